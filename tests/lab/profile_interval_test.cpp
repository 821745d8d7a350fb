// The profile interval's walk on objectives with known answers: a parabola crosses the margin
// where it should, a flat profile is bounded by the prior, a profile that jumps at the fit has
// not moved, and a bound reached first ends its side there. None of the last three is
// "identified".
#include "jobs/calibrate_job.hpp"
#include "lab/calibration.hpp"
#include "stats/error.hpp"

#include "../support/cli.hpp"
#include "../support/scenarios.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>

namespace hrcsim::lab {
namespace {

TEST(ProfileInterval, AParabolaCrossesTheMarginWhereItRisesByIt) {
  // (x - 2)^2 rises by 1 at x = 1 and x = 3; steps of 1.25 from 2 overshoot, the bisections and
  // the interpolation find the crossings.
  int calls = 0;
  const auto at = [&](double x) {
    ++calls;
    return (x - 2) * (x - 2);
  };
  const ProfileInterval p = profile_interval(at, 2.0, 0.0, 10.0, 1.25, 1.0, 0.0, 8);
  EXPECT_NEAR(p.lower, 1.0, 0.01);
  EXPECT_NEAR(p.upper, 3.0, 0.01);
  EXPECT_EQ(p.status, "identified");
  EXPECT_TRUE(p.identified);
  EXPECT_FALSE(p.lower_bounded || p.upper_bounded);
  EXPECT_EQ(p.grid.size(), static_cast<std::size_t>(calls) + 1) << "every probe and the fit";
  EXPECT_TRUE(std::is_sorted(p.grid.begin(), p.grid.end()));
}

TEST(ProfileInterval, AFlatProfileIsBoundedByThePriorNotIdentified) {
  const ProfileInterval p = profile_interval([](double) { return 0.5; }, 4.0, 1.0, 15.0, 14.0 / 6, 1.5, 0.5);
  EXPECT_EQ(p.lower, 1.0);
  EXPECT_EQ(p.upper, 15.0);
  EXPECT_TRUE(p.lower_bounded && p.upper_bounded);
  EXPECT_EQ(p.status, "bounded by the prior");
  EXPECT_FALSE(p.identified);
}

TEST(ProfileInterval, AFitAtItsBoundIsBoundedOnThatSide) {
  // The fit sits at the lower bound (the fast robot): that side ends there, whatever the other.
  const ProfileInterval p = profile_interval([](double x) { return 10 * (x - 1); }, 1.0, 1.0, 25.0, 4.0, 1.0, 0.0);
  EXPECT_EQ(p.lower, 1.0);
  EXPECT_TRUE(p.lower_bounded);
  EXPECT_FALSE(p.upper_bounded);
  EXPECT_NEAR(p.upper, 1.1, 0.01);
  EXPECT_EQ(p.status, "bounded by the prior");
}

TEST(ProfileInterval, AProfileThatJumpsAtTheFitHasNotMoved) {
  // Within the margin only at the fit itself: every probe, however close, is out.
  const auto at = [](double x) { return x == 2.0 ? 0.0 : 50.0; };
  const ProfileInterval p = profile_interval(at, 2.0, 0.0, 4.0, 0.5, 1.0, 0.0);
  EXPECT_EQ(p.status, "not moved");
  EXPECT_FALSE(p.identified);
  EXPECT_LT(p.upper - p.lower, 0.5 / 16 * 2) << "below the walk's resolution";
}


// A calibration of two unknowns small enough for a unit test, its report in `dir`.
CalibrateJobOptions small_calibration(const std::string& dir, int evaluations) {
  CalibrateJobOptions o;
  o.scenario_file = hrcsim::testing::source_path("scenarios/paper.json");
  o.overrides = {"study.subjects=12"};
  o.free = {"human.proximity_slowdown=0:1", "robot.return_s=1:15"};
  o.starts = 1;
  o.max_evaluations = evaluations;
  o.replications = 2;
  o.holdout = 0;
  o.profile_points = 3;
  o.profile_evaluations = 3;
  o.threads = 2;
  o.report = dir + "/report.json";
  return o;
}

// Through calibrate --report: every profile has a status, its widths, and with a posterior
// summary the posterior's 90 % width over the prior's.
TEST(ProfileInterval, TheCalibrationReportStatesStatusAndWidths) {
  const std::string dir = hrcsim::testing::fresh_dir("profile_report");
  std::ofstream(dir + "/posterior.json")
      << R"({"free": [{"path": "human.proximity_slowdown", "q05": 0.4, "q95": 0.7},
                      {"path": "robot.return_s", "q05": 2, "q95": 13}]})";
  CalibrateJobOptions o = small_calibration(dir, 10);
  o.posterior_summary = dir + "/posterior.json";
  run_calibration(o);
  std::ifstream in(o.report);
  const auto report = nlohmann::json::parse(in);
  const auto& profiles = report["identifiability"]["profiles"];
  ASSERT_EQ(profiles.size(), 2u);
  for (const auto& p : profiles) {
    const std::string status = p["status"];
    EXPECT_TRUE(status == "identified" || status == "bounded by the prior" || status == "not moved") << status;
    EXPECT_EQ(p["identified"], status == "identified");
    EXPECT_LE(p["lower"].get<double>(), p["fitted"].get<double>());
    EXPECT_GE(p["upper"].get<double>(), p["fitted"].get<double>());
  }
  EXPECT_EQ(profiles[0]["prior_width"], 1.0);
  EXPECT_NEAR(profiles[0]["posterior_width_90"].get<double>(), 0.3, 1e-12);
  EXPECT_NEAR(profiles[1]["posterior_to_prior"].get<double>(), 11.0 / 14, 1e-12);
  // A posterior summary that is not one: a DataError naming it.
  std::ofstream(dir + "/bad.json") << R"({"free": [{"path": "x"}]})";
  o.posterior_summary = dir + "/bad.json";
  EXPECT_THROW(run_calibration(o), hrcsim::stats::DataError);
}

