#include "jobs/calibrate_job.hpp"
#include "lab/job.hpp"
#include "lab/priors.hpp"
#include "sim/scenario.hpp"

#include "../support/cli.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

using namespace hrcsim::lab;

namespace {

std::string write_priors(const std::string& name, const std::string& text) {
  const std::string path = hrcsim::testing::fresh_dir("priors_" + name) + "/priors.json";
  std::ofstream(path) << text;
  return path;
}

std::string load_error(const std::string& name, const std::string& text) {
  const std::string path = write_priors(name, text);
  try {
    load_priors(path);
  } catch (const ScenarioError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_EQ(message.rfind(path, 0), 0u) << "the message names the file: " << message;
    return message;
  }
  ADD_FAILURE() << name << ": no error";
  return "";
}

} // namespace

TEST(Priors, TheShippedFileGivesEveryCalibratedUnknownAPriorWithASource) {
  const PriorSet priors = shipped_priors();
  ASSERT_EQ(priors.entries.size(), 8u);
  for (const auto& e : priors.entries) {
    SCOPED_TRACE(e.path);
    EXPECT_GT(e.source.size(), 20u);
    EXPECT_FALSE(e.reason.empty());
  }
  // The robot's motion times start where a SCORBOT-ER 4u can move at all (docs/human_model.md).
  const auto& deliver = priors.entries[3];
  EXPECT_EQ(deliver.path, "robot.deliver_s");
  EXPECT_EQ(deliver.prior.lower(), 3.0);
  EXPECT_NEAR(deliver.prior.median(), 6.06, 0.01); // 6 before the truncation at 3 s
  // The problem calibrate and posterior start from takes the supports and shapes.
  std::string targets;
  const auto problem = calibration_problem("", {}, "", {}, "", targets);
  ASSERT_EQ(problem.parameters.size(), 8u);
  EXPECT_EQ(problem.parameters[3].path, "robot.deliver_s");
  EXPECT_EQ(problem.parameters[3].lower, 3.0);
  EXPECT_EQ(problem.parameters[3].shape.kind, hrcsim::stats::PriorShape::Kind::lognormal);
  EXPECT_NEAR(problem.parameters[3].shape.location, std::log(6.0), 1e-15);
  EXPECT_NE(problem.priors_file.find("priors.json"), std::string::npos);
}

// The shipped default point (data/calibrated.json, which scenarios/paper.json includes) lies inside
// the shipped posterior's central 90 % for every unknown: the answers at the point (--point,
// replicate's one study) are at a point the posterior finds credible.
TEST(Priors, TheShippedCalibratedPointLiesInsideTheShippedPosteriorsNinetyPercent) {
  const auto scenario = hrcsim::sim::load_scenario(shipped_file("scenarios/paper.json"), {});
  std::ifstream in(shipped_file("data/posterior/posterior.json"));
  const auto posterior = nlohmann::json::parse(in);
  ASSERT_EQ(posterior["free"].size(), 8u);
  for (const auto& f : posterior["free"]) {
    const std::string path = f["path"];
    const nlohmann::json* value = hrcsim::sim::numeric_value(scenario, path);
    ASSERT_NE(value, nullptr) << path;
    EXPECT_GE(value->get<double>(), f["q05"].get<double>()) << path;
    EXPECT_LE(value->get<double>(), f["q95"].get<double>()) << path;
  }
}

TEST(Priors, FreeBoxesAreUniformAndExcludeAPriorsFile) {
  std::string targets;
  const auto problem = calibration_problem("", {}, "", {"robot.deliver_s=1:25"}, "", targets);
  ASSERT_EQ(problem.parameters.size(), 1u);
  EXPECT_EQ(problem.parameters[0].shape.kind, hrcsim::stats::PriorShape::Kind::uniform);
  EXPECT_TRUE(problem.priors_file.empty());
  EXPECT_THROW(calibration_problem("", {}, "", {"robot.deliver_s=1:25"}, "x.json", targets), OptionError);
}

TEST(Priors, BadFilesGetOneLineNamingTheEntryAndField) {
  const std::string entry = R"("path": "robot.deliver_s", "lower": 3, "upper": 25, "source": "datasheet")";
  EXPECT_NE(load_error("json", "{\"priors\": [").find("malformed JSON"), std::string::npos);
  EXPECT_NE(load_error("empty", R"({"priors": []})").find("priors: expected a non-empty list"), std::string::npos);
  EXPECT_NE(load_error("top", R"({"prior": []})").find("did you mean 'priors'"), std::string::npos);
  const std::string misspelt =
      load_error("misspelt", R"({"priors": [{"distribution": "lognormal", "median": 6, "logsd": 0.3, )" + entry + "}]}");
  EXPECT_NE(misspelt.find("priors[0] (robot.deliver_s).logsd: unknown key for a lognormal prior (did you mean 'log_sd'?)"),
            std::string::npos)
      << misspelt;
  EXPECT_NE(load_error("nosource", R"({"priors": [{"path": "a.b", "distribution": "uniform", "lower": 0, "upper": 1}]})")
                .find("priors[0] (a.b).source: missing"),
            std::string::npos);
  EXPECT_NE(load_error("blanksource",
                       R"({"priors": [{"path": "a.b", "distribution": "uniform", "lower": 0, "upper": 1, "source": " "}]})")
                .find(".source: expected where the prior comes from"),
            std::string::npos);
  EXPECT_NE(load_error("kind", R"({"priors": [{"distribution": "gamma", )" + entry + "}]}")
                .find(".distribution: expected uniform, normal or lognormal, got \"gamma\""),
            std::string::npos);
  EXPECT_NE(load_error("sd", R"({"priors": [{"distribution": "normal", "mean": 6, "sd": -1, )" + entry + "}]}")
                .find("expected a finite location and a positive finite scale"),
            std::string::npos);
  EXPECT_NE(load_error("median", R"({"priors": [{"distribution": "lognormal", "median": 0, "log_sd": 1, )" + entry + "}]}")
                .find(".median: expected a number above 0"),
            std::string::npos);
  EXPECT_NE(load_error("type", R"({"priors": [{"distribution": "uniform", "path": "a.b", "lower": "3", "upper": 25, "source": "x"}]})")
                .find(".lower: expected a finite number, got \"3\""),
            std::string::npos);
  EXPECT_NE(load_error("twice", R"({"priors": [{"distribution": "uniform", )" + entry + R"(}, {"distribution": "uniform", )" +
                                    entry + "}]}")
                .find("priors[1].path: robot.deliver_s has a prior already"),
            std::string::npos);
}
