#include "stats/descriptive.hpp"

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

} // namespace hrcsim::stats
