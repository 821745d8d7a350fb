#include "stats/paired_tests.hpp"

#include "common/numbers.hpp"
#include "stats/descriptive.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace hrcsim::stats {

namespace {
}

std::vector<double> average_ranks(const std::vector<double>& values) {
  std::vector<std::size_t> order(values.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t i, std::size_t j) { return values[i] < values[j]; });
  std::vector<double> ranks(values.size());
  for (std::size_t start = 0; start < order.size();) {
    std::size_t end = start + 1;
    while (end < order.size() && values[order[end]] == values[order[start]])
      ++end;
    // Positions start..end-1 hold ranks start+1..end: their average.
    const double rank = 0.5 * static_cast<double>(start + 1 + end);
    for (std::size_t i = start; i < end; ++i)
      ranks[order[i]] = rank;
    start = end;
  }
  return ranks;
}

double tie_term(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  double sum = 0;
  for (std::size_t start = 0; start < values.size();) {
    std::size_t end = start;
    while (end < values.size() && values[end] == values[start])
      ++end;
    const auto t = static_cast<double>(end - start);
    sum += t * t * t - t;
    start = end;
  }
  return sum;
}

std::vector<double> holm_adjust(const std::vector<double>& p) {
  const std::size_t m = p.size();
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t i, std::size_t j) { return p[i] < p[j]; });
  std::vector<double> adjusted(m);
  double running = 0;
  for (std::size_t i = 0; i < m; ++i) {
    running = std::max(running, std::min(1.0, static_cast<double>(m - i) * p[order[i]]));
    adjusted[order[i]] = running;
  }
  return adjusted;
}

std::vector<double> bonferroni_adjust(const std::vector<double>& p) {
  std::vector<double> adjusted;
  for (double x : p)
    adjusted.push_back(std::min(1.0, static_cast<double>(p.size()) * x));
  return adjusted;
}

double t_two_sided_p(double t, double df) {
  if (!std::isfinite(t))
    return std::isinf(t) ? 0.0 : nan;
  return 2 * boost::math::cdf(boost::math::complement(boost::math::students_t(df), std::abs(t)));
}

PairedT paired_t_test(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> d;
  for (std::size_t i = 0; i < a.size(); ++i)
    d.push_back(a[i] - b[i]);
  const GroupSummary s = summarize("d", d);
  PairedT r;
  r.mean_diff = s.mean;
  r.df = static_cast<double>(d.size()) - 1;
  if (!(s.sd > 0)) {
    r.t = r.p = r.d_z = nan;
    return r;
  }
  r.t = s.mean / (s.sd / std::sqrt(static_cast<double>(d.size())));
  r.p = t_two_sided_p(r.t, r.df);
  r.d_z = s.mean / s.sd;
  return r;
}

double signed_rank_cdf(double v, int n) {
  // counts[s] = number of subsets of {1..n} with rank sum s; exact in doubles for n < 50.
  const int max_sum = n * (n + 1) / 2;
  const double floor_v = std::floor(v + 1e-7);
  if (floor_v < 0)
    return 0;
  if (floor_v >= max_sum)
    return 1;
  std::vector<double> counts(static_cast<std::size_t>(max_sum) + 1, 0.0);
  counts[0] = 1;
  for (int r = 1; r <= n; ++r)
    for (int s = r * (r + 1) / 2; s >= r; --s)
      counts[static_cast<std::size_t>(s)] += counts[static_cast<std::size_t>(s - r)];
  double below = 0;
  for (int s = 0; s <= static_cast<int>(floor_v); ++s)
    below += counts[static_cast<std::size_t>(s)];
  return below / std::ldexp(1.0, n);
}

SignedRankTest signed_rank_test(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> d;
  bool zeros = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double x = a[i] - b[i];
    if (x == 0)
      zeros = true;
    else
      d.push_back(x);
  }
  SignedRankTest r;
  const auto n = static_cast<double>(d.size());
  if (d.empty()) {
    r.V = 0;
    r.p = nan;
    r.method = "none";
    return r;
  }
  std::vector<double> magnitude;
  for (double x : d)
    magnitude.push_back(std::abs(x));
  const std::vector<double> ranks = average_ranks(magnitude);
  for (std::size_t i = 0; i < d.size(); ++i)
    if (d[i] > 0)
      r.V += ranks[i];
  const double ties = tie_term(magnitude); // > 0 exactly when some |d| are tied
  if (n < 50 && ties == 0 && !zeros) {
    r.method = "exact";
    const int count = static_cast<int>(d.size());
    const double p =
        r.V > n * (n + 1) / 4 ? 1 - signed_rank_cdf(r.V - 1, count) : signed_rank_cdf(r.V, count);
    r.p = std::min(1.0, 2 * p);
    return r;
  }
  r.method = "normal";
  const double z0 = r.V - n * (n + 1) / 4;
  const double sigma = std::sqrt(n * (n + 1) * (2 * n + 1) / 24 - ties / 48);
  const double correction = z0 > 0 ? 0.5 : z0 < 0 ? -0.5 : 0.0;
  const double z = (z0 - correction) / sigma;
  const boost::math::normal normal;
  r.p = 2 *
        std::min(boost::math::cdf(normal, z), boost::math::cdf(boost::math::complement(normal, z)));
  return r;
}

FriedmanTest friedman_test(const std::vector<std::vector<double>>& rows) {
  const auto n = static_cast<double>(rows.size());
  const auto k = static_cast<double>(rows.front().size());
  std::vector<double> rank_sums(rows.front().size(), 0.0);
  double ties = 0;
  for (const auto& row : rows) {
    const auto ranks = average_ranks(row);
    for (std::size_t j = 0; j < row.size(); ++j)
      rank_sums[j] += ranks[j];
    ties += tie_term(row);
  }
  double spread = 0;
  for (double s : rank_sums)
    spread += (s - n * (k + 1) / 2) * (s - n * (k + 1) / 2);
  FriedmanTest r;
  r.df = k - 1;
  const double denominator = n * k * (k + 1) - ties / (k - 1);
  if (!(denominator > 0)) { // every row constant: no ranks to compare
    r.chi2 = r.p = r.kendall_w = nan;
    return r;
  }
  r.chi2 = 12 * spread / denominator;
  r.p = boost::math::cdf(boost::math::complement(boost::math::chi_squared(r.df), r.chi2));
  r.kendall_w = r.chi2 / (n * (k - 1));
  return r;
}

} // namespace hrcsim::stats
