#include "jobs/merge_job.hpp"
#include "jobs/plan_job.hpp"
#include "jobs/replicate_job.hpp"
#include "lab/replication.hpp"
#include "stats/repeated_measures.hpp"

#include "../support/jobs.hpp"
#include "../support/scenarios.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace hrcsim::lab;

namespace {

PlanOptions paper_plan(const std::string& subjects, int reps) {
  PlanOptions o;
  o.scenario_file = hrcsim::testing::source_path("scenarios/paper.json");
  o.subjects = subjects;
  o.reps = reps;
  o.threads = 2;
  return o;
}

} // namespace

// R's power.t.test (data/reference/plan/power_t_test.csv): the simulated power of 20 000 studies
// is within 4 standard errors (sqrt(p (1 - p) / 20 000) <= 0.0036) of the exact power.
TEST(Plan, PairedTEqualsRsPowerTTest) {
  std::ifstream in(std::string(HRCSIM_SOURCE_DIR) + "/data/reference/plan/power_t_test.csv");
  std::string line;
  std::getline(in, line);
  std::vector<double> exact;
  while (std::getline(in, line))
    exact.push_back(std::stod(line.substr(line.rfind(',') + 1)));
  ASSERT_EQ(exact.size(), 4u);
  PlanOptions o;
  o.function = "paired-t";
  o.effect = 0.5;
  o.sd = 1;
  o.alpha = 0.05;
  o.subjects = "10:40:10";
  o.reps = 20000;
  const PlanRun run = run_plan(o);
  ASSERT_EQ(run.rows.size(), 4u);
  EXPECT_EQ(run.mode, "power");
  for (std::size_t i = 0; i < 4; ++i) {
    SCOPED_TRACE(run.rows[i].subjects);
    const double se = std::sqrt(exact[i] * (1 - exact[i]) / 20000);
    EXPECT_NEAR(run.rows[i].probability, exact[i], 4 * se);
    EXPECT_LE(run.rows[i].low, exact[i] + 2 * se);
    EXPECT_GE(run.rows[i].high, exact[i] - 2 * se);
  }
  // 0.8 is crossed between 30 and 40 subjects (R: n = 33.4 for power 0.8).
  EXPECT_GT(run.n_for[0].subjects, 32);
  EXPECT_LT(run.n_for[0].subjects, 36);
}

// At one point and 80 subjects the studies are replicate --seeds' studies: the same fractions.
TEST(Plan, AtThePointItIsReplicateSeedsStudies) {
  PlanOptions o = paper_plan("80", 6);
  o.point = true;
  const PlanRun run = run_plan(o);
  EXPECT_EQ(run.mode, "power");
  EXPECT_TRUE(run.posterior.is_null());
  const auto scenario = hrcsim::sim::load_scenario(o.scenario_file, {"study.seed=900001"},
                                                   hrcsim::testing::source_path("scenarios/paper.json"));
  const ReplicationSetup setup = prepare_replication(scenario, "");
  SeedStudyOptions seeds;
  seeds.seeds = 6;
  seeds.threads = 2;
  const SeedStudy study = replicate_seed_study(scenario, setup, seeds);
  ASSERT_EQ(study.summary.size(), setup.rows.size());
  for (std::size_t c = 0; c < setup.rows.size(); ++c) {
    SCOPED_TRACE(setup.rows[c].claim);
    EXPECT_EQ(run.rows[c].claim, setup.rows[c].claim);
    EXPECT_EQ(run.rows[c].probability, study.summary[c].fraction_reproduced);
  }
}

