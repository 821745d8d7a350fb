#include "sim/error.hpp"
#include "sim/scenario.hpp"
#include "common/suggest.hpp"

#include "../support/scenarios.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using namespace hrcsim::sim;
using hrcsim::edit_distance;
using hrcsim::nearest;
using hrcsim::testing::deterministic;
using hrcsim::testing::deterministic_document;
using hrcsim::testing::source_path;

namespace {
std::string error_of(const nlohmann::json& doc, const std::vector<std::string>& overrides = {}) {
  try {
    scenario_from_json(doc, "s.json", overrides);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(no error)";
}
} // namespace

TEST(Scenario, PaperScenarioLoadsWithThePaperNumbers) {
  const Scenario s = load_scenario(source_path("scenarios/paper.json"));
  EXPECT_EQ(s.study.subjects, 80);
  EXPECT_EQ(s.task.cycles, 5);
  EXPECT_EQ(s.task.cubes_per_cycle, 20);
  EXPECT_EQ(s.timing.interval_s, 70.0);
  EXPECT_EQ(s.sensor.trigger_pick, 13);
  EXPECT_EQ(s.study.models.size(), 3u);
  EXPECT_GT(s.population.cube_median_s, 0.0) << "came from the included data file";
  EXPECT_EQ(s.resolved["timing"]["interval"], 70.0);
}

TEST(Scenario, EveryKeyIsDocumentedInTheScenarioReadme) {
  std::ifstream in(source_path("scenarios/README.md"));
  ASSERT_TRUE(in) << "scenarios/README.md is missing";
  std::stringstream text;
  text << in.rdbuf();
  for (const auto& path : scenario_key_paths())
    EXPECT_NE(text.str().find("`" + path + "`"), std::string::npos) << path << " undocumented";
}

TEST(Scenario, OverridesReachAnyValue) {
  const Scenario s = deterministic({"timing.interval=55.5", "timing.anchor=handover",
                                    "study.models=[\"adaptive\"]"});
  EXPECT_EQ(s.timing.interval_s, 55.5);
  EXPECT_EQ(s.timing.anchor, TimingAnchor::handover);
  ASSERT_EQ(s.study.models.size(), 1u);
  EXPECT_EQ(s.study.models[0], Model::adaptive);
}

TEST(Scenario, WeightGroupsAreNormalisedAndDtDerived) {
  const Scenario s = deterministic({"adaptive.weights.alpha=2", "adaptive.weights.beta=1",
                                    "adaptive.weights.gamma=1"});
  EXPECT_DOUBLE_EQ(s.adaptive.weights.alpha, 0.5);
  EXPECT_DOUBLE_EQ(s.adaptive.population_mean_s, 2.0); // median 2, both CVs 0
}

// Overrides layered on a loaded scenario (a posterior draw, a number of subjects) must give what
// loading the file with them gives: the derived D_T follows a drawn population. The resolved
// document holds the D_T derived before them (median 2 -> 2 s, where median 3 gives 3 s).
TEST(Scenario, OverridesOnTheOverridableDocumentRederiveDt) {
  const Scenario base = deterministic();
  ASSERT_EQ(base.derived, std::vector<std::string>{"adaptive.population_mean_s"});
  const Scenario again = scenario_from_json(overridable_document(base), "t", {"population.cube_median_s=3"}, "");
  EXPECT_DOUBLE_EQ(again.adaptive.population_mean_s, 3.0);
  EXPECT_EQ(again.adaptive.population_mean_s, deterministic({"population.cube_median_s=3"}).adaptive.population_mean_s);
  const Scenario stale = scenario_from_json(base.resolved, "t", {"population.cube_median_s=3"}, "");
  EXPECT_DOUBLE_EQ(stale.adaptive.population_mean_s, 2.0) << "the trap overridable_document avoids";
  // A D_T the document sets is kept, not re-derived.
  const Scenario fixed = deterministic({"adaptive.population_mean_s=2.5"});
  EXPECT_TRUE(fixed.derived.empty());
  EXPECT_DOUBLE_EQ(
      scenario_from_json(overridable_document(fixed), "t", {"population.cube_median_s=3"}, "").adaptive.population_mean_s,
      2.5);
}

TEST(Scenario, UnknownKeySuggestsTheNearestOne) {
  auto doc = deterministic_document();
  doc["task"]["cubes_per_cylce"] = 20;
  EXPECT_EQ(error_of(doc),
            "s.json: task.cubes_per_cylce: unknown key (did you mean 'task.cubes_per_cycle'?)");
}

TEST(Scenario, BadValuesNameTheFileThePathAndWhatWasExpected) {
  struct Case {
    std::string override_;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"robot.deliver_s=0", "--set: robot.deliver_s: expected a number > 0, got 0"},
      {"human.take_s=-1", "--set: human.take_s: expected a number > 0, got -1"},
      {"population.cube_cv=-0.1", "--set: population.cube_cv: expected a number in [0, 5], got -0.1"},
      {"timing.interval=0", "--set: timing.interval: expected a number > 0, got 0"},
      {"study.subjects=0", "--set: study.subjects: expected an integer in [1, 1e+06], got 0"},
      {"task.cycles=2.5", "--set: task.cycles: expected an integer in [1, 1000], got 2.5"},
      {"timing.interval=\"70\"", "--set: timing.interval: expected a number > 0, got \"70\""},
      {"timing.anchor=handovr",
       "--set: timing.anchor: expected one of \"task_start\" \"handover\", got \"handovr\" (did you "
       "mean \"handover\"?)"},
      {"study.models=[\"timing\",\"sensr\"]",
       "--set: study.models: unknown model \"sensr\", expected a non-empty list of distinct models "
       "from \"timing\", \"sensor\", \"adaptive\", got [\"timing\",\"sensr\"] (did you mean "
       "\"sensor\"?)"},
      {"sensor.trigger_pick=0", "--set: sensor.trigger_pick: expected an integer in [1, 10000], got 0"},
      {"sensor.trigger_pick=5",
       "s.json: sensor.trigger_pick: expected an integer in [1, task.cubes_per_cycle = 4], got 5"},
      {"timing.intervall=3", "--set timing.intervall: unknown key (did you mean 'timing.interval'?)"},
      {"timing=3", "--set timing: is a group of keys, not a value"},
      {"novalue", "--set novalue: expected key.path=value"},
  };
  for (const auto& c : cases)
    EXPECT_EQ(error_of(deterministic_document(), {c.override_}), c.message) << c.override_;
}

