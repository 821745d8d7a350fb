#include "jobs/posterior_job.hpp"

#include "../support/cli.hpp"
#include "../support/scenarios.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <atomic>
#include <filesystem>
#include <fstream>

using namespace hrcsim::lab;
using hrcsim::testing::source_path;

namespace {

PosteriorOptions small(int threads) {
  PosteriorOptions o;
  o.scenario_file = source_path("scenarios/paper.json");
  o.targets_file = source_path("data/paper_targets.json");
  o.overrides = {"study.subjects=12"};
  o.free = {"human.proximity_slowdown=0:1", "robot.secondary_chunk_s=2:20", "sensor.trigger_pick=8:16"};
  o.abc.particles = 24;
  o.abc.max_simulations = 400;
  o.abc.threads = threads;
  return o;
}

} // namespace

TEST(Posterior, SameBytesForOneAndTwoThreads) {
  const PosteriorRun one = run_posterior(small(1));
  const PosteriorRun two = run_posterior(small(2));
  EXPECT_EQ(one.particles_csv, two.particles_csv);
  EXPECT_EQ(one.generations_csv, two.generations_csv);
  EXPECT_EQ(one.summary.dump(), two.summary.dump());
  EXPECT_EQ(one.particles_csv.substr(0, one.particles_csv.find('\n')),
            "human.proximity_slowdown,robot.secondary_chunk_s,sensor.trigger_pick,weight,distance");
  // sensor.trigger_pick is an integer key: its particles stay on the integers of its bounds.
  EXPECT_TRUE(one.parameters[2].integer);
  for (const auto& p : one.result.particles) {
    EXPECT_EQ(p[2], std::round(p[2]));
    EXPECT_GE(p[2], 8);
    EXPECT_LE(p[2], 16);
  }
  EXPECT_GE(one.result.generations.size(), 2u);
}

TEST(Posterior, SeedChangesTheDraws) {
  PosteriorOptions o = small(2);
  o.overrides.push_back("study.seed=5");
  EXPECT_NE(run_posterior(o).particles_csv, run_posterior(small(2)).particles_csv);
}

