// `hrcsim plan`: how many subjects the next study needs. For each number of subjects, many
// simulated studies of the scenario's design, each analysed as `replicate` analyses one (the
// paper's block ANOVA and Tukey) and judged by the paper's claims as `replicate --seeds` judges
// them. Over the shipped posterior by default, so a probability is the assurance (O'Hagan and
// Stevens 2001: power averaged over what is not known about the human and the robot); `--point`
// gives classic power at the scenario's values. Common random numbers: study r at every number
// of subjects uses posterior draw r and the same first subjects, so the curves are smooth and
// their differences are the number of subjects' doing.
#pragma once

#include "lab/job.hpp"
#include "jobs/parts.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace hrcsim::lab {

struct PlanOptions {
  std::string scenario_file;          ///< empty: the shipped scenarios/paper.json
  std::vector<std::string> overrides; ///< --set, applied to every study
  std::string subjects;               ///< "20:200:20" or "24,48,80": the numbers of subjects
  int reps = 200;                     ///< studies per number of subjects
  std::string posterior;              ///< particles.csv; empty: the shipped one (shipped scenario)
  bool point = false;                 ///< classic power at the scenario's values
  bool allow_unconverged = false;
  std::string targets_file;           ///< the claims; empty: data/paper_targets.json
  /// How each simulated study is analysed: "paper" (the block ANOVA and Tukey HSD, as
  /// `replicate`) or "rm" (the repeated-measures ANOVA with its sphericity correction and
  /// Holm-adjusted paired t tests judging the pairwise claims; the block claims are not judged,
  /// having no test there).
  std::string analysis = "paper";
  /// "paired-t": the closed-form check instead of the simulator: n normal paired differences
  /// with mean `effect` and sd `sd`, judged by a two-sided paired t test at `alpha`.
  std::string function;
  double effect = 0.5, sd = 1, alpha = 0.05;
  std::uint64_t seed = 0; ///< the studies' seed; 0: the scenario's seed-study seed
  bool seed_given = false;
  int threads = 0;
  /// The CSV (or, with `shard`, the part file) written when the plan completes; its journal of
  /// finished studies, `out`.journal, is what `resume` continues after Ctrl-C or a kill.
  std::string out;
  std::string shard; ///< "K/N": only studies r with r mod N = K - 1, written to `out` as a part
  bool resume = false;
};

struct PlanRow {
  int subjects = 0;
  std::string claim;
  double probability = 0, low = 0, high = 0; ///< the share of studies, Wilson 95 %
  int reps = 0;
  /// A percent claim: the mean over the studies of its Tukey 95 % interval's half-width, in
  /// percentage points of the reference model's mean (how precisely a study of this size would
  /// state the percentage); NaN for other claims.
  double ci_half_width_pp = 0;
};

/// The smallest number of subjects at which a claim's probability reaches `target`: linear
/// interpolation between the grid points where the curve first crosses it, with the numbers
/// where the Wilson bounds cross it as its interval (NaN: not within the range).
struct PlanTarget {
  std::string claim;
  double target = 0.8;
  double subjects = 0, low = 0, high = 0;
  /// Reached already at the smallest number tried: `subjects` is then an upper bound ("<= N").
  bool at_smallest = false;
};

struct PlanRun {
  std::string mode; ///< "assurance" or "power"
  std::string analysis = "paper";
  std::vector<std::string> not_judged; ///< claims the analysis cannot judge (block claims under rm)
  std::vector<PlanRow> rows;        ///< per (subjects, claim), then "all claims" per subjects
  std::vector<PlanTarget> n_for;    ///< per claim and target 0.8, 0.9
  nlohmann::json posterior;         ///< its provenance (null in power mode)
  std::string csv;                  ///< subjects,claim,probability,low,high,reps,mode,ci_half_width_pp
  nlohmann::json report;            ///< {rows, n_for, posterior, mode, seed, hrcsim}
  std::uint64_t seed = 0;
  bool part = false;   ///< a shard's part was written to `out` (no table: `merge` makes it)
  bool worker = false; ///< an MPI worker rank: it simulated for rank 0 and holds no table
  std::size_t studies_resumed = 0; ///< studies read back from the journal
};

/// The crossing of `target` by `probabilities` over increasing `subjects` (see PlanTarget).
double first_crossing(const std::vector<int>& subjects, const std::vector<double>& probabilities, double target);

/// Runs the plan: study r (replication r of the seed, posterior draw r) at every number of
/// subjects is one task of lab::run_farm, so threads, MPI ranks, shards, Ctrl-C and --resume all
/// give the same bytes as one uninterrupted run. OptionError for an empty or bad SPEC, a
/// number of subjects below 2, reps outside [1, 1000000], --point with --posterior (the rules of
/// answer_posterior), a posterior with the paired-t function, an unconverged posterior (without
/// allow_unconverged), a function other than paired-t;
/// ScenarioError for a bad scenario or targets file.
/// Interrupted (the journal kept) when JobControl::cancel is set; PartError for --resume without
/// --out, --shard without --out, or a journal of another plan.
PlanRun run_plan(const PlanOptions& options, const JobControl& control = {});

/// The plan the unsharded run writes, from the parts of `plan --shard K/N` (`hrcsim merge`).
PlanRun merge_plan_parts(const std::vector<Part>& parts);

} // namespace hrcsim::lab