TEST(Scenario, WeightsSummingToZeroAreRejected) {
  EXPECT_EQ(error_of(deterministic_document(),
                     {"adaptive.weights.alpha=0", "adaptive.weights.beta=0",
                      "adaptive.weights.gamma=0"}),
            "s.json: adaptive.weights (alpha, beta, gamma): weights sum to zero; at least one must "
            "be positive");
}

TEST(Scenario, WrongTypeInTheFileNamesTheFile) {
  auto doc = deterministic_document();
  doc["task"] = 5;
  EXPECT_EQ(error_of(doc), "s.json: task: expected an object, got 5");
  doc = deterministic_document();
  doc["robot"]["return_s"] = true;
  EXPECT_EQ(error_of(doc), "s.json: robot.return_s: expected a number > 0, got true");
}

TEST(Scenario, MalformedJsonGivesLineAndColumn) {
  const std::string path = ::testing::TempDir() + "/broken.json";
  std::ofstream(path) << "{\n  \"task\": {\"cycles\": 5,}\n}\n";
  try {
    load_scenario(path);
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path + ": malformed JSON: parse error at line 2, column 24", 0), 0u)
        << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line";
  }
}

TEST(Scenario, MissingFileIsAClearError) {
  EXPECT_THROW(
      {
        try {
          load_scenario("/nonexistent/x.json");
        } catch (const ScenarioError& e) {
          EXPECT_STREQ(e.what(), "/nonexistent/x.json: cannot open scenario file");
          throw;
        }
      },
      ScenarioError);
}

