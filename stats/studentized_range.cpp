#include "stats/studentized_range.hpp"

#include "stats/detail/adaptive_quadrature.hpp"
#include "stats/detail/chebyshev.hpp"

#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <boost/math/special_functions/erf.hpp>
#include <boost/math/tools/roots.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace hrcsim::stats {

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// Beyond this many error degrees of freedom the df = infinity limit is used. The finite-df
// correction to the cdf is O(1/df) (Hartley's expansion), so at 1e12 it is below 1e-12,
// three orders under the 1e-9 accuracy goal.
constexpr double large_df = 1e12;

// Requested relative tolerance of each integral. The error estimate (20- vs 10-point Gauss)
// overstates the 20-point rule's error by orders of magnitude: at 1e-10 the cdf still agrees
// with the 15-digit reference to 3e-13 on every row (measured; tests/stats guard it), and the
// outer integral averages the inner ones, so their errors add rather than compound.
constexpr double tolerance = 1e-10;

// The normal density is below 1e-19 beyond |z| = 9.5, so [-9.5, 9.5] (extended past w/2, where
// the upper-tail integrand peaks for large w) holds all the mass that matters.
constexpr double z_reach = 9.5;

double normal_pdf(double x) { return std::exp(-0.5 * x * x) / std::sqrt(2.0 * M_PI); }

// Below this window width D = Phi(z) - Phi(z - w) comes from its midpoint series: the w^6 term
// left out is under (w c)^6 / 322560 < 1e-17 relative for |c| <= 10, while the plain difference
// would keep only ~1e-16 / (w |z|) of relative accuracy.
constexpr double narrow_window = 1e-3;

// Lower normal tails at z and z - w, and D = Phi(z) - Phi(z - w), with two erfc calls (three
// for a wide window straddling 0 from above) and no cancellation: on the upper side of the window D is a difference of upper
// tails, for narrow windows it comes from the midpoint series.
struct Window {
  double a; // Phi(z)
  double b; // Phi(z - w)
  double d; // a - b
};

Window window(double z, double w) {
  constexpr double r = 0.7071067811865475244; // 1/sqrt(2)
  Window x;
  if (z - 0.5 * w >= 0) {
    const double upper_z = 0.5 * std::erfc(z * r), upper_zw = 0.5 * std::erfc((z - w) * r);
    x.a = 1 - upper_z;
    // The upper-tail integrand needs b to relative accuracy: when z - w < 0 it is a small lower
    // tail, which 1 - upper_zw would round away.
    x.b = z - w < 0 ? 0.5 * std::erfc(-(z - w) * r) : 1 - upper_zw;
    x.d = upper_zw - upper_z;
  } else {
    x.a = 0.5 * std::erfc(-z * r);
    x.b = 0.5 * std::erfc(-(z - w) * r);
    x.d = x.a - x.b;
  }
  if (w < narrow_window) {
    const double c = z - 0.5 * w, c2 = c * c, w2 = w * w;
    x.d = w * normal_pdf(c) * (1 + (c2 - 1) * w2 / 24 + (c2 * c2 - 6 * c2 + 3) * w2 * w2 / 1920);
  }
  return x;
}

// The range of k standard normals, W(w) = P(R <= w) and its complement, both by
//   W(w)     = k Int phi(z) D(z)^(k-1) dz,            D(z) = Phi(z) - Phi(z - w)
//   1 - W(w) = k Int phi(z) [Phi(z)^(k-1) - D(z)^(k-1)] dz
// (Hartley 1942). The bracket in the second is written Phi^m (-expm1(m log(D / Phi))) so that
// it keeps its relative accuracy when D and Phi are close (large w, tiny upper tails).
struct RangeIntegrand {
  double k;
  double w;
  bool upper;

  double operator()(double z) const {
    const double m = k - 1;
    const auto [a, b, d] = window(z, w);
    if (d <= 0 || a <= 0)
      return upper ? k * normal_pdf(z) * std::pow(a, m) : 0.0;
    if (!upper)
      return k * normal_pdf(z) * std::exp(m * std::log(d));
    const double ratio_log = b / a < 0.5 ? std::log1p(-b / a) : std::log(d / a);
    return k * normal_pdf(z) * std::exp(m * std::log(a)) * -std::expm1(m * ratio_log);
  }
};

