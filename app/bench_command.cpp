// `hrcsim bench`: engine speed figures, hrcsim against a minimal reference heap and SimPy, run
// side by side on this machine. Figures to read, never assertions.
#include "lab/job.hpp"
#include "app/context.hpp"
#include "app/validators.hpp"

#include "sim/benchmark.hpp"
#include "stats/descriptive.hpp"
#include "stats/studentized_range.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <memory>

namespace hrcsim::app {

namespace {

struct BenchOptions {
  bool quick = false;
  bool json = false;
  int threads = 0;
};

// Runs scripts/simpy_workcell.py with the machine's python3 and reads its JSON line.
nlohmann::json simpy_figure(int subjects, int replications) {
  const std::string script = lab::shipped_file("scripts/simpy_workcell.py");
  const std::string command = "/usr/bin/python3 '" + script + "' --subjects " +
                              std::to_string(subjects) + " --replications " +
                              std::to_string(replications) + " 2>&1";
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe)
    return {{"skipped", "cannot start /usr/bin/python3"}};
  std::string text;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe))
    text += buf.data();
  const int status = ::pclose(pipe);
  try {
    auto j = nlohmann::json::parse(text.substr(text.rfind('{')));
    if (status == 0 || j.contains("skipped"))
      return j;
  } catch (const std::exception&) {
  }
  return {{"skipped", "the SimPy model failed: " + text.substr(0, 200)}};
}

struct SrangeTimes {
  double cdf_ms = 0, quantile_ms = 0; ///< per call, median over the (k, df) grid
};

// One cdf and one quantile of the studentized range, per call, on the grid k = 3, 10, 50 x df =
// 5, 30, 1000 (the one R's ptukey / qtukey were timed on: 0.1-0.4 and 0.8-3.6 ms). Each cell
// times `calls` cdfs at q spread over 0.5..1.5 x its 0.95 quantile and calls / 10 quantiles at p
// spread over 0.5..0.999; the figures are the medians over the 9 cells. The per-k tables are
// built before timing (their one-off cost, ~5-9 ms per k, is a first call's, not a call's).
SrangeTimes bench_srange(int calls) {
  using clock = std::chrono::steady_clock;
  std::vector<double> cdf_ms, quantile_ms;
  volatile double sink = 0; // volatile: the timed calls cannot be optimised away
  for (double k : {3.0, 10.0, 50.0})
    for (double df : {5.0, 30.0, 1000.0}) {
      const stats::StudentizedRange d(k, df);
      const double q95 = stats::quantile(d, 0.95);
      auto start = clock::now();
      for (int i = 0; i < calls; ++i)
        sink = sink + stats::cdf(d, q95 * (0.5 + static_cast<double>(i) / calls));
      cdf_ms.push_back(std::chrono::duration<double, std::milli>(clock::now() - start).count() / calls);
      const int quantiles = std::max(1, calls / 10);
      start = clock::now();
      for (int i = 0; i < quantiles; ++i)
        sink = sink + stats::quantile(d, 0.5 + 0.499 * static_cast<double>(i) / quantiles);
      quantile_ms.push_back(std::chrono::duration<double, std::milli>(clock::now() - start).count() /
                            quantiles);
    }
  std::sort(cdf_ms.begin(), cdf_ms.end());
  std::sort(quantile_ms.begin(), quantile_ms.end());
  return {stats::sorted_quantile(cdf_ms, 0.5), stats::sorted_quantile(quantile_ms, 0.5)};
}

