#include "stats/shapiro_wilk.hpp"

#include <boost/math/distributions/normal.hpp>

#include <algorithm>
#include <cmath>

namespace hrcsim::stats {

namespace {

// c[0] + c[1] x + ... + c[N-1] x^(N-1).
template <std::size_t N> double polynomial(const double (&c)[N], double x) {
  double value = 0;
  for (std::size_t i = N; i-- > 0;)
    value = value * x + c[i];
  return value;
}

// Royston's coefficients a_1..a_m (m = n / 2, a_i > 0 for the i-th smallest against the i-th
// largest): normal scores m_i = Phi^-1((i - 3/8) / (n + 1/4)), with the two extreme coefficients
// from his polynomial approximations in 1/sqrt(n) and the rest the normalised scores.
std::vector<double> coefficients(std::size_t n) {
  const std::size_t half = n / 2;
  std::vector<double> a(half);
  if (n == 3) {
    a[0] = std::sqrt(0.5);
    return a;
  }
  static constexpr double c1[] = {0.0, 0.221157, -0.147981, -2.07119, 4.434685, -2.706056};
  static constexpr double c2[] = {0.0, 0.042981, -0.293762, -1.752461, 5.682633, -3.582633};
  const boost::math::normal normal;
  const double dn = static_cast<double>(n);
  std::vector<double> m(half);
  double sum2 = 0;
  for (std::size_t i = 0; i < half; ++i) {
    m[i] = boost::math::quantile(normal, (static_cast<double>(i + 1) - 0.375) / (dn + 0.25));
    sum2 += m[i] * m[i];
  }
  sum2 *= 2;
  const double root_sum2 = std::sqrt(sum2);
  const double rsn = 1 / std::sqrt(dn);
  const double a1 = polynomial(c1, rsn) - m[0] / root_sum2;
  std::size_t first_scaled = 1;
  double scale = 0;
  if (n > 5) {
    const double a2 = -m[1] / root_sum2 + polynomial(c2, rsn);
    scale = std::sqrt((sum2 - 2 * m[0] * m[0] - 2 * m[1] * m[1]) / (1 - 2 * a1 * a1 - 2 * a2 * a2));
    a[1] = a2;
    first_scaled = 2;
  } else {
    scale = std::sqrt((sum2 - 2 * m[0] * m[0]) / (1 - 2 * a1 * a1));
  }
  a[0] = a1;
  for (std::size_t i = first_scaled; i < half; ++i)
    a[i] = -m[i] / scale;
  return a;
}

} // namespace

std::optional<ShapiroWilk> shapiro_wilk(std::vector<double> x, std::string* why) {
  const std::size_t n = x.size();
  if (n < 3 || n > 5000) {
    if (why)
      *why = "Shapiro-Wilk needs 3 to 5000 values (Royston's algorithm), got " + std::to_string(n);
    return std::nullopt;
  }
  std::sort(x.begin(), x.end());
  const double range = x.back() - x.front();
  // R's rule: a range below 1e-10 means "all values identical".
  if (!(range >= 1e-10)) {
    if (why)
      *why = "Shapiro-Wilk is undefined when all values are equal";
    return std::nullopt;
  }
  const std::vector<double> a = coefficients(n);
  // W is the squared correlation of the ordered values with the antisymmetric coefficient
  // vector (-a_1, ..., -a_m, [0,] a_m, ..., a_1); 1 - W is formed without cancellation.
  std::vector<double> c(n, 0.0);
  for (std::size_t i = 0; i < n / 2; ++i) {
    c[i] = -a[i];
    c[n - 1 - i] = a[i];
  }
  double mean_c = 0, mean_x = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mean_c += c[i];
    mean_x += x[i] / range;
  }
  mean_c /= static_cast<double>(n);
  mean_x /= static_cast<double>(n);
  double ssa = 0, ssx = 0, sax = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dc = c[i] - mean_c, dx = x[i] / range - mean_x;
    ssa += dc * dc;
    ssx += dx * dx;
    sax += dc * dx;
  }
  const double root = std::sqrt(ssa * ssx);
  const double one_minus_w = (root - sax) * (root + sax) / (ssa * ssx);
  ShapiroWilk r;
  r.W = 1 - one_minus_w;
  if (n == 3) { // exact: 6/pi (asin(sqrt(W)) - asin(sqrt(3/4)))
    r.p = std::max(0.0, 6 / M_PI * (std::asin(std::sqrt(r.W)) - M_PI / 3));
    return r;
  }
  const double dn = static_cast<double>(n);
  double y = std::log(one_minus_w), mean = 0, sd = 0;
  if (n <= 11) {
    static constexpr double g[] = {-2.273, 0.459};
    static constexpr double c3[] = {0.544, -0.39978, 0.025054, -6.714e-4};
    static constexpr double c4[] = {1.3822, -0.77857, 0.062767, -0.0020322};
    const double gamma = polynomial(g, dn);
    if (y >= gamma) { // W this small is off Royston's scale: R reports 1e-99
      r.p = 1e-99;
      return r;
    }
    y = -std::log(gamma - y);
    mean = polynomial(c3, dn);
    sd = std::exp(polynomial(c4, dn));
  } else {
    static constexpr double c5[] = {-1.5861, -0.31082, -0.083751, 0.0038915};
    static constexpr double c6[] = {-0.4803, -0.082676, 0.0030302};
    const double log_n = std::log(dn);
    mean = polynomial(c5, log_n);
    sd = std::exp(polynomial(c6, log_n));
  }
  r.p = boost::math::cdf(boost::math::complement(boost::math::normal(mean, sd), y));
  return r;
}

} // namespace hrcsim::stats
