// The paper-vs-simulation logic: claim rows, checks on synthetic analyses, the audit, and
// calibration recovering known parameters.
#include "lab/calibration.hpp"
#include "lab/paper_claims.hpp"
#include "jobs/replicate_job.hpp"
#include "jobs/parts.hpp"
#include "lab/replication.hpp"

#include "../support/jobs.hpp"
#include "../support/scenarios.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>

using namespace hrcsim::sim;
using namespace hrcsim::lab;
using hrcsim::stats::MeasureAnalysis;

namespace {

PaperTargets paper() { return load_targets(hrcsim::testing::source_path("data/paper_targets.json")); }

// An analysis with given group means and Tukey p-values, as the checks read it.
MeasureAnalysis synthetic(const std::string& measure, double timing, double sensor,
                          double adaptive, double p_st, double p_at, double p_as,
                          double block_p) {
  MeasureAnalysis m;
  m.measure = measure;
  m.groups = {{"timing", 80, timing, 1}, {"sensor", 80, sensor, 1}, {"adaptive", 80, adaptive, 1}};
  m.tukey.pairs = {{"sensor", "timing", sensor - timing, 1, 0, 0, 0, p_st},
                   {"adaptive", "timing", adaptive - timing, 1, 0, 0, 0, p_at},
                   {"adaptive", "sensor", adaptive - sensor, 1, 0, 0, 0, p_as}};
  hrcsim::stats::AnovaTable block;
  block.rows = {{"treatment", 2, 0, 0, 0, 0}, {"block", 79, 0, 0, 1, block_p}, {"Residual", 158, 0, 0, 0, 0}};
  m.block_anova = block;
  return m;
}

std::size_t row_named(const std::vector<ClaimRow>& rows, const std::string& claim) {
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i].claim == claim)
      return i;
  ADD_FAILURE() << "no row " << claim;
  return 0;
}

} // namespace

TEST(ClaimRows, OneRowPerStatedFigureAndDecision) {
  const auto rows = claim_rows(paper());
  // 5 stated percentages + 6 significance decisions + 2 block decisions + the mean time.
  EXPECT_EQ(rows.size(), 14u);
  EXPECT_EQ(rows[0].claim, "assembly_time: adaptive vs sensor = -7%");
  EXPECT_EQ(rows[1].claim, "assembly_time: adaptive vs sensor significant");
  EXPECT_EQ(rows.back().claim, "mean total assembly time = 317 s");
}

TEST(ClaimChecks, ReproducedMissedAndOnTheBoundary) {
  const PaperTargets t = paper();
  const auto rows = claim_rows(t);
  // Assembly: adaptive 7% under sensor exactly, 12% under timing (2 pp off: on the boundary),
  // timing vs sensor significant (the paper says not). Idle: adaptive 50% under sensor (missed).
  std::map<std::string, MeasureAnalysis> a;
  a.emplace("assembly_time", synthetic("assembly_time", 100.0 * 0.93 / 0.88, 100, 93, 0.001,
                                       0.0001, 0.0001, 0.001));
  a.emplace("total_idle", synthetic("total_idle", 65, 100, 50, 0.0001, 0.04, 0.0001, 0.5));
  const auto checks = check_claims(t, rows, a, 317.5);
  auto at = [&](const std::string& claim) { return checks[row_named(rows, claim)]; };
  EXPECT_NEAR(at("assembly_time: adaptive vs sensor = -7%").simulated, -7.0, 1e-12);
  EXPECT_TRUE(at("assembly_time: adaptive vs sensor = -7%").reproduced);
  EXPECT_NEAR(at("assembly_time: adaptive vs timing = -14%").simulated, -12.0, 1e-12);
  EXPECT_TRUE(at("assembly_time: adaptive vs timing = -14%").reproduced) << "2 pp is inside";
  EXPECT_FALSE(at("assembly_time: timing vs sensor not significant (p = 0.103)").reproduced);
  EXPECT_FALSE(at("total_idle: adaptive vs sensor = -60%").reproduced);
  EXPECT_TRUE(at("total_idle: adaptive vs timing significant").reproduced) << "p 0.04 < 0.05";
  EXPECT_TRUE(at("assembly_time: block (subject) effect significant").reproduced);
  EXPECT_TRUE(at("total_idle: block (subject) effect not significant (p = 0.192)").reproduced);
  EXPECT_TRUE(at("mean total assembly time = 317 s").reproduced);
  // A significant difference in the wrong direction does not reproduce.
  std::map<std::string, MeasureAnalysis> wrong = a;
  wrong.at("assembly_time") = synthetic("assembly_time", 120, 100, 107, 0.001, 0.001, 0.001, 0.001);
  EXPECT_FALSE(check_claims(t, rows, wrong, 317)[1].reproduced);
}