TEST(Posterior, WritesItsThreeFilesAndTheSummaryShape) {
  PosteriorOptions o = small(2);
  o.out_dir = hrcsim::testing::fresh_dir("posterior_files");
  const PosteriorRun run = run_posterior(o);
  for (const char* f : {"particles.csv", "generations.csv", "posterior.json"})
    EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/" + f)) << f;
  std::ifstream in(o.out_dir + "/posterior.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["free"].size(), 3u);
  for (const auto& f : j["free"]) {
    EXPECT_LE(f["q05"].get<double>(), f["median"].get<double>());
    EXPECT_LE(f["median"].get<double>(), f["q95"].get<double>());
    EXPECT_GE(f["q05"].get<double>(), f["lo"].get<double>());
    EXPECT_LE(f["q95"].get<double>(), f["hi"].get<double>());
  }
  ASSERT_EQ(j["correlation"].size(), 3u);
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_NEAR(j["correlation"][k][k].get<double>(), 1.0, 1e-12);
  EXPECT_EQ(j["simulations"].get<std::uint64_t>(), run.result.simulations);
  EXPECT_FALSE(j["stopped"].get<std::string>().empty());
}

// Simulation-based calibration at small scale: targets from one study simulated at a known
// truth; the posterior's 90 % interval must cover the truth of each unknown. The two are ones
// the paper's figures identify (the identifiability report): the cube median sets the mean time,
// and the proximity slowdown the Adaptive-vs-Sensor assembly gap.
TEST(Posterior, NinetyPercentIntervalsCoverAKnownTruth) {
  if (hrcsim::testing::sanitized_build())
    GTEST_SKIP() << "a statistical check, run in the plain build";
  PosteriorOptions o;
  o.scenario_file = source_path("scenarios/paper.json");
  o.overrides = {"population.cube_median_s=2.3", "human.proximity_slowdown=0.4"};
  const std::string targets = hrcsim::testing::fresh_dir("posterior_truth") + "/targets.json";
  std::ofstream(targets) << simulated_targets_document(o).dump(2);
  o.overrides.clear(); // the sampler starts from the shipped scenario, not from the truth
  o.targets_file = targets;
  o.free = {"population.cube_median_s=1.5:4", "human.proximity_slowdown=0:1"};
  o.abc.particles = 150;
  o.abc.max_simulations = 3000;
  o.abc.threads = 2;
  const PosteriorRun run = run_posterior(o);
  const auto& free = run.summary["free"];
  for (const auto& [k, truth] : {std::pair{0, 2.3}, std::pair{1, 0.4}}) {
    EXPECT_LE(free[k]["q05"].get<double>(), truth) << free[k].dump();
    EXPECT_GE(free[k]["q95"].get<double>(), truth) << free[k].dump();
  }
  // The interval says something: narrower than the prior for the cube median.
  EXPECT_LT(free[0]["q95"].get<double>() - free[0]["q05"].get<double>(), 0.5 * (4 - 1.5)) << free[0].dump();
}

TEST(Posterior, SimulatedTargetsKeepThePapersShapeWithNewFigures) {
  PosteriorOptions o;
  o.scenario_file = source_path("scenarios/paper.json");
  const auto doc = simulated_targets_document(o);
  const PaperTargets paper = load_targets(source_path("data/paper_targets.json"));
  EXPECT_EQ(doc["differences"].size(), paper.document["differences"].size());
  EXPECT_NE(doc["mean_total_time_s"].get<double>(), 317.0);
  EXPECT_NEAR(doc["mean_total_time_s"].get<double>(), 317.0, 20.0);
  EXPECT_TRUE(doc["differences"][2]["percent"].is_null()) << "a claim the paper gives no figure for stays so";
}

TEST(Posterior, ModelChoiceWritesEachModelsProbabilityAndHoldsTheNullValue) {
  PosteriorOptions o = small(2);
  o.null_model = "human.proximity_slowdown=0";
  const PosteriorRun run = run_posterior(o);
  EXPECT_EQ(run.particles_csv.substr(0, run.particles_csv.find('\n')),
            "human.proximity_slowdown,robot.secondary_chunk_s,sensor.trigger_pick,model,weight,distance");
  EXPECT_EQ(run.generations_csv.substr(0, run.generations_csv.find('\n')),
            "generation,tolerance,acceptance_rate,simulations,ess,p_restricted,p_free");
  for (std::size_t i = 0; i < run.result.particles.size(); ++i)
    if (run.result.models[i] == 0) {
      EXPECT_EQ(run.result.particles[i][0], 0.0) << "the null model holds the slowdown at 0";
    }
  const auto& models = run.summary["models"];
  ASSERT_EQ(models.size(), 2u);
  EXPECT_NEAR(models[0]["probability"].get<double>() + models[1]["probability"].get<double>(), 1.0, 1e-12);
  EXPECT_EQ(models[0]["particles"].get<std::size_t>() + models[1]["particles"].get<std::size_t>(),
            run.result.particles.size());
  EXPECT_EQ(models[0]["name"], "restricted (human.proximity_slowdown = 0)");
  // Labels no CSV reader takes for a missing value (pandas and R read "null" as NA).
  EXPECT_EQ(models[0]["label"], "restricted");
  EXPECT_EQ(models[1]["label"], "free");
  EXPECT_EQ(run.particles_csv.find(",null,"), std::string::npos);
  EXPECT_NE(run.particles_csv.find(",restricted,") == std::string::npos &&
                run.particles_csv.find(",free,") == std::string::npos,
            true);
  // Each probability carries a Wilson interval on the ESS that contains it and is not a point,
  // even for a model with no particle left.
  for (const auto& m : models) {
    const double p = m["probability"].get<double>(), lo = m["probability_low"].get<double>(),
                 hi = m["probability_high"].get<double>();
    EXPECT_LE(lo, p) << m.dump();
    EXPECT_GE(hi, p) << m.dump();
    EXPECT_GT(hi - lo, 0.0) << m.dump();
  }
  PosteriorOptions one = o;
  one.abc.threads = 1;
  EXPECT_EQ(run_posterior(one).particles_csv, run.particles_csv);
}

TEST(Posterior, ModelChoiceRejectsANullPathThatIsNotFree) {
  PosteriorOptions o = small(1);
  for (const char* bad : {"adaptive.lead_s=0", "human.proximity_slowdown", "human.proximity_slowdown=x"}) {
    o.null_model = bad;
    EXPECT_THROW(run_posterior(o), OptionError) << bad;
  }
}

// An interrupted posterior leaves nothing at --out, not even the folder it made, and says how to
// go on (ABC-SMC keeps no journal).
TEST(Posterior, AnInterruptLeavesNoFolderBehind) {
  const std::string parent = hrcsim::testing::fresh_dir("posterior_interrupt");
  PosteriorOptions o = small(1);
  o.out_dir = parent + "/post";
  std::atomic<bool> cancel{true};
  JobControl control;
  control.cancel = &cancel;
  try {
    run_posterior(o, control);
    ADD_FAILURE() << "not interrupted";
  } catch (const Interrupted& e) {
    EXPECT_NE(std::string(e.what()).find("nothing was written to " + o.out_dir +
                                         "; rerun the command to start again"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(o.out_dir));
  EXPECT_FALSE(std::filesystem::exists(o.out_dir + ".journal")) << "no generation finished";
}

// Stopped after two generations (as Ctrl-C would), a posterior says where its finished
// generations are; --resume continues from them to the uninterrupted run's bytes and removes the
// journal. A journal of other sampler options is refused, and --resume needs --out.
TEST(Posterior, ResumeContinuesFromTheJournalToTheUninterruptedBytes) {
  const std::string parent = hrcsim::testing::fresh_dir("posterior_resume");
  PosteriorOptions o = small(2);
  o.abc.recycle = true;
  o.out_dir = parent + "/whole";
  const PosteriorRun whole = run_posterior(o);
  ASSERT_GE(whole.result.generations.size(), 4u);
  EXPECT_FALSE(std::filesystem::exists(o.out_dir + ".journal")) << "removed once the outputs are written";

  o.out_dir = parent + "/cut";
  std::atomic<bool> cancel{false};
  JobControl control;
  control.cancel = &cancel;
  int finished = 0;
  try {
    run_posterior(o, control, [&](const AbcGeneration&) {
      if (++finished == 2)
        cancel = true;
    });
    ADD_FAILURE() << "not interrupted";
  } catch (const Interrupted& e) {
    EXPECT_NE(std::string(e.what()).find("the finished generations are in " + o.out_dir + ".journal"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(o.out_dir));
  ASSERT_TRUE(std::filesystem::exists(o.out_dir + ".journal"));

  // Without --resume the earlier journal is discarded: stopped before a generation of its own,
  // the run has none to offer, whatever file lies beside the folder.
  std::atomic<bool> at_once{true};
  JobControl stop_now;
  stop_now.cancel = &at_once;
  try {
    run_posterior(o, stop_now);
    ADD_FAILURE() << "not interrupted";
  } catch (const Interrupted& e) {
    EXPECT_NE(std::string(e.what()).find("rerun the command to start again"), std::string::npos) << e.what();
  }

  PosteriorOptions other = o;
  other.resume = true;
  other.abc.particles += 1;
  EXPECT_THROW(run_posterior(other), PartError);
  EXPECT_FALSE(std::filesystem::exists(o.out_dir)) << "a refused journal leaves no folder";

  o.resume = true;
  const PosteriorRun resumed = run_posterior(o);
  EXPECT_EQ(resumed.particles_csv, whole.particles_csv);
  EXPECT_EQ(resumed.generations_csv, whole.generations_csv);
  EXPECT_EQ(resumed.summary.dump(), whole.summary.dump());
  EXPECT_EQ(hrcsim::testing::slurp(o.out_dir + "/posterior.json"), hrcsim::testing::slurp(parent + "/whole/posterior.json"));
  EXPECT_FALSE(std::filesystem::exists(o.out_dir + ".journal"));

  o.out_dir.clear();
  EXPECT_THROW(run_posterior(o), OptionError);
}
