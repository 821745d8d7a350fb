// `hrcsim run`: simulate the study of a scenario and write the tidy tables.
#include "app/context.hpp"
#include "app/validators.hpp"
#include "app/scenario_options.hpp"

#include "common/atomic_file.hpp"
#include "jobs/tables.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <map>
#include <cstdio>
#include <memory>
#include <sstream>

namespace hrcsim::app {

namespace {

struct RunOptions {
  ScenarioOptions scenario;
  std::string out;
  std::string cycles_out;
  std::string trace_out;
  std::string timeline_out;
  int threads = 0;
};

// Per-model means of the rounds, accumulated block by block in row order (the sums of one pass
// over the whole table), printed when the table goes to a file.
class RunSummary {
public:
  explicit RunSummary(const sim::Scenario& scenario) : scenario_(scenario) {}

  void add(const lab::Table& rounds) {
    const auto& columns = rounds.columns();
    const auto column = [&](const std::string& name) -> const lab::Table::Column& {
      return *std::find_if(columns.begin(), columns.end(),
                           [&](const lab::Table::Column& c) { return c.name == name; });
    };
    const auto& model = column("model");
    const auto& assembly = column("assembly_time");
    const auto& idle = column("total_idle");
    for (std::size_t r = 0; r < rounds.rows(); ++r) {
      Sums& s = sums_[model.categories[model.codes[r]]];
      ++s.n;
      s.assembly += assembly.reals[r];
      s.idle += idle.reals[r];
    }
  }

  void print(std::ostream& out) const {
    out << "model      rounds  mean assembly_time  mean total_idle\n";
    for (sim::Model m : scenario_.study.models) {
      const auto found = sums_.find(std::string(sim::to_string(m)));
      const Sums s = found == sums_.end() ? Sums{} : found->second;
      char line[128];
      std::snprintf(line, sizeof line, "%-9s  %6d  %18.2f  %15.2f\n",
                    std::string(sim::to_string(m)).c_str(), s.n, s.assembly / s.n, s.idle / s.n);
      out << line;
    }
  }

private:
  struct Sums {
    int n = 0;
    double assembly = 0, idle = 0;
  };
  const sim::Scenario& scenario_;
  std::map<std::string, Sums> sums_;
};

void run(const RunOptions& o, Context& ctx) {
  const sim::Scenario scenario = o.scenario.load(ctx.err);
  for (const std::string* path : {&o.out, &o.cycles_out, &o.trace_out, &o.timeline_out})
    if (!path->empty())
      check_writable(*path);
  lab::StudyTablesRequest request;
  request.cycles = !o.cycles_out.empty();
  request.trace = !o.trace_out.empty();
  request.timeline = !o.timeline_out.empty();
  request.threads = o.threads;

  // Every table streams to its file block by block (a temporary file, renamed once all is
  // written), so memory stays flat in the number of subjects; the rounds go to stdout without
  // --out.
  std::vector<std::unique_ptr<AtomicFile>> files;
  const auto open = [&files](const std::string& path) -> std::ostream* {
    if (path.empty())
      return nullptr;
    files.push_back(std::make_unique<AtomicFile>(path));
    return &files.back()->stream();
  };
  std::ostream* rounds_out = o.out.empty() ? &ctx.out : open(o.out);
  std::ostream* cycles_out = open(o.cycles_out);
  std::ostream* trace_out = open(o.trace_out);
  std::ostream* timeline_out = open(o.timeline_out);
  RunSummary summary(scenario);
  bool first = true;
  lab::stream_study_tables(scenario, request, [&](const lab::StudyTables& block) {
    const std::pair<std::ostream*, const lab::Table*> outputs[] = {
        {rounds_out, &block.rounds}, {cycles_out, &block.cycles}, {trace_out, &block.trace},
        {timeline_out, &block.timeline}};
    for (const auto& [out, table] : outputs) {
      if (!out)
        continue;
      if (first)
        table->write_header(*out);
      table->write_rows(*out);
    }
    first = false;
    summary.add(block.rounds);
  });
  for (auto& f : files)
    f->commit();
  if (!o.out.empty()) {
    ctx.out << "scenario " << scenario.source << ", seed " << scenario.study.seed << ", "
            << scenario.study.subjects << " subjects: wrote " << o.out << '\n'
            << "scenario base: " << scenario.base << '\n';
    summary.print(ctx.out);
  }
}

} // namespace

void add_run_command(CLI::App& app, Context& ctx) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "Simulate the study of a scenario; tidy CSV out");
  cmd->footer("Example:\n  hrcsim run --subjects 10 --set timing.interval=60 --out results.csv --timeline-out timeline.csv\nColumns: results (one row per subject-round): subject, round, model, speed_factor, assembly_time, human_idle, robot_idle, total_idle, robot_hold, robot_wait, secondary_chunks, h_idle, r_idle, c_act, f_del\n  cycles: subject, round, model, cycle, ready_time, arrival_time, handover_time, end_time, human_wait, robot_hold, predicted_end, prediction_error, alpha..theta\n  trace: subject, round, model, time, actor, kind, cycle, cube; timeline: subject, round, model, actor, state, start, end, cycle\n  (subject, round, cycle and cube count from 1; cube is NA on events of no B cube)");
  options->scenario.add_to(*cmd);
  cmd->add_option("--out", options->out, "One row per subject-round (default: stdout)");
  cmd->add_option("--cycles-out", options->cycles_out, "One row per cycle");
  cmd->add_option("--trace-out", options->trace_out, "Every event: time, actor, kind");
  cmd->add_option("--timeline-out", options->timeline_out,
                  "One row per agent state interval (for Gantt charts; scripts/plot_gantt.sh)");
  cmd->add_option("--threads", options->threads,
                  "Threads (default: all cores; subjects split over them, the same tables for any count)")
      ->check(integer_in(lab::limits::threads));
  cmd->callback([options, &ctx] { run(*options, ctx); });
}

} // namespace hrcsim::app
