#include "jobs/merge_job.hpp"
#include "jobs/parts.hpp"
#include "jobs/sensitivity_job.hpp"

#include "sim/error.hpp"
#include "stats/shapley.hpp"
#include "stats/sobol_indices.hpp"

#include "../support/cli.hpp"
#include "../support/jobs.hpp"
#include "../support/scenarios.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace hrcsim::lab;

namespace {
SensitivityOptions small_study(int threads) {
  SensitivityOptions o;
  o.scenario_file = hrcsim::testing::source_path("scenarios/paper.json");
  o.overrides = {"study.subjects=12"};
  o.vary = {"human.proximity_slowdown=0:1", "sensor.trigger_pick=8:16"};
  o.samples = 16;
  o.bootstrap = 20;
  o.noise_points = 2;
  o.noise_studies = 3;
  o.threads = threads;
  return o;
}
} // namespace

TEST(Sensitivity, IshigamiThroughTheJobMatchesTheClosedForm) {
  SensitivityOptions o;
  o.function = "ishigami";
  o.samples = 8192;
  o.bootstrap = 0;
  const SensitivityRun run = run_sensitivity(o);
  const auto exact = hrcsim::stats::ishigami_indices();
  const auto& indices = run.report["outputs"][0]["indices"];
  ASSERT_EQ(indices.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(indices[i]["S1"].get<double>(), exact[i].s1, 0.02);
    EXPECT_NEAR(indices[i]["ST"].get<double>(), exact[i].st, 0.02);
  }
  EXPECT_EQ(run.report["evaluations"], 8192 * 5);
}

TEST(Sensitivity, AnInputAModelNeverReadsGetsTotalIndexZeroOnCommonRandomNumbers) {
  const SensitivityRun run = run_sensitivity(small_study(2));
  int checked = 0;
  for (const auto& out : run.report["outputs"]) {
    if (out["kind"] != "model" || out["model"] != "timing")
      continue;
    // sensor.trigger_pick only moves the Sensor robot: Timing's rounds are the same studies.
    EXPECT_EQ(out["indices"][1]["input"], "sensor.trigger_pick");
    EXPECT_EQ(out["indices"][1]["ST"].get<double>(), 0.0) << out["measure"];
    ++checked;
  }
  EXPECT_EQ(checked, 8); // every measure of the Timing model
  const std::string csv = run.table.csv();
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "method,kind,level,measure,input,S1,S1_lwr,S1_upr,ST,ST_lwr,ST_upr,noise_share,reliable");
}

TEST(Sensitivity, SameBytesForOneAndTwoThreadsAndMorrisToo) {
  EXPECT_EQ(run_sensitivity(small_study(1)).table.csv(), run_sensitivity(small_study(2)).table.csv());
  SensitivityOptions m = small_study(1);
  m.method = "morris";
  m.trajectories = 6;
  const std::string one = run_sensitivity(m).table.csv();
  m.threads = 2;
  EXPECT_EQ(one, run_sensitivity(m).table.csv());
  EXPECT_EQ(one.substr(0, one.find('\n')), "method,kind,level,measure,input,mu_star,mu,sigma,noise_share,reliable");
}

TEST(Sensitivity, RejectsBadInput) {
  SensitivityOptions o = small_study(1);
  o.samples = 1000;
  EXPECT_THROW(run_sensitivity(o), OptionError);
  o = small_study(1);
  o.vary = {"human.proximity_slowdown=0:1"};
  EXPECT_THROW(run_sensitivity(o), OptionError) << "Sobol' needs two inputs";
  o = small_study(1);
  o.vary = {"human.proximity_slowdown=1:0", "sensor.trigger_pick=8:16"};
  EXPECT_THROW(run_sensitivity(o), hrcsim::sim::ScenarioError);
  o = small_study(1);
  o.vary = {"timing.anchor=0:1", "sensor.trigger_pick=8:16"};
  EXPECT_THROW(run_sensitivity(o), hrcsim::sim::ScenarioError);
  o = small_study(1);
  o.method = "fast";
  EXPECT_THROW(run_sensitivity(o), OptionError);
  o = SensitivityOptions{};
  o.function = "rosenbrock";
  EXPECT_THROW(run_sensitivity(o), OptionError);
}