// A percent claim's expected CI half-width: at one study it is that study's Tukey interval over
// the reference model's mean (read back from replicate's analysis of the same replication), and
// with four times the subjects it is about half (1 / sqrt(4), times the ratio of the
// studentized range quantiles at df 38 and 158); a significance claim has none.
TEST(Plan, PercentClaimsCarryTheirIntervalHalfWidth) {
  PlanOptions o = paper_plan("20,80", 1);
  o.point = true;
  const PlanRun run = run_plan(o);
  const auto scenario = hrcsim::sim::load_scenario(o.scenario_file, {"study.seed=900001"},
                                                   hrcsim::testing::source_path("scenarios/paper.json"));
  const ReplicationSetup setup = prepare_replication(scenario, "");
  const StudyReplication rep = replicate_study(scenario, setup);
  const auto& analysis = rep.analysis["measures"]["assembly_time"];
  double sensor = 0;
  for (const auto& g : analysis["groups"])
    if (g["level"] == "sensor")
      sensor = g["mean"];
  double half = 0;
  for (const auto& p : analysis["tukey"]["pairs"])
    if ((p["a"] == "adaptive" && p["b"] == "sensor") || (p["a"] == "sensor" && p["b"] == "adaptive"))
      half = (p["upr"].get<double>() - p["lwr"].get<double>()) / 2 / sensor * 100;
  ASSERT_GT(half, 0);
  const std::size_t per_count = run.rows.size() / 2;
  const PlanRow& at80 = run.rows[per_count];
  ASSERT_EQ(at80.subjects, 80);
  ASSERT_EQ(at80.claim.rfind("assembly_time: adaptive vs sensor = -7%", 0), 0u) << at80.claim;
  EXPECT_NEAR(at80.ci_half_width_pp, half, 1e-9 * half);
  EXPECT_TRUE(std::isnan(run.rows[per_count + 1].ci_half_width_pp)) << run.rows[per_count + 1].claim;
  o.reps = 12;
  const PlanRun many = run_plan(o);
  const double ratio = many.rows[0].ci_half_width_pp / many.rows[per_count].ci_half_width_pp;
  EXPECT_GT(ratio, 1.7);
  EXPECT_LT(ratio, 2.5);
}

// --analysis rm: the block claims are not judged (listed as such), and a significance claim
// reproduces exactly when the Holm-adjusted paired t test of the same study (its within-subject
// analysis of the same rounds) decides as the paper did.
TEST(Plan, RepeatedMeasuresJudgesPairsByHolmPairedTests) {
  PlanOptions o = paper_plan("12", 1);
  o.point = true;
  o.analysis = "rm";
  const PlanRun run = run_plan(o);
  EXPECT_EQ(run.analysis, "rm");
  ASSERT_EQ(run.not_judged.size(), 2u);
  for (const auto& r : run.rows)
    EXPECT_EQ(r.claim.find("block (subject) effect"), std::string::npos) << r.claim;
  const auto scenario = hrcsim::sim::load_scenario(o.scenario_file, {"study.seed=900001", "study.subjects=12"},
                                                   hrcsim::testing::source_path("scenarios/paper.json"));
  const ReplicationSetup setup = prepare_replication(scenario, "");
  StudyRunner runner(scenario);
  const ReplicationOutcome outcome = replicate_once(runner, scenario, setup.targets, setup.rows, 0);
  int checked = 0;
  for (const auto& row : setup.rows) {
    if (row.kind != ClaimRow::Kind::significance)
      continue;
    const DifferenceClaim& d = setup.targets.differences[row.source];
    const auto w = hrcsim::stats::within_subject_analysis(
        to_long_table(outcome.rows, d.measure, scenario.study.models, scenario.source), 0.05,
        hrcsim::stats::SphericityCorrection::automatic);
    for (const auto& p : w.pairwise)
      if ((p.a == d.a && p.b == d.b) || (p.a == d.b && p.b == d.a)) {
        const bool significant = p.p_holm < 0.05;
        const auto it = std::find_if(run.rows.begin(), run.rows.end(), [&](const PlanRow& r) { return r.claim == row.claim; });
        ASSERT_NE(it, run.rows.end());
        const bool direction = d.percent ? (percent_difference(outcome.analyses.at(d.measure), d.a, d.b) < 0) ==
                                               (*d.percent < 0)
                                         : true;
        EXPECT_EQ(it->probability, (significant == d.significant && (!significant || direction)) ? 1.0 : 0.0)
            << row.claim << " p_holm " << p.p_holm;
        ++checked;
      }
  }
  EXPECT_EQ(checked, 6);
  o.analysis = "anova";
  EXPECT_THROW(run_plan(o), OptionError);
}

// Over the shipped posterior by default; the same bytes for 1 and 2 threads; a significance
// claim's probability does not fall as subjects are added beyond its Monte Carlo error.
TEST(Plan, AssuranceByDefaultIdenticalForAnyThreadCountAndSignificanceRisesWithSubjects) {
  if (hrcsim::testing::sanitized_build())
    GTEST_SKIP() << "a statistical check, run in the plain build";
  PlanOptions o = paper_plan("6,12,24", 40);
  const PlanRun two = run_plan(o);
  o.threads = 1;
  const PlanRun one = run_plan(o);
  EXPECT_EQ(one.csv, two.csv);
  EXPECT_EQ(two.mode, "assurance");
  EXPECT_EQ(two.posterior["converged"], true);
  EXPECT_EQ(two.csv.substr(0, two.csv.find('\n')), "subjects,claim,probability,low,high,reps,mode,ci_half_width_pp");
  std::map<std::string, std::vector<double>> curves;
  for (const auto& r : two.rows)
    curves[r.claim].push_back(r.probability);
  int checked = 0;
  for (const auto& [claim, p] : curves) {
    if (claim.find(" significant") == std::string::npos || claim.find("not significant") != std::string::npos)
      continue;
    ++checked;
    for (std::size_t i = 1; i < p.size(); ++i)
      EXPECT_GE(p[i], p[i - 1] - 3 * std::sqrt(0.25 / 40)) << claim;
  }
  EXPECT_GE(checked, 6);
}

