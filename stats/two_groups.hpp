// Two independent groups, as R and effectsize report them: Student's and Welch's t-test
// (t.test), the Mann-Whitney / Wilcoxon rank-sum test (wilcox.test: exact or normal path as R
// chooses), Cohen's d with its noncentral-t interval and Hedges' g (effectsize::cohens_d,
// hedges_g).
#pragma once

#include <string>
#include <vector>

namespace hrcsim::stats {

/// A two-sample t-test of mean(x) - mean(y) = 0, two-sided, with the `conf` interval of the
/// difference.
struct TwoSampleT {
  double mean_diff = 0, t = 0, df = 0, p = 0, ci_low = 0, ci_high = 0;
};

/// W = the sum of the ranks of x minus n_x (n_x + 1) / 2 (R's statistic); method "exact" (fewer
/// than 50 values in each group and no ties) or "normal" (with R's tie variance and continuity
/// correction).
struct RankSumTest {
  double W = 0, p = 0;
  std::string method;
};

/// An effect size with its `conf` interval.
struct EffectSize {
  double estimate = 0, ci_low = 0, ci_high = 0;
};

struct TwoGroupTests {
  std::string a, b; ///< the first and second level; differences are a - b, as t.test(x, y)
  std::size_t n_a = 0, n_b = 0;
  TwoSampleT student, welch;
  RankSumTest mann_whitney;
  /// (mean_a - mean_b) / pooled sd; the interval from the noncentral t distribution of the
  /// Student t statistic (the ncp at which the observed t is the upper and lower quantile).
  EffectSize cohens_d;
  /// d times the exact small-sample correction Gamma(df/2) / (sqrt(df/2) Gamma((df-1)/2)).
  EffectSize hedges_g;
};

/// Runs every test. DataError-free: undefined statistics (no variance) are NaN; each group needs
/// at least 2 values (std::invalid_argument otherwise).
TwoGroupTests two_group_tests(const std::string& a, const std::vector<double>& x,
                              const std::string& b, const std::vector<double>& y,
                              double conf = 0.95);

/// P(W <= w) for the rank-sum statistic of samples of m and n untied values (R's pwilcox).
double rank_sum_cdf(double w, int m, int n);

/// The `conf` interval of a noncentral t parameter given an observed t on df degrees of freedom:
/// (ncp with P(T <= t) = (1 + conf) / 2, ncp with P(T <= t) = (1 - conf) / 2).
std::pair<double, double> noncentral_t_interval(double t, double df, double conf);

} // namespace hrcsim::stats
