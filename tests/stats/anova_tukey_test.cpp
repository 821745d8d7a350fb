// ANOVA and Tukey HSD against R's aov() and TukeyHSD() (data/reference/anova, made by
// scripts/make_reference.R; R version and calls in its README).
#include "stats/analysis.hpp"
#include "stats/error.hpp"
#include "stats/anova.hpp"
#include "stats/descriptive.hpp"
#include "stats/long_table.hpp"
#include "stats/studentized_range.hpp"
#include "stats/tukey_hsd.hpp"
#include "../support/reference.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

using namespace hrcsim::stats;
using hrcsim::testing::expect_rel;
using hrcsim::testing::reference_json;
using hrcsim::testing::reference_path;
using nlohmann::json;

namespace {

std::string anova_reference(const std::string& name) { return reference_path("anova/" + name); }

json anova_expected(const std::string& name) { return reference_json("anova/" + name); }

void expect_row(const AnovaRow& row, const json& r, bool effect, const std::string& what) {
  EXPECT_EQ(row.df, r["df"].get<double>()) << what;
  expect_rel(row.ss, r["ss"], 1e-9, what + " SS");
  expect_rel(row.ms, r["ms"], 1e-9, what + " MS");
  if (effect) {
    expect_rel(row.F, r["F"], 1e-9, what + " F");
    // R's pf is exact to ~1e-14 relative; tiny p-values compared relatively as well.
    expect_rel(row.p, r["p"], 1e-8, what + " p");
  }
}

void expect_tukey(const TukeyResult& t, const json& r, std::size_t k, const std::string& what) {
  EXPECT_EQ(t.df, r["df"].get<double>());
  expect_rel(t.mse, r["mse"], 1e-9, what + " mse");
  // The exact critical value, checked through its defining property.
  EXPECT_NEAR(cdf(StudentizedRange(static_cast<double>(k), t.df), t.q_crit), 0.95, 1e-12);
  ASSERT_EQ(t.pairs.size(), r["pairs"].size());
  for (std::size_t i = 0; i < t.pairs.size(); ++i) {
    const TukeyPair& p = t.pairs[i];
    const json& e = r["pairs"][i];
    const std::string at = what + " " + p.a + "-" + p.b;
    EXPECT_EQ(p.a, e["a"].get<std::string>());
    EXPECT_EQ(p.b, e["b"].get<std::string>());
    expect_rel(p.diff, e["diff"], 1e-9, at + " diff");
    expect_rel(p.q, e["q"], 1e-9, at + " q");
    // R's ptukey(lower.tail = FALSE) is 1 - cdf: good to ~1e-9 absolute, so compare
    // relatively only where that leaves 6 digits, and absolutely below.
    const double rp = e["p_adj"];
    if (rp > 1e-3)
      expect_rel(p.p_adj, rp, 1e-6, at + " p");
    else
      EXPECT_NEAR(p.p_adj, rp, 1e-9) << at << " p";
    // R's intervals use qtukey, accurate to ~1e-4 (its eps); ours use the exact quantile.
    const double half = e["upr"].get<double>() - e["diff"].get<double>();
    EXPECT_NEAR((p.upr - p.diff) / half, 1.0, 2e-4) << at << " interval";
    EXPECT_NEAR(p.upr - p.diff, t.q_crit * p.se, 1e-12 * std::abs(p.upr - p.diff));
    EXPECT_NEAR(p.diff - p.lwr, p.upr - p.diff, 1e-12 * std::abs(p.upr - p.diff));
  }
}

LongTable load(const std::string& file, const std::string& measure) {
  return long_table(read_csv(anova_reference(file)), "subject", "model", measure);
}

void check_case(const std::string& file, const std::string& measure, bool block) {
  const json r = anova_expected(file.substr(0, file.size() - 4) + "_" + measure + ".expected.json");
  const LongTable t = load(file, measure);
  const auto groups = summarize_groups(t);
  ASSERT_EQ(groups.size(), r["groups"].size());
  for (std::size_t i = 0; i < groups.size(); ++i) {
    EXPECT_EQ(groups[i].level, r["groups"][i]["level"].get<std::string>());
    EXPECT_EQ(groups[i].n, r["groups"][i]["n"].get<std::size_t>());
    expect_rel(groups[i].mean, r["groups"][i]["mean"], 1e-12, "mean");
    expect_rel(groups[i].sd, r["groups"][i]["sd"], 1e-10, "sd");
  }
  const AnovaTable one = one_way_anova(t);
  expect_row(one.treatment(), r["oneway_anova"]["model"], true, file + " oneway model");
  expect_row(one.residual(), r["oneway_anova"]["residual"], false, file + " oneway residual");
  expect_tukey(tukey_hsd(groups, one.residual().ms, one.residual().df, 0.95, "oneway"),
               r["oneway_tukey"], groups.size(), file + " oneway tukey");
  if (!block)
    return;
  const AnovaTable two = randomized_block_anova(t);
  expect_row(two.treatment(), r["block_anova"]["model"], true, file + " block model");
  expect_row(*two.block(), r["block_anova"]["subject"], true, file + " block subject");
  expect_row(two.residual(), r["block_anova"]["residual"], false, file + " block residual");
  expect_tukey(tukey_hsd(groups, two.residual().ms, two.residual().df, 0.95, "block"),
               r["block_tukey"], groups.size(), file + " block tukey");
}

} // namespace