double range_probability(double k, double w, bool upper, double relative_tolerance = tolerance) {
  if (w <= 0)
    return upper ? 1.0 : 0.0;
  if (std::isinf(w))
    return upper ? 0.0 : 1.0;
  // The cdf integrand is below k phi(z): all its mass is in [-z_reach, z_reach]. The upper-tail
  // integrand peaks at z = w/2 (where phi(z) phi(z - w) is largest) and, once w/2 > z_reach,
  // what lies near 0 is e^(-w^2/4) smaller than that peak: negligible even relatively.
  // Panels must not reach far beyond the mass: a panel whose nodes all miss it looks converged.
  const double half = 0.5 * w;
  std::array<double, 4> points{};
  if (!upper)
    points = {-z_reach, 0.0, std::min(half, z_reach), z_reach};
  else if (half <= z_reach)
    points = {-z_reach, 0.0, half, half + z_reach};
  else
    points = {half - z_reach, half - 1.0, half, half + z_reach};
  return std::clamp(
      detail::integrate_adaptive(RangeIntegrand{k, w, upper}, points, relative_tolerance), 0.0, 1.0);
}

// The range of k normals as a table: log W and log(1 - W) as piecewise Chebyshev interpolants in
// x = log w, built once per k from the integrals above (run at a tighter tolerance). In x both
// are smooth: log W is nearly linear where W ~ c w^(k-1), log(1 - W) nearly -w^2/4 in the
// upper tail. Looking W up costs ~0.1 us instead of ~50 us for the integral, which is what
// makes the outer (studentizing) integral cheap; the logs keep relative accuracy in both tails.
class RangeTable {
public:
  explicit RangeTable(double k) {
    constexpr double build_tolerance = 1e-13;
    // Below w_lo, W <= k (w / sqrt(2 pi))^(k-1) < 1e-30 (the window D is at most w phi(0)):
    // counted as 0. Above w_hi, 1 - W <= k (k - 1) P(N(0,1) > w / sqrt 2) < 1e-290 (union bound
    // over pairs): counted as 0.
    x_lo_ = std::log(std::sqrt(2 * M_PI)) + std::log(1e-30 / k) / (k - 1);
    x_hi_ = std::log(2 * boost::math::erfc_inv(2e-290 / (k * (k - 1))));
    // Split where W = 1/2: each log is used where its own probability is the smaller.
    auto below_half = [&](double x) { return range_probability(k, std::exp(x), false) - 0.5; };
    std::uintmax_t iterations = 60;
    const auto [a, b] = boost::math::tools::toms748_solve(
        below_half, std::log(1e-3), std::log(50.0), boost::math::tools::eps_tolerance<double>(30),
        iterations);
    x_split_ = 0.5 * (a + b);
    log_lower_ = detail::PiecewiseChebyshev(
        [&](double x) { return std::log(range_probability(k, std::exp(x), false, build_tolerance)); },
        x_lo_, x_split_, 2e-14);
    log_upper_ = detail::PiecewiseChebyshev(
        [&](double x) { return std::log(range_probability(k, std::exp(x), true, build_tolerance)); },
        x_split_, x_hi_, 2e-14);
  }

  double probability(double w, bool upper) const {
    if (!(w > 0))
      return upper ? 1.0 : 0.0;
    const double x = std::log(w);
    if (x <= x_lo_)
      return upper ? 1.0 : 0.0;
    if (x >= x_hi_)
      return upper ? 0.0 : 1.0;
    if (x <= x_split_) {
      const double log_w = log_lower_(x);
      return upper ? -std::expm1(log_w) : std::exp(log_w);
    }
    const double log_tail = log_upper_(x);
    return upper ? std::exp(log_tail) : -std::expm1(log_tail);
  }

private:
  double x_lo_ = 0, x_split_ = 0, x_hi_ = 0;
  detail::PiecewiseChebyshev log_lower_, log_upper_;
};

// One table per k, built on first use. The map is locked only to find the entry; the build runs
// under the entry's own once_flag, so tables for different k build in parallel.
const RangeTable& range_table(double k) {
  struct Entry {
    std::once_flag built;
    std::optional<RangeTable> table;
  };
  static std::mutex mutex;
  static std::map<double, std::shared_ptr<Entry>> tables;
  std::shared_ptr<Entry> entry;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    auto& slot = tables[k];
    if (!slot)
      slot = std::make_shared<Entry>();
    entry = slot;
  }
  std::call_once(entry->built, [&] { entry->table.emplace(k); });
  return *entry->table;
}

