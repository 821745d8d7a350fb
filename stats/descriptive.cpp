#include "stats/descriptive.hpp"

#include "stats/error.hpp"

#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hrcsim::stats {

double percent_difference(double mean_a, double mean_b, bool both_signs) {
  if (both_signs || mean_b == 0)
    return std::numeric_limits<double>::quiet_NaN();
  return (mean_a - mean_b) / std::abs(mean_b) * 100;
}

double sorted_quantile(const std::vector<double>& v, double p) {
  const double h = (static_cast<double>(v.size()) - 1) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (h - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

GroupSummary summarize(const std::string& level, const std::vector<double>& values) {
  GroupSummary g;
  g.level = level;
  g.n = values.size();
  double sum = 0;
  for (double v : values)
    sum += v;
  g.mean = sum / static_cast<double>(g.n);
  // Second pass on centred values; the correction term removes the first pass's rounding.
  double ss = 0, correction = 0;
  for (double v : values) {
    ss += (v - g.mean) * (v - g.mean);
    correction += v - g.mean;
  }
  g.mean += correction / static_cast<double>(g.n);
  ss -= correction * correction / static_cast<double>(g.n);
  g.sd = g.n > 1 ? std::sqrt(ss / static_cast<double>(g.n - 1))
                 : std::numeric_limits<double>::quiet_NaN();
  return g;
}

std::vector<GroupSummary> summarize_groups(const LongTable& t) {
  std::vector<std::vector<double>> by_level(t.levels.size());
  for (std::size_t i = 0; i < t.size(); ++i)
    by_level[t.level_of[i]].push_back(t.values[i]);
  std::vector<GroupSummary> out;
  for (std::size_t l = 0; l < t.levels.size(); ++l)
    out.push_back(summarize(t.levels[l], by_level[l]));
  return out;
}

std::vector<double> within_subject_half_widths(const std::vector<std::vector<double>>& by_subject,
                                               double conf) {
  const std::size_t n = by_subject.size();
  const std::size_t levels = n > 0 ? by_subject.front().size() : 0;
  if (n < 2 || levels < 2)
    throw DataError("within-subject intervals need at least 2 subjects and 2 levels");
  double grand = 0;
  std::vector<double> subject_mean(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (by_subject[i].size() != levels)
      throw DataError("within-subject intervals need every subject at every level");
    for (double y : by_subject[i])
      subject_mean[i] += y / static_cast<double>(levels);
    grand += subject_mean[i] / static_cast<double>(n);
  }
  const double t = boost::math::quantile(boost::math::students_t(static_cast<double>(n - 1)),
                                         0.5 + conf / 2);
  const double morey = static_cast<double>(levels) / static_cast<double>(levels - 1);
  std::vector<double> half_widths;
  for (std::size_t j = 0; j < levels; ++j) {
    std::vector<double> centred;
    for (std::size_t i = 0; i < n; ++i)
      centred.push_back(by_subject[i][j] - subject_mean[i] + grand);
    const GroupSummary s = summarize("", centred);
    half_widths.push_back(t * std::sqrt(s.sd * s.sd * morey / static_cast<double>(n)));
  }
  return half_widths;
}


std::pair<double, double> wilson_interval(double successes, double n) {
  if (!(n > 0) || successes < 0 || successes > n)
    throw DataError("wilson_interval: expected 0 <= successes <= n and n > 0");
  const double z = 1.959963984540054, p = successes / n;
  const double centre = (p + z * z / (2 * n)) / (1 + z * z / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n);
  // The formula leaves rounding residue at the ends.
  return {successes == 0 ? 0.0 : std::max(0.0, centre - half),
          successes == n ? 1.0 : std::min(1.0, centre + half)};
}

} // namespace hrcsim::stats
