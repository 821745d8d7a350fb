#include "jobs/replicate_job.hpp"

#include "common/atomic_file.hpp"
#include "jobs/analysis_json.hpp"
#include "lab/cluster.hpp"
#include "jobs/farm.hpp"
#include "lab/job.hpp"
#include "lab/json_number.hpp"
#include "lab/limits.hpp"
#include "lab/particles.hpp"
#include "jobs/parts.hpp"
#include "lab/streams.hpp"
#include "common/parallel.hpp"
#include "jobs/seeds_report.hpp"
#include "jobs/tables.hpp"
#include "stats/descriptive.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

namespace hrcsim::lab {

using nlohmann::json;

namespace {
// {"h_idle": {"timing": mean, ...}, ...}: the fluency metrics' means per model.
json fluency_json(const ReplicationOutcome& o) {
  json j = json::object();
  for (const auto& measure : fluency_measures())
    for (const auto& g : o.analyses.at(measure).groups)
      j[measure][g.level] = g.mean;
  return j;
}

json joint_claims(const std::vector<ClaimRow>& rows, const std::vector<std::size_t>& joint) {
  json names = json::array();
  for (std::size_t r : joint)
    names.push_back(rows[r].claim);
  return names;
}
} // namespace

ReplicationSetup prepare_replication(const Scenario& scenario, const std::string& targets_file,
                                     const std::string& out_dir) {
  check_replicable(scenario);
  ReplicationSetup setup;
  setup.targets =
      load_targets(targets_file.empty() ? shipped_file("data/paper_targets.json") : targets_file);
  if (!out_dir.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_directory(out_dir, ec))
      std::filesystem::create_directories(out_dir, ec);
    check_writable(out_dir + "/results.csv");
  }
  setup.rows = claim_rows(setup.targets);
  const int models = static_cast<int>(scenario.study.models.size());
  setup.audit = audit_claims(setup.targets, setup.rows,
                             paper_design_df(setup.targets, scenario.study.subjects, models),
                             static_cast<double>(models));
  return setup;
}

std::string claim_kind_name(ClaimRow::Kind kind) {
  switch (kind) {
  case ClaimRow::Kind::percent:
    return "percent";
  case ClaimRow::Kind::significance:
    return "significance";
  case ClaimRow::Kind::block:
    return "block";
  case ClaimRow::Kind::mean_time:
    return "mean_time";
  }
  return "";
}