TEST(AnovaVsR, TextbookRandomizedBlock) { check_case("textbook_block.csv", "value", true); }
TEST(AnovaVsR, EightySubjectsByThreeModelsAssembly) {
  check_case("study_80x3.csv", "assembly_time", true);
}
TEST(AnovaVsR, EightySubjectsByThreeModelsIdle) { check_case("study_80x3.csv", "total_idle", true); }
TEST(AnovaVsR, UnbalancedOneWay) { check_case("chickwts_oneway.csv", "value", false); }
TEST(AnovaVsR, TwoGroupsOnly) { check_case("two_groups.csv", "value", false); }
TEST(AnovaVsR, ZeroWithinGroupVariance) { check_case("zero_variance.csv", "value", false); }

TEST(Procedure, KeepsASignificantBlockAndDropsAnInsignificantOne) {
  AnalysisOptions options;
  options.design = DesignChoice::paper;
  const MeasureAnalysis kept = analyze_measure(load("study_80x3.csv", "assembly_time"), options);
  EXPECT_EQ(kept.design, "block");
  EXPECT_EQ(kept.design_reason.rfind("paper's procedure: block term kept: F(79,158)=", 0), 0u)
      << kept.design_reason;
  EXPECT_EQ(kept.tukey.df, 158.0);
  const MeasureAnalysis dropped = analyze_measure(load("study_80x3.csv", "total_idle"), options);
  EXPECT_EQ(dropped.design, "oneway");
  EXPECT_EQ(dropped.design_reason,
            "paper's procedure: block term dropped: F(79,158)=0.814, p=0.845, not below alpha = "
            "0.05; one-way ANOVA used");
  EXPECT_EQ(dropped.tukey.df, 237.0);
  ASSERT_TRUE(dropped.block_anova.has_value());
}

TEST(Procedure, TheDefaultKeepsWithinSubjectStructureWhateverTheBlockTestSays) {
  // total_idle's block term is far from significant (p = 0.845); the default still uses the
  // block model, as R's aov(y ~ model + subject) would: the paper's rule is --design paper.
  const MeasureAnalysis a = analyze_measure(load("study_80x3.csv", "total_idle"), {});
  EXPECT_EQ(a.design, "block");
  EXPECT_EQ(a.tukey.df, 158.0);
  EXPECT_NE(a.design_reason.find("every subject has every level"), std::string::npos);
  EXPECT_NE(a.design_reason.find("p=0.845"), std::string::npos);
}

