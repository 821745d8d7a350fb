// Tests on paired samples and on a complete subjects x levels matrix, with R's conventions:
// paired t, Wilcoxon signed rank (wilcox.test), the Friedman test (friedman.test) and the
// Holm and Bonferroni adjustments (p.adjust).
#pragma once

#include <string>
#include <vector>

namespace hrcsim::stats {

/// Ranks 1..n of `values`, ties given their average rank (R's rank(), ties.method "average").
/// Ties are judged on exact equality.
std::vector<double> average_ranks(const std::vector<double>& values);

/// The sum over groups of equal values (exact equality) of t^3 - t, t the group's size: the tie
/// term of the rank tests' variance corrections.
double tie_term(std::vector<double> values);

/// p.adjust(p, "holm") and p.adjust(p, "bonferroni"), in the order given.
std::vector<double> holm_adjust(const std::vector<double>& p);
std::vector<double> bonferroni_adjust(const std::vector<double>& p);

/// The two-sided p-value of Student's t with df degrees of freedom: P(|T| >= |t|); 0 for an
/// infinite t (an effect over no error), NaN for a NaN t.
double t_two_sided_p(double t, double df);

/// Student's paired t-test of mean(a - b) = 0, two-sided, with Cohen's d_z = mean / sd of the
/// differences. t, p and d_z are NaN when the differences have no variance.
struct PairedT {
  double mean_diff = 0, t = 0, df = 0, p = 0, d_z = 0;
};
PairedT paired_t_test(const std::vector<double>& a, const std::vector<double>& b);

/// Wilcoxon's signed-rank test of a - b, two-sided, as R's wilcox.test(a, b, paired = TRUE):
/// zero differences are dropped; V is the sum of the ranks of |d| over the positive d; the
/// exact null distribution is used when fewer than 50 differences remain and there are no ties
/// and no zeros, otherwise the normal approximation with tie variance and continuity correction.
/// p is NaN (method "none") when every difference is zero.
struct SignedRankTest {
  double V = 0, p = 0;
  std::string method; ///< "exact", "normal" or "none"
};
SignedRankTest signed_rank_test(const std::vector<double>& a, const std::vector<double>& b);

/// P(V <= v) under the null for n non-zero, untied differences (R's psignrank).
double signed_rank_cdf(double v, int n);

/// The Friedman rank-sum test on `rows` (one row per subject, one column per level), with R's
/// correction for ties within rows, and Kendall's W = chi2 / (n (k - 1)).
struct FriedmanTest {
  double chi2 = 0, df = 0, p = 0, kendall_w = 0;
};
FriedmanTest friedman_test(const std::vector<std::vector<double>>& rows);

} // namespace hrcsim::stats
