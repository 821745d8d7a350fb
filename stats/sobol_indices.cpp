#include "stats/sobol_indices.hpp"

#include "stats/descriptive.hpp"

#include <boost/random/mersenne_twister.hpp>
#include <boost/random/sobol.hpp>
#include <boost/random/uniform_01.hpp>
#include <boost/random/uniform_int_distribution.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace hrcsim::stats {

std::vector<double> SaltelliDesign::ab(std::size_t i, std::size_t j) const {
  std::vector<double> row = a[j];
  row[i] = b[j][i];
  return row;
}

std::vector<double> SaltelliDesign::ba(std::size_t i, std::size_t j) const {
  std::vector<double> row = b[j];
  row[i] = a[j][i];
  return row;
}

SaltelliDesign saltelli_design(std::size_t n, std::size_t d, std::uint64_t shift_seed) {
  if (n == 0 || (n & (n - 1)) != 0)
    throw std::invalid_argument("saltelli_design: the number of base samples must be a power of two, got " +
                                std::to_string(n));
  if (d < 1 || d > 1000)
    throw std::invalid_argument("saltelli_design: expected 1 to 1000 inputs, got " + std::to_string(d));
  std::vector<double> shift(2 * d, 0.0);
  if (shift_seed != 0) {
    boost::random::mt19937_64 rng(shift_seed);
    for (double& s : shift)
      s = boost::random::uniform_01<double>()(rng);
  }
  boost::random::sobol sequence(2 * d);
  SaltelliDesign design;
  design.n = n;
  design.d = d;
  for (std::size_t j = 0; j < n; ++j) {
    std::vector<double> point(2 * d);
    for (std::size_t k = 0; k < 2 * d; ++k) {
      // The sequence's 64-bit values scaled to [0, 1): exact for the first 2^53 points.
      const double x = std::ldexp(static_cast<double>(sequence()), -64) + shift[k];
      point[k] = x >= 1 ? x - 1 : x;
    }
    design.a.emplace_back(point.begin(), point.begin() + static_cast<std::ptrdiff_t>(d));
    design.b.emplace_back(point.begin() + static_cast<std::ptrdiff_t>(d), point.end());
  }
  return design;
}

namespace {

struct Point {
  std::vector<double> s1, st;
};

// The variance of the outputs at A and B pooled, over the rows `rows`.
double pooled_variance(const std::vector<double>& fa, const std::vector<double>& fb,
                       const std::vector<std::size_t>& rows) {
  const double n = static_cast<double>(rows.size());
  double mean = 0;
  for (std::size_t j : rows)
    mean += fa[j] + fb[j];
  mean /= 2 * n;
  double variance = 0;
  for (std::size_t j : rows)
    variance += (fa[j] - mean) * (fa[j] - mean) + (fb[j] - mean) * (fb[j] - mean);
  return variance / (2 * n - 1);
}

std::vector<std::size_t> every_row(std::size_t n) {
  std::vector<std::size_t> rows(n);
  for (std::size_t j = 0; j < n; ++j)
    rows[j] = j;
  return rows;
}

// `bootstrap` resamples of the n rows, with replacement, from a generator seeded with `seed`:
// each index list goes to `use` in turn.
template <typename Use> void resample_rows(std::size_t n, int bootstrap, std::uint64_t seed, const Use& use) {
  boost::random::mt19937_64 rng(seed);
  boost::random::uniform_int_distribution<std::size_t> row(0, n - 1);
  std::vector<std::size_t> rows(n);
  for (int b = 0; b < bootstrap; ++b) {
    for (auto& r : rows)
      r = row(rng);
    use(rows);
  }
}

// The estimators over the rows `rows` (a bootstrap resample, or every row once).
Point estimate(const std::vector<double>& fa, const std::vector<double>& fb,
               const std::vector<std::vector<double>>& fab, const std::vector<std::size_t>& rows) {
  const double n = static_cast<double>(rows.size());
  const double variance = pooled_variance(fa, fb, rows);
  Point p;
  for (const auto& f : fab) {
    double first = 0, total = 0;
    for (std::size_t j : rows) {
      first += fb[j] * (f[j] - fa[j]);
      total += (fa[j] - f[j]) * (fa[j] - f[j]);
    }
    p.s1.push_back(variance > 0 ? first / n / variance : 0.0);
    p.st.push_back(variance > 0 ? total / (2 * n) / variance : 0.0);
  }
  return p;
}

} // namespace

