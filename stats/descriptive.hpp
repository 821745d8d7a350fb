// Per-group descriptive statistics, computed with centred (two-pass) sums for stability.
#pragma once

#include "stats/long_table.hpp"

#include <string>
#include <utility>
#include <vector>

namespace hrcsim::stats {

struct GroupSummary {
  std::string level;
  std::size_t n = 0;
  double mean = 0;
  double sd = 0; ///< sample standard deviation (n - 1); NaN when n = 1
};

/// One summary per treatment level, in the table's level order.
std::vector<GroupSummary> summarize_groups(const LongTable& table);

/// Mean and sample sd of a sequence (two-pass).
GroupSummary summarize(const std::string& level, const std::vector<double>& values);

/// 100 (mean_a - mean_b) / |mean_b|: positive when a is larger, whatever the sign of b. NaN when
/// mean_b is 0 or `both_signs` (a measure with negative and positive values has no baseline a
/// percentage could be relative to).
double percent_difference(double mean_a, double mean_b, bool both_signs);

/// Half-widths of the `conf` within-subject confidence intervals of each level's mean (Cousineau
/// 2005, with Morey's 2008 correction): each subject's row is centred on the grand mean
/// (y - subject mean + grand mean), and the variance of the centred values is scaled by J/(J-1)
/// for J levels; half-width = t(conf, n-1) sqrt(scaled variance / n). `by_subject[i][j]` is
/// subject i at level j, every row complete; DataError for fewer than 2 subjects or levels.
std::vector<double> within_subject_half_widths(const std::vector<std::vector<double>>& by_subject,
                                               double conf);

/// The p-quantile of values sorted ascending, by linear interpolation between order statistics
/// (R's default, type 7). `sorted` must not be empty.
double sorted_quantile(const std::vector<double>& sorted, double p);

/// The Wilson score interval (95 %) of a binomial proportion successes / n: better than the
/// normal one near 0 and 1, and never degenerate for n > 0. n need not be an integer: with the
/// effective sample size of importance weights (Kish) it bounds a weighted share, where the
/// plug-in standard error of a share that is 0 or 1 is 0 and says nothing. At 0 (or n)
/// successes the bound on that side is exactly 0 (or 1).
std::pair<double, double> wilson_interval(double successes, double n);

} // namespace hrcsim::stats
