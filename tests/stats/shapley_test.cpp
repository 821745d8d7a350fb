// Shapley effects against closed forms: the correlated linear function (Owen's definition worked
// by hand in stats/shapley.hpp), independent additive inputs (Shapley = Sobol' first = total
// order), and the copula fitted to a sample keeping its marginals and its rank correlation.
#include "stats/shapley.hpp"

#include <gtest/gtest.h>

#include <boost/random/mersenne_twister.hpp>
#include <boost/random/normal_distribution.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>

namespace hrcsim::stats {
namespace {

// 20 000 evaluations: 2 000 joint draws and 3 000 orderings x 2 prefixes x 3 inner points.
ShapleyEffects linear_effects(double rho, std::uint64_t seed, int bootstrap = 0) {
  const GaussianCopula inputs = GaussianCopula::normal(correlated_linear_correlation(rho));
  const ShapleyDesign design = shapley_design(inputs, 3000, 1, 3, 2000, seed);
  EXPECT_EQ(design.points.size(), 20000u);
  std::vector<double> y;
  for (const auto& x : design.points)
    y.push_back(correlated_linear(x));
  return shapley_effects(design, y, bootstrap, seed);
}

TEST(Shapley, CorrelatedLinearEqualsTheClosedFormWithin002At20000Evaluations) {
  double worst = 0;
  for (double rho : {-0.7, 0.0, 0.5, 0.9}) {
    const auto exact = correlated_linear_effects(rho);
    EXPECT_NEAR(exact[0] + exact[1] + exact[2], 1.0, 1e-15);
    const ShapleyEffects e = linear_effects(rho, 20161);
    EXPECT_NEAR(e.variance, 14 + 4 * rho, 0.1 * (14 + 4 * rho)) << rho;
    double sum = 0;
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(e.inputs[k].effect, exact[k], 0.02) << "rho " << rho << ", x" << k + 1;
      worst = std::max(worst, std::abs(e.inputs[k].effect - exact[k]));
      sum += e.inputs[k].effect;
    }
    EXPECT_NEAR(sum, 1.0, 1e-12) << "effects add up to Var(Y) over Var(Y)";
  }
  std::printf("correlated-linear, rho in {-0.7, 0, 0.5, 0.9}: largest error %.4f\n", worst);
}

TEST(Shapley, CorrelationMovesCreditBetweenTheCorrelatedInputsOnly) {
  // rho = 0.9: x1 borrows from x2 (they carry each other's information); x3's 9 / Var(Y) is
  // untouched apart from the larger Var(Y).
  const auto exact = correlated_linear_effects(0.9);
  EXPECT_NEAR(exact[0], (2 + 3.6 + 2.43) / 2 / 17.6, 1e-15);
  EXPECT_GT(exact[0], 1.0 / 14);
  EXPECT_NEAR(exact[2], 9 / 17.6, 1e-15);
}

TEST(Shapley, BootstrapIntervalsHoldTheTruthAndTheSameSeedGivesTheSameBytes) {
  int covered = 0, total = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const ShapleyEffects e = linear_effects(0.5, seed, 100);
    const auto exact = correlated_linear_effects(0.5);
    for (std::size_t k = 0; k < 3; ++k) {
      covered += e.inputs[k].lower <= exact[k] && exact[k] <= e.inputs[k].upper ? 1 : 0;
      ++total;
      EXPECT_LT(e.inputs[k].upper - e.inputs[k].lower, 0.1);
    }
  }
  EXPECT_GE(covered, total - 3) << covered << " of " << total << " 95 % intervals hold the truth";
  const ShapleyEffects a = linear_effects(0.5, 7, 50), b = linear_effects(0.5, 7, 50);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(a.inputs[k].effect, b.inputs[k].effect);
    EXPECT_EQ(a.inputs[k].lower, b.inputs[k].lower);
  }
}

TEST(Shapley, ManyInputsUseRandomOrderings) {
  std::vector<std::vector<double>> identity(5, std::vector<double>(5, 0.0));
  for (std::size_t k = 0; k < 5; ++k)
    identity[k][k] = 1;
  const ShapleyDesign design = shapley_design(GaussianCopula::normal(identity), 50, 1, 2, 10, 3);
  EXPECT_EQ(design.permutations, 50u); // 5! = 120 > 50
  EXPECT_EQ(design.points.size(), 10u + 50 * 4 * 2);
  for (const auto& order : design.orders) {
    std::vector<std::size_t> sorted = order;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(sorted, (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  }
}

TEST(Shapley, ACopulaFittedToASampleKeepsItsMarginalsAndItsCorrelation) {
  // 4 000 equally weighted draws of a bivariate normal with rho = -0.9, the second input shifted
  // and scaled: the fitted copula's correlation is the normal scores', about -0.9, and its
  // marginals return the sample's own values.
  boost::random::mt19937_64 rng(5);
  boost::random::normal_distribution<double> normal;
  std::vector<std::vector<double>> points;
  for (int i = 0; i < 4000; ++i) {
    const double a = normal(rng), b = -0.9 * a + std::sqrt(1 - 0.81) * normal(rng);
    points.push_back({a, 10 + 3 * b});
  }
  const GaussianCopula c = GaussianCopula::from_sample(points, std::vector<double>(4000, 1.0 / 4000));
  EXPECT_NEAR(c.correlation()[0][1], -0.9, 0.01);
  EXPECT_NEAR(c.value(1, 0.0), 10, 0.15);                 // the median
  EXPECT_NEAR(c.value(1, 1.6448536269514722), 10 + 3 * 1.6448536269514722, 0.3); // q95
  bool from_sample = false;
  for (const auto& p : points)
    from_sample = from_sample || p[1] == c.value(1, 0.3);
  EXPECT_TRUE(from_sample) << "a marginal draws the sample's values";
}

TEST(Shapley, RejectsBadDesignsAndOutputs) {
  const GaussianCopula two = GaussianCopula::normal(correlated_linear_correlation(0.2));
  EXPECT_THROW(shapley_design(two, 0, 1, 3, 10, 1), std::invalid_argument);
  EXPECT_THROW(shapley_design(two, 10, 1, 1, 10, 1), std::invalid_argument);
  EXPECT_THROW(GaussianCopula::normal({{1, 2}, {2, 1}}), std::invalid_argument);
  EXPECT_THROW(GaussianCopula::normal({{1, 0.99}, {0.99, 1.5}}), std::invalid_argument);
  const ShapleyDesign d = shapley_design(two, 6, 1, 3, 10, 1);
  EXPECT_THROW(shapley_effects(d, std::vector<double>(3, 0.0)), std::invalid_argument);
  // A constant output: no variance to share, effects 0.
  const ShapleyEffects flat = shapley_effects(d, std::vector<double>(d.points.size(), 4.0));
  for (const auto& e : flat.inputs)
    EXPECT_EQ(e.effect, 0.0);
}

} // namespace
} // namespace hrcsim::stats