void bench(const BenchOptions& o, Context& ctx) {
  const sim::Scenario scenario = sim::load_scenario(lab::shipped_file("scenarios/paper.json"));
  const int threads = lab::thread_count(o.threads);
  const std::size_t events = o.quick ? 300'000 : 3'000'000;
  const int repeats = o.quick ? 1 : 3;
  const int replications = o.quick ? 4 : 40;
  const auto hold = sim::bench_hold({1, 100, 10'000, 1'000'000}, events, repeats);
  const auto study = sim::bench_study(scenario, replications, threads, repeats);
  // hrcsim against the SimPy model of the same work cell in alternating runs, each figure the
  // median of its runs, so a noisy moment of the machine hits both alike.
  const int runs = o.quick ? 3 : 7;
  const int simpy_reps = 1;
  std::vector<double> ours, theirs, ours_events, theirs_events;
  nlohmann::json simpy;
  for (int run = 0; run < runs && !simpy.contains("skipped"); ++run) {
    const sim::StudyTiming t = sim::time_study(scenario, replications, 1);
    ours.push_back(t.subject_rounds / t.seconds);
    ours_events.push_back(t.events / t.seconds);
    simpy = simpy_figure(scenario.study.subjects, simpy_reps);
    if (simpy.contains("skipped"))
      break;
    theirs.push_back(simpy["rounds"].get<double>() / simpy["seconds"].get<double>());
    theirs_events.push_back(simpy["events_per_s"].get<double>());
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return stats::sorted_quantile(v, 0.5);
  };
  if (!simpy.contains("skipped")) {
    simpy["runs"] = runs;
    simpy["subject_rounds_per_s"] = median(theirs);
    simpy["events_per_s"] = median(theirs_events);
    simpy["hrcsim_subject_rounds_per_s"] = median(ours);
    simpy["hrcsim_events_per_s"] = median(ours_events);
    simpy["ratio"] = median(ours) / median(theirs); // subject-rounds/s: the unit of an answer
    simpy["events_ratio"] = median(ours_events) / median(theirs_events);
    simpy.erase("seconds");
    simpy.erase("events");
    simpy.erase("rounds");
  }
  const SrangeTimes srange = bench_srange(o.quick ? 100 : 1000);

  if (o.json) {
    nlohmann::json j;
    j["hrcsim"] = lab::provenance();
    for (const auto& h : hold)
      j["hold"].push_back({{"pending", h.pending},
                           {"events_per_s", h.events_per_s},
                           {"reference_events_per_s", h.reference_events_per_s}});
    j["study"] = {{"events_per_s", study.events_per_s},
                  {"subject_rounds_per_s", study.subject_rounds_per_s},
                  {"threads", study.threads},
                  {"threaded_events_per_s", study.threaded_events_per_s},
                  {"threaded_subject_rounds_per_s", study.threaded_subject_rounds_per_s},
                  {"reference_events_per_s", study.reference_events_per_s},
                  {"events_per_round", study.events_per_round},
                  {"replications", study.replications}};
    j["simpy"] = simpy;
    j["srange"] = {{"cdf_ms", srange.cdf_ms}, {"quantile_ms", srange.quantile_ms}};
    ctx.out << j.dump(2) << '\n';
    return;
  }
  char line[400];
  for (const auto& h : hold) {
    std::snprintf(line, sizeof line,
                  "hold model, %7zu pending: hrcsim %6.1f M events/s, reference binary heap %6.1f M "
                  "events/s, ratio %.2f\n",
                  h.pending, h.events_per_s / 1e6, h.reference_events_per_s / 1e6,
                  h.events_per_s / h.reference_events_per_s);
    ctx.out << line;
  }
  std::snprintf(line, sizeof line,
                "study workload (%d x %d subjects x %zu models), 1 thread: %.0f subject-rounds/s "
                "(%.1f M events/s, %.0f events/round)\n",
                study.replications, scenario.study.subjects, scenario.study.models.size(),
                study.subject_rounds_per_s, study.events_per_s / 1e6, study.events_per_round);
  ctx.out << line;
  std::snprintf(line, sizeof line,
                "study workload, %d threads: %.0f subject-rounds/s (%.1f M events/s; speed-up %.2f)\n",
                study.threads, study.threaded_subject_rounds_per_s,
                study.threaded_events_per_s / 1e6,
                study.threaded_subject_rounds_per_s / study.subject_rounds_per_s);
  ctx.out << line;
  ctx.out << "  (an event is one callback the engine runs: an arrival, a handover or attach ending, a "
             "B pick in Sensor rounds only, a B placement, a return, a chunk ending, a wake-up)\n";
  std::snprintf(line, sizeof line,
                "study workload on the reference heap, 1 thread: %.1f M events/s; engine / "
                "reference %.2f\n",
                study.reference_events_per_s / 1e6, study.events_per_s / study.reference_events_per_s);
  ctx.out << line;
  if (simpy.contains("skipped"))
    ctx.out << "simpy: skipped (" << simpy["skipped"].get<std::string>() << ")\n";
  else {
    std::snprintf(line, sizeof line,
                  "same model in SimPy %s (scripts/simpy_workcell.py), median of %d alternating runs: "
                  "%.0f subject-rounds/s against hrcsim's %.0f: hrcsim / SimPy %.0fx (events/s: %.0fx)\n",
                  simpy.value("version", "?").c_str(), simpy["runs"].get<int>(),
                  simpy["subject_rounds_per_s"].get<double>(),
                  simpy["hrcsim_subject_rounds_per_s"].get<double>(), simpy["ratio"].get<double>(),
                  simpy["events_ratio"].get<double>());
    ctx.out << line;
  }
  std::snprintf(line, sizeof line,
                "studentized range (median over k = 3,10,50 x df = 5,30,1000): cdf %.3f ms, "
                "quantile %.3f ms per call\n",
                srange.cdf_ms, srange.quantile_ms);
  ctx.out << line;
}

} // namespace

void add_bench_command(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand("bench", "Speed: hold model, study workload, reference heap, SimPy; studentized range cdf and quantile");
  cmd->footer("Example:\n  hrcsim bench --quick --json\nFigures: events and subject-rounds per second (one thread and all), the ratio to SimPy on the same machine, studentized-range cdf and quantile in ms");
  cmd->add_flag("--quick", o->quick, "A smaller run (a few seconds)");
  cmd->add_flag("--json", o->json, "Print the figures as JSON");
  cmd->add_option("--threads", o->threads, "Threads for the threaded figure (default: all cores)")
      ->check(integer_in(1, 1024));
  cmd->callback([o, &ctx] { bench(*o, ctx); });
}

} // namespace hrcsim::app
