// `hrcsim replicate`: the whole study as the paper ran it, its analysis, and the paper-vs-
// simulation table with the consistency audit; `--seeds N` for how often each claim reproduces.
#include "app/analysis_report.hpp"
#include "app/context.hpp"
#include "app/validators.hpp"
#include "app/scenario_options.hpp"
#include "app/terminal_job.hpp"

#include "common/atomic_file.hpp"
#include "common/format.hpp"
#include "jobs/html_report.hpp"
#include "lab/particles.hpp"
#include "jobs/replicate_job.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

namespace hrcsim::app {

namespace {

using lab::ClaimRow;

struct ReplicateOptions {
  ScenarioOptions scenario;
  std::string targets;
  std::string out_dir;
  bool json = false;
  int seeds = 0;
  std::string shard;
  std::string out;
  int threads = 0;
  std::string posterior;
  bool point = false;
  int posterior_draws = 400;
  bool allow_unconverged = false;
  std::string report;
  bool resume = false;
  bool quiet = false;
};


std::string p_text(double p) { return p < 1e-4 ? "p<0.0001" : "p=" + format_printf("%.4f", p); }

std::string paper_text(const ClaimRow& row) {
  switch (row.kind) {
  case ClaimRow::Kind::percent:
    return format_printf("%+.0f%%", row.paper);
  case ClaimRow::Kind::significance:
  case ClaimRow::Kind::block:
    return std::string(row.paper_significant ? "sig" : "n.s.") +
           (std::isnan(row.paper) ? "" : " (" + format_printf("%g", row.paper) + ")");
  case ClaimRow::Kind::mean_time:
    return format_printf("%.0f s", row.paper);
  }
  return "";
}

std::string simulated_text(const ClaimRow& row, double value) {
  switch (row.kind) {
  case ClaimRow::Kind::percent:
    return format_printf("%+.1f%%", value);
  case ClaimRow::Kind::significance:
  case ClaimRow::Kind::block:
    return std::isnan(value) ? "no blocks" : p_text(value);
  case ClaimRow::Kind::mean_time:
    return format_printf("%.1f s", value);
  }
  return "";
}

void print_descriptives(std::ostream& out, const lab::ReplicationOutcome& o) {
  const auto& a = o.analyses.at("assembly_time");
  const auto& i = o.analyses.at("total_idle");
  char line[160];
  out << "Descriptives (seconds)\n";
  std::snprintf(line, sizeof line, "  %-10s %5s %26s %26s\n", "model", "n", "assembly_time mean (sd)",
                "total_idle mean (sd)");
  out << line;
  for (std::size_t g = 0; g < a.groups.size(); ++g) {
    std::snprintf(line, sizeof line, "  %-10s %5zu %17.2f (%6.2f) %17.2f (%6.2f)\n",
                  a.groups[g].level.c_str(), a.groups[g].n, a.groups[g].mean, a.groups[g].sd,
                  i.groups[g].mean, i.groups[g].sd);
    out << line;
  }
}

// Hoffman's metrics: means per model, the design the analysis chose, and Tukey's adjusted p per
// pair (the full tables are in analysis.json).
void print_fluency(std::ostream& out, const lab::ReplicationOutcome& o) {
  out << "\nFluency (Hoffman 2019; shares of assembly time; docs/fluency.md)\n";
  char cell[96];
  out << "  metric ";
  for (const auto& g : o.analyses.at(lab::fluency_measures().front()).groups) {
    std::snprintf(cell, sizeof cell, " %19s", (g.level + " mean (sd)").c_str());
    out << cell;
  }
  out << "  design  Tukey p_adj\n";
  for (const auto& measure : lab::fluency_measures()) {
    const auto& a = o.analyses.at(measure);
    std::snprintf(cell, sizeof cell, "  %-7s", measure.c_str());
    out << cell;
    for (const auto& g : a.groups) {
      std::snprintf(cell, sizeof cell, "     %6.3f (%6.3f)", g.mean, g.sd);
      out << cell;
    }
    std::snprintf(cell, sizeof cell, "  %-6s ", a.design.c_str());
    out << cell;
    for (const auto& p : a.tukey.pairs)
      out << ' ' << p.a << '-' << p.b << ' ' << p_text(p.p_adj);
    out << '\n';
  }
}

void print_audit(std::ostream& out, const lab::Audit& audit) {
  out << "\nConsistency audit of the paper's own claims\n";
  for (const auto& f : audit.findings)
    out << "  - " << f << '\n';
}

lab::StudyPosteriorOptions study_posterior_options(const ReplicateOptions& o) {
  lab::StudyPosteriorOptions po;
  po.posterior = o.posterior;
  po.point = o.point;
  po.scenario_file = o.scenario.path;
  po.overrides = o.scenario.sets;
  po.draws = o.posterior_draws;
  po.allow_unconverged = o.allow_unconverged;
  po.threads = o.threads;
  return po;
}

void single(const ReplicateOptions& o, const sim::Scenario& scenario,
            const lab::ReplicationSetup& setup, Context& ctx) {
  const lab::StudyPosteriorOptions po = study_posterior_options(o);
  const lab::StudyWithPosterior answer = lab::replicate_study_with_posterior(scenario, setup, po, o.out_dir);
  const bool with_posterior = answer.with_posterior;
  const lab::PosteriorPredictive& posterior = answer.posterior;
  const std::string& posterior_line = answer.posterior_line;
  if (with_posterior && !answer.converged)
    ctx.err << "hrcsim: warning: using a posterior that did not converge (--allow-unconverged): "
            << posterior_line << '\n';
  const lab::StudyReplication& rep = answer.study;
  if (!o.report.empty())
    write_file_atomically(o.report, lab::replication_report_html(scenario, rep, nullptr, ctx.command));
  const auto& rows = setup.rows;
  const auto& outcome = rep.outcome;
  const auto& targets = setup.targets;
  if (o.json) {
    ctx.out << rep.replication.dump(2) << '\n';
    return;
  }
  auto& out = ctx.out;
  out << "hrcsim replicate: " << scenario.source << ", seed " << scenario.study.seed << ", "
      << scenario.study.subjects << " subjects x " << scenario.study.models.size()
      << " rounds (model order randomized per subject)\n"
      << "scenario base: " << scenario.base << "\n\n";
  print_descriptives(out, outcome);
  for (const auto& measure : lab::paper_measures()) {
    out << '\n';
    print_report(out, outcome.analyses.at(measure), "model", targets.alpha);
  }
  print_fluency(out, outcome);
  out << "\nPaper vs simulation (alpha = " << targets.alpha
      << "; percent = (mean_a - mean_b) / mean_b; percent rows reproduce within +-"
      << targets.percent_tolerance_pp << " pp)\n";
  char line[220];
  std::snprintf(line, sizeof line, "  %-62s %13s %13s %10s %11s%s\n", "claim", "paper", "simulated",
                "reproduced", "satisfiable", with_posterior ? "  posterior P(reproduced) [95%]  pred. p" : "");
  out << line;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const std::string p = !with_posterior
                              ? ""
                              : format_printf("  %5.1f%%", 100 * posterior.claims[r].fraction_reproduced) +
                                    format_printf(" [%.1f, ", 100 * posterior.claims[r].fraction_lo) +
                                    format_printf("%.1f]", 100 * posterior.claims[r].fraction_hi) +
                                    (std::isnan(posterior.predictive_p[r])
                                         ? std::string("      -")
                                         : format_printf("  %5.3f", posterior.predictive_p[r]));
    std::snprintf(line, sizeof line, "  %-62s %13s %13s %10s %11s%s\n", rows[r].claim.c_str(),
                  paper_text(rows[r]).c_str(),
                  simulated_text(rows[r], outcome.checks[r].simulated).c_str(),
                  outcome.checks[r].reproduced ? "yes" : "NO", setup.audit.satisfiable[r] ? "yes" : "no",
                  p.c_str());
    out << line;
  }
  if (with_posterior) {
    const auto share = [](double p, double lo, double hi) {
      return format_printf("%.1f%%", 100 * p) + format_printf(" [%.1f, ", 100 * lo) + format_printf("%.1f]", 100 * hi);
    };
    out << "  every claim in one study: posterior P = "
        << share(posterior.all_reproduced, posterior.all_lo, posterior.all_hi)
        << "; every satisfiable claim: "
        << share(posterior.satisfiable_reproduced, posterior.satisfiable_lo, posterior.satisfiable_hi)
        << "\n  the paper's " << posterior.joint_rows.size()
        << " figures together (percent rows and mean time): joint predictive p = "
        << format_printf("%.3f", posterior.joint_predictive_p)
        << "\n  (P(reproduced): the share of " << o.posterior_draws
        << " studies, unknowns drawn from the posterior, that reproduce the claim; Wilson 95 %.\n"
        << "  pred. p: two-sided posterior predictive p-value of the paper's figure; joint: the share of\n"
        << "  studies at least as far from the predictive mean, in Mahalanobis distance. The posterior\n"
        << "  was fitted to these figures, so a small p says the model cannot reach them)\n"
        << "  " << posterior_line << '\n';
  }
  print_audit(out, setup.audit);
  out << "\nFigures: hrcsim replicate --out-dir DIR, then scripts/plot_replication.sh DIR\n";
  if (!o.out_dir.empty())
    out << "Wrote " << o.out_dir << "/{results.csv,cycles.csv,analysis.json,replication.json}\n";
}

// --seed, or --set study.seed=...
bool seed_given(const ReplicateOptions& o) {
  return o.scenario.seed || lab::overrides_set_seed(o.scenario.sets);
}

void many(const ReplicateOptions& o, const sim::Scenario& scenario,
          const lab::ReplicationSetup& setup, Context& ctx) {
  TerminalJob terminal(o.quiet, ctx.err);
  const lab::SeedStudy study = terminal.run([&](const lab::JobControl& control) {
    return lab::replicate_seed_study(scenario, setup, {o.seeds, o.shard, o.out, o.out_dir, o.threads, o.resume},
                                     control);
  });
  if (study.worker || study.part)
    return;
  if (!o.report.empty()) // the report also shows replication 0 in full: one study more
    write_file_atomically(o.report, lab::replication_report_html(
                                        scenario, lab::replicate_study(scenario, setup), &study.report,
                                        ctx.command));
  if (o.json) {
    ctx.out << study.report.dump(2) << '\n';
    return;
  }
  const auto& rows = setup.rows;
  const auto& summary = study.summary;
  auto& out = ctx.out;
  out << "hrcsim replicate --seeds " << o.seeds << ": " << scenario.source << ", seed "
      << scenario.study.seed << ", replications 0.." << o.seeds - 1 << " on "
      << (study.mpi_workers > 0 ? std::to_string(study.mpi_workers) + " MPI worker rank(s)"
                                : std::to_string(study.threads) + " thread(s)")
      << "\nscenario base: " << scenario.base << "\n";
  if (const std::string note = lab::seed_study_sample_note(scenario, seed_given(o)); !note.empty())
    out << note << '\n';
  out << "How often each claim reproduces: the power of the paper's design (" << scenario.study.subjects
      << " subjects) for each finding\n";
  char line[240];
  std::snprintf(line, sizeof line, "  %-62s %9s %10s %21s %10s %15s %11s\n", "claim", "paper",
                "sim", "central 95%", "reproduced", "95% interval", "satisfiable");
  out << line;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto& s = summary[r];
    const bool pvalue = rows[r].kind == ClaimRow::Kind::significance ||
                        rows[r].kind == ClaimRow::Kind::block;
    const char* f = pvalue ? "%.3g" : "%.2f";
    std::snprintf(line, sizeof line, "  %-62s %9s %10s %21s %9.1f%% %15s %11s\n",
                  rows[r].claim.c_str(), paper_text(rows[r]).c_str(),
                  format_printf(f, pvalue ? s.median_simulated : s.mean_simulated).c_str(),
                  ("[" + format_printf(f, s.simulated_lo) + ", " + format_printf(f, s.simulated_hi) + "]").c_str(),
                  100 * s.fraction_reproduced,
                  ("[" + format_printf("%.1f", 100 * s.fraction_lo) + ", " + format_printf("%.1f", 100 * s.fraction_hi) + "]").c_str(),
                  setup.audit.satisfiable[r] ? "yes" : "no");
    out << line;
  }
  out << "  (sim: the mean over studies; for significance and block rows the simulated value is the "
         "p-value and sim their median)\n";
  print_audit(out, setup.audit);
}

