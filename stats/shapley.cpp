#include "stats/shapley.hpp"

#include "stats/descriptive.hpp"

#include <Eigen/Dense>
#include <boost/math/distributions/normal.hpp>
#include <boost/random/mersenne_twister.hpp>
#include <boost/random/normal_distribution.hpp>
#include <boost/random/uniform_int_distribution.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace hrcsim::stats {

namespace {

const boost::math::normal standard_normal;

Eigen::MatrixXd to_matrix(const std::vector<std::vector<double>>& m) {
  const auto n = static_cast<Eigen::Index>(m.size());
  Eigen::MatrixXd out(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      out(i, j) = m[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  return out;
}

void check_correlation(const std::vector<std::vector<double>>& c) {
  if (c.empty())
    throw std::invalid_argument("GaussianCopula: no input");
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c[i].size() != c.size())
      throw std::invalid_argument("GaussianCopula: the correlation matrix is not square");
    if (std::abs(c[i][i] - 1) > 1e-12)
      throw std::invalid_argument("GaussianCopula: the correlation matrix has a diagonal other than 1");
    for (std::size_t j = 0; j < c.size(); ++j)
      if (!(std::abs(c[i][j] - c[j][i]) <= 1e-12) || !(std::abs(c[i][j]) <= 1))
        throw std::invalid_argument("GaussianCopula: the correlation matrix is not symmetric with entries in [-1, 1]");
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(to_matrix(c));
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument("GaussianCopula: the correlation matrix is not positive definite");
}

// The conditional law of the normal scores z_J given z_{-J}: z_J = gain z_{-J} + cholesky e, e
// standard normal.
struct Conditional {
  std::vector<std::size_t> given, drawn;
  Eigen::MatrixXd gain, cholesky;
};

Conditional conditional(const Eigen::MatrixXd& r, const std::vector<bool>& in_j) {
  Conditional c;
  for (std::size_t k = 0; k < in_j.size(); ++k)
    (in_j[k] ? c.drawn : c.given).push_back(k);
  const auto nd = static_cast<Eigen::Index>(c.drawn.size()), ng = static_cast<Eigen::Index>(c.given.size());
  Eigen::MatrixXd rjj(nd, nd), rjg(nd, ng), rgg(ng, ng);
  for (Eigen::Index a = 0; a < nd; ++a) {
    for (Eigen::Index b = 0; b < nd; ++b)
      rjj(a, b) = r(static_cast<Eigen::Index>(c.drawn[a]), static_cast<Eigen::Index>(c.drawn[b]));
    for (Eigen::Index b = 0; b < ng; ++b)
      rjg(a, b) = r(static_cast<Eigen::Index>(c.drawn[a]), static_cast<Eigen::Index>(c.given[b]));
  }
  for (Eigen::Index a = 0; a < ng; ++a)
    for (Eigen::Index b = 0; b < ng; ++b)
      rgg(a, b) = r(static_cast<Eigen::Index>(c.given[a]), static_cast<Eigen::Index>(c.given[b]));
  if (ng == 0) {
    c.gain = Eigen::MatrixXd(nd, 0);
    c.cholesky = Eigen::LLT<Eigen::MatrixXd>(rjj).matrixL();
    return c;
  }
  const Eigen::LDLT<Eigen::MatrixXd> solve(rgg);
  c.gain = solve.solve(rjg.transpose()).transpose();
  Eigen::MatrixXd cov = rjj - c.gain * rjg.transpose();
  cov = 0.5 * (cov + cov.transpose());
  // A conditional variance that rounds to a hair below zero (inputs almost collinear) is zero.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
  const Eigen::VectorXd values = eig.eigenvalues().cwiseMax(0.0);
  c.cholesky = eig.eigenvectors() * values.cwiseSqrt().asDiagonal();
  return c;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return sorted_quantile(v, p);
}

} // namespace

GaussianCopula GaussianCopula::normal(const std::vector<std::vector<double>>& correlation) {
  check_correlation(correlation);
  GaussianCopula g;
  g.correlation_ = correlation;
  g.sorted_.assign(correlation.size(), {});
  g.cumulative_.assign(correlation.size(), {});
  return g;
}

GaussianCopula GaussianCopula::from_sample(const std::vector<std::vector<double>>& points,
                                           const std::vector<double>& weights) {
  if (points.empty() || points.size() != weights.size())
    throw std::invalid_argument("GaussianCopula::from_sample: expected one weight per point");
  const std::size_t d = points.front().size(), n = points.size();
  if (d == 0)
    throw std::invalid_argument("GaussianCopula::from_sample: no input");
  double total = 0;
  for (double w : weights) {
    if (!(w >= 0) || !std::isfinite(w))
      throw std::invalid_argument("GaussianCopula::from_sample: a weight is negative or not finite");
    total += w;
  }
  if (!(total > 0))
    throw std::invalid_argument("GaussianCopula::from_sample: every weight is zero");
  GaussianCopula g;
  g.sorted_.assign(d, {});
  g.cumulative_.assign(d, {});
  std::vector<std::vector<double>> scores(n, std::vector<double>(d));
  for (std::size_t k = 0; k < d; ++k) {
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return points[a][k] < points[b][k]; });
    double before = 0;
    for (std::size_t i = 0; i < n;) {
      // Tied values share one mid-rank, so equal inputs get equal scores.
      std::size_t end = i;
      double mass = 0;
      while (end < n && points[order[end]][k] == points[order[i]][k])
        mass += weights[order[end++]] / total;
      const double mid = std::clamp(before + mass / 2, 1e-12, 1 - 1e-12);
      for (std::size_t t = i; t < end; ++t)
        scores[order[t]][k] = boost::math::quantile(standard_normal, mid);
      before += mass;
      if (mass > 0) {
        g.sorted_[k].push_back(points[order[i]][k]);
        g.cumulative_[k].push_back(before);
      }
      i = end;
    }
    g.cumulative_[k].back() = 1.0;
  }
  // The weighted correlation of the scores.
  std::vector<double> mean(d, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < d; ++k)
      mean[k] += weights[i] / total * scores[i][k];
  std::vector<std::vector<double>> cov(d, std::vector<double>(d, 0.0));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t a = 0; a < d; ++a)
      for (std::size_t b = 0; b < d; ++b)
        cov[a][b] += weights[i] / total * (scores[i][a] - mean[a]) * (scores[i][b] - mean[b]);
  g.correlation_.assign(d, std::vector<double>(d, 0.0));
  for (std::size_t a = 0; a < d; ++a)
    for (std::size_t b = 0; b < d; ++b) {
      const double denom = std::sqrt(cov[a][a] * cov[b][b]);
      g.correlation_[a][b] = a == b ? 1.0 : (denom > 0 ? cov[a][b] / denom : 0.0);
    }
  // A sample of fewer points than inputs, or with collinear columns, gives a singular matrix:
  // shrink towards the identity just enough to invert it.
  for (double shrink = 0; shrink < 1; shrink = shrink == 0 ? 1e-6 : 10 * shrink) {
    std::vector<std::vector<double>> c = g.correlation_;
    for (std::size_t a = 0; a < d; ++a)
      for (std::size_t b = 0; b < d; ++b)
        if (a != b)
          c[a][b] *= 1 - shrink;
    if (Eigen::LLT<Eigen::MatrixXd>(to_matrix(c)).info() == Eigen::Success) {
      g.correlation_ = c;
      return g;
    }
  }
  for (std::size_t a = 0; a < d; ++a)
    for (std::size_t b = 0; b < d; ++b)
      g.correlation_[a][b] = a == b ? 1.0 : 0.0;
  return g;
}

