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

/// Replication 0 of the scenario's seed. With `out_dir`, writes results.csv, cycles.csv,
/// analysis.json and replication.json there (each atomically). With `posterior` (from
/// posterior_predictive, one per claim row), each claim of replication.json also carries its
/// "posterior_probability" and "posterior_probability_95".
StudyReplication replicate_study(const Scenario& scenario, const ReplicationSetup& setup,
                                 const std::string& out_dir = "",
                                 const std::vector<ClaimSummary>* posterior = nullptr);

struct ParticleSet;

/// The posterior predictive probability that one study of the paper's size reproduces each
/// claim: `draws` parameter vectors drawn from the weighted particles, one study each (on
/// streams apart from every seed study's), every claim checked. Per claim row, in the summary's
/// fraction_reproduced and its Wilson 95 % interval (the Monte Carlo error).
std::vector<ClaimSummary> posterior_predictive(const Scenario& scenario, const ReplicationSetup& setup,
                                               const ParticleSet& particles, int draws, int threads);

struct SeedStudyOptions {
  int seeds = 0;       ///< replications 0..seeds-1
  std::string shard;   ///< "K/N": only every N-th replication, into the part file `out`
  std::string out;     ///< the part file of `shard`
  std::string out_dir; ///< writes seeds.json there
  int threads = 0;     ///< 0: all cores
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
                               const SeedStudyOptions& options);

} // namespace hrcsim::lab
