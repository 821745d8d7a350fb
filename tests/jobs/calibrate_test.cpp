// calibrate on lab::run_farm: its starts and then its profiles are farmed tasks, journalled as
// they finish. A run stopped after any task (in the starts or in the profiles) keeps the finished
// ones in its journals, writes nothing, and resumed writes the uninterrupted run's bytes.
#include "jobs/calibrate_job.hpp"
#include "jobs/parts.hpp"
#include "lab/calibration.hpp"

#include "../support/cli.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

using namespace hrcsim::lab;

namespace {

CalibrateJobOptions small_fit(const std::string& dir) {
  CalibrateJobOptions o;
  o.scenario_file = hrcsim::testing::source_path("scenarios/paper.json");
  o.overrides = {"study.subjects=6"};
  o.free = {"population.cube_median_s=2:4", "robot.deliver_s=2:6"};
  o.replications = 2;
  o.max_evaluations = 8;
  o.starts = 2;
  o.global_evaluations = 6;
  o.threads = 2;
  o.holdout = 0;
  o.profile_points = 3;
  o.profile_evaluations = 3;
  o.out = dir + "/fit.json";
  o.report = dir + "/report.json";
  return o;
}

std::string contents(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

} // namespace

TEST(CalibrateJob, StoppedAtAnyTaskAndResumedWritesTheUninterruptedBytes) {
  const std::string whole_dir = hrcsim::testing::fresh_dir("calibrate_whole");
  std::vector<std::pair<std::size_t, std::size_t>> progress;
  JobControl watched;
  watched.progress = [&](std::size_t done, std::size_t total) { progress.emplace_back(done, total); };
  const CalibrationRun whole = run_calibration(small_fit(whole_dir), watched);
  // The three starts and the two profiles count as one run of five tasks.
  EXPECT_EQ(progress, (std::vector<std::pair<std::size_t, std::size_t>>{{1, 5}, {2, 5}, {3, 5}, {4, 5}, {5, 5}}));
  ASSERT_TRUE(whole.identifiability.has_value());
  ASSERT_EQ(whole.identifiability->profiles.size(), 2u);
  const std::string fitted = contents(whole_dir + "/fit.json"), report = contents(whole_dir + "/report.json");
  EXPECT_FALSE(std::filesystem::exists(whole_dir + "/report.json.journal")); // removed once done
  EXPECT_EQ(whole.report.at("evaluations"), whole.fit.evaluations);
  EXPECT_EQ(whole.fit.best_start, whole.report.at("best_start").get<int>());

  // Three starts (the global search's, the scenario's values, one Halton point), then two
  // profiles: progress calls 1-3, then 1-2. Stop after each of the five in turn.
  for (int stop_at = 1; stop_at <= 5; ++stop_at) {
    const std::string dir = hrcsim::testing::fresh_dir("calibrate_stop_" + std::to_string(stop_at));
    std::atomic<bool> stop{false};
    int calls = 0;
    JobControl control;
    control.cancel = &stop;
    control.progress = [&](std::size_t, std::size_t) {
      if (++calls == stop_at)
        stop = true;
    };
    CalibrateJobOptions o = small_fit(dir);
    if (stop_at < 5) { // the fifth call is the last task's: the run completes
      EXPECT_THROW(run_calibration(o, control), Interrupted) << "stopped at " << stop_at;
      EXPECT_FALSE(std::filesystem::exists(o.report));
      EXPECT_FALSE(std::filesystem::exists(o.out));
      const bool in_profiles = stop_at > 3;
      EXPECT_EQ(read_part(o.report + ".journal").rows.size(), in_profiles ? 3u : static_cast<std::size_t>(stop_at));
      if (in_profiles) {
        EXPECT_EQ(read_part(o.report + ".profiles.journal").rows.size(), static_cast<std::size_t>(stop_at - 3));
      }
      o.resume = true;
      run_calibration(o);
    } else {
      run_calibration(o, control);
    }
    EXPECT_EQ(contents(o.out), fitted) << "stopped at " << stop_at;
    EXPECT_EQ(contents(o.report), report) << "stopped at " << stop_at;
    EXPECT_FALSE(std::filesystem::exists(o.report + ".journal"));
    EXPECT_FALSE(std::filesystem::exists(o.report + ".profiles.journal"));
  }
}

TEST(CalibrateJob, AJournalOfAnotherFitIsRefusedAndResumeNeedsAFile) {
  const std::string dir = hrcsim::testing::fresh_dir("calibrate_foreign");
  std::atomic<bool> stop{false};
  JobControl control;
  control.cancel = &stop;
  control.progress = [&](std::size_t, std::size_t) { stop = true; };
  CalibrateJobOptions o = small_fit(dir);
  EXPECT_THROW(run_calibration(o, control), Interrupted);
  o.resume = true;
  o.replications = 3; // another objective: the journal's starts are not this fit's
  try {
    run_calibration(o);
    ADD_FAILURE() << "a foreign journal was used";
  } catch (const PartError& e) {
    EXPECT_EQ(std::string(e.what()), o.report + ".journal: the journal belongs to a different calibration or shard; "
                                                 "delete it or run without --resume");
  }
  CalibrateJobOptions none = small_fit(dir);
  none.out.clear();
  none.report.clear();
  none.resume = true;
  EXPECT_THROW(run_calibration(none), OptionError);
}

TEST(Calibration, StartAndProfileTextsReadBackBitForBit) {
  StartFit s;
  s.start = -1;
  s.values = {0.1, 1.0 / 3.0};
  s.objective = 2.0 / 7.0;
  s.evaluations = 17;
  const StartFit back = read_start_fit(start_fit_text(s), 2);
  EXPECT_EQ(back.start, -1);
  EXPECT_EQ(back.values, s.values);
  EXPECT_EQ(back.objective, s.objective);
  EXPECT_EQ(back.evaluations, 17);
  ProfileInterval p;
  p.grid = {1.0, 1.5, 2.0 / 3.0};
  p.objective = {3.0, 0.1, 4.0};
  p.lower = 1.2;
  p.upper = 1.0 / 7.0;
  p.upper_bounded = true;
  p.status = "bounded by the prior";
  const ProfileInterval q = read_profile(profile_text(p));
  EXPECT_EQ(q.grid, p.grid);
  EXPECT_EQ(q.objective, p.objective);
  EXPECT_EQ(q.lower, p.lower);
  EXPECT_EQ(q.upper, p.upper);
  EXPECT_FALSE(q.lower_bounded);
  EXPECT_TRUE(q.upper_bounded);
  EXPECT_EQ(q.status, p.status);
  EXPECT_FALSE(q.identified);
}