TEST(Procedure, ForcedDesignsAndPercentDifferences) {
  AnalysisOptions options;
  options.design = DesignChoice::oneway;
  const MeasureAnalysis a = analyze_measure(load("study_80x3.csv", "assembly_time"), options);
  EXPECT_EQ(a.design, "oneway");
  EXPECT_EQ(a.design_reason, "one-way ANOVA forced (--design oneway)");
  ASSERT_EQ(a.percent_differences.size(), 3u);
  const auto& g = a.groups;
  EXPECT_DOUBLE_EQ(a.percent_differences[0].percent, (g[1].mean - g[0].mean) / g[0].mean * 100);
  options.design = DesignChoice::block;
  EXPECT_THROW(analyze_measure(load("chickwts_oneway.csv", "value"), options), DataError);
}

TEST(Procedure, BetweenSubjectsDataFallsBackToOneWayWithTheReason) {
  const MeasureAnalysis a = analyze_measure(load("chickwts_oneway.csv", "value"), {});
  EXPECT_EQ(a.design, "oneway");
  EXPECT_FALSE(a.block_anova.has_value());
  EXPECT_EQ(a.design_reason,
            "each subject has one observation: between-subject one-way ANOVA");
}

TEST(Procedure, IncompleteSubjectsAreNamedOrDropped) {
  CsvFile csv = read_csv(anova_reference("textbook_block.csv"));
  // Remove batch3's p8900 row: batch3 now lacks a treatment.
  for (std::size_t r = 0; r < csv.rows.size(); ++r)
    if (csv.rows[r][0] == "batch3" && csv.rows[r][1] == "p8900") {
      csv.rows.erase_row(r);
      csv.lines.erase(csv.lines.begin() + static_cast<long>(r));
      break;
    }
  const LongTable t = long_table(csv, "subject", "model", "value");
  try {
    analyze_measure(t, {});
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("subjects missing a treatment: batch3"), std::string::npos)
        << e.what();
  }
  AnalysisOptions drop;
  drop.drop_incomplete = true;
  const MeasureAnalysis a = analyze_measure(t, drop);
  ASSERT_EQ(a.notes.size(), 1u);
  EXPECT_EQ(a.notes[0], "dropped 1 subject(s) missing a treatment: batch3; 5 of 6 subjects remain");
  ASSERT_TRUE(a.block_anova.has_value());
  EXPECT_EQ(a.block_anova->residual().df, 3.0 * 4.0);
}

TEST(SortedQuantile, IsRsTypeSeven) {
  // R: quantile(1:4, c(0, 0.25, 0.5, 0.95, 1)) = 1, 1.75, 2.5, 3.85, 4.
  const std::vector<double> v = {1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(hrcsim::stats::sorted_quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(hrcsim::stats::sorted_quantile(v, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(hrcsim::stats::sorted_quantile(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(hrcsim::stats::sorted_quantile(v, 0.95), 3.85);
  EXPECT_DOUBLE_EQ(hrcsim::stats::sorted_quantile(v, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(hrcsim::stats::sorted_quantile({7}, 0.3), 7.0);
}

// Three subjects at two levels, by hand: subject means 2, 4, 3 and grand mean 3 centre the rows to
// (2, 4), (1, 5), (3, 3); each level's centred values have variance 1, times J/(J-1) = 2, so the
// half-width is t(0.975, 2) sqrt(2/3) = 3.5131012427597827 (R: qt(0.975, 2) * sqrt(2/3)).
TEST(WithinSubjectIntervals, CousineauMoreyByHand) {
  const auto hw = hrcsim::stats::within_subject_half_widths({{1, 3}, {2, 6}, {3, 3}}, 0.95);
  ASSERT_EQ(hw.size(), 2u);
  EXPECT_NEAR(hw[0], 3.5131012427597827, 1e-12);
  EXPECT_NEAR(hw[1], 3.5131012427597827, 1e-12);
  // A constant shift per subject (the between-subject spread) changes nothing.
  const auto shifted = hrcsim::stats::within_subject_half_widths({{101, 103}, {2, 6}, {-7, -7}}, 0.95);
  EXPECT_NEAR(shifted[0], hw[0], 1e-12);
  EXPECT_THROW(hrcsim::stats::within_subject_half_widths({{1, 2}}, 0.95), hrcsim::stats::DataError);
  EXPECT_THROW(hrcsim::stats::within_subject_half_widths({{1, 2}, {3}}, 0.95), hrcsim::stats::DataError);
}