StudyReplication replicate_study(const Scenario& scenario, const ReplicationSetup& setup,
                                 const std::string& out_dir,
                                 const PosteriorPredictive* posterior) {
  StudyRunner runner(scenario);
  Table cycles = cycles_table();
  const StudyRunner::Sink add_cycle_rows = [&](const SubjectRound& r) { add_cycles(cycles, r); };
  StudyReplication rep;
  rep.outcome = replicate_once(runner, scenario, setup.targets, setup.rows, 0,
                               out_dir.empty() ? nullptr : &add_cycle_rows, /*with_fluency=*/true);
  json claims = json::array();
  for (std::size_t r = 0; r < setup.rows.size(); ++r) {
    const ClaimRow& row = setup.rows[r];
    const ClaimCheck& c = rep.outcome.checks[r];
    claims.push_back({{"claim", row.claim},
                      {"kind", claim_kind_name(row.kind)},
                      {"paper", json_number(row.paper)},
                      {"paper_significant", row.paper_significant},
                      {"simulated", json_number(c.simulated)},
                      {"simulated_p", json_number(c.simulated_p)},
                      {"reproduced", c.reproduced},
                      {"satisfiable", static_cast<bool>(setup.audit.satisfiable[r])}});
    if (posterior) {
      const ClaimSummary& p = posterior->claims[r];
      claims.back()["posterior_probability"] = p.fraction_reproduced;
      claims.back()["posterior_probability_95"] = {p.fraction_lo, p.fraction_hi};
      claims.back()["predictive_p"] = json_number(posterior->predictive_p[r]);
    }
  }
  rep.replication = {{"hrcsim", provenance()},
                     {"scenario_file", scenario.source},
                     {"scenario_base", scenario.base},
                     {"seed", scenario.study.seed},
                     {"replication", 0},
                     {"targets_file", setup.targets.source},
                     {"alpha", setup.targets.alpha},
                     {"percent_tolerance_pp", setup.targets.percent_tolerance_pp},
                     {"mean_total_time_tolerance_s", setup.targets.mean_total_time_tolerance_s},
                     {"claims", claims},
                     {"fluency", fluency_json(rep.outcome)},
                     {"audit", setup.audit.findings},
                     {"scenario", scenario.resolved}};
  if (posterior)
    rep.replication["posterior"] = {
        {"provenance", posterior->provenance},
        {"draws", posterior->draws},
        {"all_claims_reproduced", posterior->all_reproduced},
        {"all_claims_reproduced_95", {posterior->all_lo, posterior->all_hi}},
        {"all_satisfiable_claims_reproduced", posterior->satisfiable_reproduced},
        {"all_satisfiable_claims_reproduced_95", {posterior->satisfiable_lo, posterior->satisfiable_hi}},
        {"joint_predictive_p", json_number(posterior->joint_predictive_p)},
        {"joint_rows", joint_claims(setup.rows, posterior->joint_rows)},
        {"meaning", "the posterior predictive probability that one study of the paper's size, its "
                    "unknowns drawn from the posterior, reproduces the claim (all claims: every claim "
                    "row in the same study; all satisfiable claims: every row the audit calls "
                    "satisfiable); intervals: Wilson 95 % over the draws; predictive_p: the "
                    "two-sided posterior predictive p-value of the paper's figure among the draws' "
                    "figures; joint_predictive_p: the share of draws whose figures (joint_rows) are "
                    "at least as far from the draws' mean, in Mahalanobis distance, as the paper's. "
                    "The posterior was fitted to these figures, so these p-values are lenient (a "
                    "figure the model cannot reach still shows as small); validate --leave-one-out "
                    "gives the out-of-sample check"}};
  rep.analysis["hrcsim"] = provenance();
  for (const auto& [measure, a] : rep.outcome.analyses)
    rep.analysis["measures"][measure] = to_json(a);
  if (!out_dir.empty()) {
    Table results = rounds_table();
    for (const auto& r : rep.outcome.rows)
      add_round(results, r);
    std::ostringstream results_csv, cycles_csv;
    results.write_csv(results_csv);
    cycles.write_csv(cycles_csv);
    write_file_atomically(out_dir + "/results.csv", results_csv.str());
    write_file_atomically(out_dir + "/cycles.csv", cycles_csv.str());
    write_file_atomically(out_dir + "/analysis.json", rep.analysis.dump(2) + "\n");
    write_file_atomically(out_dir + "/replication.json", rep.replication.dump(2) + "\n");
  }
  return rep;
}

double predictive_p_value(const std::vector<double>& draws, double observed) {
  if (!std::isfinite(observed) || draws.empty())
    return std::numeric_limits<double>::quiet_NaN();
  double below = 0;
  for (double x : draws)
    below += x < observed ? 1.0 : x == observed ? 0.5 : 0.0;
  const double f = below / static_cast<double>(draws.size());
  return std::min(1.0, 2 * std::min(f, 1 - f));
}

namespace {
// The share of draws at least as far (Mahalanobis, the draws' own mean and covariance) from the
// centre as the paper's figures.
double joint_predictive_p_value(const std::vector<std::vector<double>>& figures,
                                const std::vector<ClaimRow>& rows, const std::vector<std::size_t>& joint) {
  const auto d = static_cast<Eigen::Index>(joint.size());
  const std::size_t n = figures.empty() ? 0 : figures[0].size();
  if (d == 0 || n <= joint.size())
    return std::numeric_limits<double>::quiet_NaN();
  Eigen::MatrixXd x(static_cast<Eigen::Index>(n), d);
  Eigen::VectorXd paper(d);
  for (Eigen::Index k = 0; k < d; ++k) {
    const std::size_t r = joint[static_cast<std::size_t>(k)];
    paper(k) = rows[r].paper;
    for (std::size_t i = 0; i < n; ++i)
      x(static_cast<Eigen::Index>(i), k) = figures[r][i];
  }
  const Eigen::RowVectorXd mean = x.colwise().mean();
  const Eigen::MatrixXd centred = x.rowwise() - mean;
  const Eigen::MatrixXd cov = centred.transpose() * centred / static_cast<double>(n - 1);
  const Eigen::LDLT<Eigen::MatrixXd> solver(cov);
  const auto distance = [&](const Eigen::VectorXd& v) {
    const Eigen::VectorXd c = v - mean.transpose();
    return c.dot(solver.solve(c));
  };
  const double observed = distance(paper);
  double at_least = 0;
  for (std::size_t i = 0; i < n; ++i)
    at_least += distance(x.row(static_cast<Eigen::Index>(i)).transpose()) >= observed ? 1.0 : 0.0;
  return at_least / static_cast<double>(n);
}
} // namespace