TEST(Audit, ThePapersAssemblyClaimsCannotAllHold) {
  const PaperTargets t = paper();
  const auto rows = claim_rows(t);
  const Audit audit = audit_claims(t, rows, paper_design_df(t, 80, 3), 3);
  EXPECT_FALSE(audit.satisfiable[row_named(rows, "assembly_time: timing vs sensor not significant (p = 0.103)")]);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].claim.find("timing vs sensor not significant") == std::string::npos) {
      EXPECT_TRUE(audit.satisfiable[r]) << rows[r].claim;
    }
  }
  std::string all;
  for (const auto& f : audit.findings)
    all += f + "\n";
  EXPECT_NE(all.find("+8.1%"), std::string::npos) << all; // 0.93 / 0.86 - 1
  EXPECT_NE(all.find("0.4000 x 1.5385 = 0.6154, stated 0.6100: consistent"), std::string::npos) << all;
  EXPECT_NE(all.find("q = 2.90 for k = 3, df = 158"), std::string::npos) << all;
}

TEST(Audit, AConsistentSetPassesAndAnInconsistentPercentFails) {
  PaperTargets t = paper();
  t.differences[2].significant = true; // timing vs sensor significant: no conflict left
  t.differences[2].p.reset();
  auto rows = claim_rows(t);
  Audit audit = audit_claims(t, rows, paper_design_df(t, 80, 3), 3);
  for (std::size_t r = 0; r < rows.size(); ++r)
    EXPECT_TRUE(audit.satisfiable[r]) << rows[r].claim;
  t.differences[5].percent = -20; // idle: timing/sensor 0.80, but 0.40 / 0.61 = 0.656
  rows = claim_rows(t);
  audit = audit_claims(t, rows, paper_design_df(t, 80, 3), 3);
  EXPECT_FALSE(audit.satisfiable[row_named(rows, "total_idle: timing vs sensor = -20%")]);
}

namespace {

const std::vector<double> toy_truth = {2.6, 4.5};

// A toy problem whose truth is known: median 2.6 s, deliver 4.5 s, fitted from median 1.5 s and
// deliver 8 s. Identifiable by construction: the median sets the human's work (assembly), and
// every model's human waits deliver_s for the first cube (human idle).
CalibrationProblem toy_problem() {
  CalibrationProblem p;
  p.scenario = hrcsim::testing::deterministic_document();
  p.scenario["task"] = {{"cycles", 3}, {"cubes_per_cycle", 10}};
  p.scenario["sensor"]["trigger_pick"] = 6;
  p.scenario["population"] = {{"cube_median_s", 2.0}, {"cube_cv", 0.2}, {"subject_cv", 0.1}};
  p.scenario["study"]["subjects"] = 20;
  p.source = "toy";
  p.parameters = {{"population.cube_median_s", 1.0, 4.0}, {"robot.deliver_s", 1.0, 10.0}};
  p.replications = 2;
  p.max_evaluations = 200;
  p.targets = {{"timing assembly", "assembly_time", "timing", "", 0, 1},
               {"sensor assembly", "assembly_time", "sensor", "", 0, 1},
               {"adaptive assembly", "assembly_time", "adaptive", "", 0, 1},
               {"timing human idle", "human_idle", "timing", "", 0, 1},
               {"sensor human idle", "human_idle", "sensor", "", 0, 1},
               {"adaptive human idle", "human_idle", "adaptive", "", 0, 1}};
  const auto figures = simulate_targets(p, toy_truth);
  for (std::size_t i = 0; i < figures.size(); ++i)
    p.targets[i].value = figures[i];
  p.scenario["population"]["cube_median_s"] = 1.5; // start away from the truth
  p.scenario["robot"]["deliver_s"] = 8.0;
  return p;
}

} // namespace