// Every row's `reliable` is the rules applied to its own columns: noise_share < 0.5, intervals no
// wider than 0.5, S1 and ST inside [-0.05, 1.05]; a small noisy design has unreliable rows and
// says so in one warning line; the closed-form Ishigami at 4096 samples has none.
TEST(Sensitivity, ReliableFollowsTheRulesRowByRowAndTheWarningCountsThem) {
  const SensitivityRun noisy = run_sensitivity(small_study(2));
  std::istringstream in(noisy.table.csv());
  std::string line;
  std::getline(in, line);
  std::size_t rows = 0, unreliable = 0;
  std::map<std::string, std::size_t> rows_failing;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');)
      f.push_back(c);
    ASSERT_EQ(f.size(), 13u) << line;
    const auto num = [&](int i) { return f[i] == "NA" ? std::nan("") : std::stod(f[i]); };
    const std::map<std::string, bool> fails = {
        {"noise_share", num(11) >= 0.5},
        {"S1 interval", num(7) - num(6) > 0.5},
        {"ST interval", num(10) - num(9) > 0.5},
        {"S1 range", !(num(5) >= -0.05 && num(5) <= 1.05)},
        {"ST range", !(num(8) >= -0.05 && num(8) <= 1.05)}};
    bool expected = true;
    for (const auto& [rule, failed] : fails) {
      rows_failing[rule] += failed ? 1 : 0;
      expected = expected && !failed;
    }
    EXPECT_EQ(f[12], expected ? "true" : "false") << line;
    ++rows;
    unreliable += expected ? 0 : 1;
  }
  // Each rule counts the rows that fail it, once a row.
  std::string per_rule;
  for (const auto& [rule, count] : rows_failing)
    if (count > 0)
      per_rule += (per_rule.empty() ? "" : ", ") + rule + " (" + std::to_string(count) + ")";
  ASSERT_GT(unreliable, 0u) << "16 samples of a 12-subject study: some indices are noise";
  ASSERT_EQ(noisy.warnings.size(), 1u);
  EXPECT_EQ(noisy.warnings[0].rfind(std::to_string(unreliable) + " of " + std::to_string(rows) +
                                        " index rows are not reliable",
                                    0),
            0u)
      << noisy.warnings[0];
  EXPECT_NE(noisy.warnings[0].find("rows per rule, a row may fail several: " + per_rule + "): "), std::string::npos)
      << noisy.warnings[0];
  EXPECT_EQ(noisy.report["reliability"]["unreliable_rows"], unreliable);

  SensitivityOptions o;
  o.function = "ishigami";
  o.samples = 4096;
  o.bootstrap = 100;
  const SensitivityRun clean = run_sensitivity(o);
  EXPECT_TRUE(clean.warnings.empty()) << clean.warnings.front();
  for (const auto& x : clean.report["outputs"][0]["indices"])
    EXPECT_EQ(x["reliable"], true) << x.dump();
}

