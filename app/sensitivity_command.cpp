// `hrcsim sensitivity`: Sobol' indices or Morris screening of every finding over uniform ranges
// of the scenario's unknowns (or of an analytic test function), as a tidy CSV or JSON.
#include "app/context.hpp"
#include "app/validators.hpp"
#include "app/scenario_options.hpp"
#include "app/terminal_job.hpp"

#include "common/atomic_file.hpp"
#include "jobs/sensitivity_job.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <sstream>

namespace hrcsim::app {

namespace {

struct SensitivityCommandOptions {
  ScenarioOptions scenario;
  lab::SensitivityOptions job;
  std::string models;
  std::string out;
  bool json = false;
  bool quiet = false;
};

void sensitivity(SensitivityCommandOptions& o, Context& ctx) {
  o.job.scenario_file = o.scenario.file();
  o.job.overrides = o.scenario.overrides();
  std::stringstream names(o.models);
  for (std::string m; std::getline(names, m, ',');)
    o.job.models.push_back(m);
  o.job.out = o.out;
  o.job.out_json = o.json;
  TerminalJob terminal(o.quiet, ctx.err);
  const lab::SensitivityRun run =
      terminal.run([&](const lab::JobControl& control) { return lab::run_sensitivity(o.job, control); });
  if (run.worker)
    return;
  if (run.part) {
    ctx.out << "wrote " << o.out << " (shard " << o.job.shard << "; hrcsim merge joins the parts)\n";
    return;
  }
  for (const auto& w : run.warnings)
    ctx.err << "hrcsim: warning: " << w << '\n';
  if (o.out.empty()) // with --out the job wrote it (and removed its journal)
    ctx.out << lab::sensitivity_output(run, o.json);
}

} // namespace

void add_sensitivity_command(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<SensitivityCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sensitivity", "Global sensitivity of every finding: Sobol' indices, Morris screening or Shapley effects");
  cmd->footer("Example:\n  hrcsim sensitivity --vary robot.deliver_s=0.5:2 --vary human.proximity_slowdown=0:1 --samples 256 --out indices.csv\nColumns: method, kind, level, measure, input, then S1, S1_lwr, S1_upr, ST, ST_lwr, ST_upr, noise_share (sobol; S2.. with second order) or mu_star, mu, sigma, noise_share (morris) or shapley, shapley_low, shapley_high, noise_share (shapley), then reliable (false: noise_share >= 0.5, an interval wider than 0.5, or S1/ST outside [-0.05, 1.05])");
  o->scenario.add_to(*cmd);
  cmd->add_option("--method", o->job.method,
                  "sobol (first and total indices), morris (screening) or shapley (Shapley effects of "
                  "dependent inputs: --posterior, or --function correlated-linear)")
      ->check(one_of(lab::limits::method))
      ->capture_default_str();
  cmd->add_option("--posterior", o->job.posterior,
                  "shapley: particles.csv of hrcsim posterior; its unknowns, with their correlations, are the inputs "
                  "(default for the shipped scenario: data/posterior/particles.csv)");
  cmd->add_flag("--allow-unconverged", o->job.allow_unconverged, "Use a --posterior that did not converge");
  cmd->add_option("--rho", o->job.rho, "--function correlated-linear: corr(x1, x2)")->capture_default_str();
  cmd->add_option("--vary", o->job.vary, "An input, uniform on key.path=lo:hi (repeatable)");
  cmd->add_option("--function", o->job.function,
                  "Instead of the simulator: ishigami, sobol-g or (shapley) correlated-linear (closed-form "
                  "indices, to check the estimators)")
      ->check(one_of(lab::limits::test_function));
  cmd->add_option("--samples", o->job.samples,
                  "Sobol' base samples N (a power of two; N (d + 2) evaluations); shapley: the evaluations in all")
      ->capture_default_str();
  cmd->add_option("--trajectories", o->job.trajectories, "Morris trajectories r (r (d + 1) evaluations)")
      ->capture_default_str();
  cmd->add_option("--levels", o->job.levels, "Morris grid levels (even)")->capture_default_str();
  cmd->add_option("--reps", o->job.reps, "Studies averaged per sample point")->capture_default_str();
  cmd->add_option("--bootstrap", o->job.bootstrap, "Bootstrap resamples for the Sobol' intervals")
      ->capture_default_str();
  cmd->add_flag("--second-order", o->job.second_order, "Sobol': also S2 of every pair of inputs");
  cmd->add_option("--models", o->models, "Comma list of models (default: the scenario's)");
  cmd->add_option("--alpha", o->job.alpha, "Significance level of the Tukey comparisons")->capture_default_str();
  cmd->add_option("--threads", o->job.threads, "Threads (default: all cores)")->check(integer_in(lab::limits::threads));
  cmd->add_option("--out", o->out,
                  "Output file (default: stdout); finished points are journalled to OUT.journal until it is written");
  cmd->add_flag("--resume", o->job.resume,
                "Keep the points an interrupted or killed run of this analysis finished (its --out.journal)");
  cmd->add_option("--shard", o->job.shard,
                  "K/N: compute the K-th of N shards of the design's points into the part file --out (no analysis); "
                  "hrcsim merge of the N parts writes what the unsharded run writes (with --json, the JSON)");
  cmd->add_flag("--json", o->json, "The JSON report instead of the CSV");
  cmd->add_flag("--quiet", o->quiet, "No progress bar");
  cmd->callback([o, &ctx] { sensitivity(*o, ctx); });
}

} // namespace hrcsim::app