// Finite df: average W(q s) over the law of s = S, written in t = log s, where its density is
// proportional to h(t) = exp(df t - df (e^(2t) - 1) / 2), peaked at t = 0 with spread
// 1/sqrt(2 df). In t the step of W(q e^t) has the same width whatever q is, which s does not
// offer (it sharpens as 1/q). The normalising constant is integrated with the same rule rather
// than taken from lgamma: df/2 log(df/2) - lgamma(df/2) cancels catastrophically at large df.
double studentized_probability(double k, double df, double q, bool upper) {
  auto h = [df](double t) { return std::exp(df * t - 0.5 * df * std::expm1(2 * t)); };
  const double spread = 1.0 / std::sqrt(2.0 * df);
  // h < e^-80 of its peak outside [lo, hi]: on the left it decays like e^(df t + df/2), on the
  // right like exp(-df e^(2t) / 2).
  // For large q the upper tail lives further left: with 1 - W(w) ~ exp(-w^2 / 4), the product
  // h(t) (1 - W(q e^t)) peaks at t* = log(df / (df + q^2 / 2)) / 2 with the same spread, and
  // its value there may be far below e^-80; so the range and break points follow t* too.
  const double t_star = 0.5 * std::log(df / (df + 0.5 * q * q));
  const double lo = std::min(-(80.0 / df + 0.5), t_star - 12.0 * spread);
  const double hi = std::max(9.0 * spread, 0.5 * std::log1p(200.0 / df));
  std::vector<double> points{lo, hi};
  for (double at : {-6.0, -2.0, 0.0, 2.0, 6.0})
    points.push_back(at * spread);
  if (upper)
    for (double at : {-3.0, 0.0, 3.0})
      points.push_back(t_star + at * spread);
  // Where W(q e^t) climbs from ~0 to ~1 for k in 2..100: w from about 0.5 to 8.
  for (double w : {0.5, 2.0, 8.0})
    points.push_back(std::log(w / q));
  std::sort(points.begin(), points.end());
  points.erase(std::remove_if(points.begin(), points.end(),
                              [&](double t) { return t < lo || t > hi; }),
               points.end());
  const double norm = detail::integrate_adaptive(h, points, tolerance);
  const RangeTable& table = range_table(k);
  const double value = detail::integrate_adaptive(
      [&](double t) { return h(t) * table.probability(q * std::exp(t), upper); }, points,
      tolerance);
  return std::clamp(value / norm, 0.0, 1.0);
}

double probability(const StudentizedRange& d, double q, bool upper) {
  if (std::isnan(q))
    throw std::domain_error("studentized range: q is NaN");
  if (q <= 0)
    return upper ? 1.0 : 0.0;
  if (std::isinf(q))
    return upper ? 0.0 : 1.0;
  if (d.df() >= large_df)
    return range_table(d.groups()).probability(q, upper);
  return studentized_probability(d.groups(), d.df(), q, upper);
}

// A starting guess for the upper alpha quantile. For k = 2 it is exact: Q / sqrt 2 is |T| with
// df degrees of freedom. For k > 2 the known-variance quantile q_inf is rescaled by the ratio
// of t to normal quantiles at the level where z = q_inf / sqrt 2; typically within a few percent.
double approximate_upper_quantile(const StudentizedRange& d, double q_inf) {
  const double level = std::clamp(std::erfc(0.5 * q_inf), 1e-300, 1.0); // 2 (1 - Phi(q_inf/sqrt2))
  if (std::isinf(d.df()) || d.df() >= large_df)
    return q_inf;
  const double t = boost::math::quantile(
      boost::math::complement(boost::math::students_t(d.df()), 0.5 * level));
  return q_inf * t / (q_inf / std::sqrt(2.0));
}

