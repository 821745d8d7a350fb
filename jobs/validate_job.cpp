#include "jobs/validate_job.hpp"

#include "common/atomic_file.hpp"
#include "common/parallel.hpp"
#include "jobs/calibrate_job.hpp"
#include "lab/calibration.hpp"
#include "jobs/journal.hpp"
#include "lab/limits.hpp"
#include "lab/particles.hpp"
#include "lab/posterior_verdict.hpp"
#include "jobs/replicate_job.hpp"
#include "lab/streams.hpp"
#include "stats/bounded_prior.hpp"
#include "stats/descriptive.hpp"

#include <boost/random/mersenne_twister.hpp>
#include <boost/random/uniform_01.hpp>

#include <algorithm>
#include <filesystem>
#include <sstream>

namespace hrcsim::lab {

namespace {

// Left-out figure t's predictive studies simulate replications 2^61 + 2^50 (t + 1) + i: apart
// from every seed study, ABC proposal, truth and replicate --posterior draw.
std::uint64_t predictive_replication(std::size_t target, std::size_t draw) {
  return streams::validate_predictive_first + streams::validate_target_stride * (target + 1) + draw;
}

// Particle i of `run` with probability its weight, for draw `draw` of stream `key`.
std::size_t draw_particle(const AbcResult& r, std::uint64_t key, std::size_t draw) {
  boost::random::mt19937_64 rng(key * 1000003 + draw);
  const double u = boost::random::uniform_01<double>()(rng);
  double cumulative = 0;
  for (std::size_t i = 0; i < r.weights.size(); ++i) {
    cumulative += r.weights[i];
    if (u < cumulative)
      return i;
  }
  return r.weights.size() - 1;
}

// A posterior run as the particle set replicate --posterior draws from.
ParticleSet particles_of(const PosteriorRun& run) {
  ParticleSet set;
  set.source = "(the posterior given every figure, in memory)";
  for (const auto& p : run.parameters) {
    set.paths.push_back(p.name);
    set.integer.push_back(p.integer);
  }
  set.values = run.result.particles;
  set.weights = run.result.weights;
  const PosteriorVerdict v = judge_posterior(run.result);
  set.provenance = {set.source, "", set.weights.size(), v.ess, v.final_tolerance, v.converged, v.reasons,
                    "posterior.json"};
  return set;
}

nlohmann::json verdict_json(const PosteriorRun& run) {
  const PosteriorVerdict v = judge_posterior(run.result);
  return {{"converged", v.converged}, {"reasons", v.reasons}, {"ess", v.ess},
          {"final_tolerance", v.final_tolerance}, {"simulations", v.simulations}};
}

// Everything loo.json's numbers depend on: the posterior problem's, the sampler's (as a
// posterior's journal names them), the seed every stage takes from the scenario, and the draws.
nlohmann::json validation_fingerprint(const CalibrationProblem& full, const ValidateOptions& o, std::uint64_t seed) {
  nlohmann::json fingerprint = problem_fingerprint(full);
  fingerprint["abc"] = sampler_fingerprint(o.posterior.abc);
  fingerprint["seed"] = seed;
  fingerprint["draws"] = o.draws;
  return fingerprint;
}

std::string interrupted_message(const std::string& journal) {
  return journal.empty() ? "validate: interrupted; nothing was written"
                         : "validate: interrupted; the finished stages are in " + journal + " (--resume continues)";
}

// One stage's posterior; an interruption says where the finished stages are.
PosteriorRun stage_posterior(const PosteriorOptions& options, const JobControl& control, const std::string& journal) {
  try {
    return run_posterior(options, control);
  } catch (const Interrupted&) {
    throw Interrupted(interrupted_message(journal));
  }
}

// --out DIR: its loo.json writable (the folder itself is made at the end, so an interrupted run
// leaves none).
void check_out_dir(const std::string& out_dir) {
  if (out_dir.empty())
    return;
  std::error_code ec;
  const std::string journal = journal_path_of(out_dir); // the folder's name without a trailing slash
  check_writable(std::filesystem::is_directory(out_dir, ec) ? out_dir + "/loo.json"
                                                            : journal.substr(0, journal.size() - 8));
}

// Target t's row: the left-out figure in `draws` studies of the paper's size, the unknowns drawn
// from the posterior that did not see it, and whether the paper's figure is inside q05..q95.
nlohmann::json left_out_row(const CalibrationProblem& full, const PosteriorRun& run, std::size_t t,
                            std::size_t draws, int threads, std::uint64_t seed, const JobControl& control,
                            const std::string& journal) {
  CalibrationProblem predict = full;
  predict.replications = 1;
  predict.threads = 1;
  std::vector<double> figure(draws);
  parallel_for(draws, threads, [&](std::size_t i) {
    const std::vector<double>& theta = run.result.particles[draw_particle(run.result, t + 1, i)];
    figure[i] = targets_per_replication(predict, theta, seed, 1, predictive_replication(t, i)).front()[t];
    return true;
  });
  if (control.cancel && control.cancel->load())
    throw Interrupted(interrupted_message(journal));
  std::sort(figure.begin(), figure.end());
  const double q05 = stats::sorted_quantile(figure, 0.05), q50 = stats::sorted_quantile(figure, 0.5),
               q95 = stats::sorted_quantile(figure, 0.95);
  const double paper = full.targets[t].value;
  return {{"target", full.targets[t].name}, {"paper", paper}, {"q05", q05}, {"q50", q50},
          {"q95", q95}, {"inside_90", paper >= q05 && paper <= q95}, {"posterior", verdict_json(run)}};
}

// The statements that are no calibration target (every significance and block decision), each
// with its probability of reproducing over the posterior given every figure.
nlohmann::json statements_given_all(const Scenario& scenario, const PosteriorOptions& base, const PosteriorRun& all,
                                    int draws) {
  const ReplicationSetup setup = prepare_replication(scenario, base.targets_file);
  const PosteriorPredictive predictive = posterior_predictive(scenario, setup, particles_of(all), draws, base.abc.threads);
  nlohmann::json statements = nlohmann::json::array();
  for (std::size_t r = 0; r < setup.rows.size(); ++r) {
    const ClaimRow& row = setup.rows[r];
    if (row.kind != ClaimRow::Kind::significance && row.kind != ClaimRow::Kind::block)
      continue;
    const auto& c = predictive.claims[r];
    statements.push_back({{"claim", row.claim},
                          {"paper", std::isnan(row.paper) ? nlohmann::json(row.paper_significant ? "sig" : "n.s.")
                                                          : nlohmann::json(row.paper)},
                          {"paper_significant", row.paper_significant},
                          {"satisfiable", static_cast<bool>(setup.audit.satisfiable[r])},
                          {"probability", c.fraction_reproduced},
                          {"probability_95", {c.fraction_lo, c.fraction_hi}}});
  }
  return statements;
}

// The left-out rows as they come (computed or from the journal), counted.
struct LeftOutRows {
  nlohmann::json rows = nlohmann::json::array();
  std::size_t inside = 0;
  bool all_converged = true;