TEST(Suggest, NearestOnlyForPlausibleTypos) {
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(nearest("intervl", {"interval", "anchor"}), "interval");
  EXPECT_EQ(nearest("zzz", {"interval", "anchor"}), std::nullopt);
}

TEST(ScenarioGuards, ExpectedRoundLengthIsTheClockOrTheHumanWork) {
  // Human: deliver 3 + 2 cycles x (take 1 + attach 1 + 4 cubes x 2 s) = 23 s; Timing clock:
  // (2 - 1) x 12 + 3 + 10 = 25 s.
  EXPECT_EQ(expected_round_s(deterministic()), 25.0);
  EXPECT_EQ(expected_round_s(deterministic({"study.models=[\"sensor\"]"})), 23.0);
  EXPECT_EQ(expected_round_s(deterministic({"timing.interval=5"})), 23.0);
  // Learning shortens the second cycle's cubes by 2^-1: 3 + 10 + (2 + 4) = 19 s.
  EXPECT_EQ(expected_round_s(deterministic({"study.models=[\"sensor\"]",
                                            "population.learning_exponent=1"})), 19.0);
}

TEST(ScenarioGuards, MeaninglessValuesAreRejectedAndDoubtfulOnesWarned) {
  EXPECT_THROW(deterministic({"timing.interval=2.5"}), ScenarioError); // deliver is 3 s
  try {
    deterministic({"limits.horizon_s=24"});
    FAIL() << "expected ScenarioError";
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(e.what(), "test.json: limits.horizon_s: a round is expected to take at least "
                           "about 25 s, more than the horizon of 24 s; raise limits.horizon_s or "
                           "shorten the task");
  }
  // One robot cycle is deliver 3 + take 1 + return 2 = 6 s.
  EXPECT_TRUE(deterministic({"timing.interval=6"}).warnings.empty());
  const auto warned = deterministic({"timing.interval=5"}).warnings;
  ASSERT_EQ(warned.size(), 1u);
  EXPECT_EQ(warned[0].path, "timing.interval");
  EXPECT_EQ(warned[0].message, "test.json: timing.interval: 5 s is shorter than one robot cycle "
                               "(robot.deliver_s + human.take_s + robot.return_s = 6 s), so Timing "
                               "deliveries fall behind its clock");
  // Not a Timing study: the interval is not used, so it is not warned about.
  EXPECT_TRUE(deterministic({"timing.interval=5", "study.models=[\"sensor\"]"}).warnings.empty());
}

TEST(Scenario, ResolvedDocumentLoadsBackToExactlyItself) {
  // Found by fuzzing: normalising (0.5, 2.3, 0.2) gives weights whose sum is 1 only up to
  // rounding, and normalising those again moved their last bits, so a scenario recorded in an
  // output did not reproduce the run it came from.
  const Scenario once = deterministic({"adaptive.weights.epsilon=2.3"});
  const Scenario twice = scenario_from_json(once.resolved, "again.json");
  EXPECT_EQ(twice.resolved, once.resolved);
  EXPECT_EQ(twice.adaptive.weights.epsilon, once.adaptive.weights.epsilon);
  EXPECT_DOUBLE_EQ(once.adaptive.weights.epsilon, 2.3 / 3.0);
}

namespace {
// A scenario file written into a fresh folder, for the layering tests.
std::string write_scenario(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "hrcsim_scenario_test";
  std::filesystem::create_directories(dir);
  const auto path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}
} // namespace

