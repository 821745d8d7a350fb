// `replicate` as library calls: the paper's study once (its analysis, the claim table, the audit
// and the files of --out-dir) or over many seeds (how often each claim reproduces), sharded into
// part files or farmed over MPI ranks. The CLI prints what these return; Python returns it.
#pragma once

#include "lab/job.hpp"
#include "lab/paper_claims.hpp"
#include "lab/replication.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hrcsim::lab {

/// What every replication of a scenario is judged by: the targets, their claim rows and the
/// audit of the paper's own claims for this study's size.
struct ReplicationSetup {
  PaperTargets targets;
  std::vector<ClaimRow> rows;
  Audit audit;
};

/// Checks the scenario can replicate the study and loads the targets (empty: the shipped
/// data/paper_targets.json). With `out_dir`, creates it and checks it is writable, before any
/// simulation.
ReplicationSetup prepare_replication(const Scenario& scenario, const std::string& targets_file,
                                     const std::string& out_dir = "");

/// The kind of a claim row as replication.json names it ("percent", "significance", ...).
std::string claim_kind_name(ClaimRow::Kind kind);

struct StudyReplication {
  ReplicationOutcome outcome;  ///< rows, analyses (paper and fluency measures), checks
  nlohmann::json replication;  ///< replication.json
  nlohmann::json analysis;     ///< analysis.json: {"measures": {name: analysis}}
};

/// What one study of the paper's size would show with its unknowns drawn from a posterior.
struct PosteriorPredictive {
  /// Per claim row: the probability that it reproduces (fraction_reproduced) with its Wilson
  /// 95 % interval (the Monte Carlo error of the draws).
  std::vector<ClaimSummary> claims;
  /// The probability that every claim row reproduces in the same study, with its Wilson 95 %.
  double all_reproduced = 0, all_lo = 0, all_hi = 0;
  /// The same over the rows the audit calls satisfiable (a claim that cannot hold together with
  /// the others makes the first 0 whatever the model).
  double satisfiable_reproduced = 0, satisfiable_lo = 0, satisfiable_hi = 0;
  /// Per claim row: the two-sided posterior predictive p-value of the paper's figure,
  /// 2 min(F, 1 - F) with F the mid-rank share of the draws' figures below it (Gelman, Meng &
  /// Stern 1996); NaN where the paper gives no number (a "sig 0.00" row).
  std::vector<double> predictive_p;
  /// The same for the figures jointly: the share of draws whose Mahalanobis distance from the
  /// draws' mean (their covariance) is at least the paper's, over the percent and mean-time rows
  /// (`joint_rows`). Small: the paper's figures together are unusual for the model.
  double joint_predictive_p = 0;
  std::vector<std::size_t> joint_rows;
  int draws = 0;
  nlohmann::json provenance; ///< PosteriorProvenance::to_json(draws)
};

/// Replication 0 of the scenario's seed. With `out_dir`, writes results.csv, cycles.csv,
/// analysis.json and replication.json there (each atomically). With `posterior`, each claim of
/// replication.json also carries its "posterior_probability" and "posterior_probability_95",
/// and replication.json a "posterior" object: the provenance, the draws and the joint
/// probability that all claims reproduce.
StudyReplication replicate_study(const Scenario& scenario, const ReplicationSetup& setup,
                                 const std::string& out_dir = "",
                                 const PosteriorPredictive* posterior = nullptr);

struct ParticleSet;

/// The posterior predictive probability that one study of the paper's size reproduces each
/// claim, and all of them: `draws` parameter vectors drawn from the weighted particles, one
/// study each (on streams apart from every seed study's), every claim checked.
/// 2 min(F, 1 - F), F = (#draws below `observed` + half the ties) / #draws; NaN for a NaN
/// observation or no draws.
double predictive_p_value(const std::vector<double>& draws, double observed);

