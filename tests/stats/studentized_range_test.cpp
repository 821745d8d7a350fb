#include "stats/studentized_range.hpp"

#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using hrcsim::stats::StudentizedRange;
using hrcsim::stats::cdf;
using hrcsim::stats::quantile;
using hrcsim::stats::sf;

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

std::vector<std::vector<double>> read_reference(const std::string& name) {
  std::ifstream in(std::string(HRCSIM_SOURCE_DIR) + "/data/reference/" + name);
  EXPECT_TRUE(in) << name;
  std::string line;
  std::getline(in, line); // header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::stringstream fields(line);
    std::string field;
    std::vector<double> row;
    while (std::getline(fields, field, ','))
      row.push_back(field == "Inf" ? inf : std::stod(field));
    rows.push_back(row);
  }
  return rows;
}

// The known closed form for two means: Q / sqrt 2 = |T|, T ~ t(df) (normal when df = inf).
double two_group_cdf(double q, double df) {
  const double x = q / std::sqrt(2.0);
  if (std::isinf(df))
    return 2 * boost::math::cdf(boost::math::normal(), x) - 1;
  return 2 * boost::math::cdf(boost::math::students_t(df), x) - 1;
}
double two_group_sf(double q, double df) {
  const double x = q / std::sqrt(2.0);
  if (std::isinf(df))
    return 2 * boost::math::cdf(boost::math::complement(boost::math::normal(), x));
  return 2 * boost::math::cdf(boost::math::complement(boost::math::students_t(df), x));
}

} // namespace

// The accuracy goal: cdf to 1e-12 absolute, quantiles to 1e-12 relative, against the
// independent high-precision tables (themselves good to ~1e-13); measured worst cases are
// 3.2e-13 (cdf), 3.9e-13 (sf, relative) and 1.6e-13 (quantile).
TEST(StudentizedRange, MatchesTheHighPrecisionCdfTableToOneInATrillion) {
  const auto rows = read_reference("ptukey_highprec.csv");
  ASSERT_EQ(rows.size(), 324u);
  for (const auto& r : rows) {
    const StudentizedRange d(r[1], r[2]);
    EXPECT_NEAR(cdf(d, r[0]), r[3], 1e-12) << "q=" << r[0] << " k=" << r[1] << " df=" << r[2];
    EXPECT_NEAR(sf(d, r[0]), r[4], 1e-12) << "q=" << r[0] << " k=" << r[1] << " df=" << r[2];
    // The upper tail is computed directly, so it keeps relative digits too (measured: 2.3e-13).
    if (r[4] > 1e-200) {
      EXPECT_NEAR(sf(d, r[0]) / r[4], 1.0, 1e-11) << "q=" << r[0] << " k=" << r[1];
    }
  }
}

TEST(StudentizedRange, MatchesTheHighPrecisionQuantileTableToOneInATrillion) {
  const auto rows = read_reference("qtukey_highprec.csv");
  ASSERT_EQ(rows.size(), 180u);
  for (const auto& r : rows) {
    const StudentizedRange d(r[1], r[2]);
    EXPECT_NEAR(quantile(d, r[0]) / r[3], 1.0, 1e-12)
        << "p=" << r[0] << " k=" << r[1] << " df=" << r[2];
  }
}

TEST(StudentizedRange, TwoGroupsEqualTheClosedFormThroughStudentsT) {
  for (double df : {0.5, 1.0, 2.0, 3.7, 10.0, 158.0, 1e4, 1e8, inf})
    for (double q : {0.01, 0.3, 1.0, 2.77, 5.0, 12.0, 40.0}) {
      const StudentizedRange d(2, df);
      EXPECT_NEAR(cdf(d, q), two_group_cdf(q, df), 1e-12) << "df=" << df << " q=" << q;
      const double tail = two_group_sf(q, df);
      // Relative, down to tails of 1e-172 (q = 40): the outer integral's 1e-10 tolerance.
      EXPECT_NEAR(sf(d, q) / tail, 1.0, 1e-9) << "df=" << df << " q=" << q;
    }
}

