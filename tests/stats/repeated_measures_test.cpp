// Within-subject analyses against R (data/reference/within, made by
// scripts/make_reference_within.R with afex / car / rstatix; versions and calls in its README).
#include "stats/error.hpp"
#include "stats/long_table.hpp"
#include "stats/paired_tests.hpp"
#include "stats/repeated_measures.hpp"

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

std::string within_reference(const std::string& name) { return reference_path("within/" + name); }

LongTable within_dataset(const std::string& name) {
  return long_table(read_csv(within_reference(name + ".csv")), "subject", "model", "value");
}

class AgainstR : public ::testing::TestWithParam<const char*> {};

TEST_P(AgainstR, EveryStatisticEqualsRsToOneInABillion) {
  const std::string name = GetParam();
  std::ifstream in(within_reference(name + ".expected.json"));
  ASSERT_TRUE(in) << name;
  const json want = json::parse(in);
  const auto a = within_subject_analysis(within_dataset(name), 0.05, SphericityCorrection::automatic);
  const double tol = 1e-9;
  const json& rm = want["rm_anova"];
  const RmAnova& r = a.rm_anova;
  for (const auto& [key, value] :
       std::vector<std::pair<std::string, double>>{{"F", r.F},
                                                   {"df1", r.df1},
                                                   {"df2", r.df2},
                                                   {"p", r.p},
                                                   {"ss_effect", r.ss_effect},
                                                   {"ss_error", r.ss_error},
                                                   {"ges", r.ges},
                                                   {"pes", r.pes},
                                                   {"lb_epsilon", r.lb_epsilon}})
    expect_rel(value, rm[key].get<double>(), tol, name + " rm_anova." + key);
  EXPECT_EQ(r.mauchly_W.has_value(), rm.contains("mauchly_W")) << name;
  if (rm.contains("mauchly_W")) {
    expect_rel(*r.mauchly_W, rm["mauchly_W"].get<double>(), tol, name + " mauchly_W");
    expect_rel(*r.mauchly_p, rm["mauchly_p"].get<double>(), tol, name + " mauchly_p");
    expect_rel(r.gg_epsilon, rm["gg_epsilon"].get<double>(), tol, name + " gg_epsilon");
    expect_rel(r.hf_epsilon, rm["hf_epsilon"].get<double>(), tol, name + " hf_epsilon");
    for (const auto& [key, c] : {std::pair{"gg", r.gg}, std::pair{"hf", r.hf}}) {
      expect_rel(c.df1, rm[key]["df1"].get<double>(), tol, name + " " + key + ".df1");
      expect_rel(c.df2, rm[key]["df2"].get<double>(), tol, name + " " + key + ".df2");
      expect_rel(c.p, rm[key]["p"].get<double>(), tol, name + " " + key + ".p");
    }
  }
  const json& fr = want["friedman"];
  expect_rel(a.friedman.chi2, fr["chi2"].get<double>(), tol, name + " friedman chi2");
  expect_rel(a.friedman.df, fr["df"].get<double>(), tol, name + " friedman df");
  expect_rel(a.friedman.p, fr["p"].get<double>(), tol, name + " friedman p");
  expect_rel(a.friedman.kendall_w, fr["kendall_w"].get<double>(), tol, name + " kendall W");
  ASSERT_EQ(a.pairwise.size(), want["pairwise"].size()) << name;
  for (std::size_t i = 0; i < a.pairwise.size(); ++i) {
    const auto& p = a.pairwise[i];
    const json& w = want["pairwise"][i];
    const std::string what = name + " " + p.a + " - " + p.b + " ";
    EXPECT_EQ(p.a, w["a"].get<std::string>()) << what;
    EXPECT_EQ(p.b, w["b"].get<std::string>()) << what;
    expect_rel(p.t.mean_diff, w["mean_diff"].get<double>(), tol, what + "mean_diff");
    expect_rel(p.t.t, w["t"].get<double>(), tol, what + "t");
    expect_rel(p.t.df, w["df"].get<double>(), tol, what + "df");
    expect_rel(p.t.p, w["p"].get<double>(), tol, what + "p");
    expect_rel(p.p_holm, w["p_holm"].get<double>(), tol, what + "p_holm");
    expect_rel(p.p_bonferroni, w["p_bonferroni"].get<double>(), tol, what + "p_bonferroni");
    expect_rel(p.t.d_z, w["d_z"].get<double>(), tol, what + "d_z");
    expect_rel(p.wilcoxon.V, w["wilcoxon_V"].get<double>(), tol, what + "V");
    expect_rel(p.wilcoxon.p, w["wilcoxon_p"].get<double>(), tol, what + "wilcoxon p");
    expect_rel(p.wilcoxon_p_holm, w["wilcoxon_p_holm"].get<double>(), tol, what + "wilcoxon holm");
    EXPECT_EQ(p.wilcoxon.method, w["wilcoxon_method"].get<std::string>()) << what;
  }
}

