// `hrcsim validate --leave-one-out --out DIR`: does the posterior predict each published figure
// when it is not given that figure? Prints the table of DIR/loo.json and the coverage.
#include "app/context.hpp"
#include "app/scenario_options.hpp"
#include "app/terminal_job.hpp"
#include "app/validators.hpp"

#include "common/format.hpp"
#include "jobs/validate_job.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <memory>
#include <unistd.h>

namespace hrcsim::app {

namespace {

struct ValidateCommandOptions {
  ScenarioOptions scenario;
  lab::ValidateOptions job;
  bool leave_one_out = false;
  bool quiet = false;
  bool no_statements = false;
};

void validate(ValidateCommandOptions& o, Context& ctx) {
  if (!o.leave_one_out)
    throw lab::OptionError("validate: name the check, --leave-one-out (the only one so far)");
  if (o.job.out_dir.empty())
    throw lab::OptionError("validate --leave-one-out: --out DIR is required (DIR/loo.json)");
  o.job.posterior.scenario_file = o.scenario.file();
  o.job.posterior.overrides = o.scenario.overrides();
  o.job.statements = !o.no_statements;
  // Ctrl-C and warnings as every long command has them; stage lines instead of a bar (each stage's
  // sampler would restart one).
  TerminalJob terminal(/*quiet=*/true, ctx.err);
  const bool say = !o.quiet && ::isatty(STDERR_FILENO);
  const lab::ValidateRun run = terminal.run([&](const lab::JobControl& control) {
    return lab::run_leave_one_out(o.job, control, [&](const std::string& stage) {
      if (say)
        ctx.err << "hrcsim validate: " << stage << '\n';
    });
  });
  if (run.worker)
    return;
  const auto& r = run.report;
  auto& out = ctx.out;
  out << "hrcsim validate --leave-one-out: each figure predicted by the posterior given the others ("
      << r["draws"].get<int>() << " studies of the paper's size per figure)\n";
  char line[240];
  std::snprintf(line, sizeof line, "  %-40s %9s %9s %9s %9s  %-9s %s\n", "left out", "paper", "q05", "median", "q95",
                "inside 90", "its posterior");
  out << line;
  for (const auto& t : r["targets"]) {
    std::snprintf(line, sizeof line, "  %-40s %9.4g %9.4g %9.4g %9.4g  %-9s %s\n",
                  t["target"].get<std::string>().c_str(), t["paper"].get<double>(), t["q05"].get<double>(),
                  t["q50"].get<double>(), t["q95"].get<double>(), t["inside_90"].get<bool>() ? "yes" : "NO",
                  t["posterior"]["converged"].get<bool>()
                      ? ("converged, ESS " + format_rounded(t["posterior"]["ess"].get<double>(), 4)).c_str()
                      : "NOT converged");
    out << line;
  }
  out << "  coverage: " << r["coverage"]["inside"].get<int>() << " of " << r["coverage"]["of"].get<int>()
      << " figures inside their 90 % predictive interval (about 90 % is what a well-specified model gives)\n";
  if (o.job.statements)
    out << "statements that are no calibration target, given every figure: posterior predictive probability "
           "that one study reproduces them [95 %]\n";
  for (const auto& s : r["statements"]) {
    const auto& ci = s["probability_95"];
    std::snprintf(line, sizeof line, "  %-62s %6.1f%% [%.1f, %.1f]%s\n", s["claim"].get<std::string>().c_str(),
                  100 * s["probability"].get<double>(), 100 * ci[0].get<double>(), 100 * ci[1].get<double>(),
                  s["satisfiable"].get<bool>() ? "" : "  (not satisfiable with the other claims)");
    out << line;
  }
  if (!r["all_converged"].get<bool>())
    out << "warning: not every posterior converged (see each row's posterior in loo.json): raise "
           "--max-simulations before reading the coverage\n";
  out << "wrote " << o.job.out_dir << "/loo.json\n";
}

} // namespace

void add_validate_command(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<ValidateCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "validate", "Validation on figures the fit never saw: the posterior given all but one, predicting it");
  cmd->footer("Example:\n  hrcsim validate --leave-one-out --out loo/\nFiles of --out: loo.json (per target: "
              "paper, q05, q50, q95, inside_90, its posterior's verdict; the coverage; the statements' "
              "probabilities)");
  o->scenario.add_to(*cmd);
  cmd->add_flag("--leave-one-out", o->leave_one_out, "Each calibration target predicted by the posterior given the others");
  cmd->add_option("--targets", o->job.posterior.targets_file, "The paper's figures (default: data/paper_targets.json)");
  cmd->add_option("--free", o->job.posterior.free,
                  "An unknown with a uniform prior, key.path=lower:upper (repeatable; default: the eight unknowns of data/priors.json)");
  cmd->add_option("--priors", o->job.posterior.priors_file,
                  "The unknowns' priors, each with its source (default: data/priors.json; not with --free)");
  cmd->add_option("--particles", o->job.posterior.abc.particles, "Particles per posterior")
      ->check(integer_in(lab::limits::particles))
      ->capture_default_str();
  cmd->add_option("--max-simulations", o->job.posterior.abc.max_simulations, "Simulation budget per posterior")
      ->capture_default_str();
  cmd->add_option("--min-acceptance", o->job.posterior.abc.min_acceptance,
                  "Stop a posterior after a generation whose acceptance rate is below this")
      ->capture_default_str();
  cmd->add_option("--kernel-scale", o->job.posterior.abc.kernel_scale,
                  "Multiply every posterior's kernel covariances by this (as posterior --kernel-scale)")
      ->capture_default_str();
  cmd->add_flag("--recycle", o->job.posterior.abc.recycle,
                "Each posterior pools every generation's particles within its final tolerance (as posterior --recycle)");
  cmd->add_option("--draws", o->job.draws, "Predictive studies per left-out figure and for the statements")
      ->check(integer_in(lab::limits::validate_draws))
      ->capture_default_str();
  cmd->add_flag("--no-statements", o->no_statements,
                "Only the left-out figures: no posterior given every figure, no statements (for synthetic truths)");
  cmd->add_option("--threads", o->job.posterior.abc.threads, "Threads (default: all cores)")->check(integer_in(lab::limits::threads));
  cmd->add_option("--out", o->job.out_dir, "The folder of loo.json");
  cmd->add_flag("--quiet", o->quiet, "No stage lines");
  cmd->add_flag("--resume", o->job.resume,
                "Keep the stages an interrupted run of the same validation finished (DIR.journal)");
  cmd->callback([o, &ctx] { validate(*o, ctx); });
}

} // namespace hrcsim::app
