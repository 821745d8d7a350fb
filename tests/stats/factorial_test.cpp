// The factorial ANOVA, its follow-ups and the two-group tests against afex, car, emmeans and
// effectsize (data/reference/factorial, made by scripts/make_reference_factorial.R).
#include "stats/analysis.hpp"
#include "stats/error.hpp"
#include "stats/factorial_anova.hpp"
#include "stats/factorial_data.hpp"
#include "stats/marginal_means.hpp"
#include "stats/two_groups.hpp"
#include "../support/reference.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace hrcsim::stats {
namespace {

using testing::expect_rel;
using testing::reference_json;
using testing::reference_path;

constexpr double tol = 1e-9;

// Relative closeness, or absolute at `scale` x tol for values that are zero up to R's round-off
// (a difference of two equal marginal means is 1e-15 in R and exactly 0 here).
void expect_close(double actual, double want, double scale, const std::string& what) {
  EXPECT_NEAR(actual, want, tol * std::max(std::abs(want), scale)) << what;
}

struct Case {
  FactorialData data;
  FactorialAnova anova;
  nlohmann::json want;
};

Case load(const std::string& name) {
  const nlohmann::json want = reference_json("factorial/" + name + ".expected.json");
  const CsvFile csv = read_csv(reference_path("factorial/" + name + ".csv"));
  FactorialDesign design;
  design.subject = want["design"]["subject"];
  for (const auto& w : want["design"]["within"])
    design.within.push_back(w);
  for (const auto& b : want["design"]["between"])
    design.between.push_back(b);
  FactorialOptions options;
  if (want["design"]["aggregate"] == "mean")
    options.aggregate = Aggregate::mean;
  FactorialData data = factorial_data(csv, design, want["design"]["measure"], options);
  FactorialAnova anova = factorial_anova(data, 0.05, SphericityCorrection::automatic);
  return {std::move(data), std::move(anova), want};
}

const FactorialEffect& effect_named(const FactorialAnova& a, const std::string& name) {
  for (const auto& e : a.effects)
    if (e.name == name)
      return e;
  throw std::runtime_error("no effect " + name);
}

void expect_anova_equal(const Case& c, const std::string& name) {
  ASSERT_EQ(c.anova.effects.size(), c.want["anova"].size()) << name;
  for (std::size_t i = 0; i < c.anova.effects.size(); ++i) {
    const auto& want = c.want["anova"][i];
    const FactorialEffect& e = c.anova.effects[i];
    const std::string what = name + " " + want["effect"].get<std::string>();
    EXPECT_EQ(e.name, want["effect"].get<std::string>()) << name << ": afex's effect order";
    expect_rel(e.test.df1, want["df1"], tol, what + " df1");
    expect_rel(e.test.df2, want["df2"], tol, what + " df2");
    expect_rel(e.test.F, want["F"], tol, what + " F");
    expect_rel(e.test.p, want["p"], tol, what + " p");
    expect_rel(e.test.ges, want["ges"], tol, what + " ges");
    expect_rel(e.test.pes, want["pes"], tol, what + " pes");
    expect_rel(e.test.ss_effect, want["ss"], tol, what + " SS");
    expect_rel(e.test.ss_error, want["ss_error"], tol, what + " error SS");
    if (want.contains("mauchly_W")) {
      ASSERT_TRUE(e.test.mauchly_W.has_value()) << what;
      expect_rel(*e.test.mauchly_W, want["mauchly_W"], tol, what + " Mauchly W");
      expect_rel(*e.test.mauchly_p, want["mauchly_p"], tol, what + " Mauchly p");
      expect_rel(e.test.gg_epsilon, want["gg_epsilon"], tol, what + " GG epsilon");
      expect_rel(e.test.hf_epsilon, want["hf_epsilon"], tol, what + " HF epsilon");
      for (const char* k : {"gg", "hf"}) {
        const CorrectedDf& got = std::string(k) == "gg" ? e.test.gg : e.test.hf;
        expect_rel(got.df1, want[k]["df1"], tol, what + " " + k + " df1");
        expect_rel(got.df2, want[k]["df2"], tol, what + " " + k + " df2");
        expect_rel(got.p, want[k]["p"], tol, what + " " + k + " p");
      }
    } else {
      EXPECT_FALSE(e.test.mauchly_W.has_value()) << what << ": one contrast, no Mauchly test";
      EXPECT_EQ(e.test.gg_epsilon, 1) << what;
    }
  }
}

// "a:b" and "b:a" name one term (emmeans orders the factors by afex's wide columns).
bool same_factors(const std::string& x, const std::string& y) {
  auto parts = [](const std::string& t) {
    std::vector<std::string> p;
    std::size_t start = 0, colon;
    while ((colon = t.find(':', start)) != std::string::npos) {
      p.push_back(t.substr(start, colon - start));
      start = colon + 1;
    }
    p.push_back(t.substr(start));
    std::sort(p.begin(), p.end());
    return p;
  };
  return parts(x) == parts(y);
}

void expect_follow_ups_equal(const Case& c, const std::string& name) {
  for (const auto& e : c.anova.effects) {
    const MarginalMeans m = marginal_means(c.data, c.anova, e, 0.95);
    const auto& want_means = c.want["emmeans"][e.name];
    ASSERT_EQ(m.means.size(), want_means.size()) << name << " " << e.name;
    for (std::size_t i = 0; i < m.means.size(); ++i) {
      const auto& w = want_means[i];
      const std::string what = name + " emmean " + e.name + " #" + std::to_string(i);
      // jsonlite writes a one-element list as a plain string.
      const auto levels = w["levels"].is_string()
                              ? std::vector<std::string>{w["levels"].get<std::string>()}
                              : w["levels"].get<std::vector<std::string>>();
      EXPECT_EQ(m.means[i].levels, levels) << what;
      expect_rel(m.means[i].emmean, w["emmean"], tol, what);
      expect_rel(m.means[i].se, w["se"], tol, what + " SE");
      expect_rel(m.means[i].df, w["df"], tol, what + " df");
      expect_rel(m.means[i].lower, w["lower"], tol, what + " lower");
      expect_rel(m.means[i].upper, w["upper"], tol, what + " upper");
    }
    const auto& want_pairs = c.want["pairwise"][e.name];
    ASSERT_EQ(m.pairs.size(), want_pairs.size()) << name << " " << e.name;
    for (std::size_t i = 0; i < m.pairs.size(); ++i) {
      const auto& w = want_pairs[i];
      const std::string what = name + " pair " + w["contrast"].get<std::string>();
      EXPECT_EQ(m.pairs[i].contrast, w["contrast"].get<std::string>()) << what;
      expect_close(m.pairs[i].estimate, w["estimate"], m.pairs[i].se, what);
      expect_rel(m.pairs[i].se, w["se"], tol, what + " SE");
      expect_close(m.pairs[i].t, w["t"], 1, what + " t");
      expect_rel(m.pairs[i].p_holm, w["p_holm"], tol, what + " Holm p");
      expect_close(m.pairs[i].lower, w["lower"], m.pairs[i].se, what + " lower");
      expect_close(m.pairs[i].upper, w["upper"], m.pairs[i].se, what + " upper");
    }
    if (e.between.size() + e.within.size() < 2)
      continue;
    for (const FactorRef& by : effect_factors(e)) {
      const std::string by_name = by.within ? c.data.within[by.index].name : c.data.between[by.index].name;
      const auto& want = c.want["simple_effects"][e.name + "|" + by_name];
      const std::vector<JointTest> got = joint_tests(c.data, c.anova, by);
      ASSERT_EQ(got.size(), want.size()) << name << " joint tests by " << by_name;
      for (const auto& w : want) {
        const std::string what = name + " joint " + w["term"].get<std::string>() + " at " +
                                 by_name + "=" + w["level"].get<std::string>();
        const JointTest* found = nullptr;
        for (const auto& g : got)
          if (same_factors(g.term, w["term"].get<std::string>()) && g.level == w["level"].get<std::string>())
            found = &g;
        ASSERT_NE(found, nullptr) << what;
        expect_rel(found->df1, w["df1"], tol, what + " df1");
        expect_rel(found->df2, w["df2"], tol, what + " df2");
        // emmeans rounds F.ratio to 3 decimals (test.emmGrid: round(F, 3)) but computes its p
        // from the unrounded F: F to the rounding, p to 1e-9.
        EXPECT_NEAR(found->F, w["F"].get<double>(), 0.0005 + 1e-12) << what + " F";
        expect_rel(found->p, w["p"], tol, what + " p");
      }
    }
  }
}

class FactorialReference : public ::testing::TestWithParam<const char*> {};

TEST_P(FactorialReference, AnovaEqualsAfex) {
  const Case c = load(GetParam());
  expect_anova_equal(c, GetParam());
}

TEST_P(FactorialReference, FollowUpsEqualEmmeans) {
  const Case c = load(GetParam());
  try {
    expect_follow_ups_equal(c, GetParam());
  } catch (const std::exception& e) {
    FAIL() << e.what();
  }
}

// 2 within x 0 between; 1 x 1 (the issue's obk.long case); 1 x 2 with unequal groups (type III);
// 2 x 1 with a 2-level within factor; 2 x 1 from 12 960 trials aggregated per cell.
INSTANTIATE_TEST_SUITE_P(Designs, FactorialReference,
                         ::testing::Values("obk_within2", "obk_mixed", "obk_between2", "sk2011",
                                           "fhch2010"));

TEST(FactorialAnova, MixedDesignIsNotThePooledOneFactorAnalysis) {
  // The issue's misreading: pooling treatment away gave phase F = 14.85; afex says 19.29.
  const Case c = load("obk_mixed");
  EXPECT_NEAR(effect_named(c.anova, "phase").test.F, 19.293949759254, 1e-9);
  EXPECT_NEAR(effect_named(c.anova, "treatment:phase").test.p, 0.00257810789313108, 1e-12);
  // Mauchly's chi-square (JASP prints it; car only W and p): -n rho log W with n = 13 error df,
  // p = 2 contrasts, rho = 1 - (2 p^2 + p + 2) / (6 p n) = 1 - 12 / 156, W from car.
  const RmAnova& phase = effect_named(c.anova, "phase").test;
  EXPECT_NEAR(phase.mauchly_chi2, -13 * (1 - 12.0 / 156) * std::log(0.851511891409344), 1e-12);
  EXPECT_EQ(phase.mauchly_df, 2); // p (p + 1) / 2 - 1
}

TEST(FactorialAnova, SphericityInvariantsHold) {
  for (const char* name : {"obk_within2", "obk_between2", "fhch2010", "sk2011"}) {
    const Case c = load(name);
    for (const auto& e : c.anova.effects) {
      const RmAnova& r = e.test;
      EXPECT_GE(r.gg_epsilon, 1.0 / static_cast<double>(e.within_df) - 1e-12) << name << e.name;
      EXPECT_LE(r.gg_epsilon, 1 + 1e-12) << name << e.name;
      EXPECT_LE(r.gg.p, 1.0);
      if (r.F > 1) {
        EXPECT_GE(r.gg.p, r.p - 1e-15) << "with F > 1, fewer df never give a smaller p";
      }
      EXPECT_LE(r.pes, 1.0);
      EXPECT_LE(r.ges, r.pes + 1e-15) << "ges divides by every stratum's error";
    }
  }
}

TEST(FactorialData, RefusesWhatItCannotRead) {
  const std::string head = "id,g,t,v\n";
  auto read = [&](const std::string& body, const FactorialOptions& o = {}) {
    return factorial_data(parse_csv(head + body, "d.csv"), {"id", {"t"}, {"g"}}, "v", o);
  };
  // A subject whose between level changes: restarting ids, and the option that settles it.
  const std::string restart = "1,a,x,1\n1,a,y,2\n2,a,x,3\n2,a,y,5\n1,b,x,4\n1,b,y,4\n2,b,x,2\n2,b,y,7\n";
  try {
    read(restart);
    FAIL();
  } catch (const DataError& e) {
    EXPECT_EQ(std::string(e.what()),
              "d.csv:6: subject '1' has g 'b' here but 'a' on line 2: a subject belongs to one level "
              "of a between factor; ids that restart in each group? --ids-restart reads a subject as "
              "its id within its group (or declare g with --within)");
  }
  FactorialOptions restarting;
  restarting.ids_restart = true;
  const FactorialData d = read(restart, restarting);
  EXPECT_EQ(d.subjects.size(), 4u);
  // An incomplete subject, and dropping it.
  const std::string incomplete = "1,a,x,1\n1,a,y,2\n2,a,x,3\n3,b,x,4\n3,b,y,4\n4,b,x,2\n4,b,y,7\n5,a,x,1\n5,a,y,3\n";
  EXPECT_THROW(read(incomplete), DataError);
  FactorialOptions drop;
  drop.drop_incomplete = true;
  EXPECT_EQ(read(incomplete, drop).subjects.size(), 4u);
  // NA in a factor is a missing row, never a level.
  const FactorialData na = read("1,a,x,1\n1,a,y,2\n2,a,x,3\n2,a,y,5\n3,b,x,4\n3,b,y,4\n4,b,x,2\n4,b,y,7\n5,NA,x,9\n");
  EXPECT_EQ(na.between[0].levels, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(na.notes.front(), "1 row with a missing subject or factor level dropped");
  // An empty between cell: not full factorial.
  EXPECT_THROW(factorial_data(parse_csv("id,g,h,v\n1,a,x,1\n2,a,y,2\n3,b,x,3\n4,b,x,4\n", "e.csv"),
                              {"id", {}, {"g", "h"}}, "v"),
               DataError);  // A declared factor's level order: every level once, by the rule the one factor's --levels
  // follows (check_level_permutation), in the words of a declared factor.
  const std::string complete = "1,a,x,1\n1,a,y,2\n2,a,x,3\n2,a,y,5\n3,b,x,4\n3,b,y,4\n4,b,x,2\n4,b,y,7\n";
  const auto order_error = [&](const std::vector<std::string>& order) {
    FactorialOptions o;
    o.level_order["t"] = order;
    try {
      read(complete, o);
    } catch (const DataError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(order_error({"y", "xx"}), "d.csv: levels of 't': no level 'xx' (did you mean 'x'?); levels are: x, y");
  EXPECT_EQ(order_error({"y"}), "d.csv: levels of 't': expected every level once; missing: x");
  EXPECT_EQ(order_error({"y", "x", "y"}), "d.csv: levels of 't': expected every level once (a level is listed twice)");
  EXPECT_EQ(order_error({"y", "x"}), "accepted");
}

TEST(LevelOrder, APermutationOfTheLevelsReadOrOneLineSayingWhatIsWrong) {
  const std::vector<std::string> levels{"timing", "sensor", "adaptive"};
  const auto message = [&](const std::vector<std::string>& wanted) {
    try {
      check_level_permutation(wanted, levels, "f.csv: --levels", " in column 'model'", " of 'model'");
    } catch (const DataError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message({"adaptive", "timing", "sensor"}), "accepted");
  EXPECT_EQ(message({"timing", "sensr", "adaptive"}),
            "f.csv: --levels: no level 'sensr' in column 'model' (did you mean 'sensor'?); levels are: timing, "
            "sensor, adaptive");
  EXPECT_EQ(message({"timing", "sensor"}), "f.csv: --levels: expected every level of 'model' once; missing: adaptive");
  EXPECT_EQ(message({"timing", "sensor", "adaptive", "timing"}),
            "f.csv: --levels: expected every level of 'model' once (a level is listed twice)");
}

TEST(FactorialData, LevelsSortAsRSorts) {
  EXPECT_EQ(default_level_order({"10", "2", "1"}), (std::vector<std::string>{"1", "2", "10"}));
  EXPECT_EQ(default_level_order({"b", "B", "a", "control"}),
            (std::vector<std::string>{"a", "b", "B", "control"}));
}

TEST(FactorialTerms, InROrder) {
  EXPECT_EQ(factorial_terms(3), (std::vector<std::vector<std::size_t>>{
                                    {0}, {1}, {2}, {0, 1}, {0, 2}, {1, 2}, {0, 1, 2}}));
}

class TwoGroupReference : public ::testing::TestWithParam<const char*> {};

TEST_P(TwoGroupReference, EqualsR) {
  const std::string name = GetParam();
  const nlohmann::json want = reference_json("factorial/" + name + ".expected.json");
  const CsvFile csv = read_csv(reference_path("factorial/" + name + ".csv"));
  LongTableOptions options;
  options.level_order = want["levels"].get<std::vector<std::string>>();
  const LongTable t = long_table(csv, "", "group", "value", options);
  std::vector<double> x, y;
  for (std::size_t i = 0; i < t.size(); ++i)
    (t.level_of[i] == 0 ? x : y).push_back(t.values[i]);
  const TwoGroupTests r = two_group_tests(t.levels[0], x, t.levels[1], y, 0.95);
  for (const char* k : {"student", "welch"}) {
    const TwoSampleT& got = std::string(k) == "student" ? r.student : r.welch;
    expect_rel(got.t, want[k]["t"], tol, name + " " + k + " t");
    expect_rel(got.df, want[k]["df"], tol, name + " " + k + " df");
    expect_rel(got.p, want[k]["p"], tol, name + " " + k + " p");
    expect_rel(got.ci_low, want[k]["ci_low"], tol, name + " " + k + " CI");
    expect_rel(got.ci_high, want[k]["ci_high"], tol, name + " " + k + " CI");
  }
  EXPECT_EQ(r.mann_whitney.method, want["mann_whitney"]["method"].get<std::string>());
  expect_rel(r.mann_whitney.W, want["mann_whitney"]["W"], tol, name + " W");
  expect_rel(r.mann_whitney.p, want["mann_whitney"]["p"], tol, name + " Mann-Whitney p");
  expect_rel(r.cohens_d.estimate, want["cohens_d"]["d"], tol, name + " d");
  // effectsize's limits are an optim() result good to ~1e-7; the uniroot limits to 1e-14 are
  // the exact reference, and hrcsim meets them to 1e-9.
  expect_rel(r.cohens_d.ci_low, want["cohens_d"]["ci_low_exact"], tol, name + " d CI (exact)");
  expect_rel(r.cohens_d.ci_high, want["cohens_d"]["ci_high_exact"], tol, name + " d CI (exact)");
  expect_rel(r.cohens_d.ci_low, want["cohens_d"]["ci_low"], 1e-6, name + " d CI (effectsize)");
  expect_rel(r.cohens_d.ci_high, want["cohens_d"]["ci_high"], 1e-6, name + " d CI (effectsize)");
  expect_rel(r.hedges_g.estimate, want["hedges_g"]["g"], tol, name + " g");
  expect_rel(r.hedges_g.ci_low, want["hedges_g"]["ci_low"], 1e-6, name + " g CI");
  expect_rel(r.hedges_g.ci_high, want["hedges_g"]["ci_high"], 1e-6, name + " g CI");
}

INSTANTIATE_TEST_SUITE_P(Datasets, TwoGroupReference,
                         ::testing::Values("mtcars_am", "usarrests_urban", "airquality_ozone"));

TEST(RankSum, ExactDistributionByHand) {
  // m = n = 2: the 6 arrangements give W = 0, 1, 2, 2, 3, 4.
  EXPECT_DOUBLE_EQ(rank_sum_cdf(0, 2, 2), 1.0 / 6);
  EXPECT_DOUBLE_EQ(rank_sum_cdf(1, 2, 2), 2.0 / 6);
  EXPECT_DOUBLE_EQ(rank_sum_cdf(2, 2, 2), 4.0 / 6);
  EXPECT_DOUBLE_EQ(rank_sum_cdf(3, 2, 2), 5.0 / 6);
  EXPECT_DOUBLE_EQ(rank_sum_cdf(4, 2, 2), 1.0);
  // m = 1, n = 3: uniform on 0..3.
  EXPECT_DOUBLE_EQ(rank_sum_cdf(1, 1, 3), 0.5);
}

} // namespace
} // namespace hrcsim::stats

namespace hrcsim::stats {
namespace {

TEST(PairwiseEffectSizes, ByHandOnTwoSmallGroups) {
  // a: 1, 2, 3 and b: 5, 6, 7 (one value per subject): both sds 1, so MSE = 1 and every d is
  // (6 - 2) / 1 = 4 for b - a.
  const LongTable t = long_table(parse_csv("subject,g,y\ns1,a,1\ns2,a,2\ns3,a,3\ns4,b,5\ns5,b,6\ns6,b,7\n", "t.csv"),
                                 "subject", "g", "y");
  AnalysisOptions options;
  const MeasureAnalysis m = analyze_measure(t, options);
  ASSERT_EQ(m.design, "oneway");
  EXPECT_DOUBLE_EQ(m.tukey.pairs.at(0).d, 4.0);
  EXPECT_DOUBLE_EQ(m.between->games_howell.at(0).d, 4.0);
  ASSERT_TRUE(m.two_group.has_value());
  EXPECT_DOUBLE_EQ(m.two_group->cohens_d.estimate, -4.0); // a - b, as t.test(x, y)
  EXPECT_DOUBLE_EQ(m.two_group->student.t, -4.0 / std::sqrt(2.0 / 3.0));
}

} // namespace
} // namespace hrcsim::stats