// Solves P(Q > q) = target (upper) or P(Q <= q) = target by TOMS 748 on a bracket grown from
// `guess` by factors of 1.05, 1.1, 1.2, ... until it straddles the root.
double solve_from(const StudentizedRange& d, double target, bool upper, double guess) {
  auto f = [&](double q) { return upper ? sf(d, q) - target : cdf(d, q) - target; };
  // f falls with q for the upper tail and rises for the cdf: "below" means q under the root.
  auto below = [&](double fq) { return upper ? fq > 0 : fq < 0; };
  double lo = guess / 1.05, hi = guess * 1.05;
  double f_lo = f(lo), f_hi = f(hi);
  for (double step = 1.1; !below(f_lo); step *= step) {
    hi = lo;
    f_hi = f_lo;
    lo /= step;
    f_lo = f(lo);
  }
  for (double step = 1.1; below(f_hi); step *= step) {
    lo = hi;
    f_lo = f_hi;
    hi *= step;
    if (hi > 1e12)
      throw std::domain_error("studentized range quantile: no solution below 1e12");
    f_hi = f(hi);
  }
  std::uintmax_t iterations = 100;
  // 46 bits: a relative bracket width of 1.4e-14, at the level of the cdf's own rounding.
  const auto [a, b] = boost::math::tools::toms748_solve(
      f, lo, hi, f_lo, f_hi, boost::math::tools::eps_tolerance<double>(46), iterations);
  if (iterations >= 100)
    throw std::runtime_error("studentized range quantile: root finder did not converge");
  return 0.5 * (a + b);
}

double solve(const StudentizedRange& d, double target, bool upper) {
  // The known-variance quantile first: each evaluation is a single integral, so it is cheap,
  // and it seeds the finite-df search.
  const StudentizedRange known(d.groups(), inf);
  const double alpha = upper ? target : 1 - target;
  const double normal_guess = std::sqrt(2.0) * boost::math::quantile(boost::math::complement(
                                                   boost::math::normal(), 0.25 * alpha));
  const double q_inf = solve_from(known, target, upper, std::max(normal_guess, 1e-3));
  if (std::isinf(d.df()) || d.df() >= large_df)
    return q_inf;
  return solve_from(d, target, upper, approximate_upper_quantile(d, q_inf));
}

} // namespace

bool in_domain(double groups, double df) { return groups >= 2 && !std::isinf(groups) && df > 0; }

StudentizedRange::StudentizedRange(double groups, double df) : groups_(groups), df_(df) {
  if (in_domain(groups, df))
    return;
  if (!(groups >= 2) || std::isinf(groups))
    throw std::domain_error("studentized range: groups must be a finite number >= 2, got " +
                            std::to_string(groups));
  throw std::domain_error("studentized range: df must be > 0 (or infinity), got " + std::to_string(df));
}

double cdf(const StudentizedRange& d, double q) { return probability(d, q, false); }

double sf(const StudentizedRange& d, double q) { return probability(d, q, true); }

double quantile(const StudentizedRange& d, double p) {
  if (!(p >= 0 && p <= 1))
    throw std::domain_error("studentized range quantile: p must be in [0, 1], got " +
                            std::to_string(p));
  if (p == 0)
    return 0;
  if (p == 1)
    return inf;
  // Above the median solve on the upper tail: 1 - p is exact there (Sterbenz) and keeps digits.
  return p > 0.5 ? solve(d, 1 - p, true) : solve(d, p, false);
}

double quantile(const boost::math::complemented2_type<StudentizedRange, double>& c) {
  const double alpha = c.param;
  if (!(alpha >= 0 && alpha <= 1))
    throw std::domain_error("studentized range quantile: alpha must be in [0, 1], got " +
                            std::to_string(alpha));
  if (alpha == 1)
    return 0;
  if (alpha == 0)
    return inf;
  return alpha < 0.5 ? solve(c.dist, alpha, true) : solve(c.dist, 1 - alpha, false);
}

std::vector<std::vector<double>> critical_values(double alpha, int k_min, int k_max,
                                                 const std::vector<double>& dfs) {
  // Every cell is independent; columns run in parallel and are joined in order.
  std::vector<std::future<std::vector<double>>> columns;
  for (int k = k_min; k <= k_max; ++k)
    columns.push_back(std::async(std::launch::async, [k, &dfs, alpha] {
      std::vector<double> column;
      for (double df : dfs)
        column.push_back(quantile(boost::math::complement(StudentizedRange(k, df), alpha)));
      return column;
    }));
  std::vector<std::vector<double>> values;
  for (auto& c : columns)
    values.push_back(c.get());
  return values;
}

std::vector<double> classic_table_dfs() {
  return {1,  2,  3,  4,  5,  6,  7,  8,  9,  10, 11, 12,  13, 14,
          15, 16, 17, 18, 19, 20, 24, 30, 40, 60, 120, std::numeric_limits<double>::infinity()};
}

} // namespace hrcsim::stats
