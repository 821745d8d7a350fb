// `hrcsim sweep`: vary scenario parameters over a full grid, replicate the study at each point,
// and write one tidy row per (point, model, measure) plus per-point Tukey significance shares.
#include "app/context.hpp"
#include "app/validators.hpp"
#include "app/scenario_options.hpp"
#include "app/terminal_job.hpp"

#include "jobs/sweep_job.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <sstream>

namespace hrcsim::app {

namespace {

struct SweepOptions {
  ScenarioOptions scenario;
  lab::SweepJobOptions job;
  std::string models;
  bool quiet = false;
  std::size_t stop_after_units = 0; // hidden: simulates Ctrl-C after this many units (tests)
};

void sweep(SweepOptions& o, Context& ctx) {
  lab::SweepJobOptions& job = o.job;
  job.scenario_file = o.scenario.file();
  job.overrides = o.scenario.overrides();
  job.command = ctx.command;
  job.models.clear();
  std::stringstream names(o.models);
  for (std::string m; std::getline(names, m, ',');)
    job.models.push_back(m);

  TerminalJob terminal(o.quiet, ctx.err, o.stop_after_units);
  terminal.run([&](const lab::JobControl& control) {
    return lab::run_sweep_job(job, control, [&](const std::string& text) { ctx.out << text; });
  });
}

} // namespace

void add_sweep_command(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sweep", "Vary scenario parameters over a grid; replicate the study at every point");
  cmd->footer("Example:\n  hrcsim sweep --vary timing.interval=40:120:5 --reps 20 --out sweep.csv --raw raw.csv\nColumns: the swept paths, kind (model or comparison), level, measure, n, mean, sd, ci_low, ci_high, significant_share; --raw: the swept paths, rep, then the run columns");
  o->scenario.add_to(*cmd);
  cmd->add_option("--vary", o->job.vary, "key.path=from:to:step or key.path=a,b,c (repeatable: a full grid)")
      ->required();
  cmd->add_option("--reps", o->job.reps, "Replications of the study per point")
      ->check(integer_in(lab::limits::study_reps))
      ->capture_default_str();
  cmd->add_option("--models", o->models, "Comma list of models (default: the scenario's)");
  cmd->add_option("--threads", o->job.threads, "Threads (default: all cores)")->check(integer_in(lab::limits::threads));
  cmd->add_option("--alpha", o->job.alpha, "Significance level of the Tukey comparisons")
      ->check(CLI::Range(1e-12, 0.5))
      ->capture_default_str();
  cmd->add_option("--out", o->job.out, "Summary CSV (default: stdout)");
  cmd->add_option("--raw", o->job.raw, "Every subject-round, streamed");
  cmd->add_option("--report", o->job.report,
                  "Also a self-contained HTML report (figures as inline SVG, the comparisons)");
  cmd->add_option("--posterior", o->job.posterior,
                  "particles.csv of hrcsim posterior: each replication draws the unknowns from it "
                  "(adds q05, q95 and prob_less, and a first line '# posterior: {provenance}'); "
                  "default for the shipped scenario: data/posterior/particles.csv");
  cmd->add_flag("--point", o->job.point,
                "Answer at the scenario's own values (Monte Carlo precision at one parameter point, "
                "said in the CSV's first line), not over the posterior");
  cmd->add_flag("--allow-unconverged", o->job.allow_unconverged,
                "Use a --posterior that did not converge (its verdict goes into the CSV's first line)");
  cmd->add_flag("--quiet", o->quiet, "No progress bar");
  cmd->add_option("--shard", o->job.shard,
                  "K/N: run the K-th of N shards of the grid into the part file --out "
                  "(hrcsim merge joins them)");
  cmd->add_flag("--resume", o->job.resume,
                "Keep the points an interrupted or killed run of this sweep finished (its --out.journal)");
  cmd->add_option("--stop-after-units", o->stop_after_units)->group("");
  cmd->callback([o, &ctx] { sweep(*o, ctx); });
}

} // namespace hrcsim::app