TEST(StudentizedRange, LargeDfApproachesTheKnownVarianceLimit) {
  for (double k : {3.0, 10.0}) {
    const StudentizedRange limit(k, inf);
    const double q = 3.5;
    // Finite-df correction is O(1/df): successive tenfold df steps shrink the gap tenfold.
    const double gap3 = std::abs(cdf(StudentizedRange(k, 1e3), q) - cdf(limit, q));
    const double gap4 = std::abs(cdf(StudentizedRange(k, 1e4), q) - cdf(limit, q));
    EXPECT_NEAR(gap3 / gap4, 10.0, 0.5);
    EXPECT_LT(std::abs(cdf(StudentizedRange(k, 1e13), q) - cdf(limit, q)), 1e-12);
  }
}

TEST(StudentizedRange, TheRangeOfManyNormalsByMonteCarloIsConsistent) {
  // A coarse independent check of the df = inf integral for k = 5: P(R <= 3) by simulation.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> z;
  const int n = 200000;
  int below = 0;
  for (int i = 0; i < n; ++i) {
    double lo = inf, hi = -inf;
    for (int j = 0; j < 5; ++j) {
      const double x = z(rng);
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    below += hi - lo <= 3.0;
  }
  const double p = cdf(StudentizedRange(5, inf), 3.0);
  EXPECT_NEAR(static_cast<double>(below) / n, p, 5 * std::sqrt(p * (1 - p) / n));
}

TEST(StudentizedRange, QuantileInvertsTheCdfAndTheUpperTail) {
  for (double k : {2.0, 3.0, 7.0, 30.0, 100.0})
    for (double df : {1.0, 4.0, 158.0, inf}) {
      const StudentizedRange d(k, df);
      for (double p : {0.01, 0.5, 0.95, 0.999}) {
        const double q = quantile(d, p);
        EXPECT_NEAR(cdf(d, q), p, 1e-12) << k << " " << df << " " << p;
      }
      const double q = quantile(boost::math::complement(d, 1e-8));
      EXPECT_NEAR(sf(d, q) / 1e-8, 1.0, 1e-9) << "upper-tail quantile keeps relative digits";
      EXPECT_DOUBLE_EQ(cdf(boost::math::complement(d, q)), sf(d, q));
    }
}

TEST(StudentizedRange, EdgeRows) {
  const StudentizedRange d(3, 10);
  EXPECT_EQ(cdf(d, 0.0), 0.0);
  EXPECT_EQ(cdf(d, -1.0), 0.0);
  EXPECT_EQ(sf(d, -1.0), 1.0);
  EXPECT_EQ(cdf(d, inf), 1.0);
  EXPECT_EQ(sf(d, inf), 0.0);
  EXPECT_EQ(quantile(d, 0.0), 0.0);
  EXPECT_EQ(quantile(d, 1.0), inf);
  EXPECT_THROW(cdf(d, std::nan("")), std::domain_error);
  EXPECT_THROW(quantile(d, 1.5), std::domain_error);
  EXPECT_THROW(quantile(d, std::nan("")), std::domain_error);
  EXPECT_THROW(StudentizedRange(1.5, 10), std::domain_error);
  EXPECT_THROW(StudentizedRange(3, 0), std::domain_error);
  EXPECT_THROW(StudentizedRange(3, -2), std::domain_error);
  EXPECT_THROW(StudentizedRange(std::nan(""), 10), std::domain_error);
  EXPECT_THROW(StudentizedRange(3, std::nan("")), std::domain_error);
  EXPECT_NO_THROW(StudentizedRange(3, inf));
}

TEST(StudentizedRange, PublishedTableValues) {
  // Critical values q_0.05 as printed, to 2 decimals, in the classic tables (Harter 1960, as
  // reproduced in Montgomery, Design and Analysis of Experiments, Table VIII).
  struct Row {
    double k, df, q;
  };
  for (const Row& r : {Row{2, 10, 3.15}, Row{3, 10, 3.88}, Row{4, 20, 3.96}, Row{5, 60, 3.98},
                       Row{10, 120, 4.56}, Row{3, inf, 3.31}, Row{20, 30, 5.47}})
    EXPECT_NEAR(quantile(StudentizedRange(r.k, r.df), 0.95), r.q, 0.006)
        << "k=" << r.k << " df=" << r.df;
}
