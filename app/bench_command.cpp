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
#include <ostream>
#include <string>
#include <vector>

namespace hrcsim::app {

namespace {

struct BenchOptions {
  bool quick = false;
  bool json = false;
  int threads = 0;
  std::string simpy4_path; ///< SimPy 4's folder; empty: HRCSIM_SIMPY4 or the path
};

// Runs scripts/simpy_workcell.py with the machine's python3 for one SimPy API (2: Debian's 2.3;
// 4: SimPy 4 from `simpy4_path`, HRCSIM_SIMPY4 or the path) and reads its JSON line.
nlohmann::json simpy_figure(int api, const std::string& simpy4_path, int subjects, int replications) {
  const std::string script = lab::shipped_file("scripts/simpy_workcell.py");
  std::string command = "/usr/bin/python3 '" + script + "' --simpy " + std::to_string(api) +
                        " --subjects " + std::to_string(subjects) + " --replications " +
                        std::to_string(replications);
  if (api == 4 && !simpy4_path.empty())
    command += " --simpy4-path '" + simpy4_path + "'";
  command += " 2>&1";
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

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return stats::sorted_quantile(v, 0.5);
}

// One SimPy API's runs, each beside the hrcsim run just before it.
struct SimPyRuns {
  int api = 2;
  nlohmann::json last;                  ///< the last run's line, or {"skipped": why}
  std::vector<double> rounds_per_s, events_per_s;
  std::vector<double> ratios;           ///< hrcsim / SimPy subject-rounds/s, run by run

  bool skipped() const { return last.contains("skipped"); }

