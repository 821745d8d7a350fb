// Piecewise Chebyshev interpolation of a smooth function on an interval, built adaptively: each
// piece is interpolated at n + 1 Chebyshev points and split in half until its trailing
// coefficients are below the tolerance times the piece's largest |value| (at least 1), the test
// chebfun uses, so the interpolant is accurate to about that everywhere. Evaluation is a binary
// search plus Clenshaw.
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace hrcsim::stats::detail {

class PiecewiseChebyshev {
public:
  PiecewiseChebyshev() = default;

  /// Interpolates f on [a, b] to accuracy ~`tolerance` x max(1, |f|), with pieces of at most
  /// `degree` + 1 points and no narrower than (b - a) / 2^max_depth.
  template <class F>
  PiecewiseChebyshev(F f, double a, double b, double tolerance, int degree = 32,
                     int max_depth = 12) {
    build(f, a, b, tolerance, degree, max_depth);
  }

  double lower() const { return breaks_.front(); }
  double upper() const { return breaks_.back(); }
  std::size_t pieces() const { return coefficients_.size(); }

  /// The interpolant at x, clamped to the interval.
  double operator()(double x) const {
    x = std::clamp(x, breaks_.front(), breaks_.back());
    const auto it = std::upper_bound(breaks_.begin() + 1, breaks_.end() - 1, x);
    const std::size_t piece = static_cast<std::size_t>(it - breaks_.begin()) - 1;
    const double a = breaks_[piece], b = breaks_[piece + 1];
    const double s = (2 * x - a - b) / (b - a);
    const std::vector<double>& c = coefficients_[piece];
    double b1 = 0, b2 = 0;
    for (std::size_t j = c.size() - 1; j > 0; --j) {
      const double t = 2 * s * b1 - b2 + c[j];
      b2 = b1;
      b1 = t;
    }
    return s * b1 - b2 + c[0];
  }

private:
  template <class F> void build(F& f, double a, double b, double tolerance, int degree, int depth) {
    double scale = 1;
    const std::vector<double> c = interpolate(f, a, b, degree, scale);
    const double tail = std::max(std::abs(c[c.size() - 1]), std::abs(c[c.size() - 2])) / scale;
    if (tail > tolerance && depth > 0) {
      const double mid = 0.5 * (a + b);
      build(f, a, mid, tolerance, degree, depth - 1);
      build(f, mid, b, tolerance, degree, depth - 1);
      return;
    }
    if (tail > tolerance)
      throw std::runtime_error("Chebyshev interpolation: tolerance not reached");
    if (breaks_.empty())
      breaks_.push_back(a);
    breaks_.push_back(b);
    coefficients_.push_back(c);
  }

  // Coefficients of the degree-n interpolant at the points cos(pi j / n), j = 0..n.
  // `scale` becomes max(1, max |f|) over the points.
  template <class F>
  static std::vector<double> interpolate(F& f, double a, double b, int n, double& scale) {
    std::vector<double> values(static_cast<std::size_t>(n) + 1);
    for (int j = 0; j <= n; ++j) {
      const double v = f(0.5 * (a + b) + 0.5 * (b - a) * std::cos(M_PI * j / n));
      values[static_cast<std::size_t>(j)] = v;
      scale = std::max(scale, std::abs(v));
    }
    std::vector<double> c(static_cast<std::size_t>(n) + 1);
    for (int k = 0; k <= n; ++k) {
      double sum = 0;
      for (int j = 0; j <= n; ++j) {
        const double weight = (j == 0 || j == n) ? 0.5 : 1.0;
        sum += weight * values[static_cast<std::size_t>(j)] * std::cos(M_PI * k * j / n);
      }
      c[static_cast<std::size_t>(k)] = sum * 2 / n * ((k == 0 || k == n) ? 0.5 : 1.0);
    }
    return c;
  }

  std::vector<double> breaks_;
  std::vector<std::vector<double>> coefficients_;
};

} // namespace hrcsim::stats::detail
