// Replication of the paper's study: simulate it, run the paper's analysis on both measures, and
// check every claim; over many seeds, how often each claim reproduces (the design's power).
#pragma once

#include "lab/model_names.hpp"
#include "lab/experiment.hpp"
#include "lab/paper_claims.hpp"

#include <map>
#include <string>
#include <vector>

namespace hrcsim::lab {

/// The measures the paper analysed.
const std::vector<std::string>& paper_measures();

/// Hoffman's fluency metrics (sim/fluency.hpp), analysed beside the paper's measures.
const std::vector<std::string>& fluency_measures();

struct ReplicationOutcome {
  std::vector<RoundRow> rows;
  std::map<std::string, stats::MeasureAnalysis> analyses; ///< paper (and fluency) measures
  double mean_total_time_s = 0; ///< mean assembly time over every round
  std::vector<ClaimCheck> checks;
};

/// ScenarioError unless the scenario can replicate the paper's study: all three models (the
/// claims compare each pair) and at least 2 subjects (the analysis needs residual df > 0).
void check_replicable(const Scenario& scenario);

/// One replication (index `replication` of the scenario's seed). alpha comes from the targets.
/// With `with_fluency` the fluency metrics get the same analysis (left out across many seeds:
/// the claims do not use them and their Tukey p-values would double the cost).
/// With ClaimJudge::rm each paper measure also gets its within-subject analysis (the
/// repeated-measures ANOVA with its correction and the Holm-adjusted paired t tests), which then
/// judges the pairwise claims.
ReplicationOutcome replicate_once(StudyRunner& runner, const Scenario& scenario,
                                  const PaperTargets& targets, const std::vector<ClaimRow>& rows,
                                  std::uint64_t replication,
                                  const StudyRunner::Sink* also = nullptr,
                                  bool with_fluency = false, ClaimJudge judge = ClaimJudge::paper);

/// Per claim row, across seeds.
struct ClaimSummary {
  double mean_simulated = 0;
  /// The median over seeds: what a row of p-values reports (their mean is pulled by a few large
  /// ones and is no p-value of any study).
  double median_simulated = 0;
  double simulated_lo = 0, simulated_hi = 0; ///< central 95 % range over seeds
  double fraction_reproduced = 0;
  double fraction_lo = 0, fraction_hi = 0;   ///< Wilson 95 % interval of the fraction
};

/// Replications 0..seeds-1 on `threads` threads; identical for every thread count.
std::vector<ClaimSummary> replicate_seeds(const Scenario& scenario, const PaperTargets& targets,
                                          const std::vector<ClaimRow>& rows, int seeds,
                                          int threads);

/// The claim checks of the given replications (any subset: a shard, an MPI task), in the order
/// given, on `threads` threads.
std::vector<std::vector<ClaimCheck>> seed_checks(const Scenario& scenario,
                                                 const PaperTargets& targets,
                                                 const std::vector<ClaimRow>& rows,
                                                 const std::vector<std::size_t>& replications,
                                                 int threads);

/// Per claim row: the summary over every replication's checks, given in replication order.
std::vector<ClaimSummary> summarize_seeds(const std::vector<std::vector<ClaimCheck>>& checks);

/// The residual df of the design the paper used for each measure (block if it reported the block
/// as significant), for a balanced study of `subjects` x `models`.
std::map<std::string, double> paper_design_df(const PaperTargets& targets, int subjects, int models);

} // namespace hrcsim::lab
