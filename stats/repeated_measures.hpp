// One-factor repeated-measures analysis of a complete subjects x levels design, as afex / car
// and SPSS's GLM Repeated Measures report it: the univariate F test with Mauchly's sphericity
// test and the Greenhouse-Geisser and Huynh-Feldt corrections, generalized and partial eta
// squared; pairwise paired t and Wilcoxon tests; the Friedman test.
#pragma once

#include "stats/long_table.hpp"
#include "stats/paired_tests.hpp"

#include <optional>
#include <string>
#include <vector>

namespace hrcsim::stats {

/// Which sphericity correction the reported F test uses. automatic: none when Mauchly's p >=
/// alpha (or with 2 levels, where sphericity always holds), else Greenhouse-Geisser when its
/// epsilon < 0.75 and Huynh-Feldt otherwise (Girden 1992).
enum class SphericityCorrection { automatic, none, greenhouse_geisser, huynh_feldt };

/// Reads "auto", "none", "gg" or "hf"; std::invalid_argument otherwise.
SphericityCorrection parse_sphericity_correction(const std::string& text);

struct CorrectedDf {
  double df1 = 0, df2 = 0, p = 0;
};

struct RmAnova {
  double F = 0, df1 = 0, df2 = 0, p = 0;
  double ss_effect = 0, ss_error = 0, ss_subject = 0;
  double ges = 0; ///< SS_effect / (SS_effect + SS_subject + SS_error) (Olejnik & Algina 2003)
  double pes = 0; ///< SS_effect / (SS_effect + SS_error)
  /// Mauchly's W and p (R's chi-squared approximation with the second-order term); absent with
  /// 2 levels, or when there are fewer subjects than levels (the covariance is singular).
  std::optional<double> mauchly_W, mauchly_p;
  double mauchly_chi2 = 0, mauchly_df = 0; ///< the chi-squared statistic -n rho log W and its df
  double gg_epsilon = 1, hf_epsilon = 1, lb_epsilon = 1; ///< hf unclipped (car's formula)
  CorrectedDf gg, hf;            ///< df x epsilon (min(1, epsilon) for hf) and the p-value on them
  std::string correction;        ///< "none", "gg" or "hf": the test a report should read
  std::string correction_reason; ///< e.g. "sphericity violated (Mauchly W=0.71, p=0.031): ..."
  double reported_p() const;     ///< p of the correction used
};

/// Pairwise comparison of two levels on the same subjects (a the later level, b the earlier,
/// differences a - b, in TukeyHSD's pair order).
struct PairedComparison {
  std::string a, b;
  PairedT t;
  double p_holm = 0, p_bonferroni = 0;
  SignedRankTest wilcoxon;
  double wilcoxon_p_holm = 0;
};

struct WithinSubjectAnalysis {
  RmAnova rm_anova;
  FriedmanTest friedman;
  std::vector<PairedComparison> pairwise;
};

/// Runs the analysis on a complete design. `alpha` decides the automatic correction.
WithinSubjectAnalysis within_subject_analysis(const LongTable& table, double alpha,
                                              SphericityCorrection correction);

} // namespace hrcsim::stats