TEST(Sensitivity, SecondOrderAddsEveryPairAndFindsIshigamisOneInteraction) {
  SensitivityOptions o;
  o.function = "ishigami";
  o.samples = 4096;
  o.bootstrap = 0;
  o.second_order = true;
  const SensitivityRun run = run_sensitivity(o);
  EXPECT_EQ(run.report["evaluations"], 4096 * 8);
  const auto& pairs = run.report["outputs"][0]["second_order"];
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[1]["inputs"], nlohmann::json({"x1", "x3"}));
  EXPECT_NEAR(pairs[1]["S2"].get<double>(), 0.2437, 0.05);
  EXPECT_NEAR(pairs[0]["S2"].get<double>(), 0.0, 0.05);
  const std::string csv = run.table.csv();
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "method,kind,level,measure,input,S1,S1_lwr,S1_upr,ST,ST_lwr,ST_upr,noise_share,S2,S2_lwr,S2_upr,reliable");
  EXPECT_NE(csv.find("sobol,function,ishigami,f,x1:x3,NA,NA,NA,NA,NA,NA,NA,"), std::string::npos);
  // The reliable column is a boolean (pandas reads true/false as bool): the typed table says so.
  EXPECT_EQ(run.table.columns().back().name, "reliable");
  EXPECT_EQ(run.table.columns().back().type, Table::Type::boolean);
}

TEST(Sensitivity, CancelStopsWithInterruptedAndKeepsNothing) {
  std::atomic<bool> cancel{false};
  JobControl control;
  control.cancel = &cancel;
  std::size_t calls = 0;
  control.progress = [&](std::size_t done, std::size_t total) {
    EXPECT_LE(done, total);
    if (++calls == 5)
      cancel = true; // as Ctrl-C would, mid-run
  };
  EXPECT_THROW(run_sensitivity(small_study(2), control), Interrupted);
  EXPECT_GE(calls, 5u);
}

// With --out the finished points are journalled: an interrupted run resumed gives the
// uninterrupted run's file, and the journal is gone once the file is written.
TEST(Sensitivity, AnInterruptedRunResumesFromItsJournalToTheSameBytes) {
  const std::string dir = hrcsim::testing::fresh_dir("sensitivity_resume");
  SensitivityOptions whole = small_study(2);
  whole.out = dir + "/whole.csv";
  const SensitivityRun full = run_sensitivity(whole);
  EXPECT_EQ(hrcsim::testing::slurp(whole.out), full.table.csv());
  EXPECT_FALSE(std::filesystem::exists(whole.out + ".journal"));

  hrcsim::testing::StopAfter nine(9);
  SensitivityOptions o = small_study(1);
  o.out = dir + "/resumed.csv";
  EXPECT_THROW(run_sensitivity(o, nine.control), Interrupted);
  EXPECT_FALSE(std::filesystem::exists(o.out));
  ASSERT_TRUE(std::filesystem::exists(o.out + ".journal"));
  SensitivityOptions other = o;
  other.samples = 32;
  other.resume = true;
  EXPECT_THROW(run_sensitivity(other), PartError); // another design's journal
  o.resume = true;
  o.threads = 2;
  const SensitivityRun resumed = run_sensitivity(o);
  EXPECT_EQ(resumed.table.csv(), full.table.csv());
  EXPECT_EQ(hrcsim::testing::slurp(o.out), full.table.csv());
  EXPECT_FALSE(std::filesystem::exists(o.out + ".journal"));
  SensitivityOptions no_out = small_study(1);
  no_out.resume = true;
  EXPECT_THROW(run_sensitivity(no_out), PartError);
}

