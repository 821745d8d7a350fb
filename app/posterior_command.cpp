// `hrcsim posterior`: ABC-SMC over the scenario's unknowns given the paper's figures, into
// DIR/particles.csv, DIR/generations.csv and DIR/posterior.json.
#include "app/context.hpp"
#include "app/validators.hpp"
#include "app/interrupt.hpp"
#include "app/scenario_options.hpp"
#include "app/terminal_job.hpp"

#include "common/atomic_file.hpp"
#include "common/format.hpp"
#include "jobs/certificate.hpp"
#include "lab/cluster.hpp"
#include "jobs/posterior_job.hpp"
#include "lab/posterior_verdict.hpp"

#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <unistd.h>

namespace hrcsim::app {

namespace {

struct PosteriorCommandOptions {
  ScenarioOptions scenario;
  lab::PosteriorOptions job;
  std::string make_targets;
  bool compare_models = false;
  std::string null_model = "human.proximity_slowdown=0";
  bool quiet = false;
  int certify = 0; ///< > 0: the calibration certificate over this many truths instead
  lab::CertifyOptions certificate;
  std::size_t stop_after_units = 0; // hidden: --certify acts as after Ctrl-C after this many studies (tests)
};

// --certify N: the certificate over N truths into --out, and its table in words.
void certify(PosteriorCommandOptions& o, Context& ctx) {
  if (!o.make_targets.empty() || o.compare_models)
    throw lab::OptionError("posterior --certify: not with --make-targets or --compare-models");
  if (o.job.out_dir.empty())
    throw lab::OptionError("posterior --certify: --out DIR is required (with --shard, the part file)");
  o.certificate.posterior = o.job;
  o.certificate.truths = o.certify;
  const auto start = std::chrono::steady_clock::now();
  TerminalJob terminal(o.quiet, ctx.err, o.stop_after_units);
  const lab::CertifyRun run =
      terminal.run([&](const lab::JobControl& control) { return lab::run_certificate(o.certificate, control); });
  if (run.worker)
    return; // an MPI worker rank: it simulated studies for rank 0, which writes
  if (run.part) {
    ctx.out << "wrote " << o.job.out_dir << " (shard " << o.certificate.shard << "; hrcsim merge joins the parts)\n";
    return;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto& r = run.report;
  auto& out = ctx.out;
  out << "hrcsim posterior --certify: " << r["truths"].get<int>() << " truths from the prior, each "
      << "with its " << r["accept"].get<int>() << " nearest of " << r["table"].get<std::uint64_t>()
      << " reference studies" << (o.certificate.adjust ? ", regression-adjusted," : "") << " in "
      << format_printf("%.1f", seconds) << " s\n";
  out << "tolerance per truth: median " << format_rounded(r["tolerance"]["median"].get<double>(), 3)
      << " (10-90 %: " << format_rounded(r["tolerance"]["q10"].get<double>(), 3) << "-"
      << format_rounded(r["tolerance"]["q90"].get<double>(), 3) << ")\n";
  char text[300];
  std::snprintf(text, sizeof text, "  %-32s %7s %7s %7s %7s %6s %6s\n", "unknown", "50 %", "80 %", "90 %",
                "95 %", "band", "width");
  out << text;
  for (const auto& u : r["unknowns"]) {
    std::string cells;
    for (const auto& c : u["coverage"])
      cells += format_printf(" %6.1f%%", 100 * c["share"].get<double>());
    std::snprintf(text, sizeof text, "  %-32s%s %6s %5.0f%%\n", u["path"].get<std::string>().c_str(),
                  cells.c_str(), u["ranks_inside_band"].get<bool>() ? "in" : "OUT",
                  100 * u["width_share_90"].get<double>());
    out << text;
  }
  out << "(share of truths inside each central interval; band: the ranks' ECDF inside its simultaneous "
         "95 % band; width: the 90 % interval's median share of the prior's)\n";
  for (const auto& u : r["unknowns"])
    out << "  " << u["path"].get<std::string>() << ": " << u["verdict"].get<std::string>() << "\n";
  out << "wrote " << o.job.out_dir << "/{certificate.json,ranks.csv,ecdf.csv,coverage.csv}\n";
}

// --make-targets FILE: the figures of one simulated study, as a targets file.
void make_targets(const PosteriorCommandOptions& o, Context& ctx, bool worker) {
  if (o.job.resume)
    throw lab::OptionError("posterior --make-targets: not with --resume (one study, nothing to continue)");
  if (worker)
    return;
  check_writable(o.make_targets);
  write_file_atomically(o.make_targets, lab::simulated_targets_document(o.job).dump(2) + "\n");
  ctx.out << "wrote " << o.make_targets << ": the figures of one simulated study of the scenario\n";
}

struct TimedRun {
  lab::PosteriorRun run;
  double seconds;
};

// The sampler, with one progress line on a terminal (the last finished generation, the
// simulations, their rate and the budget's ETA) and Ctrl-C as a clean stop.
TimedRun run_with_progress_line(const lab::PosteriorOptions& job, bool line) {
  SigintScope sigint;
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  lab::JobControl control;
  control.cancel = &SigintScope::flag();
  lab::AbcGeneration last{};
  control.progress = [&](std::size_t done, std::size_t budget) {
    if (!line)
      return;
    const double rate = static_cast<double>(done) / std::max(elapsed(), 1e-9);
    std::fprintf(stderr, "\rgeneration %d done (tolerance %.3g, acceptance %.3g); %zu simulations, %.0f/s, budget ETA %.0f s   ",
                 last.index, last.tolerance, last.acceptance_rate, done, rate,
                 static_cast<double>(budget - done) / std::max(rate, 1e-9));
  };
  const auto on_generation = [&](const lab::AbcGeneration& g) { last = g; };
  TimedRun timed;
  try {
    timed.run = lab::run_posterior(job, control, on_generation);
  } catch (const lab::Interrupted&) {
    if (line)
      std::fprintf(stderr, "\n");
    throw;
  }
  if (line)
    std::fprintf(stderr, "\n");
  timed.seconds = elapsed();
  return timed;
}

// Each model's probability with its interval, or why there is none.
void print_model_choice(std::ostream& out, const nlohmann::json& summary, bool converged) {
  out << "model choice (equal priors; 95 % interval: Wilson's on the ESS):\n";
  char text[220];
  for (const auto& m : summary["models"]) {
    // A degenerate population's shares are a few particles' weights: no probability at all.
    const std::string p = converged ? format_printf("P = %.4f", m["probability"].get<double>()) +
                                          format_printf(" [%.4f, ", m["probability_low"].get<double>()) +
                                          format_printf("%.4f]", m["probability_high"].get<double>())
                                    : std::string("P not estimated (posterior not converged)");
    std::snprintf(text, sizeof text, "  %-50s %s, %d particles\n", m["name"].get<std::string>().c_str(), p.c_str(),
                  m["particles"].get<int>());
    out << text;
  }
}

// The run in words: its size, each unknown's prior and posterior, the model choice, the final
// tolerance and ESS, the files, and last the verdict.
void print_posterior(std::ostream& out, const lab::PosteriorRun& run, double seconds, const std::string& out_dir) {
  const auto& r = run.result;
  out << "hrcsim posterior: ABC-SMC, " << r.particles.size() << " particles, " << r.generations.size()
      << " generations, " << r.simulations << " simulated studies in " << format_printf("%.1f", seconds)
      << " s\n";
  out << "stopped: " << r.stopped << "\n";
  char text[220];
  std::snprintf(text, sizeof text, "  %-32s %10s %10s %10s %10s %10s\n", "parameter", "prior lo",
                "prior hi", "median", "q05", "q95");
  out << text;
  for (const auto& f : run.summary["free"]) {
    std::snprintf(text, sizeof text, "  %-32s %10.4g %10.4g %10.4g %10.4g %10.4g\n",
                  f["path"].get<std::string>().c_str(), f["lo"].get<double>(), f["hi"].get<double>(),
                  f["median"].get<double>(), f["q05"].get<double>(), f["q95"].get<double>());
    out << text;
  }
  const lab::PosteriorVerdict verdict = lab::judge_posterior(r);
  if (run.summary.contains("models"))
    print_model_choice(out, run.summary, verdict.converged);
  out << "final tolerance " << format_rounded(r.generations.back().tolerance, 4) << ", ESS "
      << format_rounded(lab::effective_sample_size(r.weights), 4);
  if (run.summary.contains("recycled")) { // counted once, for posterior.json
    out << " (recycled: " << r.particles.size() << " particles from "
        << run.summary["recycled"]["generations_contributing"].get<std::size_t>()
        << " generations; the last generation alone: ESS " << format_rounded(r.generations.back().ess, 4) << ")";
  }
  out << "\n";
  if (!out_dir.empty())
    out << "wrote " << out_dir << "/{particles.csv,generations.csv,posterior.json}\n";
  // Last, in words: whether the posterior can be used (exit 0 either way).
  out << verdict.in_words() << "\n";
}

void posterior(PosteriorCommandOptions& o, Context& ctx) {
  o.job.scenario_file = o.scenario.file();
  o.job.overrides = o.scenario.overrides();
  if (o.certify > 0)
    return certify(o, ctx);
  const bool worker = lab::Cluster::world().rank() != 0; // under mpirun: simulate, print nothing
  if (!o.make_targets.empty())
    return make_targets(o, ctx, worker);
  if (o.compare_models)
    o.job.null_model = o.null_model;
  if (o.job.out_dir.empty())
    throw lab::OptionError("posterior: --out DIR is required (or --make-targets FILE)");
  const TimedRun timed = run_with_progress_line(o.job, !o.quiet && !worker && ::isatty(STDERR_FILENO));
  if (timed.run.worker)
    return;
  print_posterior(ctx.out, timed.run, timed.seconds, o.job.out_dir);
}

} // namespace

void add_posterior_command(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<PosteriorCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "posterior", "Approximate Bayesian posterior (ABC-SMC) of the unknowns given the paper");
  cmd->footer("Example:\n  hrcsim posterior --free population.cube_cv=0.2:1.2 --free human.proximity_slowdown=0:1 --out post/\nFiles of --out: particles.csv (one column per free path, weight, distance), generations.csv (one row per ABC generation), posterior.json (weighted summaries)");
  o->scenario.add_to(*cmd);
  cmd->add_option("--targets", o->job.targets_file, "The paper's figures (default: data/paper_targets.json)");
  cmd->add_option("--free", o->job.free,
                  "An unknown with a uniform prior, key.path=lower:upper (repeatable; default: the "
                  "eight unknowns of data/priors.json)");
  cmd->add_option("--priors", o->job.priors_file,
                  "The unknowns' priors, each with its source (default: data/priors.json; not with --free)");
  cmd->add_option("--particles", o->job.abc.particles, "Particles per generation (at least 10)")
      ->capture_default_str();
  cmd->add_option("--min-acceptance", o->job.abc.min_acceptance,
                  "Stop after a generation whose acceptance rate is below this")
      ->capture_default_str();
  cmd->add_option("--max-simulations", o->job.abc.max_simulations, "Stop when this many studies are simulated")
      ->capture_default_str();
  cmd->add_option("--kernel", o->job.abc.kernel, "Perturbation kernel: silverman, beaumont or olcm")
      ->transform(CLI::CheckedTransformer(std::map<std::string, lab::AbcKernel>{
          {"silverman", lab::AbcKernel::silverman}, {"beaumont", lab::AbcKernel::beaumont},
          {"olcm", lab::AbcKernel::olcm}}))
      ->capture_default_str();
  cmd->add_option("--target-tolerance", o->job.abc.target_tolerance,
                  "The tolerance to reach: the generation that would step to or below it runs at it and is the last (0: none)")
      ->capture_default_str();
  cmd->add_option("--kernel-scale", o->job.abc.kernel_scale,
                  "Multiply every kernel covariance by this (below 1: proposals nearer their parents)")
      ->capture_default_str();
  cmd->add_option("--defensive", o->job.abc.defensive,
                  "Share of proposals drawn from their kernel widened 4x in covariance (bounds the weights)")
      ->capture_default_str();
  cmd->add_flag("--recycle", o->job.abc.recycle,
                "The result pools every generation's particles within the final tolerance, weighted "
                "over the mixture of all generations' proposals (not with --compare-models)");
  cmd->add_option("--threads", o->job.abc.threads, "Threads (default: all cores)")->check(integer_in(lab::limits::threads));
  cmd->add_option("--out", o->job.out_dir, "Folder for particles.csv, generations.csv, posterior.json");
  cmd->add_flag("--resume", o->job.resume,
                "Continue an interrupted run from the generations in DIR.journal (with --certify, the "
                "studies in DIR.certificate.journal; the same bytes as an uninterrupted run); without it "
                "an earlier journal is discarded");
  cmd->add_option("--make-targets", o->make_targets,
                  "Instead: simulate one study of the scenario (the truth, e.g. set by --set) and "
                  "write its figures as a targets file (for checks on known truths)");
  cmd->add_flag("--compare-models", o->compare_models,
                "ABC model choice: is the --null-model restriction enough to explain the paper?");
  cmd->add_option("--null-model", o->null_model,
                  "The restricted model of --compare-models: one free parameter held at a value")
      ->capture_default_str();
  CLI::Option* certify_option = cmd->add_option("--certify", o->certify,
                  "Instead: the calibration certificate (simulation-based calibration) over N truths "
                  "drawn from the prior, into --out")
      ->check(integer_in(lab::limits::certify));
  cmd->add_option("--table", o->certificate.table,
                  "--certify: reference-table studies shared by every truth")
      ->capture_default_str()
      ->needs(certify_option);
  cmd->add_option("--accept", o->certificate.accept,
                  "--certify: each truth's posterior draws (its nearest table studies)")
      ->capture_default_str()
      ->needs(certify_option);
  cmd->add_flag("--adjust", o->certificate.adjust,
                "--certify: regression-adjust each truth's draws (Beaumont et al. 2002, local-linear)")
      ->needs(certify_option);
  cmd->add_option("--shard", o->certificate.shard,
                  "--certify: simulate only shard K/N of the table's studies into the part file --out names "
                  "(hrcsim merge of every shard writes the folder)")
      ->needs(certify_option);
  cmd->add_flag("--quiet", o->quiet, "No progress line");
  cmd->add_option("--stop-after-units", o->stop_after_units)->group("");
  cmd->callback([o, &ctx] { posterior(*o, ctx); });
}

} // namespace hrcsim::app
