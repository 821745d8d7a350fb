#include "../support/cli.hpp"
#include "../support/scenarios.hpp"

#include <boost/math/distributions/normal.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

using hrcsim::testing::cli;
using hrcsim::testing::fresh_dir;
using hrcsim::testing::source_path;
using hrcsim::testing::write_file;

namespace {
const std::string study = source_path("data/reference/anova/study_80x3.csv");

} // namespace

TEST(AnalyzeCommand, JsonHasTheDocumentedShapeForEveryNumericMeasure) {
  const auto r = cli({"analyze", study, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["measures"].size(), 2u);
  const auto& a = j["measures"]["assembly_time"];
  EXPECT_EQ(a["design"], "block");
  for (const char* key : {"design_reason", "groups", "block_anova", "oneway_anova", "tukey"})
    EXPECT_TRUE(a.contains(key)) << key;
  for (const char* key : {"treatment", "block", "residual"})
    EXPECT_TRUE(a["block_anova"].contains(key)) << key;
  for (const char* key : {"df", "mse", "conf_level", "q_crit", "pairs", "design"})
    EXPECT_TRUE(a["tukey"].contains(key)) << key;
  const auto& pair = a["tukey"]["pairs"][0];
  for (const char* key : {"a", "b", "diff", "lwr", "upr", "q", "p_adj"})
    EXPECT_TRUE(pair.contains(key)) << key;
  EXPECT_EQ(pair["a"], "sensor");
  EXPECT_EQ(pair["b"], "timing");
  EXPECT_EQ(j["measures"]["total_idle"]["design"], "block"); // within-subject data: the default
  EXPECT_TRUE(r.err.empty());
}

TEST(AnalyzeCommand, HumanReportShowsTablesDecisionAndPercentages) {
  const auto r = cli({"analyze", study, "--measure", "total_idle"});
  ASSERT_EQ(r.code, 0) << r.err;
  // total_idle of this synthetic set has negative values: no percentages (NA).
  for (const char* part : {"== total_idle ==", "Descriptives", "Randomized block ANOVA",
                           "Design: every subject has every level",
                           "Tukey HSD on the block model (df=158", "adaptive - sensor",
                           "        NA "})
    EXPECT_NE(r.out.find(part), std::string::npos) << part << "\n" << r.out;
  EXPECT_EQ(r.out.find("assembly_time"), std::string::npos);
  // The one-way model is the wrong model for within-subject data: not printed beside it.
  EXPECT_EQ(r.out.find("One-way ANOVA"), std::string::npos) << r.out;
}

TEST(AnalyzeCommand, OptionsRenameColumnsAndForceDesigns) {
  const std::string dir = fresh_dir("analyze_opts");
  const std::string f = write_file(dir, "d.csv",
                              "person,arm,score\np1,x,1\np1,y,2.5\np2,x,2\np2,y,3\np3,x,1.5\np3,y,3.5\n");
  const auto r = cli({"analyze", f, "--subject", "person", "--treatment", "arm", "--design",
                      "oneway", "--conf", "0.9", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["measures"]["score"]["design"], "oneway");
  EXPECT_EQ(j["measures"]["score"]["tukey"]["conf_level"], 0.9);
}

TEST(AnalyzeCommand, DropIncompleteNamesWhatItDropped) {
  const std::string dir = fresh_dir("analyze_drop");
  const std::string f = write_file(dir, "inc.csv",
                              "subject,model,y\ns1,a,1\ns1,b,2\ns2,a,3\ns2,b,5\ns3,a,2\ns4,a,1\ns4,b,4\n");
  // Inferred from --treatment, a subject under one level beside subjects under several could be
  // a mixed design or restarting ids: refused, even with --drop-incomplete (the trap).
  const auto refused = cli({"analyze", f, "--drop-incomplete", "--json"});
  EXPECT_EQ(refused.code, 2);
  EXPECT_TRUE(refused.out.empty());
  EXPECT_NE(refused.err.find("declare the design: --within model"), std::string::npos) << refused.err;
  // Declared within subjects, the incomplete subject is dropped and named.
  const auto r = cli({"analyze", f, "--within", "model", "--drop-incomplete", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["measures"]["y"]["notes"][0], "dropped 1 subject(s) missing a within cell: s3; 3 of 4 subjects remain");
  EXPECT_EQ(j["measures"]["y"]["groups"][0]["n"], 3);
}

TEST(AnalyzeCommand, WithinSubjectDataGetTheRepeatedMeasuresReportAndItsJson) {
  const std::string ref = std::string(HRCSIM_SOURCE_DIR) + "/data/reference/within/";
  auto r = cli({"analyze", ref + "co2_uptake.csv", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out)["measures"]["value"];
  EXPECT_EQ(j["rm_anova"]["correction"], "gg");
  for (const char* key : {"F", "df1", "df2", "p", "ss_effect", "ss_error", "ges", "pes", "mauchly_W",
                          "mauchly_p", "gg_epsilon", "hf_epsilon", "lb_epsilon", "gg", "hf",
                          "correction_reason"})
    EXPECT_TRUE(j["rm_anova"].contains(key)) << key;
  EXPECT_EQ(j["pairwise"].size(), 6u);
  EXPECT_EQ(j["pairwise"][0]["a"], j["tukey"]["pairs"][0]["a"]); // same pair naming as Tukey
  EXPECT_TRUE(j.contains("friedman"));
  EXPECT_TRUE(j.contains("residual_normality"));
  EXPECT_FALSE(j.contains("welch")); // the block model was used: no between-subject block
  // Two levels: no Mauchly test, and its fields are absent rather than null.
  r = cli({"analyze", ref + "sleep.csv", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out)["measures"]["value"];
  EXPECT_FALSE(j["rm_anova"].contains("mauchly_W"));
  EXPECT_EQ(j["rm_anova"]["gg_epsilon"], 1.0);
  // The text report states the correction and why.
  r = cli({"analyze", ref + "co2_uptake.csv"});
  EXPECT_NE(r.out.find("-> sphericity violated (Mauchly W=0.0505, p<0.001): Greenhouse-Geisser "
                       "correction used, epsilon=0.425"),
            std::string::npos)
      << r.out;
  r = cli({"analyze", ref + "co2_uptake.csv", "--correction", "none", "--json"});
  EXPECT_EQ(nlohmann::json::parse(r.out)["measures"]["value"]["rm_anova"]["correction"], "none");
}

TEST(AnalyzeCommand, JsonRecordsTheVersionAndSourceCommit) {
  const auto r = cli({"analyze", std::string(HRCSIM_SOURCE_DIR) + "/data/reference/within/sleep.csv",
                      "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out)["hrcsim"];
  EXPECT_EQ(j["version"], "0.1.0");
  // A 12-hex-digit commit (with "+modified" for an edited tree), or "unknown" outside git.
  const std::string commit = j["commit"];
  EXPECT_TRUE(commit == "unknown" ||
              (commit.size() >= 12 && commit.substr(0, 12).find_first_not_of("0123456789abcdef") ==
                                          std::string::npos))
      << commit;
}

TEST(AnalyzeCommand, BetweenSubjectDataGetWelchLeveneGamesHowellAndKruskal) {
  const auto r = cli({"analyze", std::string(HRCSIM_SOURCE_DIR) + "/data/reference/between/plantgrowth.csv",
                      "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out)["measures"]["value"];
  for (const char* key : {"welch", "levene", "games_howell", "kruskal", "effect", "residual_normality"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_FALSE(j.contains("rm_anova"));
  EXPECT_EQ(j["games_howell"].size(), 3u);
}

TEST(AnalyzeCommand, ConstantDataSayWhichTestsAreUndefinedAndRunTheRest) {
  const std::string dir = fresh_dir("analyze_constant");
  const std::string f = write_file(dir, "flat.csv", "subject,model,y\ns1,a,2\ns1,b,2\ns2,a,2\ns2,b,2\ns3,a,2\ns3,b,2\n");
  // Named, a constant measure is analysed and every test that needs variation says so.
  const auto r = cli({"analyze", f, "--design", "block", "--measure", "y"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("undefined: no variation within subjects"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no variation"), std::string::npos) << r.out;
  // By default it is not a measure to analyse, and the error says why.
  const auto d = cli({"analyze", f});
  EXPECT_EQ(d.code, 2);
  EXPECT_NE(d.err.find("'y' skipped: no variation (every value is 2)"), std::string::npos) << d.err;
  EXPECT_NE(r.out.find("Shapiro-Wilk not run: the model leaves no residual variation"), std::string::npos)
      << r.out;
}

TEST(SrangeCommand, CdfQuantileAndJson) {
  auto r = cli({"srange", "--q", "3.5", "--k", "3", "--df", "10", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["cdf"].get<double>(), 0.92289668916, 1e-10); // R: ptukey(3.5, 3, 10)
  EXPECT_NEAR(j["cdf"].get<double>() + j["sf"].get<double>(), 1.0, 1e-15);
  r = cli({"srange", "--p", "0.95", "--k", "2", "--df", "inf", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  // Two means, known variance: Q = sqrt 2 |Z|, so q_0.95 = sqrt 2 z_0.975.
  const double expected = std::sqrt(2.0) * boost::math::quantile(boost::math::normal(), 0.975);
  EXPECT_NEAR(j["quantile"].get<double>() / expected, 1.0, 1e-12);
  EXPECT_EQ(j["df"], "inf");
}

TEST(SrangeCommand, BadInput) {
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"srange", "--k", "3", "--df", "10"},
           {"srange", "--q", "3", "--k", "1", "--df", "10"},
           {"srange", "--q", "3", "--k", "3", "--df", "-1"},
           {"srange", "--q", "3", "--k", "3", "--df", "ten"},
           {"srange", "--p", "1.2", "--k", "3", "--df", "10"},
           {"srange", "--q", "3", "--k", "3"},
           {"srange", "--q", "3", "--k", "2.5", "--df", "10"}}) {
    const auto r = cli(args);
    EXPECT_EQ(r.code, 2) << args.back();
    EXPECT_FALSE(r.err.empty());
    EXPECT_TRUE(r.out.empty());
  }
  EXPECT_NE(cli({"srange", "--q", "3", "--k", "2.5", "--df", "10"}).err.find(
                "--k: expected a whole number >= 2, got 2.5"),
            std::string::npos);
}

TEST(Cli, VersionPrintsTheVersionAndTheSourceCommit) {
  const auto r = cli({"--version"});
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out.rfind("hrcsim 0.1.0 (source commit ", 0), 0u) << r.out;
}

TEST(Cli, ReplicateWarnsWhenASmallSeedLooksLikeSeeds) {
  const auto r = cli(hrcsim::testing::replicate_args({"--seed", "50", "--subjects", "4"}));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: --seed 50 sets the study's random seed and runs one study; for "
                       "50 studies use --seeds 50"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(cli(hrcsim::testing::replicate_args({"--seed", "20161", "--subjects", "4"})).err.find("warning"),
            std::string::npos);
}