TEST(Plan, RefusesWhatItCannotPlan) {
  EXPECT_THROW(run_plan(paper_plan("", 10)), OptionError);
  EXPECT_THROW(run_plan(paper_plan("1,10", 10)), OptionError);
  EXPECT_THROW(run_plan(paper_plan("10:40:0", 10)), std::exception);
  PlanOptions both = paper_plan("10", 10);
  both.point = true;
  both.posterior = hrcsim::testing::source_path("data/posterior/particles.csv");
  EXPECT_THROW(run_plan(both), OptionError);
  PlanOptions f;
  f.function = "unpaired-t";
  f.subjects = "10";
  EXPECT_THROW(run_plan(f), OptionError);
}

TEST(Plan, FirstCrossingInterpolates) {
  EXPECT_DOUBLE_EQ(first_crossing({10, 20, 30}, {0.5, 0.7, 0.9}, 0.8), 25);
  EXPECT_DOUBLE_EQ(first_crossing({10, 20, 30}, {0.85, 0.9, 0.95}, 0.8), 10);
  EXPECT_TRUE(std::isnan(first_crossing({10, 20}, {0.1, 0.2}, 0.8)));
}

namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

PlanOptions point_plan(const std::string& out) {
  PlanOptions o = paper_plan("6,10", 12);
  o.point = true;
  o.out = out;
  return o;
}

} // namespace

// Every long job's farm: two shards merged, and a run stopped after 5 studies and resumed, give
// the uninterrupted run's bytes; the journal is gone once the table is written.
TEST(Plan, ShardsMergeAndAnInterruptedRunResumesToTheSameBytes) {
  const std::string dir = ::testing::TempDir() + "/hrcsim_plan_farm";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const PlanRun whole = run_plan(point_plan(dir + "/whole.csv"));
  EXPECT_EQ(read_all(dir + "/whole.csv"), whole.csv);
  EXPECT_FALSE(std::filesystem::exists(dir + "/whole.csv.journal"));

  std::vector<std::string> parts;
  for (const char* shard : {"1/2", "2/2"}) {
    PlanOptions o = point_plan(dir + "/part" + std::string(1, shard[0]) + ".jsonl");
    o.shard = shard;
    EXPECT_TRUE(run_plan(o).part);
    parts.push_back(o.out);
  }
  EXPECT_EQ(merge_part_files(parts).text, whole.csv);
  std::reverse(parts.begin(), parts.end());
  EXPECT_EQ(merge_part_files(parts).text, whole.csv);
  EXPECT_THROW(merge_part_files({parts[0]}), PartError); // a shard missing

  hrcsim::testing::StopAfter five(5, 12);
  PlanOptions o = point_plan(dir + "/resumed.csv");
  o.threads = 1;
  EXPECT_THROW(run_plan(o, five.control), Interrupted);
  EXPECT_FALSE(std::filesystem::exists(o.out));
  ASSERT_TRUE(std::filesystem::exists(o.out + ".journal"));
  // A journal is continued only by the same plan.
  PlanOptions other = o;
  other.reps = 13;
  other.resume = true;
  EXPECT_THROW(run_plan(other), PartError);
  o.resume = true;
  const PlanRun resumed = run_plan(o);
  EXPECT_EQ(resumed.studies_resumed, 5u);
  EXPECT_EQ(resumed.csv, whole.csv);
  EXPECT_EQ(read_all(o.out), whole.csv);
  EXPECT_FALSE(std::filesystem::exists(o.out + ".journal"));

  PlanOptions no_out = paper_plan("6", 4);
  no_out.resume = true;
  EXPECT_THROW(run_plan(no_out), PartError);
  no_out.resume = false;
  no_out.shard = "1/2";
  EXPECT_THROW(run_plan(no_out), PartError);
}
