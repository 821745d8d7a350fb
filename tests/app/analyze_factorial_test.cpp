// `analyze` with declared factors, end to end through the command line: the JSON equals afex and
// emmeans (data/reference/factorial), the tables are tidy, and what the issue found misread is
// read right: NA levels, numeric levels, R's write.table header, two groups.
#include "../support/cli.hpp"
#include "../support/reference.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

using hrcsim::testing::analyze_json;
using hrcsim::testing::cli;
using hrcsim::testing::expect_rel;
using hrcsim::testing::fresh_dir;
using hrcsim::testing::reference_json;
using hrcsim::testing::reference_path;
using hrcsim::testing::slurp;
using hrcsim::testing::write_file;

namespace {


TEST(AnalyzeFactorial, MixedDesignJsonEqualsAfexAndEmmeans) {
  const auto want = reference_json("factorial/obk_mixed.expected.json");
  const auto j = analyze_json({reference_path("factorial/obk_mixed.csv"), "--subject", "id",
                               "--within", "phase", "--between", "treatment", "--aggregate", "mean",
                               "--measure", "value"});
  EXPECT_EQ(j["within"], nlohmann::json::array({"phase"}));
  const auto& m = j["measures"]["value"];
  EXPECT_EQ(m["design"], "factorial");
  ASSERT_EQ(m["anova"].size(), want["anova"].size());
  for (std::size_t i = 0; i < want["anova"].size(); ++i) {
    const auto& got = m["anova"][i];
    const auto& w = want["anova"][i];
    EXPECT_EQ(got["effect"], w["effect"]);
    for (const char* k : {"df1", "df2", "F", "p", "ges", "pes"})
      expect_rel(got[k].get<double>(), w[k].get<double>(), 1e-9, w["effect"].get<std::string>() + " " + k);
    if (w.contains("mauchly_W")) {
      expect_rel(got["mauchly_W"].get<double>(), w["mauchly_W"].get<double>(), 1e-9, "W");
      expect_rel(got["gg"]["p"].get<double>(), w["gg"]["p"].get<double>(), 1e-9, "GG p");
      EXPECT_EQ(got["correction"], "none"); // Mauchly p = 0.38: sphericity not rejected
    }
  }
  // phase and the interaction are significant: their marginal means and pairs are reported.
  ASSERT_TRUE(m["emmeans"].contains("phase"));
  EXPECT_FALSE(m["emmeans"].contains("treatment")); // p = 0.090
  for (std::size_t i = 0; i < 3; ++i) {
    expect_rel(m["emmeans"]["phase"][i]["emmean"].get<double>(),
               want["emmeans"]["phase"][i]["emmean"].get<double>(), 1e-9, "emmean");
    expect_rel(m["pairwise"]["phase"][i]["p_holm"].get<double>(),
               want["pairwise"]["phase"][i]["p_holm"].get<double>(), 1e-9, "Holm p");
  }
  EXPECT_EQ(m["simple_effects"].size(), 6u); // phase at each treatment, treatment at each phase
  EXPECT_EQ(m["groups"].size(), 9u);
  EXPECT_EQ(m["groups"][0]["levels"], (nlohmann::json{{"phase", "fup"}, {"treatment", "A"}}));
}

TEST(AnalyzeFactorial, TextReportLaysOutTheCorrectionsAsJasp) {
  const auto r = cli({"analyze", reference_path("factorial/obk_within2.csv"), "--subject", "id",
                      "--within", "phase,hour", "--measure", "value"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* part : {"within: phase, hour; between: none", "Greenhouse-Geisser", "Huynh-Feldt",
                           "Mauchly's test of sphericity", "phase:hour", "Test read per effect",
                           "Marginal means of hour"})
    EXPECT_NE(r.out.find(part), std::string::npos) << part << "\n" << r.out;
  EXPECT_EQ(r.out.find("One-way ANOVA"), std::string::npos);
  EXPECT_EQ(r.out.find("Simple effects"), std::string::npos) << "phase:hour p = 0.22: none";
}

TEST(AnalyzeFactorial, TwoIndependentGroupsGetTheTwoGroupTests) {
  const auto want = reference_json("factorial/mtcars_am.expected.json");
  const auto j = analyze_json({reference_path("factorial/mtcars_am.csv"), "--between", "group"});
  const auto& t = j["measures"]["value"]["two_group"];
  expect_rel(t["student"]["t"].get<double>(), want["student"]["t"].get<double>(), 1e-9, "t");
  expect_rel(t["welch"]["df"].get<double>(), want["welch"]["df"].get<double>(), 1e-9, "Welch df");
  expect_rel(t["mann_whitney"]["p"].get<double>(), want["mann_whitney"]["p"].get<double>(), 1e-9, "W p");
  EXPECT_EQ(t["mann_whitney"]["method"], "normal");
  expect_rel(t["cohens_d"]["d"].get<double>(), want["cohens_d"]["d"].get<double>(), 1e-9, "d");
  // The same file through the one-factor shorthand: each row its own subject.
  const auto one = analyze_json({reference_path("factorial/mtcars_am.csv"), "--treatment", "group"});
  expect_rel(one["measures"]["value"]["two_group"]["hedges_g"]["g"].get<double>(),
             want["hedges_g"]["g"].get<double>(), 1e-9, "g");
}

TEST(AnalyzeFactorial, NaLevelsAreMissingRowsNeverALevel) {
  // PlantGrowth with two rows whose group is NA and one with an empty group: R drops them.
  const std::string dir = fresh_dir("factorial_na");
  std::string text = slurp(reference_path("between/plantgrowth.csv"));
  text += "x1,NA,9.5\nx2,NA,1.0\nx3,,7\n";
  const std::string f = write_file(dir, "na.csv", text);
  const auto with_na = analyze_json({f, "--between", "model"});
  const auto plain = analyze_json({reference_path("between/plantgrowth.csv"), "--between", "model"});
  EXPECT_EQ(with_na["measures"]["value"]["anova"], plain["measures"]["value"]["anova"]);
  EXPECT_EQ(with_na["measures"]["value"]["notes"][0], "3 rows with a missing subject or factor level dropped");
  // The one-factor path drops them too: 3 levels, not 4.
  const auto one = analyze_json({f, "--treatment", "model"});
  EXPECT_EQ(one["measures"]["value"]["groups"].size(), 3u);
}

TEST(AnalyzeFactorial, LevelsKeepTheirTextAndSortAsR) {
  const std::string dir = fresh_dir("factorial_levels");
  const std::string f = write_file(dir, "d.csv",
                              "subject,dose,y\ns1,10,5\ns1,2,3\ns1,1,2\ns2,10,6\ns2,2,3.5\ns2,1,1\n"
                              "s3,10,7\ns3,2,4\ns3,1,2.5\n");
  const auto j = analyze_json({f, "--within", "dose"});
  const auto& g = j["measures"]["y"]["groups"];
  EXPECT_EQ(g[0]["levels"]["dose"], "1");
  EXPECT_EQ(g[1]["levels"]["dose"], "2");
  EXPECT_EQ(g[2]["levels"]["dose"], "10");
  const auto ordered = analyze_json({f, "--within", "dose", "--levels", "dose=10,2,1"});
  EXPECT_EQ(ordered["measures"]["y"]["groups"][0]["levels"]["dose"], "10");
}

TEST(AnalyzeFactorial, RestartingIdsReadWithIdsRestart) {
  // Two groups of three subjects, ids P1..P3 in each: six subjects with --ids-restart.
  const std::string dir = fresh_dir("factorial_restart");
  const std::string f = write_file(dir, "d.csv",
                              "id,group,y\nP1,a,1\nP2,a,2\nP3,a,4\nP1,b,3\nP2,b,5\nP3,b,7\n");
  // As --treatment the file reads as a complete within design; declared between, the ids clash.
  const auto clash = cli({"analyze", f, "--subject", "id", "--between", "group", "--json"});
  EXPECT_EQ(clash.code, 2);
  EXPECT_NE(clash.err.find("--ids-restart"), std::string::npos) << clash.err;
  const auto j = analyze_json({f, "--subject", "id", "--between", "group", "--ids-restart"});
  EXPECT_EQ(j["measures"]["y"]["anova"][0]["df2"], 4); // 6 subjects - 2 groups
}

TEST(AnalyzeFactorial, RWriteTableHeaderIsReadAsRReadsIt) {
  const auto j = analyze_json({std::string(HRCSIM_SOURCE_DIR) + "/tests/data/analyze/r_write_table.csv"});
  EXPECT_EQ(j["notes"][0], "header one field short with quoted names (R's write.table): the first "
                           "column is R's row names");
  EXPECT_TRUE(j["measures"].contains("time"));
}

TEST(AnalyzeFactorial, TablesAreTidyPerFactor) {
  const std::string dir = fresh_dir("factorial_tables");
  const auto r = cli({"analyze", reference_path("factorial/obk_mixed.csv"), "--subject", "id",
                      "--within", "phase", "--between", "treatment", "--aggregate", "mean",
                      "--measure", "value", "--tables", dir});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(dir + "/descriptives.csv").substr(0, 54),
            "measure,treatment,phase,n,mean,sd,se,ci_low,ci_high\nva");
  const std::string anova = slurp(dir + "/anova.csv");
  EXPECT_NE(anova.find("value,phase,gg,1.74141985889"), std::string::npos) << anova;
  EXPECT_NE(slurp(dir + "/simple_effects.csv").find("value,treatment,B,phase,2,13,"), std::string::npos);
}

} // namespace