  nlohmann::json figures(const std::vector<double>& ours, const std::vector<double>& ours_events) const {
    if (skipped())
      return last;
    nlohmann::json j = last;
    j.erase("seconds");
    j.erase("events");
    j.erase("rounds");
    j["runs"] = ratios.size();
    j["subject_rounds_per_s"] = median_of(rounds_per_s);
    j["events_per_s"] = median_of(events_per_s);
    j["hrcsim_subject_rounds_per_s"] = median_of(ours);
    j["hrcsim_events_per_s"] = median_of(ours_events);
    j["ratio"] = median_of(ours) / median_of(rounds_per_s); // subject-rounds/s: the unit of an answer
    j["events_ratio"] = median_of(ours_events) / median_of(events_per_s);
    // The spread a single figure hides: this machine's speed wanders from minute to minute.
    const auto [low, high] = std::minmax_element(ratios.begin(), ratios.end());
    j["ratio_per_run"] = {{"min", *low}, {"median", median_of(ratios)}, {"max", *high}, {"all", ratios}};
    return j;
  }
};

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
  return {median_of(cdf_ms), median_of(quantile_ms)};
}

struct BenchFigures {
  std::vector<sim::HoldFigure> hold;
  sim::StudyFigure study;
  nlohmann::json simpy2, simpy4;
  SrangeTimes srange;
};

// hrcsim against the SimPy models of the same work cell (SimPy 2.3 and 4) in alternating runs,
// each figure the median of its runs, so a noisy moment of the machine hits all alike; each run's
// ratio is to the hrcsim run just before it.
std::array<nlohmann::json, 2> simpy_figures(const BenchOptions& o, const sim::Scenario& scenario, int replications) {
  const int runs = o.quick ? 3 : 7;
  const int simpy_reps = o.quick ? 1 : 3;
  std::vector<double> ours, ours_events;
  std::array<SimPyRuns, 2> simpy;
  simpy[1].api = 4;
  for (int run = 0; run < runs; ++run) {
    const sim::StudyTiming t = sim::time_study(scenario, replications, 1);
    ours.push_back(t.subject_rounds / t.seconds);
    ours_events.push_back(t.events / t.seconds);
    for (SimPyRuns& s : simpy) {
      if (run > 0 && s.skipped())
        continue;
      s.last = simpy_figure(s.api, o.simpy4_path, scenario.study.subjects, simpy_reps);
      if (s.skipped())
        continue;
      s.rounds_per_s.push_back(s.last["rounds"].get<double>() / s.last["seconds"].get<double>());
      s.events_per_s.push_back(s.last["events_per_s"].get<double>());
      s.ratios.push_back(ours.back() / s.rounds_per_s.back());
    }
  }
  return {simpy[0].figures(ours, ours_events), simpy[1].figures(ours, ours_events)};
}

BenchFigures measure(const BenchOptions& o, const sim::Scenario& scenario) {
  const int threads = lab::thread_count(o.threads);
  const std::size_t events = o.quick ? 300'000 : 3'000'000;
  const int repeats = o.quick ? 1 : 3;
  const int replications = o.quick ? 4 : 40;
  BenchFigures f;
  f.hold = sim::bench_hold({1, 100, 10'000, 1'000'000}, events, repeats);
  f.study = sim::bench_study(scenario, replications, threads, repeats);
  auto [simpy2, simpy4] = simpy_figures(o, scenario, replications);
  f.simpy2 = std::move(simpy2);
  f.simpy4 = std::move(simpy4);
  f.srange = bench_srange(o.quick ? 100 : 1000);
  return f;
}

nlohmann::json bench_json(const BenchFigures& f) {
  nlohmann::json j;
  j["hrcsim"] = lab::provenance();
  for (const auto& h : f.hold)
    j["hold"].push_back({{"pending", h.pending},
                         {"events_per_s", h.events_per_s},
                         {"reference_events_per_s", h.reference_events_per_s}});
  const auto& study = f.study;
  j["study"] = {{"events_per_s", study.events_per_s},
                {"subject_rounds_per_s", study.subject_rounds_per_s},
                {"threads", study.threads},
                {"threaded_events_per_s", study.threaded_events_per_s},
                {"threaded_subject_rounds_per_s", study.threaded_subject_rounds_per_s},
                {"reference_events_per_s", study.reference_events_per_s},
                {"events_per_round", study.events_per_round},
                {"replications", study.replications}};
  j["simpy"] = f.simpy2;
  j["simpy4"] = f.simpy4;
  j["srange"] = {{"cdf_ms", f.srange.cdf_ms}, {"quantile_ms", f.srange.quantile_ms}};
  return j;
}

void print_engine_figures(std::ostream& out, const BenchFigures& f, const sim::Scenario& scenario) {
  char line[400];
  for (const auto& h : f.hold) {
    std::snprintf(line, sizeof line,
                  "hold model, %7zu pending: hrcsim %6.1f M events/s, reference binary heap %6.1f M "
                  "events/s, ratio %.2f\n",
                  h.pending, h.events_per_s / 1e6, h.reference_events_per_s / 1e6,
                  h.events_per_s / h.reference_events_per_s);
    out << line;
  }
  const auto& study = f.study;
  std::snprintf(line, sizeof line,
                "study workload (%d x %d subjects x %zu models), 1 thread: %.0f subject-rounds/s "
                "(%.1f M events/s, %.0f events/round)\n",
                study.replications, scenario.study.subjects, scenario.study.models.size(),
                study.subject_rounds_per_s, study.events_per_s / 1e6, study.events_per_round);
  out << line;
  std::snprintf(line, sizeof line,
                "study workload, %d threads: %.0f subject-rounds/s (%.1f M events/s; speed-up %.2f)\n",
                study.threads, study.threaded_subject_rounds_per_s,
                study.threaded_events_per_s / 1e6,
                study.threaded_subject_rounds_per_s / study.subject_rounds_per_s);
  out << line;
  out << "  (an event is one callback the engine runs: an arrival, a handover or attach ending, a "
         "B pick in Sensor rounds only, a B placement, a return, a chunk ending, a wake-up)\n";
  std::snprintf(line, sizeof line,
                "study workload on the reference heap, 1 thread: %.1f M events/s; engine / "
                "reference %.2f\n",
                study.reference_events_per_s / 1e6, study.events_per_s / study.reference_events_per_s);
  out << line;
}

void print_comparisons(std::ostream& out, const BenchFigures& f) {
  char line[400];
  for (const nlohmann::json* figures : {&f.simpy2, &f.simpy4}) {
    const char* which = figures == &f.simpy2 ? "simpy" : "simpy4";
    const auto& s = *figures;
    if (s.contains("skipped")) {
      out << which << ": skipped (" << s["skipped"].get<std::string>() << ")\n";
      continue;
    }
    const auto& per = s["ratio_per_run"];
    std::snprintf(line, sizeof line,
                  "same model in SimPy %s (scripts/simpy_workcell.py), median of %d alternating runs: "
                  "%.0f subject-rounds/s against hrcsim's %.0f: hrcsim / SimPy %.0fx (per run %.0f-%.0fx; "
                  "events/s: %.0fx)\n",
                  s.value("version", "?").c_str(), s["runs"].get<int>(), s["subject_rounds_per_s"].get<double>(),
                  s["hrcsim_subject_rounds_per_s"].get<double>(), s["ratio"].get<double>(),
                  per["min"].get<double>(), per["max"].get<double>(), s["events_ratio"].get<double>());
    out << line;
  }
  std::snprintf(line, sizeof line,
                "studentized range (median over k = 3,10,50 x df = 5,30,1000): cdf %.3f ms, "
                "quantile %.3f ms per call\n",
                f.srange.cdf_ms, f.srange.quantile_ms);
  out << line;
}

void bench(const BenchOptions& o, Context& ctx) {
  const sim::Scenario scenario = sim::load_scenario(lab::shipped_file("scenarios/paper.json"));
  const BenchFigures figures = measure(o, scenario);
  if (o.json) {
    ctx.out << bench_json(figures).dump(2) << '\n';
    return;
  }
  print_engine_figures(ctx.out, figures, scenario);
  print_comparisons(ctx.out, figures);
}

} // namespace

void add_bench_command(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand("bench", "Speed: hold model, study workload, reference heap, SimPy; studentized range cdf and quantile");
  cmd->footer("Example:\n  hrcsim bench --quick --json\nFigures: events and subject-rounds per second (one thread and all), the ratios to SimPy 2.3 and 4 on the same machine, with their spread over runs, studentized-range cdf and quantile in ms");
  cmd->add_flag("--quick", o->quick, "A smaller run (a few seconds)");
  cmd->add_flag("--json", o->json, "Print the figures as JSON");
  cmd->add_option("--threads", o->threads, "Threads for the threaded figure (default: all cores)")
      ->check(integer_in(lab::limits::threads));
  cmd->add_option("--simpy4", o->simpy4_path,
                  "Folder holding SimPy 4's simpy/ package (default: HRCSIM_SIMPY4, or import simpy; "
                  "Debian packages only SimPy 2.3)");
  cmd->callback([o, &ctx] { bench(*o, ctx); });
}

} // namespace hrcsim::app