SobolIndices sobol_indices(const std::vector<double>& fa, const std::vector<double>& fb,
                           const std::vector<std::vector<double>>& fab, int bootstrap, std::uint64_t seed,
                           double level) {
  const std::size_t n = fa.size();
  if (n < 2 || fb.size() != n || fab.empty() ||
      std::any_of(fab.begin(), fab.end(), [n](const auto& f) { return f.size() != n; }))
    throw std::invalid_argument("sobol_indices: expected n >= 2 outputs at A, at B and at every AB_i");
  if (bootstrap < 0 || !(level > 0 && level < 1))
    throw std::invalid_argument("sobol_indices: expected bootstrap >= 0 and level in (0, 1)");
  const std::vector<std::size_t> all = every_row(n);
  const Point point = estimate(fa, fb, fab, all);
  SobolIndices out;
  out.variance = pooled_variance(fa, fb, all);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::vector<double>> s1(fab.size()), st(fab.size());
  resample_rows(n, bootstrap, seed, [&](const std::vector<std::size_t>& rows) {
    const Point p = estimate(fa, fb, fab, rows);
    for (std::size_t i = 0; i < fab.size(); ++i) {
      s1[i].push_back(p.s1[i]);
      st[i].push_back(p.st[i]);
    }
  });
  const double tail = (1 - level) / 2;
  for (std::size_t i = 0; i < fab.size(); ++i) {
    SobolIndex index{point.s1[i], nan, nan, point.st[i], nan, nan};
    if (bootstrap > 0) {
      std::sort(s1[i].begin(), s1[i].end());
      std::sort(st[i].begin(), st[i].end());
      index.s1_lower = sorted_quantile(s1[i], tail);
      index.s1_upper = sorted_quantile(s1[i], 1 - tail);
      index.st_lower = sorted_quantile(st[i], tail);
      index.st_upper = sorted_quantile(st[i], 1 - tail);
    }
    out.inputs.push_back(index);
  }
  return out;
}

std::vector<SobolPair> sobol_second_order(const std::vector<double>& fa, const std::vector<double>& fb,
                                          const std::vector<std::vector<double>>& fab,
                                          const std::vector<std::vector<double>>& fba, int bootstrap,
                                          std::uint64_t seed, double level) {
  const std::size_t n = fa.size(), d = fab.size();
  if (fba.size() != d || std::any_of(fba.begin(), fba.end(), [n](const auto& f) { return f.size() != n; }))
    throw std::invalid_argument("sobol_second_order: expected n outputs at every BA_i");
  sobol_indices(fa, fb, fab); // checks the other sizes
  const auto pairs_over = [&](const std::vector<std::size_t>& rows) {
    const Point first = estimate(fa, fb, fab, rows);
    const double m = static_cast<double>(rows.size());
    const double variance = pooled_variance(fa, fb, rows);
    std::vector<double> s2;
    for (std::size_t i = 0; i < d; ++i)
      for (std::size_t j = i + 1; j < d; ++j) {
        double sum = 0;
        for (std::size_t r : rows)
          sum += fba[i][r] * fab[j][r] - fa[r] * fb[r];
        s2.push_back(variance > 0 ? sum / m / variance - first.s1[i] - first.s1[j] : 0.0);
      }
    return s2;
  };
  const std::vector<double> point = pairs_over(every_row(n));
  std::vector<std::vector<double>> resampled(point.size());
  resample_rows(n, bootstrap, seed, [&](const std::vector<std::size_t>& rows) {
    const auto s2 = pairs_over(rows);
    for (std::size_t k = 0; k < s2.size(); ++k)
      resampled[k].push_back(s2[k]);
  });
  const double nan = std::numeric_limits<double>::quiet_NaN(), tail = (1 - level) / 2;
  std::vector<SobolPair> out;
  std::size_t k = 0;
  for (std::size_t i = 0; i < d; ++i)
    for (std::size_t j = i + 1; j < d; ++j, ++k) {
      SobolPair pair{i, j, point[k], nan, nan};
      if (bootstrap > 0) {
        std::sort(resampled[k].begin(), resampled[k].end());
        pair.lower = sorted_quantile(resampled[k], tail);
        pair.upper = sorted_quantile(resampled[k], 1 - tail);
      }
      out.push_back(pair);
    }
  return out;
}

double ishigami(const std::vector<double>& u, double a, double b) {
  const double pi = std::numbers::pi;
  const double x1 = -pi + 2 * pi * u.at(0), x2 = -pi + 2 * pi * u.at(1), x3 = -pi + 2 * pi * u.at(2);
  return std::sin(x1) + a * std::sin(x2) * std::sin(x2) + b * std::pow(x3, 4) * std::sin(x1);
}

std::vector<SobolIndex> ishigami_indices(double a, double b) {
  const double pi4 = std::pow(std::numbers::pi, 4), pi8 = pi4 * pi4;
  const double v1 = 0.5 * (1 + b * pi4 / 5) * (1 + b * pi4 / 5);
  const double v2 = a * a / 8;
  const double v13 = b * b * pi8 * (1.0 / 18 - 1.0 / 50); // the x1-x3 interaction: 8 b^2 pi^8 / 225
  const double v = v1 + v2 + v13;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {{v1 / v, nan, nan, (v1 + v13) / v, nan, nan},
          {v2 / v, nan, nan, v2 / v, nan, nan},
          {0.0, nan, nan, v13 / v, nan, nan}};
}

double sobol_g(const std::vector<double>& u, const std::vector<double>& a) {
  double g = 1;
  for (std::size_t i = 0; i < a.size(); ++i)
    g *= (std::abs(4 * u.at(i) - 2) + a[i]) / (1 + a[i]);
  return g;
}

std::vector<SobolIndex> sobol_g_indices(const std::vector<double>& a) {
  std::vector<double> vi;
  double product = 1;
  for (double ai : a) {
    vi.push_back(1 / (3 * (1 + ai) * (1 + ai)));
    product *= 1 + vi.back();
  }
  const double v = product - 1;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<SobolIndex> out;
  for (double x : vi)
    out.push_back({x / v, nan, nan, x * product / (1 + x) / v, nan, nan});
  return out;
}

} // namespace hrcsim::stats