INSTANTIATE_TEST_SUITE_P(Datasets, AgainstR,
                         ::testing::Values("montgomery", "md_12_1_angle", "sleep", "indometh",
                                           "study_assembly", "study_idle", "co2_uptake"));

TEST(WithinSubject, BothWilcoxonPathsAreCoveredByTheReferenceData) {
  // Guards the reference set itself: if a regenerated dataset stopped exercising one path,
  // the R comparison above would silently test less.
  int exact = 0, normal = 0;
  for (const char* name : {"montgomery", "md_12_1_angle", "sleep", "indometh", "study_assembly",
                           "study_idle", "co2_uptake"}) {
    std::ifstream in(within_reference(std::string(name) + ".expected.json"));
    const json want = json::parse(in);
    for (const auto& p : want["pairwise"])
      (p["wilcoxon_method"] == "exact" ? exact : normal)++;
  }
  EXPECT_GT(exact, 0);
  EXPECT_GT(normal, 0);
}

TEST(WithinSubject, TwoLevelsHaveEpsilonOneAndNoMauchlyTest) {
  const auto a = within_subject_analysis(within_dataset("sleep"), 0.05, SphericityCorrection::automatic);
  EXPECT_FALSE(a.rm_anova.mauchly_W.has_value());
  EXPECT_EQ(a.rm_anova.gg_epsilon, 1.0);
  EXPECT_EQ(a.rm_anova.hf_epsilon, 1.0);
  EXPECT_EQ(a.rm_anova.lb_epsilon, 1.0);
  EXPECT_EQ(a.rm_anova.gg.p, a.rm_anova.p);
  EXPECT_EQ(a.rm_anova.correction, "none");
  // With two levels the F test is the square of the paired t test.
  EXPECT_NEAR(a.rm_anova.F, a.pairwise[0].t.t * a.pairwise[0].t.t, 1e-9 * a.rm_anova.F);
}

TEST(WithinSubject, TheAutomaticCorrectionFollowsMauchlyAndGirden) {
  // co2_uptake: Mauchly p = 2.6e-5 and GG epsilon 0.43 < 0.75.
  const auto co2 =
      within_subject_analysis(within_dataset("co2_uptake"), 0.05, SphericityCorrection::automatic);
  EXPECT_EQ(co2.rm_anova.correction, "gg");
  EXPECT_NE(
      co2.rm_anova.correction_reason.find("sphericity violated (Mauchly W=0.0505, p<0.001): "
                                          "Greenhouse-Geisser correction used, epsilon=0.425"),
      std::string::npos)
      << co2.rm_anova.correction_reason;
  EXPECT_EQ(co2.rm_anova.reported_p(), co2.rm_anova.gg.p);
  // md_12_1_angle: Mauchly p = 0.85: no correction, and HF epsilon > 1 stays unclipped.
  const auto md =
      within_subject_analysis(within_dataset("md_12_1_angle"), 0.05, SphericityCorrection::automatic);
  EXPECT_EQ(md.rm_anova.correction, "none");
  EXPECT_GT(md.rm_anova.hf_epsilon, 1.0);
  EXPECT_EQ(md.rm_anova.hf.df1, 2.0);
  // Forced corrections are stated as forced.
  const auto forced =
      within_subject_analysis(within_dataset("md_12_1_angle"), 0.05, SphericityCorrection::huynh_feldt);
  EXPECT_EQ(forced.rm_anova.correction, "hf");
  EXPECT_NE(forced.rm_anova.correction_reason.find("--correction hf"), std::string::npos);
}