TEST(Calibration, RecoversKnownParametersFromTheirOwnTargets) {
  CalibrationProblem p = toy_problem();
  p.starts = 3;
  const auto& truth = toy_truth;
  const CalibrationFit fit = calibrate(p);
  EXPECT_NEAR(fit.values[0], truth[0], 0.02 * truth[0]);
  EXPECT_NEAR(fit.values[1], truth[1], 0.05 * truth[1]);
  EXPECT_LT(fit.objective, 0.05) << fit.values[0] << " " << fit.values[1] << " after "
                                 << fit.evaluations << " evaluations";
}

TEST(Calibration, GlobalSearchRecoversTheTruthAndIsReproducible) {
  // One local search from far away, helped by 300 CRS2 evaluations over the whole box: the fit
  // must come back, from the global search's point, and twice in a row to the same bits.
  CalibrationProblem p = toy_problem();
  p.starts = 1;
  p.max_evaluations = 150;
  p.global_evaluations = 300;
  const CalibrationFit fit = calibrate(p), again = calibrate(p);
  EXPECT_NEAR(fit.values[0], toy_truth[0], 0.02 * toy_truth[0]);
  EXPECT_NEAR(fit.values[1], toy_truth[1], 0.05 * toy_truth[1]);
  EXPECT_EQ(fit.values, again.values);
  EXPECT_EQ(fit.evaluations, again.evaluations);
  EXPECT_GT(fit.evaluations, 300);
  EXPECT_NE(fit.algorithm.find("GN_CRS2_LM (300 evaluations)"), std::string::npos);
}

TEST(Replication, SeedsSummaryIsTheSameAtAnyThreadCount) {
  const Scenario s = load_scenario(hrcsim::testing::source_path("scenarios/paper.json"),
                                   {"study.subjects=20"});
  const PaperTargets t = paper();
  const auto rows = claim_rows(t);
  const auto one = replicate_seeds(s, t, rows, 6, 1);
  const auto two = replicate_seeds(s, t, rows, 6, 2);
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].mean_simulated, two[i].mean_simulated) << rows[i].claim;
    EXPECT_EQ(one[i].fraction_reproduced, two[i].fraction_reproduced);
    EXPECT_LE(one[i].simulated_lo, one[i].simulated_hi);
    EXPECT_LE(one[i].fraction_lo, one[i].fraction_reproduced);
    EXPECT_GE(one[i].fraction_hi, one[i].fraction_reproduced);
  }
}

