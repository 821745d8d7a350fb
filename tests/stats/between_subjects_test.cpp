// Between-subject analyses and Shapiro-Wilk against R (data/reference/between and
// data/reference/shapiro.csv, made by scripts/make_reference_between.R; the within-subject
// residual checks use data/reference/within, made by scripts/make_reference_within.R).
#include "stats/anova.hpp"
#include "stats/between_subjects.hpp"
#include "stats/long_table.hpp"
#include "stats/shapiro_wilk.hpp"
#include "stats/studentized_range.hpp"

#include "../support/reference.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

using namespace hrcsim::stats;
using hrcsim::testing::expect_rel;
using hrcsim::testing::reference_path;
using nlohmann::json;

namespace {


LongTable between_dataset(const std::string& path) {
  return long_table(read_csv(reference_path(path)), "subject", "model", "value");
}

void expect_f(const FTest& f, const json& want, const std::string& what) {
  expect_rel(f.F, want["F"].get<double>(), 1e-9, what + ".F");
  expect_rel(f.df1, want["df1"].get<double>(), 1e-9, what + ".df1");
  expect_rel(f.df2, want["df2"].get<double>(), 1e-9, what + ".df2");
  expect_rel(f.p, want["p"].get<double>(), 1e-9, what + ".p");
}

class BetweenAgainstR : public ::testing::TestWithParam<const char*> {};

TEST_P(BetweenAgainstR, EveryStatisticEqualsRs) {
  const std::string name = GetParam();
  const json want = hrcsim::testing::reference_json("between/" + name + ".expected.json");
  const LongTable table = between_dataset("between/" + name + ".csv");
  const auto a = between_subject_analysis(table, 0.95);
  expect_f(a.welch, want["welch"], name + " welch");
  expect_f(a.levene_mean, want["levene"]["mean"], name + " levene mean");
  expect_f(a.levene_median, want["levene"]["median"], name + " levene median");
  expect_rel(a.kruskal.chi2, want["kruskal"]["chi2"].get<double>(), 1e-9, name + " kruskal");
  expect_rel(a.kruskal.df, want["kruskal"]["df"].get<double>(), 1e-9, name + " kruskal df");
  expect_rel(a.kruskal.p, want["kruskal"]["p"].get<double>(), 1e-9, name + " kruskal p");
  expect_rel(a.eta2, want["effect"]["eta2"].get<double>(), 1e-9, name + " eta2");
  expect_rel(a.omega2, want["effect"]["omega2"].get<double>(), 1e-9, name + " omega2");
  const auto sw = shapiro_wilk(one_way_residuals(table));
  ASSERT_TRUE(sw);
  expect_rel(sw->W, want["residual_normality"]["W"].get<double>(), 1e-9, name + " W");
  expect_rel(sw->p, want["residual_normality"]["p"].get<double>(), 1e-6, name + " SW p");
  ASSERT_EQ(a.games_howell.size(), want["games_howell"].size());
  for (std::size_t i = 0; i < a.games_howell.size(); ++i) {
    const auto& p = a.games_howell[i];
    const json& w = want["games_howell"][i];
    const std::string what = name + " " + p.a + " - " + p.b + " ";
    EXPECT_EQ(p.a, w["a"].get<std::string>());
    EXPECT_EQ(p.b, w["b"].get<std::string>());
    expect_rel(p.diff, w["diff"].get<double>(), 1e-9, what + "diff");
    expect_rel(p.t, w["t"].get<double>(), 1e-9, what + "t");
    expect_rel(p.df, w["df"].get<double>(), 1e-9, what + "df");
    // R's ptukey is good to about 1e-10 absolute here; its qtukey only to ~1e-4 (its eps), so
    // the intervals are held to that and checked exactly below through the quantile identity.
    EXPECT_NEAR(p.p_adj, w["p_adj"].get<double>(), 1e-9) << what << "p_adj";
    EXPECT_NEAR(p.lwr, w["lwr"].get<double>(),
                1e-4 * std::abs(w["upr"].get<double>() - w["lwr"].get<double>()))
        << what << "lwr";
    EXPECT_NEAR(p.upr, w["upr"].get<double>(),
                1e-4 * std::abs(w["upr"].get<double>() - w["lwr"].get<double>()))
        << what << "upr";
  }
}

INSTANTIATE_TEST_SUITE_P(Datasets, BetweenAgainstR,
                         ::testing::Values("chickwts", "plantgrowth", "insectsprays",
                                           "warpbreaks_tension", "iris_sepal_width",
                                           "toothgrowth_dose"));

TEST(GamesHowell, IntervalsUseTheExactStudentizedRangeQuantile) {
  const auto a = between_subject_analysis(between_dataset("between/plantgrowth.csv"), 0.95);
  for (const auto& p : a.games_howell) {
    const double half = 0.5 * (p.upr - p.lwr);
    const double se = std::abs(p.diff) / p.t / std::sqrt(2.0);
    EXPECT_NEAR(cdf(StudentizedRange(3, p.df), half / se), 0.95, 1e-12) << p.a << " - " << p.b;
  }
}

class ShapiroAgainstR : public ::testing::TestWithParam<int> {};

TEST_P(ShapiroAgainstR, WToOneInABillionAndPToOneInAMillion) {
  const int n = GetParam();
  std::ifstream in(reference_path("shapiro.csv"));
  std::string line;
  std::getline(in, line);
  bool found = false;
  while (std::getline(in, line)) {
    const auto c1 = line.find(','), c2 = line.find(',', c1 + 1);
    if (std::stoi(line.substr(0, c1)) != n)
      continue;
    found = true;
    std::vector<double> x;
    for (int i = 1; i <= n; ++i)
      x.push_back(std::pow(std::sin(i), 3) + static_cast<double>(i) / n);
    const auto sw = shapiro_wilk(x);
    ASSERT_TRUE(sw);
    expect_rel(sw->W, std::stod(line.substr(c1 + 1, c2 - c1 - 1)), 1e-9,
               "W n=" + std::to_string(n));
    expect_rel(sw->p, std::stod(line.substr(c2 + 1)), 1e-6, "p n=" + std::to_string(n));
  }
  EXPECT_TRUE(found) << n;
}

// n = 3 (exact p), 4-6 (the n <= 5 / n > 5 coefficient switch), 11 and 12 (the p-value
// approximation switch), 50, and 5000 (the largest n R accepts).
INSTANTIATE_TEST_SUITE_P(SampleSizes, ShapiroAgainstR,
                         ::testing::Values(3, 4, 5, 6, 11, 12, 50, 5000));

TEST(ShapiroWilk, SaysWhyItDoesNotApply) {
  std::string why;
  EXPECT_FALSE(shapiro_wilk({1.0, 2.0}, &why));
  EXPECT_NE(why.find("3 to 5000"), std::string::npos) << why;
  EXPECT_FALSE(shapiro_wilk(std::vector<double>(5001, 0.0), &why));
  EXPECT_FALSE(shapiro_wilk({4.0, 4.0, 4.0, 4.0}, &why));
  EXPECT_NE(why.find("all values are equal"), std::string::npos) << why;
}

TEST(ShapiroWilk, WithinSubjectResidualsEqualRs) {
  for (const char* name : {"montgomery", "md_12_1_angle", "sleep", "indometh", "study_assembly",
                           "study_idle", "co2_uptake"}) {
    const json want = hrcsim::testing::reference_json(std::string("within/") + name + ".expected.json");
    const auto sw = shapiro_wilk(block_residuals(between_dataset(std::string("within/") + name + ".csv")));
    ASSERT_TRUE(sw) << name;
    expect_rel(sw->W, want["residual_normality"]["W"].get<double>(), 1e-9,
               std::string(name) + " W");
    expect_rel(sw->p, want["residual_normality"]["p"].get<double>(), 1e-6,
               std::string(name) + " p");
  }
}

TEST(BetweenSubjects, ALevelWithoutVarianceLeavesWelchUndefinedAndSaysSo) {
  const auto a = between_subject_analysis(between_dataset("anova/zero_variance.csv"), 0.95);
  EXPECT_TRUE(std::isnan(a.welch.F));
  ASSERT_EQ(a.notes.size(), 1u);
  EXPECT_NE(a.notes[0].find("no variance"), std::string::npos);
  EXPECT_FALSE(std::isnan(a.kruskal.chi2)); // the rank test still runs
}

} // namespace
