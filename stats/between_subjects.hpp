// One-way between-subject analyses beyond the classic ANOVA, as R, SPSS and JASP report them:
// Welch's ANOVA, Levene's test (mean- and median-centred), Games-Howell pairs, Kruskal-Wallis,
// and eta and omega squared.
#pragma once

#include "stats/long_table.hpp"

#include <string>
#include <vector>

namespace hrcsim::stats {

struct FTest {
  double F = 0, df1 = 0, df2 = 0, p = 0;
};

/// A Games-Howell comparison: mean_a - mean_b (a the later level), Welch's t and df for the
/// pair, the simultaneous interval from the studentized range quantile at that df, and
/// p = P(Q > t sqrt 2) for k means.
struct GamesHowellPair {
  std::string a, b;
  double diff = 0, lwr = 0, upr = 0, t = 0, df = 0, p_adj = 0;
  double d = 0; ///< diff / sqrt((sd_a^2 + sd_b^2) / 2): Cohen's d without the equal-variance pooling
};

struct KruskalWallis {
  double chi2 = 0, df = 0, p = 0;
};

struct BetweenSubjectAnalysis {
  FTest welch;         ///< oneway.test(var.equal = FALSE); NaN if a level has no variance
  FTest levene_mean;   ///< car::leveneTest(center = mean)
  FTest levene_median; ///< car::leveneTest(center = median), Brown-Forsythe
  std::vector<GamesHowellPair> games_howell; ///< TukeyHSD's pair order; NaN where undefined
  KruskalWallis kruskal;                     ///< tie-corrected (kruskal.test)
  double eta2 = 0;                           ///< SS_between / SS_total
  double omega2 = 0;              ///< (SS_between - df_between MS_within) / (SS_total + MS_within)
  std::vector<std::string> notes; ///< tests left undefined, and why
};

/// Levene's test: the one-way ANOVA of |y - the centre of its level| (the mean, or with
/// `median` the median: Brown-Forsythe), as car::leveneTest.
FTest levene_test(const LongTable& table, bool median);

/// Runs every test on a one-way layout (each level needs at least 2 observations; DataError
/// otherwise, as for the one-way ANOVA). `conf_level` sets the Games-Howell intervals.
BetweenSubjectAnalysis between_subject_analysis(const LongTable& table, double conf_level);

} // namespace hrcsim::stats
