#include "stats/morris.hpp"
#include "stats/sobol_indices.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>

using namespace hrcsim::stats;

namespace {
template <typename F>
std::vector<MorrisIndex> screen(const F& f, std::size_t r, std::size_t d, std::uint64_t seed) {
  const MorrisDesign m = morris_design(r, d, 4, seed);
  std::vector<std::vector<double>> out;
  for (const auto& trajectory : m.points) {
    out.emplace_back();
    for (const auto& x : trajectory)
      out.back().push_back(f(x));
  }
  return morris_indices(m, out);
}
} // namespace

TEST(Morris, LinearModelEffectsAreItsCoefficientsExactly) {
  // f = 3 x0 - 2 x1 + 0 x2: every elementary effect of input i is its coefficient, so mu* = |c|,
  // mu = c and sigma = 0 (up to rounding).
  const auto idx = screen([](const std::vector<double>& x) { return 3 * x[0] - 2 * x[1]; }, 10, 3, 4);
  EXPECT_NEAR(idx[0].mu_star, 3, 1e-12);
  EXPECT_NEAR(idx[0].mu, 3, 1e-12);
  EXPECT_NEAR(idx[1].mu, -2, 1e-12);
  EXPECT_NEAR(idx[1].mu_star, 2, 1e-12);
  EXPECT_NEAR(idx[0].sigma, 0, 1e-12);
  EXPECT_EQ(idx[2].mu_star, 0.0);
}

TEST(Morris, TrajectoriesStayOnTheGridAndMoveOneInputAtATime) {
  const MorrisDesign m = morris_design(50, 4, 4, 7);
  EXPECT_DOUBLE_EQ(m.delta, 2.0 / 3);
  for (std::size_t t = 0; t < m.points.size(); ++t)
    for (std::size_t s = 0; s < m.points[t].size(); ++s) {
      for (double x : m.points[t][s]) {
        EXPECT_GE(x, 0.0);
        EXPECT_LE(x, 1.0 + 1e-12);
        EXPECT_NEAR(x * 3, std::round(x * 3), 1e-12) << "on the 4-level grid";
      }
      if (s > 0) {
        for (std::size_t k = 0; k < 4; ++k)
          EXPECT_EQ(m.points[t][s][k] == m.points[t][s - 1][k], k != m.moved[t][s - 1]);
      }
    }
  EXPECT_THROW(morris_design(1, 3), std::invalid_argument);
  EXPECT_THROW(morris_design(10, 3, 5), std::invalid_argument);
}

TEST(Morris, IshigamiScreeningMatchesItsExpectationByHand) {
  // On 4 levels (-pi, -pi/3, pi/3, pi) with delta = 2/3 of the range (so EE = change / (2/3)),
  // and every other input uniform over its levels when one moves:
  //  - x2 always steps between sin^2 = 0 and 3/4: |EE| = 7 x 0.75 x 1.5 = 7.875 exactly;
  //  - x1 changes |sin x1| by 0.866 either way, times (1 + 0.1 x3^4) with x3^4 = 97.41 or 1.203:
  //    E|EE| = 0.866 x (10.741 + 1.120) / 2 x 1.5 = 7.704, sd 6.25;
  //  - x3 changes x3^4 by 96.21, times 0.1 |sin x1| (0 or 0.866): E|EE| = 6.249, sd 6.25.
  // With r = 1000 each mean has a standard error of 0.2. Morris ranks x2 above x1 here although
  // ST ranks x1 first: it is a screening measure, not a variance share; x3 is lowest by both.
  const auto idx = screen([](const std::vector<double>& u) { return ishigami(u); }, 1000, 3, 11);
  std::printf("Ishigami mu*: %.3f %.3f %.3f\n", idx[0].mu_star, idx[1].mu_star, idx[2].mu_star);
  EXPECT_NEAR(idx[1].mu_star, 7.875, 1e-12);
  EXPECT_NEAR(idx[0].mu_star, 7.704, 0.8);
  EXPECT_NEAR(idx[2].mu_star, 6.249, 0.8);
  EXPECT_NEAR(idx[0].sigma, 6.25, 0.6);
  EXPECT_NEAR(idx[2].mu, 0.0, 0.8) << "x3's effects change sign with sin x1: they cancel on average";
}
