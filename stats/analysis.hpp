// The paper's procedure for one measure: fit the randomized block model, keep the block term if
// it is significant at alpha and drop it otherwise, then Tukey HSD on the chosen model. The
// result carries the decision and its reason, so a report can say which test ran and why.
#pragma once

#include "stats/anova.hpp"
#include "stats/between_subjects.hpp"
#include "stats/descriptive.hpp"
#include "stats/long_table.hpp"
#include "stats/repeated_measures.hpp"
#include "stats/shapiro_wilk.hpp"
#include "stats/tukey_hsd.hpp"
#include "stats/two_groups.hpp"

#include <optional>
#include <string>
#include <vector>

namespace hrcsim::stats {

/// automatic: the within-subject (block) model whenever every subject has every level, the
/// one-way model when each subject has one observation. paper: the paper's procedure, which
/// keeps the block term only when its F test is significant at alpha (replicate uses it).
enum class DesignChoice { automatic, paper, block, oneway };

struct AnalysisOptions {
  DesignChoice design = DesignChoice::automatic;
  double alpha = 0.05;
  double conf_level = 0.95;
  bool drop_incomplete = false; ///< drop subjects missing a treatment instead of failing
  /// false: skip the per-pair upper tails (p_adj NaN). With conf_level = 1 - alpha a pair is
  /// significant exactly when q > q_crit, which sweeps use instead (the quantile is cached).
  bool tukey_p_values = true;
  /// The analyses a JASP / SPSS user expects beside the paper's: repeated-measures ANOVA with
  /// sphericity checks, pairwise paired and rank tests, Friedman (complete within-subject data);
  /// Welch, Levene, Games-Howell, Kruskal-Wallis, eta / omega squared (one-way); Shapiro-Wilk
  /// on the residuals of the model used. Off where only the paper's comparison is needed (sweeps,
  /// calibration), which then costs nothing extra.
  bool full_report = true;
  SphericityCorrection correction = SphericityCorrection::automatic;
};

/// 100 (mean_a - mean_b) / |mean_b| for each Tukey pair; NaN when mean_b is 0 or the measure
/// takes both signs (a ratio to a baseline is then meaningless).
struct PercentDifference {
  std::string a, b;
  double percent = 0;
};

struct MeasureAnalysis {
  std::string measure;
  std::string design;        ///< "block" or "oneway": the model Tukey used
  std::string design_reason; ///< e.g. "block term kept: F(79,158)=3.21, p=0.000 < 0.05"
  std::vector<std::string> notes; ///< e.g. subjects dropped
  std::vector<GroupSummary> groups;
  bool both_signs = false; ///< the measure has negative and positive values: no percentages
  std::optional<AnovaTable> block_anova; ///< absent when there is no complete block structure
  AnovaTable oneway_anova;
  TukeyResult tukey;
  std::vector<PercentDifference> percent_differences;
  // With options.full_report:
  std::optional<WithinSubjectAnalysis> within;   ///< complete within-subject data
  std::optional<BetweenSubjectAnalysis> between; ///< the one-way model (one value per subject, or forced)
  std::optional<ShapiroWilk> residual_normality; ///< of the residuals of the model Tukey used
  std::string residual_normality_note;           ///< why it is absent, when it is
  /// The one-way model with two levels: Student and Welch t, Mann-Whitney, Cohen's d, Hedges' g.
  std::optional<TwoGroupTests> two_group;
};

/// Runs the procedure. DataError for data the chosen design cannot use (see long_table.hpp and
/// anova.hpp), and for subjects missing a treatment when blocks are needed, unless
/// drop_incomplete (then they are dropped and named in `notes`).
MeasureAnalysis analyze_measure(const LongTable& table, const AnalysisOptions& options);

} // namespace hrcsim::stats