PosteriorPredictive posterior_predictive(const Scenario& scenario, const ReplicationSetup& setup,
                                         const ParticleSet& particles, int draws, int threads,
                                         const std::vector<std::string>& held) {
  check_count(limits::posterior_draws, draws);
  // Draw i simulates replication 2^61 + i: apart from replicate --seeds (0..N-1), ABC and truths
  // (lab/streams.hpp; the certificate's table shares them, never compared with these).
  constexpr std::uint64_t first = streams::predictive_first;
  std::vector<std::vector<ClaimCheck>> checks(static_cast<std::size_t>(draws));
  const nlohmann::json document = sim::overridable_document(scenario);
  parallel_for(checks.size(), thread_count(threads), [&](std::size_t i) {
    std::vector<std::string> overrides = draw_overrides(particles, scenario.study.seed, i);
    overrides.insert(overrides.end(), held.begin(), held.end());
    const Scenario drawn = sim::scenario_from_json(document, scenario.source, overrides, "");
    StudyRunner runner(drawn);
    checks[i] = replicate_once(runner, drawn, setup.targets, setup.rows, first + i).checks;
    return true;
  });
  PosteriorPredictive out;
  out.claims = summarize_seeds(checks);
  out.draws = draws;
  const auto all = static_cast<double>(std::count_if(checks.begin(), checks.end(), [](const auto& study) {
    return std::all_of(study.begin(), study.end(), [](const ClaimCheck& c) { return c.reproduced; });
  }));
  out.all_reproduced = all / draws;
  std::tie(out.all_lo, out.all_hi) = stats::wilson_interval(all, draws);
  const auto& satisfiable = setup.audit.satisfiable;
  const auto all_satisfiable = static_cast<double>(std::count_if(checks.begin(), checks.end(), [&](const auto& study) {
    for (std::size_t r = 0; r < study.size(); ++r)
      if (satisfiable[r] && !study[r].reproduced)
        return false;
    return true;
  }));
  out.satisfiable_reproduced = all_satisfiable / draws;
  std::vector<std::vector<double>> figures(setup.rows.size());
  for (std::size_t r = 0; r < setup.rows.size(); ++r)
    for (const auto& study : checks)
      figures[r].push_back(study[r].simulated);
  for (std::size_t r = 0; r < setup.rows.size(); ++r) {
    out.predictive_p.push_back(predictive_p_value(figures[r], setup.rows[r].paper));
    const auto kind = setup.rows[r].kind;
    if (kind == ClaimRow::Kind::percent || kind == ClaimRow::Kind::mean_time)
      out.joint_rows.push_back(r);
  }
  out.joint_predictive_p = joint_predictive_p_value(figures, setup.rows, out.joint_rows);
  std::tie(out.satisfiable_lo, out.satisfiable_hi) = stats::wilson_interval(all_satisfiable, draws);
  out.provenance = particles.provenance.to_json(static_cast<std::size_t>(draws));
  return out;
}

void check_seed_study_posterior(int seeds, const StudyPosteriorOptions& o) {
  if (seeds > 0 && !o.posterior.empty())
    throw OptionError("--posterior goes with one replication, not --seeds (it draws its own studies)");
  if (seeds > 0 && o.point)
    throw OptionError("--point goes with one replication: --seeds always runs at the scenario's values");
}

StudyWithPosterior replicate_study_with_posterior(const Scenario& scenario, const ReplicationSetup& setup,
                                                  const StudyPosteriorOptions& o, const std::string& out_dir) {
  const AnswerPosterior answer =
      answer_posterior(o.posterior, o.point, o.scenario_file, scenario, o.overrides, o.allow_unconverged);
  StudyWithPosterior out;
  out.with_posterior = answer.particles != nullptr;
  if (out.with_posterior) {
    const ParticleSet& particles = *answer.particles;
    out.converged = particles.provenance.converged;
    out.posterior = posterior_predictive(scenario, setup, particles, o.draws, o.threads, answer.held_overrides);
    out.posterior_line = particles.provenance.in_words(static_cast<std::size_t>(o.draws));
    if (o.posterior.empty())
      out.posterior_line += "\n  (the shipped posterior, by default for the shipped scenario; --point leaves it out)";
    for (const auto& held : answer.held_overrides)
      out.posterior_line += "\n  held at the value set, not drawn: " + held;
    if (!answer.held_overrides.empty())
      out.posterior.provenance["held"] = answer.held_overrides;
  }
  out.study = replicate_study(scenario, setup, out_dir, out.with_posterior ? &out.posterior : nullptr);
  return out;
}