void replicate(const ReplicateOptions& o, Context& ctx) {
  // "--seed 50" is the study's seed, one study; it is easily typed meaning "--seeds 50".
  if (o.scenario.seed && *o.scenario.seed < 1000 && o.seeds == 0)
    ctx.err << "hrcsim: warning: --seed " << *o.scenario.seed
            << " sets the study's random seed and runs one study; for " << *o.scenario.seed
            << " studies use --seeds " << *o.scenario.seed << '\n';
  if (!o.report.empty() && !o.shard.empty())
    throw lab::OptionError("--report cannot be combined with --shard (merge the parts, then report)");
  if (o.resume && o.seeds == 0)
    throw lab::OptionError("--resume goes with --seeds: one study has nothing to resume");
  if (!o.report.empty())
    check_writable(o.report);
  std::ostringstream warnings;
  sim::Scenario scenario = o.scenario.load(warnings);
  if (o.seeds > 0 && !seed_given(o) && lab::default_seed_study_seed(scenario) != scenario.study.seed) {
    // Studies of the scenario's own seed are those the calibration was fitted on.
    ScenarioOptions held_out = o.scenario;
    held_out.seed = lab::default_seed_study_seed(scenario);
    scenario = held_out.load(ctx.err);
  } else {
    ctx.err << warnings.str();
  }
  const lab::ReplicationSetup setup = lab::prepare_replication(scenario, o.targets, o.out_dir);
  lab::check_seed_study_posterior(o.seeds, study_posterior_options(o));
  if (o.seeds > 0)
    many(o, scenario, setup, ctx);
  else
    single(o, scenario, setup, ctx);
}

} // namespace

