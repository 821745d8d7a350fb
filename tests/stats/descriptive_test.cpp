// The small descriptive helpers, against values worked by hand.
#include "stats/descriptive.hpp"
#include "stats/error.hpp"

#include <gtest/gtest.h>

namespace hrcsim::stats {
namespace {

// Wilson (1927): centre (p + z^2/2n) / (1 + z^2/n), half-width z sqrt(p(1-p)/n + z^2/4n^2) / (1 +
// z^2/n), z = 1.959963984540054; values worked in double precision from the formula.
TEST(WilsonInterval, EqualsTheScoreIntervalWorkedByHand) {
  const auto [lo, hi] = wilson_interval(5, 10);
  EXPECT_NEAR(lo, 0.236593090512564, 1e-14);
  EXPECT_NEAR(hi, 0.7634069094874361, 1e-14);
}

TEST(WilsonInterval, AtNoSuccessesTheUpperBoundIsZSquaredOverNPlusZSquared) {
  const double z2 = 1.959963984540054 * 1.959963984540054;
  EXPECT_EQ(wilson_interval(0, 10).first, 0.0);
  EXPECT_NEAR(wilson_interval(0, 10).second, z2 / (10 + z2), 1e-15);
  // A non-integer n (an effective sample size) is allowed: ESS 2.2 bounds a share of 0 by 0.64,
  // where the plug-in standard error would be 0.
  EXPECT_NEAR(wilson_interval(0, 2.2).second, 0.6358495414279371, 1e-14);
  EXPECT_EQ(wilson_interval(2.2, 2.2).second, 1.0);
  EXPECT_NEAR(wilson_interval(2.2, 2.2).first, 1 - 0.6358495414279371, 1e-14);
}

TEST(WilsonInterval, RefusesAnImpossibleProportion) {
  EXPECT_THROW(wilson_interval(1, 0), DataError);
  EXPECT_THROW(wilson_interval(3, 2), DataError);
  EXPECT_THROW(wilson_interval(-1, 2), DataError);
}

} // namespace
} // namespace hrcsim::stats
