// The paper's claims (data/paper_targets.json), an audit of whether they can all hold together
// under the analysis the paper ran, and their check against a simulated replication.
#pragma once

#include "lab/model_names.hpp"
#include "stats/analysis.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace hrcsim::lab {

/// "mean(a) differs from mean(b) by percent % (significant or not)" for one measure.
struct DifferenceClaim {
  std::string measure, a, b;
  std::optional<double> percent; ///< (mean_a - mean_b) / mean_b x 100, as reported (rounded)
  bool significant = true;
  std::optional<double> p;       ///< reported p-value, if any
  std::string quote;
};

/// "the block (subject) term is (not) significant" for one measure.
struct BlockClaim {
  std::string measure;
  bool significant = true;
  std::optional<double> p;
  std::string quote;
};

struct PaperTargets {
  nlohmann::json document; ///< the file as read: what identifies a run's targets
  std::string source;
  double alpha = 0.05;
  double mean_total_time_s = 317;
  double mean_total_time_tolerance_s = 10;
  double percent_tolerance_pp = 2;
  std::vector<DifferenceClaim> differences;
  std::vector<BlockClaim> blocks;
};

/// Reads the targets file; ScenarioError naming the file and field on any problem.
PaperTargets load_targets(const std::string& path);

/// One row of the paper-vs-simulation table.
struct ClaimRow {
  enum class Kind { percent, significance, block, mean_time };
  Kind kind = Kind::percent;
  std::string claim;         ///< e.g. "assembly_time: adaptive vs sensor = -7%"
  double paper = 0;          ///< percent, p-value (NaN if not reported), or seconds
  bool paper_significant = false;
  std::size_t source = 0;    ///< index into differences / blocks
};

/// The rows, in the targets' order: per difference a percent row (if reported) and a
/// significance row; then the block rows and the mean total time.
std::vector<ClaimRow> claim_rows(const PaperTargets& targets);

/// The consistency audit: which rows can hold together, and the arithmetic that says so.
struct Audit {
  std::vector<bool> satisfiable; ///< per claim row
  std::vector<std::string> findings;
};

/// Under Tukey HSD with equal group sizes every pair shares one standard error, so a larger mean
/// difference can never be less significant than a smaller one. Percentages are rounded to whole
/// numbers in the paper, so identities between them are checked on +-0.5 intervals. `df` gives
/// the residual df of the design the paper used per measure, `groups` the number of means.
Audit audit_claims(const PaperTargets& targets, const std::vector<ClaimRow>& rows,
                   const std::map<std::string, double>& df, double groups);

/// What one replication shows for each row.
struct ClaimCheck {
  double simulated = 0;     ///< percent, p-value or seconds
  double simulated_p = 0;   ///< the test's p-value (NaN for the mean time)
  bool reproduced = false;
};

/// Which test decides a pairwise claim: the paper's Tukey HSD, or the Holm-adjusted paired t
/// tests a repeated-measures analysis follows its ANOVA with (JASP's and afex's post hoc; each
/// analysis then needs its `within`).
enum class ClaimJudge { paper, rm };

/// Percent rows: within percent_tolerance_pp. Significance rows: same decision at alpha and, when
/// significant, the same direction. Block rows: same decision (under ClaimJudge::rm not judged:
/// the repeated-measures ANOVA has no block test; NaN, not reproduced). Mean time: within its
/// tolerance.
std::vector<ClaimCheck> check_claims(const PaperTargets& targets, const std::vector<ClaimRow>& rows,
                                     const std::map<std::string, stats::MeasureAnalysis>& analyses,
                                     double mean_total_time_s, ClaimJudge judge = ClaimJudge::paper);

/// (mean_a - mean_b) / mean_b x 100 from an analysis's group means.
double percent_difference(const stats::MeasureAnalysis& analysis, const std::string& a,
                          const std::string& b);

} // namespace hrcsim::lab
