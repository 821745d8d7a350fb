// The rank ECDF and its simultaneous band: exact on perfectly uniform ranks, a false-alarm rate
// at its level on uniform ranks it was not built from, stricter than pointwise and looser than
// Bonferroni, and its gamma against bayesplot's (R) for the same N and points.
#include "stats/rank_ecdf.hpp"

#include "../support/scenarios.hpp"

#include <boost/math/distributions/binomial.hpp>
#include <boost/random/mersenne_twister.hpp>
#include <boost/random/uniform_int_distribution.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

using hrcsim::stats::rank_ecdf;

namespace {

TEST(RankEcdf, EveryValueEquallyOftenIsExactlyUniform) {
  std::vector<int> ranks;
  for (int rep = 0; rep < 5; ++rep)
    for (int r = 0; r <= 19; ++r)
      ranks.push_back(r);
  const auto e = rank_ecdf(ranks, 19);
  ASSERT_EQ(e.z.size(), 19u);
  EXPECT_DOUBLE_EQ(e.z.front(), 1.0 / 20);
  for (std::size_t i = 0; i < e.z.size(); ++i) {
    EXPECT_NEAR(e.difference[i], 0, 1e-15) << i;
    EXPECT_LT(e.lower[i], 0);
    EXPECT_GT(e.upper[i], 0);
  }
  EXPECT_TRUE(e.inside);
  EXPECT_DOUBLE_EQ(e.mean_fraction, 0.5);
}

// Uniform ranks from another generator leave the 95 % band about 5 % of the time: 500 sets,
// binomial sd 1.0 pp, so 1.7..8.3 % (9..41 sets) is 3.4 sd either side.
TEST(RankEcdf, UniformRanksLeaveTheBandAtItsLevel) {
  if (hrcsim::testing::sanitized_build())
    GTEST_SKIP() << "a statistical check of 500 bands; the plain build runs it";
  boost::random::mt19937_64 rng(99);
  boost::random::uniform_int_distribution<int> rank(0, 20);
  int outside = 0;
  const int sets = 500;
  for (int s = 0; s < sets; ++s) {
    std::vector<int> ranks(100);
    for (int& r : ranks)
      r = rank(rng);
    outside += rank_ecdf(ranks, 20, 0.95, 1000).inside ? 0 : 1;
  }
  EXPECT_GE(outside, 9);
  EXPECT_LE(outside, 41);
  RecordProperty("outside", outside);
}

TEST(RankEcdf, SimultaneousIsStricterThanPointwiseAndLooserThanBonferroni) {
  const std::vector<int> ranks(200, 10);
  const auto e = rank_ecdf(ranks, 20);
  EXPECT_LT(e.gamma, 0.05);
  EXPECT_GT(e.gamma, 0.05 / 20);
}

TEST(RankEcdf, RanksPiledLowLeaveTheBandAndSayWhere) {
  std::vector<int> ranks;
  for (int i = 0; i < 200; ++i)
    ranks.push_back(i % 8); // only the lowest 8 of 0..20
  const auto e = rank_ecdf(ranks, 20);
  EXPECT_FALSE(e.inside);
  EXPECT_LT(e.mean_fraction, 0.2);
  EXPECT_GT(e.difference[5], e.upper[5]);
}

// bayesplot's gamma (R; data/reference/rank_band/, scripts/make_reference_rank_band.R) comes from
// the exact coverage of the band, ours from 20 000 simulated rank sets: the gammas agree within
// the simulation's error and the statistic's discreteness, and the bands they give (binomial
// quantiles at gamma / 2 and 1 - gamma / 2, as bayesplot draws them) differ by at most one count
// at any point (they differ at 17 of the 210 points).
TEST(RankEcdf, GammaAndBandAgreeWithBayesplot) {
  std::ifstream in(std::string(HRCSIM_SOURCE_DIR) + "/data/reference/rank_band/gamma.csv");
  ASSERT_TRUE(in) << "data/reference/rank_band/gamma.csv";
  std::string line;
  std::getline(in, line); // header
  int rows = 0;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(fields, cell, ','))
      v.push_back(std::stod(cell));
    const int n = static_cast<int>(v.at(0)), points = static_cast<int>(v.at(1));
    const double level = v.at(2), gamma = v.at(3);
    const std::vector<int> ranks(static_cast<std::size_t>(n), 0);
    const auto e = rank_ecdf(ranks, points - 1, level, 20000, 7);
    // The smallest tail takes few distinct values at small n (at n = 50 and 10 points the
    // simulated quantile lands on 0.016 against the exact 0.0119), so within a factor 1.5.
    EXPECT_LT(std::abs(std::log(e.gamma / gamma)), std::log(1.5)) << "n " << n << ", points " << points;
    for (std::size_t i = 0; i < e.z.size(); ++i) {
      // R's qbinom(p): the smallest count whose CDF reaches p.
      const boost::math::binomial_distribution<double> counts(n, e.z[i]);
      const auto qbinom = [&](double p) {
        int c = 0;
        while (c < n && boost::math::cdf(counts, c) < p)
          ++c;
        return static_cast<double>(c);
      };
      const double lower = qbinom(gamma / 2), upper = qbinom(1 - gamma / 2);
      EXPECT_NEAR((e.lower[i] + e.z[i]) * n, lower, 1 + 1e-9) << "n " << n << ", point " << i;
      EXPECT_NEAR((e.upper[i] + e.z[i]) * n, upper, 1 + 1e-9) << "n " << n << ", point " << i;
    }
    ++rows;
  }
  EXPECT_EQ(rows, 9);
}

TEST(RankEcdf, RejectsWhatIsNotARankSet) {
  EXPECT_THROW(rank_ecdf({}, 10), std::invalid_argument);
  EXPECT_THROW(rank_ecdf({0, 11}, 10), std::invalid_argument);
  EXPECT_THROW(rank_ecdf({0, -1}, 10), std::invalid_argument);
  EXPECT_THROW(rank_ecdf({0}, 0), std::invalid_argument);
  EXPECT_THROW(rank_ecdf({0}, 10, 1.0), std::invalid_argument);
  EXPECT_THROW(rank_ecdf({0}, 10, 0.95, 10), std::invalid_argument);
}

} // namespace