TEST(ScenarioBase, AFileWithoutIncludeLayersOverTheCalibratedPaperScenario) {
  const std::string paper = source_path("scenarios/paper.json");
  const Scenario calibrated = load_scenario(paper);
  const Scenario layered =
      load_scenario(write_scenario("layer.json", R"({"timing": {"interval": 60}})"), {}, paper);
  EXPECT_EQ(layered.timing.interval_s, 60.0);
  // Every other value is the calibrated one, bit for bit.
  nlohmann::json expected = calibrated.resolved;
  expected["timing"]["interval"] = 60.0;
  EXPECT_EQ(layered.resolved, expected);
  EXPECT_NE(layered.base.find("paper (the shipped calibrated scenario"), std::string::npos)
      << layered.base;
  // A library caller without a default base keeps the uncalibrated defaults, and says so.
  const Scenario bare = load_scenario(write_scenario("layer.json", R"({"timing": {"interval": 60}})"));
  EXPECT_EQ(bare.population.cube_median_s, PopulationParams{}.cube_median_s);
  EXPECT_EQ(bare.base, "none (the uncalibrated defaults)");
}

TEST(ScenarioBase, BaseNoneStartsFromTheDefaultsAndIncludeReplacesTheBase) {
  const std::string paper = source_path("scenarios/paper.json");
  const Scenario none = load_scenario(
      write_scenario("none.json", R"({"base": "none", "timing": {"interval": 60}})"), {}, paper);
  EXPECT_EQ(none.population.cube_median_s, PopulationParams{}.cube_median_s);
  EXPECT_EQ(none.robot.deliver_s, RobotParams{}.deliver_s);
  EXPECT_EQ(none.base, "none (the uncalibrated defaults)");
  const Scenario included = load_scenario(paper, {}, paper);
  EXPECT_EQ(included.base, R"(include ["../data/calibrated.json"])");
  const Scenario said = load_scenario(write_scenario("said.json", R"({"base": "paper"})"), {}, paper);
  EXPECT_EQ(said.resolved, load_scenario(paper).resolved);
}

TEST(ScenarioBase, ABadBaseIsAnErrorNamingTheKey) {
  const std::string paper = source_path("scenarios/paper.json");
  const auto error = [&](const std::string& text) {
    try {
      load_scenario(write_scenario("bad.json", text), {}, paper);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error(R"({"base": "pap"})").find(R"(bad.json: base: expected "paper")"),
            std::string::npos);
  EXPECT_NE(error(R"({"base": "none", "include": "x.json"})")
                .find("give either \"include\" or \"base\", not both"),
            std::string::npos);
  EXPECT_NE(error(R"({"bsae": "none"})").find("did you mean 'base'"), std::string::npos);
}

TEST(ScenarioBase, EveryKeyNamesWhereItsValueCameFrom) {
  const std::string paper = source_path("scenarios/paper.json");
  const std::string file = write_scenario("origin.json", R"({"timing": {"interval": 60}})");
  const auto keys = resolve_with_origins(file, {"adaptive.lead_s=1"}, paper);
  ASSERT_EQ(keys.size(), scenario_key_paths().size());
  std::map<std::string, std::string> from;
  for (const auto& k : keys)
    from[k.path] = k.origin;
  EXPECT_EQ(from["timing.interval"], file);
  EXPECT_EQ(from["adaptive.lead_s"], "--set");
  EXPECT_EQ(from["study.subjects"], std::filesystem::path(paper).lexically_normal().string());
  EXPECT_EQ(from["robot.deliver_s"],
            std::filesystem::path(source_path("data/calibrated.json")).lexically_normal().string());
  EXPECT_EQ(from["limits.horizon_s"], "default");
  EXPECT_EQ(from["adaptive.population_mean_s"], "derived");
}

TEST(ScenarioKeys, EveryKeyHasAUnitAMeaningAndASource) {
  for (const auto& d : scenario_key_docs()) {
    EXPECT_TRUE(d.unit == "s" || d.unit == "-") << d.path << ": " << d.unit;
    EXPECT_NE(d.meaning, "(undocumented)") << d.path;
    EXPECT_FALSE(d.source.empty()) << d.path;
    EXPECT_FALSE(d.valid.empty()) << d.path;
  }
  // The defaults come from the code's own structs.
  const auto docs = scenario_key_docs();
  EXPECT_EQ(docs.front().path, "study.subjects");
  EXPECT_EQ(docs.front().default_value, "80");
}
