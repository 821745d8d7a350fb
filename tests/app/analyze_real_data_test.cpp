// analyze on the shapes real study files come in (tests/data/analyze, see its README): CSV
// dialects, missing values, repeated trials, no subject column, columns that are not measures,
// percentages with a negative baseline, and the within-subject default.
#include "../support/cli.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

using namespace hrcsim::testing;

namespace {

std::string input(const std::string& name) {
  return std::string(HRCSIM_SOURCE_DIR) + "/tests/data/analyze/" + name;
}

bool has_note(const nlohmann::json& notes, const std::string& part) {
  for (const auto& n : notes)
    if (n.get<std::string>().find(part) != std::string::npos)
      return true;
  return false;
}

// The reference layout: s1..s3 x a, b with a = 1.5, 1.75, 1.25 and b = 2.25, 2.5, 2.75.
void expect_reference_means(const nlohmann::json& measure) {
  ASSERT_EQ(measure["groups"].size(), 2u);
  EXPECT_DOUBLE_EQ(measure["groups"][0]["mean"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(measure["groups"][1]["mean"].get<double>(), 2.5);
}

TEST(AnalyzeRealData, SemicolonsWithDecimalCommasAreDetected) {
  const auto j = analyze_json({input("semicolon_decimal_comma.csv")});
  expect_reference_means(j["measures"]["time"]);
  EXPECT_TRUE(has_note(j["notes"], "separator ';' detected from the header"));
  EXPECT_TRUE(has_note(j["notes"], "decimal commas detected"));
  // Forcing the other decimal mark names the fix.
  const auto r =
      cli({"analyze", input("semicolon_decimal_comma.csv"), "--decimal", ".", "--measure", "time"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("semicolon_decimal_comma.csv:2: column 'time': expected a number, got "
                       "'1,5' (a decimal comma? --decimal , reads them)"),
            std::string::npos)
      << r.err;
}

TEST(AnalyzeRealData, TabsAndATitleLine) {
  const auto tab = analyze_json({input("tab.csv")});
  expect_reference_means(tab["measures"]["time"]);
  EXPECT_TRUE(has_note(tab["notes"], "separator tab detected"));
  const auto titled = analyze_json({input("title_line.csv")});
  expect_reference_means(titled["measures"]["time"]);
  EXPECT_TRUE(has_note(titled["notes"], "first line 'Pilot study, March' skipped as a title"));
  // A wrong --sep says which separator it used and how to change it.
  const auto r = cli({"analyze", input("tab.csv"), "--sep", ","});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("the header is a single field: another separator? --sep"), std::string::npos)
      << r.err;
}

TEST(AnalyzeRealData, AWideFileIsRecognisedAndReadWithWide) {
  const auto r = cli({"analyze", input("wide.csv")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("the file looks wide (one column per level: a, b, c)"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("--wide a,b,..."), std::string::npos) << r.err;
  const auto j = analyze_json({input("wide.csv"), "--wide", "a,b,c"});
  const auto& m = j["measures"]["value"];
  ASSERT_EQ(m["groups"].size(), 3u);
  EXPECT_DOUBLE_EQ(m["groups"][2]["mean"].get<double>(), 3.25);
  EXPECT_EQ(m["design"], "block"); // each subject has every level: within-subject
}

TEST(AnalyzeRealData, MissingCellsAreDroppedAndCounted) {
  const auto r = cli({"analyze", input("missing.csv")});
  EXPECT_EQ(r.code, 2); // s1 and s3 now lack a level
  EXPECT_NE(r.err.find("subject 's1' has no value for level 'b'"), std::string::npos) << r.err;
  const auto j = analyze_json({input("missing.csv"), "--drop-incomplete"});
  const auto& notes = j["measures"]["time"]["notes"];
  EXPECT_TRUE(has_note(notes, "2 rows with a missing time dropped"));
  EXPECT_TRUE(
      has_note(notes, "dropped 2 subject(s) missing a treatment: s1, s3; 2 of 4 subjects remain"));
  EXPECT_EQ(j["measures"]["time"]["groups"][0]["n"], 2);
}

TEST(AnalyzeRealData, RepeatedTrialsNeedAggregate) {
  const auto r = cli({"analyze", input("repeated_trials.csv"), "--design", "oneway"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("repeated_trials.csv:3: subject 's1' already has a row for model 'a' "
                       "(line 2): repeated trials? --aggregate mean|median"),
            std::string::npos)
      << r.err;
  const auto mean = analyze_json({input("repeated_trials.csv"), "--aggregate", "mean"});
  // Cell means: a = 1.5, 2.5, 1 -> 5/3; b = 5, 7, 4 -> 16/3.
  EXPECT_NEAR(mean["measures"]["time"]["groups"][0]["mean"].get<double>(), 5.0 / 3, 1e-15);
  EXPECT_NEAR(mean["measures"]["time"]["groups"][1]["mean"].get<double>(), 16.0 / 3, 1e-15);
  EXPECT_TRUE(
      has_note(mean["measures"]["time"]["notes"],
               "repeated trials combined by their mean per subject and level (--aggregate): "
               "12 rows into 6 cells, 6 of them from several rows"));
  const auto median = analyze_json({input("repeated_trials.csv"), "--aggregate", "median"});
  EXPECT_EQ(median["measures"]["time"]["groups"][0]["n"], 3);
}

TEST(AnalyzeRealData, NoSubjectColumnIsABetweenSubjectDesign) {
  const auto j = analyze_json({input("no_subject.csv")});
  EXPECT_TRUE(has_note(j["notes"], "no 'subject' column: each row is its own subject"));
  EXPECT_EQ(j["measures"]["time"]["design"], "oneway");
  EXPECT_TRUE(j["measures"]["time"].contains("welch"));
  // Naming a subject column that is not there stays an error.
  const auto r = cli({"analyze", input("no_subject.csv"), "--subject", "participant"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no column 'participant'"), std::string::npos) << r.err;
}

TEST(AnalyzeRealData, RowNamesAndIdsAreNotMeasures) {
  const auto rows = analyze_json({input("r_row_names.csv")});
  EXPECT_EQ(rows["measures"].size(), 1u);
  EXPECT_TRUE(rows["measures"].contains("time"));
  ASSERT_EQ(rows["skipped"].size(), 1u);
  EXPECT_EQ(rows["skipped"][0]["column"], "");
  const auto ids = analyze_json({input("id_column.csv")});
  ASSERT_EQ(ids["skipped"].size(), 1u);
  EXPECT_EQ(ids["skipped"][0]["column"], "participant_id");
  EXPECT_EQ(ids["skipped"][0]["reason"],
            "integer and constant within each subject: an id, not a measure");
}

TEST(AnalyzeRealData, PercentagesUseTheBaselinesMagnitude) {
  // b has mean -0.85/3, a -0.30/3: a is larger, so its percentage is positive:
  // (-0.1 - -0.2833) / 0.2833 = +64.7 %.
  const auto j = analyze_json({input("negative_baseline.csv")});
  const auto& d = j["measures"]["f_del"]["percent_differences"][0];
  EXPECT_EQ(d["a"], "b");
  EXPECT_EQ(d["b"], "a");
  const double a = -0.30 / 3, b = -0.85 / 3;
  EXPECT_NEAR(d["percent"].get<double>(), (b - a) / std::abs(a) * 100, 1e-12);
  // A measure with both signs has no baseline: no percentage at all.
  const auto mixed = analyze_json({input("mixed_sign.csv")});
  EXPECT_FALSE(mixed["measures"]["f_del"]["percent_differences"][0].contains("percent"));
}

TEST(AnalyzeRealData, LevelsSetThePairOrder) {
  const auto j = analyze_json({input("tab.csv"), "--levels", "b,a"});
  EXPECT_EQ(j["measures"]["time"]["groups"][0]["level"], "b");
  EXPECT_EQ(j["measures"]["time"]["tukey"]["pairs"][0]["a"], "a");
  const auto r = cli({"analyze", input("tab.csv"), "--levels", "b,x"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--levels: no level 'x'"), std::string::npos) << r.err;
}

TEST(AnalyzeRealData, TheDefaultKeepsBlocksWhereThePapersRuleWouldFlipTheConclusion) {
  // R's npk, cell means per block x N: the block term is not significant (p = 0.098), and
  // dropping it turns N's p = 0.0269 (R: aov(yield ~ N + block)) into 0.0653 (aov(yield ~ N)).
  const std::string npk = std::string(HRCSIM_SOURCE_DIR) + "/data/reference/npk_cell_means.csv";
  const auto def = analyze_json({npk});
  const auto& m = def["measures"]["yield"];
  EXPECT_EQ(m["design"], "block");
  EXPECT_NEAR(m["block_anova"]["treatment"]["p"].get<double>() / 0.026870771717553931, 1, 1e-9);
  const auto paper = analyze_json({npk, "--design", "paper"});
  EXPECT_EQ(paper["measures"]["yield"]["design"], "oneway");
  EXPECT_NEAR(paper["measures"]["yield"]["oneway_anova"]["treatment"]["p"].get<double>() /
                  0.065302285000499366,
              1, 1e-9);
}

TEST(AnalyzeRealData, HrcsimsOwnCyclesCsvWithAggregate) {
  // cycles.csv has five rows per subject x model and columns only the adaptive model fills (NA
  // elsewhere): with --aggregate it is analysable as it is.
  const std::string dir = fresh_dir("analyze_cycles");
  ASSERT_EQ(cli({"run", "--subjects", "4", "--out", dir + "/r.csv", "--cycles-out", dir + "/c.csv"}).code, 0);
  const auto j = analyze_json({dir + "/c.csv", "--aggregate", "mean"});
  EXPECT_TRUE(j["measures"].contains("human_wait"));
  bool skipped_prediction = false;
  for (const auto& k : j["skipped"])
    skipped_prediction = skipped_prediction ||
                         (k["column"] == "predicted_end" &&
                          k["reason"] == "values for one level only (adaptive): nothing to compare");
  EXPECT_TRUE(skipped_prediction) << j["skipped"].dump();
}

TEST(AnalyzeRealData, TablesAreTidyCsvsForAPaper) {
  const std::string dir = fresh_dir("analyze_tables") + "/tables";
  const auto r =
      cli({"analyze", std::string(HRCSIM_SOURCE_DIR) + "/data/reference/within/co2_uptake.csv",
           "--tables", dir});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto read = [&](const std::string& name) {
    std::ifstream in(dir + "/" + name);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string d = read("descriptives.csv");
  EXPECT_EQ(d.substr(0, d.find('\n')), "measure,level,n,mean,sd,se,ci_low,ci_high");
  EXPECT_EQ(std::count(d.begin(), d.end(), '\n'), 5); // header + 4 levels
  const std::string a = read("anova.csv");
  EXPECT_NE(a.find("value,repeated_measures_gg,model,"), std::string::npos) << a;
  EXPECT_NE(a.find("value,block,subject,11,33,"), std::string::npos) << a;
  const std::string p = read("pairwise.csv");
  EXPECT_EQ(p.substr(0, p.find('\n')),
            "measure,test,a,b,estimate,lwr,upr,statistic,df,p,p_adj,significant");
  EXPECT_NE(p.find("value,paired_t,c95,c175,-10.025,NA,NA,"), std::string::npos) << p;
  EXPECT_NE(p.find(",TRUE\n"), std::string::npos);
  EXPECT_NE(p.find(",FALSE\n"), std::string::npos); // c1000 - c350 under Tukey: p = 0.35
  // An unusable directory is one line and exit 2, and nothing half-written.
  const std::string file = fresh_dir("analyze_tables_file") + "/a_file";
  std::ofstream(file) << "x";
  const auto bad =
      cli({"analyze", std::string(HRCSIM_SOURCE_DIR) + "/data/reference/within/sleep.csv",
           "--tables", file});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("--tables " + file + ": cannot create the directory"), std::string::npos)
      << bad.err;
}

} // namespace
