// `hrcsim calibrate`: fit the free parameters (population, robot timings) to the paper's
// figures and write them as the shipped defaults, with the fit's residuals.
#include "app/context.hpp"
#include "app/terminal_job.hpp"
#include "app/validators.hpp"

#include "common/format.hpp"
#include "jobs/calibrate_job.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <memory>

namespace hrcsim::app {

namespace {

struct CalibrateCommandOptions {
  lab::CalibrateJobOptions job;
  bool quiet = false;
  std::size_t stop_after_units = 0; // hidden: simulates Ctrl-C after this many starts (tests)
};

void calibrate(const CalibrateCommandOptions& options, Context& ctx) {
  const lab::CalibrateJobOptions& o = options.job;
  TerminalJob terminal(options.quiet, ctx.err, options.stop_after_units);
  const lab::CalibrationRun run =
      terminal.run([&](const lab::JobControl& control) { return lab::run_calibration(o, control); });
  if (run.worker)
    return; // an MPI worker rank: rank 0 writes
  const auto& problem = run.problem;
  const auto& fit = run.fit;
  char line[200];
  ctx.out << "hrcsim calibrate: " << fit.algorithm << ", " << fit.evaluations
          << " evaluations, objective (sum of squared scaled residuals) " << fit.objective << "\n";
  std::snprintf(line, sizeof line, "  %-32s %10s %10s %10s %10s\n", "parameter", "lower", "upper",
                "start", "fitted");
  ctx.out << line;
  for (std::size_t i = 0; i < problem.parameters.size(); ++i) {
    std::snprintf(line, sizeof line, "  %-32s %10.4g %10.4g %10.4g %10.4g\n",
                  problem.parameters[i].path.c_str(), problem.parameters[i].lower,
                  problem.parameters[i].upper, fit.start[i], fit.values[i]);
    ctx.out << line;
  }
  std::snprintf(line, sizeof line, "  %-42s %10s %10s %9s\n", "target", "paper", "simulated",
                "residual");
  ctx.out << line;
  for (std::size_t i = 0; i < problem.targets.size(); ++i) {
    std::snprintf(line, sizeof line, "  %-42s %10.4g %10.4g %9.3f\n", problem.targets[i].name.c_str(),
                  problem.targets[i].value, fit.simulated[i], fit.residuals[i]);
    ctx.out << line;
  }
  if (!run.holdout.targets.empty()) {
    ctx.out << "held out: replications 0.." << run.holdout.replications - 1 << " of seed "
            << run.holdout.seed << " (the fit used 0.." << std::max(o.replications, o.polish_replications) - 1
            << " of the scenario's seed)\n";
    std::snprintf(line, sizeof line, "  %-42s %10s %10s %8s %9s\n", "target", "paper", "mean", "se",
                  "residual");
    ctx.out << line;
    for (const auto& t : run.holdout.targets) {
      std::snprintf(line, sizeof line, "  %-42s %10.4g %10.4g %8.3f %9.3f\n", t.name.c_str(),
                    t.target, t.mean, t.se, t.residual);
      ctx.out << line;
    }
  }
  if (run.identifiability) {
    ctx.out << "profile intervals (from the fit outward until the objective rises by "
            << run.identifiability->profile_margin << ", the others re-fitted)\n";
    for (std::size_t i = 0; i < problem.parameters.size(); ++i) {
      const auto& pr = run.identifiability->profiles[i];
      const std::string side = pr.lower_bounded && pr.upper_bounded ? " (both bounds)"
                               : pr.lower_bounded                   ? " (lower bound)"
                               : pr.upper_bounded                   ? " (upper bound)"
                                                                    : "";
      std::snprintf(line, sizeof line, "  %-32s %10.4g [%.4g, %.4g]  %s%s\n",
                    problem.parameters[i].path.c_str(), fit.values[i], pr.lower, pr.upper, pr.status.c_str(),
                    pr.status == "bounded by the prior" ? side.c_str() : "");
      ctx.out << line;
    }
    ctx.out << "singular values of the range-scaled Jacobian:";
    for (double v : run.identifiability->singular_values)
      ctx.out << ' ' << format_printf("%.3g", v);
    ctx.out << '\n';
  }
  if (!o.out.empty())
    ctx.out << "wrote " << o.out << '\n';
  else
    ctx.out << run.fitted.dump(2) << '\n';
}

} // namespace

void add_calibrate_command(CLI::App& app, Context& ctx) {
  auto options = std::make_shared<CalibrateCommandOptions>();
  lab::CalibrateJobOptions* o = &options->job;
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "Fit population and robot timings to the paper's figures (NLopt, CRN)");
  cmd->footer("Example:\n  hrcsim calibrate --scenario scenarios/calibration_start.json --out fitted.json --report report.json\nOutputs: --out a partial scenario of the fitted keys (include it from a scenario file); --report the parameters, residuals and hold-out figures as JSON");
  cmd->add_option("--scenario", o->scenario_file, "Starting scenario (default: scenarios/paper.json)");
  cmd->add_option("--set", o->overrides, "Override a scenario value before fitting (repeatable)");
  cmd->add_option("--targets", o->targets_file, "Targets (default: data/paper_targets.json)");
  cmd->add_option("--free", o->free,
                  "A parameter to fit, key.path=lower:upper (repeatable; default: the eight unknowns "
                  "of data/priors.json, within their supports)");
  cmd->add_option("--priors", o->priors_file,
                  "The unknowns' priors; the fit stays inside their supports (default: data/priors.json; not with --free)");
  cmd->add_option("--replications", o->replications, "Replications per evaluation (common random numbers)")
      ->check(integer_in(lab::limits::replications))
      ->capture_default_str();
  cmd->add_option("--max-evals", o->max_evaluations, "Objective evaluations per local search")
      ->check(integer_in(lab::limits::max_evaluations))
      ->capture_default_str();
  cmd->add_option("--starts", o->starts, "Local searches (the scenario's values, then Halton points)")
      ->check(integer_in(lab::limits::starts))
      ->capture_default_str();
  cmd->add_option("--global-evals", o->global_evaluations,
                  "Evaluations of a global search (CRS2) whose best point is one more start")
      ->check(integer_in(lab::limits::global_evaluations))
      ->capture_default_str();
  cmd->add_option("--global-replications", o->global_replications,
                  "Replications per global-search evaluation (default: --replications)")
      ->check(integer_in(lab::limits::global_replications));
  cmd->add_option("--polish-replications", o->polish_replications,
                  "A last local search from the best fit over this many replications (0: none)")
      ->check(integer_in(lab::limits::polish_replications))
      ->capture_default_str();
  cmd->add_option("--polish-evals", o->polish_evaluations, "Evaluations of that last search")
      ->check(integer_in(lab::limits::polish_evaluations))
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "Threads (default: all cores)")->check(integer_in(lab::limits::threads));
  cmd->add_option("--holdout", o->holdout,
                  "Held-out replications that judge the fit out of sample (0: none)")
      ->check(integer_in(lab::limits::holdout))
      ->capture_default_str();
  cmd->add_option("--holdout-seed", o->holdout_seed,
                  "Seed of the held-out replications (not the scenario's, which the fit uses)")
      ->capture_default_str();
  cmd->add_flag("--no-identifiability", [o](std::int64_t) { o->identifiability = false; },
                "Leave the Jacobian, singular values and profile intervals out of --report");
  cmd->add_option("--profile-points", o->profile_points,
                  "Profile steps from a bound to the other (the walk's step: range / (points - 1))")
      ->check(integer_in(lab::limits::profile_points))
      ->capture_default_str();
  cmd->add_option("--profile-evals", o->profile_evaluations,
                  "Evaluations re-fitting the other parameters at each profile point")
      ->check(integer_in(lab::limits::profile_evaluations))
      ->capture_default_str();
  cmd->add_option("--out", o->out, "Write the fitted partial scenario here (e.g. data/calibrated.json)");
  cmd->add_option("--report", o->report, "Write the fit's parameters and residuals here");
  cmd->add_option("--posterior-summary", o->posterior_summary,
                  "posterior.json of hrcsim posterior: the report's profiles also give each unknown's "
                  "posterior 90 % width and its ratio to the prior's");
  cmd->add_option("--inside-posterior", o->inside_posterior,
                  "posterior.json of hrcsim posterior: search each unknown only inside its posterior 90 % "
                  "interval, so the fitted point is a credible one (also the --posterior-summary unless given)");
  cmd->add_flag("--resume", o->resume,
                "Keep the starts and profiles a stopped run journalled beside --report (or --out) and run the rest");
  cmd->add_flag("--quiet", options->quiet, "No progress bar");
  cmd->add_option("--stop-after-units", options->stop_after_units)->group("");
  cmd->callback([options, &ctx] { calibrate(*options, ctx); });
}

} // namespace hrcsim::app
