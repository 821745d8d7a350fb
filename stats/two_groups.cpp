#include "stats/two_groups.hpp"

#include "common/numbers.hpp"
#include "stats/descriptive.hpp"
#include "stats/paired_tests.hpp"

#include <boost/math/distributions/non_central_t.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <boost/math/tools/roots.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace hrcsim::stats {

namespace {

TwoSampleT t_test(double diff, double se, double df, double conf) {
  TwoSampleT r;
  r.mean_diff = diff;
  r.df = df;
  r.t = se > 0 ? diff / se : nan;
  r.p = t_two_sided_p(r.t, df);
  const double q = boost::math::quantile(boost::math::students_t(df), 0.5 + conf / 2);
  r.ci_low = se > 0 ? diff - q * se : nan;
  r.ci_high = se > 0 ? diff + q * se : nan;
  return r;
}

RankSumTest rank_sum(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> pooled = x;
  pooled.insert(pooled.end(), y.begin(), y.end());
  const std::vector<double> ranks = average_ranks(pooled);
  const auto m = static_cast<double>(x.size()), n = static_cast<double>(y.size());
  double rank_x = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    rank_x += ranks[i];
  RankSumTest r;
  r.W = rank_x - m * (m + 1) / 2;
  const double ties = tie_term(pooled);
  if (x.size() < 50 && y.size() < 50 && ties == 0) {
    r.method = "exact";
    const int mi = static_cast<int>(x.size()), ni = static_cast<int>(y.size());
    const double p = r.W > m * n / 2 ? 1 - rank_sum_cdf(r.W - 1, mi, ni) : rank_sum_cdf(r.W, mi, ni);
    r.p = std::min(1.0, 2 * p);
    return r;
  }
  r.method = "normal";
  const double z0 = r.W - m * n / 2;
  const double sigma = std::sqrt(m * n / 12 * ((m + n + 1) - ties / ((m + n) * (m + n - 1))));
  if (!(sigma > 0)) {
    r.p = nan;
    return r;
  }
  const double correction = z0 > 0 ? 0.5 : z0 < 0 ? -0.5 : 0.0;
  const double z = (z0 - correction) / sigma;
  const boost::math::normal normal;
  r.p = 2 * std::min(boost::math::cdf(normal, z), boost::math::cdf(boost::math::complement(normal, z)));
  return r;
}

} // namespace

double rank_sum_cdf(double w, int m, int n) {
  if (w < 0)
    return 0;
  const int top = m * n;
  if (w >= top)
    return 1;
  // Walk the pooled ranks upwards; an x at a position after j y's adds j to W. ways[i][u]: the
  // share of arrangements with i x's so far and statistic u (normalised at the end).
  std::vector<std::vector<double>> ways(static_cast<std::size_t>(m) + 1,
                                        std::vector<double>(static_cast<std::size_t>(top) + 1, 0.0));
  ways[0][0] = 1;
  for (int t = 0; t < m + n; ++t)
    for (int i = std::min(t, m - 1); i >= 0; --i) {
      const int ys_before = t - i;
      if (ys_before > n)
        continue;
      auto& from = ways[static_cast<std::size_t>(i)];
      auto& to = ways[static_cast<std::size_t>(i) + 1];
      for (int u = top - ys_before; u >= 0; --u)
        if (from[static_cast<std::size_t>(u)] != 0)
          to[static_cast<std::size_t>(u + ys_before)] += from[static_cast<std::size_t>(u)];
    }
  // ways[i] still holds arrangements that stopped adding x's early; only i = m with n y's is a
  // full arrangement, and each (x positions) choice appears once there.
  const auto& full = ways[static_cast<std::size_t>(m)];
  double below = 0, total = 0;
  for (int u = 0; u <= top; ++u) {
    total += full[static_cast<std::size_t>(u)];
    if (u <= std::floor(w + 1e-7))
      below += full[static_cast<std::size_t>(u)];
  }
  return below / total;
}

std::pair<double, double> noncentral_t_interval(double t, double df, double conf) {
  const auto solve = [&](double target) {
    // P(T <= t | ncp) falls as ncp grows: bracket around t, then TOMS 748.
    const auto f = [&](double ncp) {
      return boost::math::cdf(boost::math::non_central_t(df, ncp), t) - target;
    };
    double lo = t - 1, hi = t + 1;
    for (int i = 0; i < 200 && f(lo) < 0; ++i)
      lo -= 2 * (1 + std::abs(lo - t));
    for (int i = 0; i < 200 && f(hi) > 0; ++i)
      hi += 2 * (1 + std::abs(hi - t));
    std::uintmax_t iterations = 200;
    const auto [a, b] = boost::math::tools::toms748_solve(
        f, lo, hi, boost::math::tools::eps_tolerance<double>(50), iterations);
    return (a + b) / 2;
  };
  return {solve(0.5 + conf / 2), solve(0.5 - conf / 2)};
}

TwoGroupTests two_group_tests(const std::string& a, const std::vector<double>& x,
                              const std::string& b, const std::vector<double>& y, double conf) {
  if (x.size() < 2 || y.size() < 2)
    throw std::invalid_argument("two_group_tests: each group needs at least 2 values");
  TwoGroupTests r;
  r.a = a;
  r.b = b;
  r.n_a = x.size();
  r.n_b = y.size();
  const GroupSummary sx = summarize(a, x), sy = summarize(b, y);
  const auto m = static_cast<double>(x.size()), n = static_cast<double>(y.size());
  const double diff = sx.mean - sy.mean;
  const double vx = sx.sd * sx.sd, vy = sy.sd * sy.sd;
  const double df = m + n - 2;
  const double pooled_var = ((m - 1) * vx + (n - 1) * vy) / df;
  r.student = t_test(diff, std::sqrt(pooled_var * (1 / m + 1 / n)), df, conf);
  const double sex = vx / m, sey = vy / n;
  const double welch_df = (sex + sey) * (sex + sey) / (sex * sex / (m - 1) + sey * sey / (n - 1));
  r.welch = t_test(diff, std::sqrt(sex + sey), welch_df, conf);
  r.mann_whitney = rank_sum(x, y);
  const double sd_pooled = std::sqrt(pooled_var);
  if (sd_pooled > 0) {
    const double scale = std::sqrt(1 / m + 1 / n);
    r.cohens_d.estimate = diff / sd_pooled;
    const auto [lo, hi] = noncentral_t_interval(r.cohens_d.estimate / scale, df, conf);
    r.cohens_d.ci_low = lo * scale;
    r.cohens_d.ci_high = hi * scale;
    const double j = std::exp(std::lgamma(df / 2) - std::log(std::sqrt(df / 2)) - std::lgamma((df - 1) / 2));
    r.hedges_g = {r.cohens_d.estimate * j, r.cohens_d.ci_low * j, r.cohens_d.ci_high * j};
  } else {
    r.cohens_d = r.hedges_g = {nan, nan, nan};
  }
  return r;
}

} // namespace hrcsim::stats