double GaussianCopula::value(std::size_t k, double z) const {
  if (sorted_[k].empty())
    return z;
  const double u = boost::math::cdf(standard_normal, z);
  const auto& c = cumulative_[k];
  const auto at = std::lower_bound(c.begin(), c.end(), u);
  return sorted_[k][static_cast<std::size_t>(std::min<std::ptrdiff_t>(at - c.begin(), static_cast<std::ptrdiff_t>(c.size()) - 1))];
}

ShapleyDesign shapley_design(const GaussianCopula& inputs, std::size_t permutations, std::size_t n_outer,
                             std::size_t n_inner, std::size_t variance_points, std::uint64_t seed) {
  const std::size_t d = inputs.dimension();
  if (d < 2)
    throw std::invalid_argument("shapley_design: at least 2 inputs");
  if (permutations < 1 || n_outer < 1 || variance_points < 1)
    throw std::invalid_argument("shapley_design: permutations, n_outer and variance_points must be at least 1");
  if (n_inner < 2)
    throw std::invalid_argument("shapley_design: n_inner must be at least 2 (an inner variance needs two points)");
  ShapleyDesign design;
  design.d = d;
  design.n_outer = n_outer;
  design.n_inner = n_inner;
  design.variance_points = variance_points;
  boost::random::mt19937_64 rng(seed);
  // With few inputs (d! <= permutations) every ordering, each floor(permutations / d!) times with
  // draws of its own: stratified, so no ordering is over- or under-drawn; else random ones.
  std::vector<std::size_t> order(d);
  std::iota(order.begin(), order.end(), std::size_t{0});
  double factorial = 1;
  for (std::size_t k = 2; k <= d; ++k)
    factorial *= static_cast<double>(k);
  if (factorial <= static_cast<double>(permutations)) {
    const auto repeats = static_cast<std::size_t>(static_cast<double>(permutations) / factorial);
    for (std::size_t t = 0; t < repeats; ++t) {
      do
        design.orders.push_back(order);
      while (std::next_permutation(order.begin(), order.end()));
    }
  } else {
    for (std::size_t p = 0; p < permutations; ++p) {
      for (std::size_t k = d - 1; k > 0; --k) // Fisher-Yates
        std::swap(order[k], order[boost::random::uniform_int_distribution<std::size_t>(0, k)(rng)]);
      design.orders.push_back(order);
    }
  }
  design.permutations = design.orders.size();

  const Eigen::MatrixXd r = to_matrix(inputs.correlation());
  const Conditional joint = conditional(r, std::vector<bool>(d, true));
  boost::random::normal_distribution<double> normal;
  const auto to_point = [&](const Eigen::VectorXd& z) {
    std::vector<double> x(d);
    for (std::size_t k = 0; k < d; ++k)
      x[k] = inputs.value(k, z(static_cast<Eigen::Index>(k)));
    return x;
  };
  const auto joint_draw = [&] {
    Eigen::VectorXd e(static_cast<Eigen::Index>(d));
    for (Eigen::Index k = 0; k < e.size(); ++k)
      e(k) = normal(rng);
    return Eigen::VectorXd(joint.cholesky * e);
  };
  for (std::size_t v = 0; v < variance_points; ++v)
    design.points.push_back(to_point(joint_draw()));
  for (const auto& perm : design.orders) {
    std::vector<bool> in_j(d, false);
    for (std::size_t j = 0; j + 1 < d; ++j) {
      in_j[perm[j]] = true;
      const Conditional c = conditional(r, in_j);
      for (std::size_t o = 0; o < n_outer; ++o) {
        Eigen::VectorXd z = joint_draw();
        Eigen::VectorXd given(static_cast<Eigen::Index>(c.given.size()));
        for (std::size_t g = 0; g < c.given.size(); ++g)
          given(static_cast<Eigen::Index>(g)) = z(static_cast<Eigen::Index>(c.given[g]));
        const Eigen::VectorXd centre = c.gain * given;
        for (std::size_t i = 0; i < n_inner; ++i) {
          Eigen::VectorXd e(static_cast<Eigen::Index>(c.drawn.size()));
          for (Eigen::Index k = 0; k < e.size(); ++k)
            e(k) = normal(rng);
          const Eigen::VectorXd drawn = centre + c.cholesky * e;
          for (std::size_t k = 0; k < c.drawn.size(); ++k)
            z(static_cast<Eigen::Index>(c.drawn[k])) = drawn(static_cast<Eigen::Index>(k));
          design.points.push_back(to_point(z));
        }
      }
    }
  }
  return design;
}

