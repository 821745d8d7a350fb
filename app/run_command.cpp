// `hrcsim run`: simulate the study of a scenario and write the tidy tables.
#include "app/context.hpp"
#include "app/validators.hpp"
#include "app/scenario_options.hpp"

#include "common/atomic_file.hpp"
#include "lab/tables.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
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

// Per-model means of the rounds table, printed when the table goes to a file.
void print_summary(std::ostream& out, const sim::Scenario& scenario, const lab::Table& rounds) {
  const auto& columns = rounds.columns();
  const auto column = [&](const std::string& name) -> const lab::Table::Column& {
    return *std::find_if(columns.begin(), columns.end(),
                         [&](const lab::Table::Column& c) { return c.name == name; });
  };
  const auto& model = column("model");
  const auto& assembly = column("assembly_time");
  const auto& idle = column("total_idle");
  out << "model      rounds  mean assembly_time  mean total_idle\n";
  for (sim::Model m : scenario.study.models) {
    int n = 0;
    double sum_assembly = 0, sum_idle = 0;
    for (std::size_t r = 0; r < rounds.rows(); ++r)
      if (model.categories[model.codes[r]] == sim::to_string(m)) {
        ++n;
        sum_assembly += assembly.reals[r];
        sum_idle += idle.reals[r];
      }
    char line[128];
    std::snprintf(line, sizeof line, "%-9s  %6d  %18.2f  %15.2f\n",
                  std::string(sim::to_string(m)).c_str(), n, sum_assembly / n, sum_idle / n);
    out << line;
  }
}

std::string csv_text(const lab::Table& table) {
  std::ostringstream s;
  table.write_csv(s);
  return s.str();
}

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
  const lab::StudyTables tables = lab::simulate_study_tables(scenario, request);

  if (o.out.empty()) {
    tables.rounds.write_csv(ctx.out);
  } else {
    write_file_atomically(o.out, csv_text(tables.rounds));
    ctx.out << "scenario " << scenario.source << ", seed " << scenario.study.seed << ", "
            << scenario.study.subjects << " subjects: wrote " << o.out << '\n'
            << "scenario base: " << scenario.base << '\n';
    print_summary(ctx.out, scenario, tables.rounds);
  }
  if (request.cycles)
    write_file_atomically(o.cycles_out, csv_text(tables.cycles));
  if (request.trace)
    write_file_atomically(o.trace_out, csv_text(tables.trace));
  if (request.timeline)
    write_file_atomically(o.timeline_out, csv_text(tables.timeline));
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
      ->check(integer_in(1, 1024));
  cmd->callback([options, &ctx] { run(*options, ctx); });
}

} // namespace hrcsim::app