// Shards of the design's points, merged, are the unsharded run's bytes: the simulator's Sobol'
// CSV (three shards, merged in any order, any thread count) and the JSON document, and Shapley
// on the test function. The parts carry the options: a missing shard, parts of two analyses, or
// a scenario file changed since the shards read it are refused.
TEST(Sensitivity, ShardsMergeToTheUnshardedBytesAndChangedInputsAreRefused) {
  const std::string dir = hrcsim::testing::fresh_dir("sensitivity_shards");
  const auto sharded = [&](SensitivityOptions o, int count, const std::string& name) {
    std::vector<std::string> parts;
    for (int k = 1; k <= count; ++k) {
      o.shard = std::to_string(k) + "/" + std::to_string(count);
      o.out = dir + "/" + name + std::to_string(k) + ".jsonl";
      o.threads = k % 2 + 1;
      const SensitivityRun part = run_sensitivity(o);
      EXPECT_TRUE(part.part);
      EXPECT_TRUE(part.report.is_null()); // no analysis in a shard
      EXPECT_FALSE(std::filesystem::exists(o.out + ".journal"));
      parts.push_back(o.out);
    }
    return parts;
  };
  // The scenario is a copy (its base, ../data/calibrated.json, beside it), changed at the end.
  std::filesystem::create_directories(dir + "/data");
  std::filesystem::copy_file(hrcsim::testing::source_path("data/calibrated.json"), dir + "/data/calibrated.json");
  std::filesystem::create_directories(dir + "/scenarios");
  const std::string copied = dir + "/scenarios/paper.json";
  std::filesystem::copy_file(hrcsim::testing::source_path("scenarios/paper.json"), copied);
  SensitivityOptions sobol = small_study(2);
  sobol.scenario_file = copied;
  const SensitivityRun whole = run_sensitivity(sobol);
  std::vector<std::string> parts = sharded(sobol, 3, "sobol");
  EXPECT_EQ(merge_part_files(parts).text, whole.table.csv());
  EXPECT_EQ(merge_part_files({parts[2], parts[0], parts[1]}).text, whole.table.csv());
  EXPECT_EQ(merge_part_files(parts).warnings, whole.warnings);
  EXPECT_THROW(merge_part_files({parts[0], parts[1]}), PartError); // a shard missing

  SensitivityOptions as_json = sobol;
  as_json.out_json = true;
  const std::vector<std::string> json_parts = sharded(as_json, 2, "json");
  EXPECT_EQ(merge_part_files(json_parts).text, sensitivity_output(whole, true));
  EXPECT_THROW(merge_part_files({parts[0], json_parts[1]}), PartError); // two analyses' parts

  SensitivityOptions shapley;
  shapley.method = "shapley";
  shapley.function = "correlated-linear";
  shapley.samples = 400;
  shapley.bootstrap = 20;
  EXPECT_EQ(merge_part_files(sharded(shapley, 2, "shapley")).text, run_sensitivity(shapley).table.csv());

  // The scenario the shards read, changed before the merge: the parts no longer describe it.
  std::ofstream(copied, std::ios::app) << "\n";
  EXPECT_EQ(merge_part_files(parts).text, whole.table.csv()); // a byte of whitespace is no change
  std::string text = hrcsim::testing::slurp(copied);
  const std::size_t seed = text.find("\"seed\": 20161");
  ASSERT_NE(seed, std::string::npos);
  std::ofstream(copied, std::ios::trunc) << text.replace(seed, 13, "\"seed\": 20162");
  try {
    merge_part_files(parts);
    ADD_FAILURE() << "merged parts of another scenario";
  } catch (const PartError& e) {
    EXPECT_NE(std::string(e.what()).find("no longer the one the shards read"), std::string::npos) << e.what();
  }
  std::filesystem::remove(copied);
  try {
    merge_part_files(parts);
    ADD_FAILURE() << "merged without the scenario file";
  } catch (const PartError& e) {
    EXPECT_NE(std::string(e.what()).find("is not there from this directory"), std::string::npos) << e.what();
  }

  SensitivityOptions no_out = small_study(1);
  no_out.shard = "1/2";
  EXPECT_THROW(run_sensitivity(no_out), PartError);
}