namespace {
// Per permutation, c(J) = E[Var(Y | X_{-J})] after each of its first d - 1 inputs joins: the mean
// over outer samples of the inner points' variance.
std::vector<std::vector<double>> permutation_costs(const ShapleyDesign& design, const std::vector<double>& y) {
  std::vector<std::vector<double>> cost(design.permutations, std::vector<double>(design.d, 0.0));
  std::size_t next = design.variance_points;
  for (std::size_t p = 0; p < design.permutations; ++p)
    for (std::size_t j = 0; j + 1 < design.d; ++j) {
      double c = 0;
      for (std::size_t o = 0; o < design.n_outer; ++o) {
        const std::vector<double> inner(y.begin() + static_cast<std::ptrdiff_t>(next),
                                        y.begin() + static_cast<std::ptrdiff_t>(next + design.n_inner));
        const double sd = summarize("", inner).sd;
        c += sd * sd / static_cast<double>(design.n_outer);
        next += design.n_inner;
      }
      cost[p][j] = c;
    }
  return cost;
}
} // namespace

ShapleyEffects shapley_effects(const ShapleyDesign& design, const std::vector<double>& y, int bootstrap,
                               std::uint64_t seed, double level) {
  const std::size_t d = design.d, block = design.n_outer * design.n_inner;
  if (y.size() != design.points.size() ||
      y.size() != design.variance_points + design.permutations * (d - 1) * block)
    throw std::invalid_argument("shapley_effects: expected one output per design point");
  const std::vector<std::vector<double>> cost = permutation_costs(design, y);
  const std::vector<double> joint(y.begin(), y.begin() + static_cast<std::ptrdiff_t>(design.variance_points));
  const std::size_t per_permutation = (d - 1) * block;
  const auto estimate = [&](const std::vector<std::size_t>& perms, const std::vector<std::size_t>& draws) {
    // Var(Y) over every point: an inner point's given inputs are a joint draw and its drawn ones
    // follow their conditional law, so each point is a draw of the joint law too. The variance
    // then rests on all the evaluations, not the joint draws alone, whose error would otherwise
    // pass to every effect through the last increment and the normalisation.
    std::vector<double> values;
    for (std::size_t v : draws)
      values.push_back(joint[v]);
    for (std::size_t p : perms) {
      const auto first = y.begin() + static_cast<std::ptrdiff_t>(design.variance_points + p * per_permutation);
      values.insert(values.end(), first, first + static_cast<std::ptrdiff_t>(per_permutation));
    }
    const double sd = values.size() > 1 ? summarize("", values).sd : 0.0;
    const double variance = sd * sd;
    std::vector<double> sum(d, 0.0);
    for (std::size_t p : perms) {
      double before = 0;
      for (std::size_t j = 0; j < d; ++j) {
        const double c = j + 1 < d ? cost[p][j] : variance; // all inputs known: c = Var(Y)
        sum[design.orders[p][j]] += c - before;
        before = c;
      }
    }
    std::vector<double> effects(d, 0.0);
    if (variance > 0)
      for (std::size_t k = 0; k < d; ++k)
        effects[k] = sum[k] / static_cast<double>(perms.size()) / variance;
    return std::pair{variance, effects};
  };
  std::vector<std::size_t> all_perms(design.permutations), all_draws(design.variance_points);
  std::iota(all_perms.begin(), all_perms.end(), std::size_t{0});
  std::iota(all_draws.begin(), all_draws.end(), std::size_t{0});
  const auto [variance, effects] = estimate(all_perms, all_draws);
  ShapleyEffects out;
  out.variance = variance;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double e : effects)
    out.inputs.push_back({e, nan, nan});
  if (bootstrap > 0) {
    boost::random::mt19937_64 rng(seed);
    boost::random::uniform_int_distribution<std::size_t> perm(0, design.permutations - 1),
        draw(0, design.variance_points - 1);
    std::vector<std::vector<double>> resampled(d);
    std::vector<std::size_t> perms(design.permutations), draws(design.variance_points);
    for (int b = 0; b < bootstrap; ++b) {
      for (auto& p : perms)
        p = perm(rng);
      for (auto& v : draws)
        v = draw(rng);
      const auto [v, e] = estimate(perms, draws);
      for (std::size_t k = 0; k < d; ++k)
        resampled[k].push_back(e[k]);
    }
    for (std::size_t k = 0; k < d; ++k) {
      out.inputs[k].lower = percentile(resampled[k], (1 - level) / 2);
      out.inputs[k].upper = percentile(resampled[k], (1 + level) / 2);
    }
  }
  return out;
}

double correlated_linear(const std::vector<double>& x) { return x.at(0) + 2 * x.at(1) + 3 * x.at(2); }

std::vector<double> correlated_linear_effects(double rho) {
  const double variance = 14 + 4 * rho;
  return {(2 + 4 * rho + 3 * rho * rho) / 2 / variance, (8 + 4 * rho - 3 * rho * rho) / 2 / variance,
          9 / variance};
}

std::vector<std::vector<double>> correlated_linear_correlation(double rho) {
  return {{1, rho, 0}, {rho, 1, 0}, {0, 0, 1}};
}

} // namespace hrcsim::stats