  void add(const nlohmann::json& row) {
    inside += row["inside_90"].get<bool>() ? 1 : 0;
    all_converged = all_converged && row["posterior"]["converged"].get<bool>();
    rows.push_back(row);
  }
};

// loo.json.
nlohmann::json loo_report(const CalibrationProblem& full, const std::string& targets_path, const LeftOutRows& left_out,
                          const nlohmann::json& statements, const nlohmann::json& all_verdict, bool all_converged,
                          const ValidateOptions& o, const PosteriorOptions& base,
                          const nlohmann::json& resumed) {
  const std::size_t n = full.targets.size();
  nlohmann::json report = {
      {"hrcsim", provenance()},
      {"scenario_file", full.source},
      {"targets_file", targets_path},
      {"method", "for each calibration target, ABC-SMC given the other figures, then the left-out "
                 "figure in `draws` studies of the paper's size with the unknowns drawn from that "
                 "posterior; inside_90: the paper's figure within the predictive q05..q95"},
      {"targets", left_out.rows},
      {"coverage",
       {{"inside", left_out.inside}, {"of", n}, {"share", static_cast<double>(left_out.inside) / static_cast<double>(n)}}},
      {"statements", statements},
      {"posterior_given_all", all_verdict},
      {"all_converged", all_converged},
      {"draws", o.draws},
      {"particles", base.abc.particles},
      {"max_simulations", base.abc.max_simulations}};
  if (base.abc.recycle)
    report["recycle"] = true;
  if (base.abc.kernel_scale != 1)
    report["kernel_scale"] = base.abc.kernel_scale;
  if (!resumed.empty())
    report["stages_from_other_builds"] = resumed;
  return report;
}

// Announces a stage, and says so when an earlier run's journal finished it (marked resumed then):
// that run's result, or nullptr when the stage is to run.
const nlohmann::json* begin_stage(Journal& journal, const std::string& stage, const std::string& of,
                                  const std::function<void(const std::string&)>& on_stage) {
  const nlohmann::json* done = journal.finished(stage);
  if (on_stage)
    on_stage(stage + of + (done ? ": kept from the journal" : ""));
  if (!done)
    return nullptr;
  journal.mark_resumed(stage);
  return &done->at("result");
}

// The last stage: the posterior given every figure, and the paper's statements it predicts (kept
// from the journal when a resumed run finished it before).
struct GivenAll {
  nlohmann::json statements = nlohmann::json::array();
  nlohmann::json verdict;
  bool worker = false; // under mpirun, a rank that only simulated
};

GivenAll stage_given_all(const Scenario& scenario, const PosteriorOptions& base, const ValidateOptions& o,
                         Journal& journal, const std::string& of, bool worker, const JobControl& control,
                         const std::function<void(const std::string&)>& on_stage) {
  const std::string stage = "posterior given every figure";
  GivenAll given;
  if (const nlohmann::json* kept = begin_stage(journal, stage, of, on_stage)) {
    given.statements = kept->at("statements");
    given.verdict = kept->at("verdict");
    return given;
  }
  const PosteriorRun all = stage_posterior(base, control, journal_path_of(o.out_dir));
  if (all.worker || worker) {
    given.worker = true;
    return given;
  }
  given.statements = statements_given_all(scenario, base, all, o.draws);
  given.verdict = verdict_json(all);
  journal.record(stage, {{"statements", given.statements}, {"verdict", given.verdict}});
  return given;
}

} // namespace

ValidateRun run_leave_one_out(const ValidateOptions& o, const JobControl& control,
                              const std::function<void(const std::string&)>& on_stage) {
  check_count(limits::validate_draws, o.draws);
  check_out_dir(o.out_dir);
  PosteriorOptions base = o.posterior;
  base.out_dir.clear();
  base.null_model.clear();
  // The targets, from a posterior problem built as the sampler builds it.
  std::string targets_path;
  const CalibrationProblem full =
      calibration_problem(base.scenario_file, base.overrides, base.targets_file, base.free, base.priors_file, targets_path);
  const std::size_t n = full.targets.size();
  if (n < 2)
    throw OptionError("validate --leave-one-out: " + targets_path + " has " + std::to_string(n) +
                      " calibration target(s); leaving one out needs at least 2");
  const Scenario scenario = sim::scenario_from_json(full.scenario, full.source, full.overrides, full.base_dir);
  const auto draws = static_cast<std::size_t>(o.draws);
  const int threads = thread_count(base.abc.threads);

  Journal journal(journal_path_of(o.out_dir), validation_fingerprint(full, o, scenario.study.seed),
                  earlier_journal_text(journal_path_of(o.out_dir), o.resume, control), "validation");
  ValidateRun out;
  LeftOutRows left_out;
  // " (K of STAGES)": a posterior per left-out figure, then the one given every figure.
  const std::size_t stages = o.statements ? n + 1 : n;
  const auto stage_of = [stages](std::size_t k) {
    return " (" + std::to_string(k) + " of " + std::to_string(stages) + ")";
  };
  for (std::size_t t = 0; t < n; ++t) {
    const std::string stage = "posterior without " + full.targets[t].name;
    const std::string of = stage_of(t + 1);
    if (const nlohmann::json* kept = begin_stage(journal, stage, of, on_stage)) {
      left_out.add(*kept);
      continue;
    }
    PosteriorOptions loo = base;
    loo.leave_out = {full.targets[t].name};
    const PosteriorRun run = stage_posterior(loo, control, journal_path_of(o.out_dir));
    if (run.worker) {
      out.worker = true;
      continue;
    }
    const nlohmann::json row =
        left_out_row(full, run, t, draws, threads, scenario.study.seed, control, journal_path_of(o.out_dir));
    journal.record(stage, row);
    left_out.add(row);
  }
  GivenAll given;
  if (o.statements) // without them the left-out rows are the whole answer
    given = stage_given_all(scenario, base, o, journal, stage_of(n + 1), out.worker, control, on_stage);
  if (given.worker || out.worker) {
    out.worker = true;
    return out;
  }
  const bool all_converged = left_out.all_converged && (!o.statements || given.verdict["converged"].get<bool>());
  out.report = loo_report(full, targets_path, left_out, given.statements, given.verdict, all_converged, o, base,
                          journal.resumed());
  if (!o.out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.out_dir, ec);
    write_file_atomically(o.out_dir + "/loo.json", out.report.dump(2) + "\n");
    journal.remove();
  }
  return out;
}

} // namespace hrcsim::lab