// Shapley effects through the job: the test function equals its closed form (within 0.02 at
// 20 000 evaluations, the intervals holding it), and over a posterior the inputs are the
// particles' unknowns, the bytes are the same for any thread count, and every output's effects
// add up to 1.
TEST(Sensitivity, ShapleyOnTheCorrelatedLinearFunctionEqualsTheClosedForm) {
  SensitivityOptions o;
  o.method = "shapley";
  o.function = "correlated-linear";
  o.rho = -0.6;
  o.samples = 20000;
  o.bootstrap = 100;
  const SensitivityRun run = run_sensitivity(o);
  const auto exact = hrcsim::stats::correlated_linear_effects(-0.6);
  const auto& indices = run.report["outputs"][0]["indices"];
  ASSERT_EQ(indices.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(indices[k]["input"], "x" + std::to_string(k + 1));
    EXPECT_NEAR(indices[k]["shapley"].get<double>(), exact[k], 0.02) << indices[k].dump();
    EXPECT_LE(indices[k]["shapley_low"].get<double>(), exact[k]) << indices[k].dump();
    EXPECT_GE(indices[k]["shapley_high"].get<double>(), exact[k]) << indices[k].dump();
  }
  EXPECT_EQ(run.report["evaluations"], 20000);
  const std::string csv = run.table.csv();
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "method,kind,level,measure,input,shapley,shapley_low,shapley_high,noise_share,reliable");
}

TEST(Sensitivity, ShapleyOverAPosteriorSharesEachOutputAmongItsUnknowns) {
  const std::string dir = hrcsim::testing::fresh_dir("sensitivity_shapley");
  {
    // Eight particles in which the slowdown and the trigger pick move together.
    std::ofstream f(dir + "/particles.csv");
    f << "human.proximity_slowdown,sensor.trigger_pick,weight,distance\n";
    for (int i = 0; i < 8; ++i)
      f << 0.1 * i << ',' << 9 + i << ",0.125,1\n";
  }
  SensitivityOptions o;
  o.method = "shapley";
  o.scenario_file = hrcsim::testing::source_path("scenarios/paper.json");
  o.overrides = {"study.subjects=6"};
  o.posterior = dir + "/particles.csv";
  o.allow_unconverged = true; // eight particles
  o.samples = 200;
  o.bootstrap = 20;
  o.noise_points = 2;
  o.noise_studies = 2;
  o.threads = 1;
  const SensitivityRun one = run_sensitivity(o);
  o.threads = 2;
  EXPECT_EQ(run_sensitivity(o).table.csv(), one.table.csv());
  EXPECT_NEAR(one.report["correlation"][0][1].get<double>(), 1.0, 1e-5) << "the particles' rank correlation";
  EXPECT_EQ(one.report["inputs"][0]["path"], "human.proximity_slowdown");
  EXPECT_EQ(one.report["posterior"]["particles"], 8);
  for (const auto& out : one.report["outputs"]) {
    double sum = 0;
    for (const auto& x : out["indices"])
      sum += x["shapley"].get<double>();
    if (out["variance"].get<double>() > 0) {
      EXPECT_NEAR(sum, 1.0, 1e-9) << out.dump();
    }
  }
  o.overrides.push_back("human.proximity_slowdown=0.3");
  EXPECT_THROW(run_sensitivity(o), OptionError) << "a named posterior refuses a --set of a path it draws";
  o.overrides.pop_back();
  o.method = "sobol";
  EXPECT_THROW(run_sensitivity(o), OptionError) << "--posterior goes with shapley";
}

// Over the shipped posterior (the default), a --set of a path it draws holds that path at the
// value set, as sweep and plan do: it is no input, and the report says so.
TEST(Sensitivity, ShapleyOverTheShippedPosteriorHoldsASetPath) {
  SensitivityOptions o;
  o.method = "shapley";
  o.overrides = {"study.subjects=6", "robot.deliver_s=8"};
  o.samples = 100;
  o.bootstrap = 10;
  o.noise_points = 2;
  o.noise_studies = 2;
  o.threads = 2;
  const SensitivityRun run = run_sensitivity(o);
  ASSERT_EQ(run.report["inputs"].size(), 7u);
  for (const auto& in : run.report["inputs"])
    EXPECT_NE(in["path"], "robot.deliver_s");
  EXPECT_EQ(run.report["posterior"]["held_at_set_value"], nlohmann::json::array({"robot.deliver_s=8"}));
}