void add_replicate_command(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<ReplicateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "replicate", "Run the paper's study and analysis; compare every claim with the paper");
  cmd->footer("Examples:\n  hrcsim replicate\n  hrcsim replicate --seeds 200 --threads 2 --out-dir out/\nFiles of --out-dir: results.csv (the run columns), cycles.csv, analysis.json, replication.json (claims with paper, simulated, reproduced) or seeds.json");
  o->scenario.add_to(*cmd);
  cmd->add_option("--targets", o->targets, "The paper's claims (default: data/paper_targets.json)");
  cmd->add_option("--out-dir", o->out_dir,
                  "Write results.csv, cycles.csv, analysis.json, replication.json (or seeds.json)");
  cmd->add_flag("--json", o->json, "Print replication.json (or the seeds summary) on stdout");
  cmd->add_option("--seeds", o->seeds, "Run N independent replications and report how often each "
                                       "claim reproduces (without --seed, of seed 900001 when the "
                                       "scenario's is 20161: the shipped calibration fitted that one)")
      ->check(integer_in(lab::limits::seeds));
  cmd->add_option("--shard", o->shard,
                  "K/N with --seeds: run every N-th replication from the K-th into the part file --out");
  cmd->add_option("--out", o->out, "The part file of --shard (hrcsim merge joins the parts)");
  cmd->add_flag("--resume", o->resume,
                "With --seeds: keep the replications an interrupted or killed run finished (the journal in "
                "--out-dir, or beside the part file --out)");
  cmd->add_flag("--quiet", o->quiet, "No progress bar (--seeds)");
  cmd->add_option("--posterior", o->posterior,
                  "particles.csv of hrcsim posterior: each claim's posterior predictive probability beside the study "
                  "(default for the shipped scenario: data/posterior/particles.csv)");
  cmd->add_flag("--point", o->point,
                "One study at the scenario's values only: no posterior column (the shipped scenario has "
                "one by default, from data/posterior/)");
  cmd->add_flag("--allow-unconverged", o->allow_unconverged,
                "Use a --posterior that did not converge (its verdict is printed and kept in the outputs)");
  cmd->add_option("--posterior-draws", o->posterior_draws, "Studies drawn from the posterior")
      ->check(integer_in(lab::limits::posterior_draws))
      ->capture_default_str();
  cmd->add_option("--report", o->report,
                  "Also a self-contained HTML report: claims, audit, ANOVA, Tukey, fluency, figures "
                  "(and with --seeds the reproduction rates)");
  cmd->add_option("--threads", o->threads, "Threads for --seeds and --posterior (default: all cores)")
      ->check(integer_in(lab::limits::threads));
  cmd->callback([o, &ctx] { replicate(*o, ctx); });
}

} // namespace hrcsim::app