// --inside-posterior: the fit searches each unknown's posterior 90 % interval only (cut to the
// prior's support), says so per parameter, and the profiles still walk the whole support.
TEST(ProfileInterval, InsidePosteriorKeepsTheFitInsideTheNinetyPercentIntervals) {
  const std::string dir = hrcsim::testing::fresh_dir("inside_posterior");
  std::ofstream(dir + "/posterior.json")
      << R"({"free": [{"path": "human.proximity_slowdown", "q05": 0.6, "q95": 0.7},
                      {"path": "robot.return_s", "q05": 0.5, "q95": 3}]})";
  CalibrateJobOptions o = small_calibration(dir, 12);
  o.inside_posterior = dir + "/posterior.json";
  const CalibrationRun run = run_calibration(o);
  ASSERT_EQ(run.fit.values.size(), 2u);
  EXPECT_GE(run.fit.values[0], 0.6);
  EXPECT_LE(run.fit.values[0], 0.7);
  EXPECT_GE(run.fit.values[1], 1.0) << "the support's lower bound, above the posterior's q05";
  EXPECT_LE(run.fit.values[1], 3.0);
  std::ifstream in(o.report);
  const auto report = nlohmann::json::parse(in);
  EXPECT_EQ(report["search"]["inside_posterior"], o.inside_posterior);
  const auto& parameters = report["parameters"];
  EXPECT_EQ(parameters[0]["search_lower"], 0.6);
  EXPECT_EQ(parameters[0]["search_upper"], 0.7);
  EXPECT_EQ(parameters[1]["search_lower"], 1.0);
  EXPECT_EQ(parameters[1]["lower"], 1.0);
  EXPECT_EQ(parameters[1]["upper"], 15.0) << "the prior's support is still reported as such";
  // The profiles walk the prior's support and read the widths from the same file.
  const auto& profiles = report["identifiability"]["profiles"];
  EXPECT_EQ(profiles[0]["prior_width"], 1.0);
  EXPECT_NEAR(profiles[0]["posterior_width_90"].get<double>(), 0.1, 1e-12);
  // A posterior that lacks an unknown the fit moves: refused before any simulation.
  std::ofstream(dir + "/other.json") << R"({"free": [{"path": "robot.return_s", "q05": 2, "q95": 3}]})";
  o.inside_posterior = dir + "/other.json";
  try {
    run_calibration(o);
    ADD_FAILURE() << "expected a DataError";
  } catch (const hrcsim::stats::DataError& e) {
    EXPECT_NE(std::string(e.what()).find("no posterior interval for human.proximity_slowdown"), std::string::npos)
        << e.what();
  }
}

} // namespace
} // namespace hrcsim::lab
