// `hrcsim plan`: how many subjects a study needs for each of the paper's claims to come out
// again, as assurance over the shipped posterior (or power at a point, or the paired-t check).
#include "app/context.hpp"
#include "app/scenario_options.hpp"
#include "app/terminal_job.hpp"
#include "app/validators.hpp"

#include "common/atomic_file.hpp"
#include "common/format.hpp"
#include "jobs/html_report.hpp"
#include "jobs/plan_job.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

namespace hrcsim::app {

namespace {

struct PlanCommandOptions {
  ScenarioOptions scenario;
  lab::PlanOptions job;
  std::string report;
  bool json = false;
  bool quiet = false;
  std::size_t stop_after_units = 0; // hidden: simulates Ctrl-C after this many studies (tests)
};

std::string subjects_text(const nlohmann::json& x) {
  return x.is_null() ? std::string("not within the range") : format_printf("%.1f", x.get<double>());
}

void plan(PlanCommandOptions& o, Context& ctx) {
  if (o.job.function.empty()) {
    o.job.scenario_file = o.scenario.file();
    o.job.overrides = o.scenario.sets; // the seed is the job's own option, the subjects its axis
  }
  if (o.scenario.seed) {
    o.job.seed = *o.scenario.seed;
    o.job.seed_given = true;
  }
  if (!o.job.shard.empty() && (!o.report.empty() || o.json))
    throw lab::PartError("--shard writes a part file only: --report and --json come from the merged plan");
  for (const std::string* path : {&o.job.out, &o.report})
    if (!path->empty())
      check_writable(*path);
  TerminalJob terminal(o.quiet, ctx.err, o.stop_after_units);
  const lab::PlanRun run = terminal.run([&](const lab::JobControl& control) { return lab::run_plan(o.job, control); });
  if (run.worker)
    return; // an MPI worker rank: rank 0 writes
  if (run.part) {
    ctx.out << "wrote " << o.job.out << " (shard " << o.job.shard << "; hrcsim merge joins the parts)\n";
    return;
  }
  if (!o.report.empty())
    write_file_atomically(o.report, lab::plan_report_html(run, ctx.command));
  auto& out = ctx.out;
  if (o.json) {
    out << run.report.dump(2) << '\n';
    return;
  }
  out << "hrcsim plan: " << (run.mode == "assurance" ? "assurance (each study's unknowns drawn from the posterior)"
                                                      : "power (every study at the same parameter point)")
      << ", " << run.rows.front().reps << " studies per number of subjects, seed " << run.seed
      << (run.analysis == "rm" ? ", analysed as repeated measures (Holm-adjusted paired t tests judge the pairs)" : "")
      << "\n";
  for (const auto& claim : run.not_judged)
    out << "not judged under --analysis " << run.analysis << " (no test for it there): " << claim << '\n';
  if (!run.posterior.is_null())
    out << "posterior " << run.posterior["file"].get<std::string>() << " (sha256 "
        << run.posterior["sha256"].get<std::string>().substr(0, 12) << "), "
        << (run.posterior["converged"].get<bool>() ? "converged" : "NOT converged") << "\n";
  char line[260];
  std::snprintf(line, sizeof line, "  %-62s %8s  %-28s %s\n", "claim", "subjects", "P(reproduced) [Wilson 95 %]",
                "95 % CI half-width");
  out << line;
  for (const auto& r : run.rows) {
    const std::string probability = format_printf("%5.1f%%", 100 * r.probability) +
                                    format_printf(" [%.1f, ", 100 * r.low) + format_printf("%.1f]", 100 * r.high);
    const std::string width = std::isnan(r.ci_half_width_pp) ? "" : format_printf("+-%.2f pp", r.ci_half_width_pp);
    std::snprintf(line, sizeof line, "  %-62s %8d  %-28s %s\n", r.claim.c_str(), r.subjects, probability.c_str(),
                  width.c_str());
    out << line;
  }
  if (std::any_of(run.rows.begin(), run.rows.end(), [](const lab::PlanRow& r) { return !std::isnan(r.ci_half_width_pp); }))
    out << "(95 % CI half-width: the mean over the studies of "
        << (run.analysis == "rm" ? "the paired t test's 95 % interval" : "Tukey's simultaneous interval")
        << " for the difference, in pp of the reference model's mean)\n";
  out << "subjects needed (interpolated; interval: where the Wilson bounds cross)\n";
  for (const auto& t : run.report["n_for"]) {
    // Reached at the smallest number tried: that number is an upper bound, not a crossing.
    const std::string n = t["at_smallest"].get<bool>() ? "<= " + subjects_text(t["subjects"])
                                                        : subjects_text(t["subjects"]);
    std::snprintf(line, sizeof line, "  %-62s P >= %.1f: %s [%s, %s]\n", t["claim"].get<std::string>().c_str(),
                  t["target"].get<double>(), n.c_str(), subjects_text(t["low"]).c_str(),
                  subjects_text(t["high"]).c_str());
    out << line;
  }
  if (!o.job.out.empty())
    out << "wrote " << o.job.out << '\n';
  if (!o.report.empty())
    out << "wrote " << o.report << '\n';
}

} // namespace

void add_plan_command(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<PlanCommandOptions>();
  auto* cmd = app.add_subcommand(
      "plan", "How many subjects a study needs: each claim's probability of reproducing, per number of subjects");
  cmd->footer("Example:\n  hrcsim plan --subjects 20:120:20 --reps 200 --out plan.csv\n"
              "Columns of --out: subjects, claim, probability, low, high, reps, mode (assurance or power), "
              "ci_half_width_pp (percent claims: the expected half-width of their 95 % interval)");
  // --scenario, --seed and --set as everywhere; --subjects is the axis here, not one number.
  cmd->add_option("--scenario", o->scenario.path, "Scenario JSON (default: scenarios/paper.json)");
  cmd->add_option("--seed", o->scenario.seed,
                  "The studies' seed (default: the scenario's seed-study seed, 900001 for the shipped one)")
      ->check(non_negative_integer());
  cmd->add_option("--set", o->scenario.sets, "Overrides any scenario value: key.path=value (repeatable)");
  cmd->add_option("--subjects", o->job.subjects, "Numbers of subjects, from:to:step or a,b,c")->required();
  cmd->add_option("--reps", o->job.reps, "Simulated studies per number of subjects")
      ->check(integer_in(lab::limits::study_reps))
      ->capture_default_str();
  cmd->add_option("--posterior", o->job.posterior,
                  "particles.csv of hrcsim posterior (default for the shipped scenario: data/posterior/particles.csv)");
  cmd->add_flag("--point", o->job.point, "Classic power at the scenario's values, not assurance over the posterior");
  cmd->add_flag("--allow-unconverged", o->job.allow_unconverged, "Use a --posterior that did not converge");
  cmd->add_option("--analysis", o->job.analysis,
                  "How each study is analysed: paper (block ANOVA, Tukey HSD) or rm (repeated-measures ANOVA, "
                  "Holm-adjusted paired t tests; block claims not judged)")
      ->check(one_of(lab::limits::plan_analysis))
      ->capture_default_str();
  cmd->add_option("--targets", o->job.targets_file, "The paper's claims (default: data/paper_targets.json)");
  cmd->add_option("--function", o->job.function,
                  "paired-t: the closed-form check (n normal paired differences, a two-sided paired t test)")
      ->check(one_of(lab::limits::plan_function));
  cmd->add_option("--effect", o->job.effect, "paired-t: the differences' mean")->capture_default_str();
  cmd->add_option("--sd", o->job.sd, "paired-t: the differences' sd")->capture_default_str();
  cmd->add_option("--alpha", o->job.alpha, "paired-t: the test's level")->capture_default_str();
  cmd->add_option("--threads", o->job.threads, "Threads (default: all cores); the same bytes for any count")
      ->check(integer_in(lab::limits::threads));
  cmd->add_option("--out", o->job.out,
                  "The table as CSV (finished studies are journalled to OUT.journal until it is written)");
  cmd->add_option("--shard", o->job.shard,
                  "K/N: simulate the K-th of N shares of the studies into the part file --out (hrcsim merge joins them)");
  cmd->add_flag("--resume", o->job.resume,
                "Keep the studies an interrupted or killed run of this plan finished (its --out.journal)");
  cmd->add_flag("--quiet", o->quiet, "No progress bar");
  cmd->add_option("--stop-after-units", o->stop_after_units)->group("");
  cmd->add_flag("--json", o->json, "The table and the subjects needed as JSON");
  cmd->add_option("--report", o->report,
                  "Also a self-contained HTML report: the subjects needed, a figure per claim, the table and the command");
  cmd->callback([o, &ctx] { plan(*o, ctx); });
}

} // namespace hrcsim::app