bool overrides_set_seed(const std::vector<std::string>& overrides) {
  return std::any_of(overrides.begin(), overrides.end(),
                     [](const std::string& o) { return o.rfind("study.seed=", 0) == 0; });
}

std::uint64_t default_seed_study_seed(const Scenario& scenario) {
  return scenario.study.seed == calibration_fit_seed ? calibration_holdout_seed : scenario.study.seed;
}

std::string seed_study_sample_note(const Scenario& scenario, bool seed_given) {
  if (scenario.study.seed == calibration_fit_seed)
    return "in-sample: the shipped calibration was fitted on replications 0.." +
           std::to_string(calibration_fit_replications - 1) + " of seed " + std::to_string(calibration_fit_seed) +
           " (without --seed, seed studies run the held-out seed " + std::to_string(calibration_holdout_seed) + ")";
  if (!seed_given && scenario.study.seed == calibration_holdout_seed)
    return "seed " + std::to_string(scenario.study.seed) +
           ": held out (the shipped calibration was fitted on seed " + std::to_string(calibration_fit_seed) +
           "; --seed S for another)";
  return "";
}

SeedStudy replicate_seed_study(const Scenario& scenario, const ReplicationSetup& setup,
                               const SeedStudyOptions& o, const JobControl& control) {
  check_count(limits::seeds, o.seeds);
  SeedStudy study;
  study.threads = thread_count(o.threads);
  const bool sharded = !o.shard.empty();
  const Shard shard = shard_option(o.shard, o.out);
  if (!o.out.empty() && !sharded)
    throw PartError("--out names the part file of --shard; without --shard use --out-dir or --json");
  if (sharded)
    check_writable(o.out);
  if (o.resume && o.out.empty() && o.out_dir.empty())
    throw PartError("--resume needs --out-dir (or --shard with --out): the journal of finished replications lives there");
  const json report_template = seeds_report_template(scenario, o.seeds, setup.rows, setup.audit);
  const PartHeader header{{{"command", "replicate --seeds"},
                           {"seeds", o.seeds},
                           {"report", report_template},
                           {"targets", setup.targets.document}}, // they decide every check
                          shard,
                          static_cast<std::size_t>(o.seeds)};
  // One replication's checks as text: what the journal and a shard store and an MPI worker
  // sends back.
  const auto compute = [&](std::size_t r) {
    return checks_to_text(seed_checks(scenario, setup.targets, setup.rows, {r}, 1).front());
  };
  FarmOptions farm;
  farm.identity = header.identity;
  farm.tasks = header.points_total;
  farm.shard = shard;
  farm.journal = sharded ? o.out + ".journal" : o.out_dir.empty() ? "" : o.out_dir + "/seeds.json.journal";
  farm.resume = o.resume;
  farm.threads = study.threads;
  const FarmRun done = run_farm(farm, compute, control);
  if (done.worker) {
    study.worker = true;
    return study;
  }
  if (Cluster::world().distributed())
    study.mpi_workers = Cluster::world().size() - 1;
  if (!done.complete)
    throw interrupted_run(done.texts.size(), done.wanted, "replications", farm.journal, "",
                          " (nothing was written; --out-dir keeps them in a journal)");
  const std::map<std::size_t, std::string>& texts = done.texts;
  if (sharded) {
    write_part_file(o.out, header, texts);
    std::filesystem::remove(farm.journal);
    study.part = true;
    return study;
  }
  std::vector<std::string> in_order; // every replication 0..seeds-1, by the map's order
  for (const auto& [r, text] : texts)
    in_order.push_back(text);
  study.summary = summarize_check_texts(in_order);
  study.report = seeds_report(report_template, study.summary);
  if (!o.out_dir.empty()) {
    write_file_atomically(o.out_dir + "/seeds.json", study.report.dump(2) + "\n");
    std::filesystem::remove(farm.journal);
  }
  return study;
}

} // namespace hrcsim::lab