// replicate --seeds on lab::run_farm: interrupted after 3 of 8 replications, resumed from the
// journal in --out-dir, the report is the uninterrupted one; the journal goes once it is written.
TEST(Replication, AnInterruptedSeedStudyResumesToTheSameReport) {
  const Scenario s = load_scenario(hrcsim::testing::source_path("scenarios/paper.json"), {"study.subjects=10"});
  const std::string dir = ::testing::TempDir() + "/hrcsim_seeds_resume";
  std::filesystem::remove_all(dir);
  const ReplicationSetup setup = prepare_replication(s, "", dir);
  const SeedStudy whole = replicate_seed_study(s, setup, {8, "", "", "", 2, false});
  hrcsim::testing::StopAfter three(3, 8);
  EXPECT_THROW(replicate_seed_study(s, setup, {8, "", "", dir, 1, false}, three.control), Interrupted);
  EXPECT_FALSE(std::filesystem::exists(dir + "/seeds.json"));
  ASSERT_TRUE(std::filesystem::exists(dir + "/seeds.json.journal"));
  const SeedStudy resumed = replicate_seed_study(s, setup, {8, "", "", dir, 2, true});
  EXPECT_EQ(resumed.report.dump(), whole.report.dump());
  EXPECT_TRUE(std::filesystem::exists(dir + "/seeds.json"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/seeds.json.journal"));
  EXPECT_THROW(replicate_seed_study(s, setup, {8, "", "", "", 1, true}), PartError);
}

TEST(Calibration, TheHeldOutCheckRunsStudiesTheFitNeverSaw) {
  CalibrationProblem p = toy_problem();
  const Scenario base = hrcsim::sim::scenario_from_json(p.scenario, p.source, {}, "");
  // The fit's studies: replications 0..R-1 of the scenario's seed; the held-out ones: of another.
  const auto fitted = targets_per_replication(p, toy_truth, base.study.seed, 6);
  const std::uint64_t other = base.study.seed + 1;
  const auto held = targets_per_replication(p, toy_truth, other, 6);
  for (const auto& h : held)
    for (const auto& f : fitted)
      EXPECT_NE(h, f) << "a held-out study repeats one of the fit's";
  // holdout_check: each target's mean over those studies, its standard error and residual.
  const Holdout h = holdout_check(p, toy_truth, other, 6);
  EXPECT_EQ(h.seed, other);
  ASSERT_EQ(h.targets.size(), p.targets.size());
  for (std::size_t t = 0; t < p.targets.size(); ++t) {
    double mean = 0, ss = 0;
    for (const auto& r : held)
      mean += r[t] / 6;
    for (const auto& r : held)
      ss += (r[t] - mean) * (r[t] - mean);
    EXPECT_NEAR(h.targets[t].mean, mean, 1e-9 * std::abs(mean));
    EXPECT_NEAR(h.targets[t].se, std::sqrt(ss / 5 / 6), 1e-9 * (1 + std::sqrt(ss)));
    EXPECT_NEAR(h.targets[t].residual, (mean - p.targets[t].value) / p.targets[t].scale, 1e-9 * (1 + std::abs(mean)));
  }
}

TEST(Calibration, APolishOverMoreReplicationsReportsItsOwnFit) {
  CalibrationProblem p = toy_problem();
  p.max_evaluations = 60;
  p.polish_replications = 6;
  p.polish_evaluations = 20;
  const CalibrationFit fit = calibrate(p);
  EXPECT_EQ(fit.replications, 6);
  CalibrationProblem fine = p;
  fine.replications = 6;
  // The reported figures are the polished point's over the polish's replications.
  EXPECT_EQ(fit.simulated, simulate_targets(fine, fit.values));
  EXPECT_NE(fit.algorithm.find("over 6 replications (at most 20 evaluations)"), std::string::npos) << fit.algorithm;
  EXPECT_NEAR(fit.values[0], toy_truth[0], 0.05 * toy_truth[0]);
}

TEST(PosteriorPredictive, PValueIsTwiceTheSmallerTailWithHalfTies) {
  std::vector<double> draws;
  for (int i = 1; i <= 100; ++i)
    draws.push_back(i);
  EXPECT_DOUBLE_EQ(hrcsim::lab::predictive_p_value(draws, 50.5), 1.0);
  EXPECT_NEAR(hrcsim::lab::predictive_p_value(draws, 5.5), 0.1, 1e-15); // 5 of 100 below
  EXPECT_NEAR(hrcsim::lab::predictive_p_value(draws, 96), 0.09, 1e-15); // 95 below, one tie
  EXPECT_DOUBLE_EQ(hrcsim::lab::predictive_p_value(draws, 1000), 0.0);
  EXPECT_TRUE(std::isnan(hrcsim::lab::predictive_p_value(draws, std::nan(""))));
}