/// `held` ("path=value"): overrides applied after each draw (a path the posterior draws, held at
/// the value set).
PosteriorPredictive posterior_predictive(const Scenario& scenario, const ReplicationSetup& setup,
                                         const ParticleSet& particles, int draws, int threads,
                                         const std::vector<std::string>& held = {});

/// Which posterior one study is judged beside, and how many draws.
struct StudyPosteriorOptions {
  std::string posterior;                 ///< particles.csv; empty: the shipped one for the shipped scenario
  bool point = false;                    ///< no posterior: the study at the scenario's values only
  std::string scenario_file;             ///< as given (empty: the shipped scenario)
  std::vector<std::string> overrides;    ///< the user's --set: a drawn path is held (default) or refused
  int draws = 400;
  bool allow_unconverged = false;
  int threads = 0;
};

struct StudyWithPosterior {
  StudyReplication study;
  bool with_posterior = false;
  PosteriorPredictive posterior; ///< when with_posterior
  std::string posterior_line;    ///< its provenance in words, and what was held or chosen by default
  bool converged = true;
};

/// OptionError for a posterior option with a seed study (`seeds` > 0), which runs at the point.
void check_seed_study_posterior(int seeds, const StudyPosteriorOptions& options);

/// `replicate` without --seeds: the one study at the scenario's values (the paper's procedure) and,
/// beside it, each claim's posterior predictive probability from the posterior answer_posterior
/// picks (the shipped one by default for the shipped scenario; none with `point`).
StudyWithPosterior replicate_study_with_posterior(const Scenario& scenario, const ReplicationSetup& setup,
                                                  const StudyPosteriorOptions& options,
                                                  const std::string& out_dir = "");

/// The shipped calibration was fitted on replications 0..399 of the paper scenario's seed, 20161
/// (data/calibrated.json): a seed study of that seed is in-sample.
inline constexpr std::uint64_t calibration_fit_seed = 20161;
inline constexpr int calibration_fit_replications = 400;
/// The seed `calibrate` judges the fit on (never used by the fit).
inline constexpr std::uint64_t calibration_holdout_seed = 900001;

/// Whether overrides ("key.path=value") set study.seed: a seed the user gave.
bool overrides_set_seed(const std::vector<std::string>& overrides);

/// The seed a seed study runs when the user gave none: the held-out seed when the scenario's own
/// is the one the calibration was fitted on, else the scenario's.
std::uint64_t default_seed_study_seed(const Scenario& scenario);

/// One line saying whether a seed study of `scenario` is in-sample for the shipped calibration:
/// "in-sample: ..." (its seed is the fit's), "seed S: held out ..." (`seed_given` false) or "".
std::string seed_study_sample_note(const Scenario& scenario, bool seed_given);

struct SeedStudyOptions {
  int seeds = 0;       ///< replications 0..seeds-1
  std::string shard;   ///< "K/N": only every N-th replication, into the part file `out`
  std::string out;     ///< the part file of `shard`
  std::string out_dir; ///< writes seeds.json there
  int threads = 0;     ///< 0: all cores
  /// Keep the replications an interrupted or killed run finished: its journal, beside the part
  /// file (`out`.journal) or in `out_dir` (seeds.json.journal). The replications run on
  /// lab::run_farm, so the report is the uninterrupted run's byte for byte.
  bool resume = false;
};

struct SeedStudy {
  std::vector<ClaimSummary> summary; ///< per claim row (empty for a shard or a worker)
  nlohmann::json report;             ///< seeds.json (null for a shard or a worker)
  int threads = 1;
  int mpi_workers = 0; ///< > 0 when farmed over MPI ranks
  bool worker = false; ///< an MPI worker rank: computed replications, reports nothing
  bool part = false;   ///< wrote the shard's part file instead of a report
};

/// Replications 0..seeds-1: the same report for any thread count, shard split or MPI job.
SeedStudy replicate_seed_study(const Scenario& scenario, const ReplicationSetup& setup,
                               const SeedStudyOptions& options, const JobControl& control = {});

} // namespace hrcsim::lab