TEST(WithinSubject, MissingCellsNameTheSubjectAndLevel) {
  const CsvFile csv =
      parse_csv("subject,model,value\ns1,a,1\ns1,b,2\ns2,a,3\ns2,c,4\ns1,c,5\n", "t.csv");
  const LongTable t = long_table(csv, "subject", "model", "value");
  try {
    within_subject_analysis(t, 0.05, SphericityCorrection::automatic);
    FAIL() << "expected a DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("subject 's2' has no value for level 'b'"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("--drop-incomplete"), std::string::npos);
  }
}

TEST(WithinSubject, ConstantDataLeaveTheUndefinedTestsUndefined) {
  const CsvFile csv = parse_csv("subject,model,value\ns1,a,2\ns1,b,2\ns1,c,2\ns2,a,2\ns2,b,2\n"
                                "s2,c,2\ns3,a,2\ns3,b,2\ns3,c,2\n",
                                "t.csv");
  const auto a = within_subject_analysis(long_table(csv, "subject", "model", "value"), 0.05,
                                         SphericityCorrection::automatic);
  EXPECT_TRUE(std::isnan(a.rm_anova.F));
  EXPECT_TRUE(std::isnan(a.rm_anova.p));
  EXPECT_TRUE(std::isnan(a.friedman.chi2));
  EXPECT_EQ(a.pairwise[0].wilcoxon.method, "none");
  EXPECT_TRUE(std::isnan(a.pairwise[0].t.t));
}

TEST(PairedTests, SignedRankDistributionByHand) {
  // n = 3: the 8 subsets of {1,2,3} have sums 0,1,2,3,3,4,5,6.
  EXPECT_DOUBLE_EQ(signed_rank_cdf(0, 3), 1.0 / 8);
  EXPECT_DOUBLE_EQ(signed_rank_cdf(3, 3), 5.0 / 8);
  EXPECT_DOUBLE_EQ(signed_rank_cdf(6, 3), 1.0);
  EXPECT_DOUBLE_EQ(signed_rank_cdf(-1, 3), 0.0);
}

TEST(PairedTests, HolmAndBonferroniByHand) {
  const std::vector<double> p{0.01, 0.04, 0.03};
  const auto holm = holm_adjust(p);
  // Sorted 0.01, 0.03, 0.04 times 3, 2, 1: 0.03, 0.06, 0.04 -> running max 0.03, 0.06, 0.06.
  EXPECT_DOUBLE_EQ(holm[0], 0.03);
  EXPECT_DOUBLE_EQ(holm[2], 0.06);
  EXPECT_DOUBLE_EQ(holm[1], 0.06);
  const auto bonferroni = bonferroni_adjust({0.01, 0.5});
  EXPECT_DOUBLE_EQ(bonferroni[0], 0.02);
  EXPECT_DOUBLE_EQ(bonferroni[1], 1.0);
  EXPECT_EQ(average_ranks({3, 1, 3, 2}), (std::vector<double>{3.5, 1, 3.5, 2}));
}

TEST(PairedTests, CorrectionNamesAreChecked) {
  EXPECT_EQ(parse_sphericity_correction("gg"), SphericityCorrection::greenhouse_geisser);
  EXPECT_THROW(parse_sphericity_correction("greenhouse"), std::invalid_argument);
}

} // namespace
