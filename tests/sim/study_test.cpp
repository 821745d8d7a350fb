// Invariants on random scenarios, and the study's use of random streams.
#include "sim/study.hpp"

#include "../support/scenarios.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

using namespace hrcsim::sim;

namespace {

// Records the trace of one round for the invariant checks.
struct TraceLog final : TraceSink {
  std::vector<TraceEvent> events;
  void begin_round(int, int, Model) override { events.clear(); }
  void on_event(const TraceEvent& e) override { events.push_back(e); }
};

Scenario random_scenario(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  auto between = [&](double a, double b) { return a + (b - a) * u(rng); };
  const int cubes = 1 + static_cast<int>(u(rng) * 25);
  const double deliver = between(0.5, 15);
  const std::vector<std::string> sets = {
      "task.cycles=" + std::to_string(1 + static_cast<int>(u(rng) * 6)),
      "task.cubes_per_cycle=" + std::to_string(cubes),
      "sensor.trigger_pick=" + std::to_string(1 + static_cast<int>(u(rng) * cubes)),
      "population.cube_median_s=" + std::to_string(between(0.5, 5)),
      "population.cube_cv=" + std::to_string(between(0, 0.8)),
      "population.subject_cv=" + std::to_string(between(0, 0.4)),
      "human.take_s=" + std::to_string(between(0.1, 3)),
      "human.attach_s=" + std::to_string(between(0.1, 5)),
      "human.pick_fraction=" + std::to_string(u(rng)),
      "robot.deliver_s=" + std::to_string(deliver),
      "robot.return_s=" + std::to_string(between(0.5, 10)),
      "robot.secondary_chunk_s=" + std::to_string(between(0.5, 30)),
      // An interval below the delivery motion is rejected at load (a guard tested elsewhere).
      "timing.interval=" + std::to_string(between(deliver + 0.001, 120)),
      std::string("timing.anchor=") + (u(rng) < 0.5 ? "task_start" : "handover"),
      "adaptive.lead_s=" + std::to_string(between(0, 5)),
      "study.subjects=3",
      "study.seed=" + std::to_string(rng() % 1000),
  };
  return hrcsim::testing::deterministic(sets);
}

} // namespace

TEST(StudyInvariants, HoldOnRandomScenariosForEveryModel) {
  std::mt19937_64 rng(2024);
  int rounds = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Scenario s = random_scenario(rng);
    StudyRunner runner(s);
    TraceLog log;
    runner.set_trace(&log);
    runner.run(0, [&](const SubjectRound& r) {
      ++rounds;
      const RoundResult& x = r.result;
      const double tol = 1e-9 * x.assembly_time;
      EXPECT_NEAR(x.human_busy + x.human_idle, x.assembly_time, tol);
      EXPECT_NEAR(x.robot_busy + x.robot_idle, x.assembly_time, tol);
      EXPECT_GE(x.human_idle, 0.0);
      EXPECT_GE(x.robot_hold, 0.0);
      EXPECT_GE(x.robot_wait, 0.0);
      ASSERT_EQ(static_cast<int>(x.cycles.size()), s.task.cycles);
      for (const CycleRecord& c : x.cycles) {
        // No cube is handed over before it is delivered, nor before the human is ready.
        EXPECT_GE(c.handover_time, c.arrival_time);
        EXPECT_GE(c.handover_time, c.ready_time);
        EXPECT_EQ(c.handover_time, std::max(c.arrival_time, c.ready_time));
        EXPECT_GT(c.end_time, c.handover_time);
      }
      double last = 0;
      std::map<int, int> picks, places;
      int deliveries = 0;
      for (const TraceEvent& e : log.events) {
        EXPECT_GE(e.time, last) << "time went backwards";
        last = e.time;
        if (e.kind == "pick")
          ++picks[e.cycle];
        if (e.kind == "place")
          ++places[e.cycle];
        if (e.kind == "deliver_start")
          ++deliveries;
      }
      EXPECT_EQ(deliveries, s.task.cycles);
      for (int c = 1; c <= s.task.cycles; ++c) {
        EXPECT_EQ(picks[c], s.task.cubes_per_cycle) << "the sensor fires once per B pick";
        EXPECT_EQ(places[c], s.task.cubes_per_cycle);
      }
    });
  }
  EXPECT_EQ(rounds, 60 * 3 * 3);
}

TEST(Study, SameReplicationGivesIdenticalRoundsAndAnotherDiffers) {
  const Scenario s = hrcsim::testing::deterministic(
      {"population.cube_cv=0.3", "population.subject_cv=0.15", "study.subjects=10"});
  auto collect = [&](std::uint64_t replication) {
    StudyRunner runner(s);
    std::vector<double> v;
    runner.run(replication, [&](const SubjectRound& r) {
      v.push_back(r.result.assembly_time);
      v.push_back(r.result.total_idle());
      v.push_back(static_cast<double>(r.model));
    });
    return v;
  };
  EXPECT_EQ(collect(0), collect(0));
  EXPECT_NE(collect(0), collect(1));
}

TEST(Study, SubjectDrawDoesNotDependOnOtherSubjects) {
  const Scenario s = hrcsim::testing::deterministic({"population.subject_cv=0.2"});
  const SubjectProfile a = draw_subject(s, 3, 17);
  const SubjectProfile b = draw_subject(s, 3, 17);
  EXPECT_EQ(a.speed_factor, b.speed_factor);
  EXPECT_EQ(a.order, b.order);
  EXPECT_NE(draw_subject(s, 3, 18).speed_factor, a.speed_factor);
}

TEST(Study, ModelOrdersAreUniformPermutations) {
  const Scenario s = hrcsim::testing::deterministic();
  std::map<std::vector<Model>, int> counts;
  const int n = 6000;
  for (int subject = 1; subject <= n; ++subject) {
    auto order = draw_subject(s, 0, subject).order;
    auto sorted = order;
    std::sort(sorted.begin(), sorted.end());
    ASSERT_EQ(sorted, (std::vector<Model>{Model::timing, Model::sensor, Model::adaptive}));
    ++counts[order];
  }
  ASSERT_EQ(counts.size(), 6u);
  // Each order expects 1000; a binomial sd is ~29, so 5 sd either side.
  for (const auto& [order, count] : counts) {
    EXPECT_GT(count, 855);
    EXPECT_LT(count, 1145);
  }
}

// study.order=latin: subjects 1, 2, 3, 4 take rows 0, 1, 2, 0 of the cyclic Latin square (by
// hand: T S A, S A T, A T S, T S A), so over each 3 subjects every model is once in every position;
// the subjects' speeds are those of the random order.
TEST(Study, LatinOrderCountersBalancesPositionsAndKeepsTheSubjects) {
  const Scenario random = hrcsim::testing::deterministic({"population.subject_cv=0.2"});
  const Scenario latin = hrcsim::testing::deterministic({"population.subject_cv=0.2", "study.order=latin"});
  using M = Model;
  const std::vector<std::vector<Model>> expected = {{M::timing, M::sensor, M::adaptive},
                                                    {M::sensor, M::adaptive, M::timing},
                                                    {M::adaptive, M::timing, M::sensor},
                                                    {M::timing, M::sensor, M::adaptive}};
  for (int subject = 1; subject <= 4; ++subject) {
    const SubjectProfile p = draw_subject(latin, 5, subject);
    EXPECT_EQ(p.order, expected[static_cast<std::size_t>(subject - 1)]) << subject;
    EXPECT_EQ(p.speed_factor, draw_subject(random, 5, subject).speed_factor) << subject;
  }
  EXPECT_THROW(hrcsim::testing::deterministic({"study.order=williams"}), ScenarioError);
}

TEST(Study, CubeTimesHaveTheRequestedMedianAndCv) {
  const Scenario s = hrcsim::testing::deterministic(
      {"population.cube_median_s=2.5", "population.cube_cv=0.3", "task.cubes_per_cycle=1000",
       "sensor.trigger_pick=1", "task.cycles=20"});
  SubjectProfile p;
  p.subject = 1;
  std::vector<double> t;
  draw_cube_times(s, p, 0, 1, t);
  ASSERT_EQ(t.size(), 20000u);
  std::vector<double> sorted = t;
  std::nth_element(sorted.begin(), sorted.begin() + 10000, sorted.end());
  EXPECT_NEAR(sorted[10000], 2.5, 0.03);
  double mean = 0, sq = 0;
  for (double x : t)
    mean += x;
  mean /= static_cast<double>(t.size());
  for (double x : t)
    sq += (x - mean) * (x - mean);
  const double cv = std::sqrt(sq / static_cast<double>(t.size() - 1)) / mean;
  EXPECT_NEAR(mean, 2.5 * std::sqrt(1 + 0.09), 0.02);
  EXPECT_NEAR(cv, 0.3, 0.01);
}

TEST(Study, LearningMakesLaterCyclesFaster) {
  const Scenario s = hrcsim::testing::deterministic({"population.learning_exponent=0.5"});
  SubjectProfile p;
  p.subject = 1;
  std::vector<double> t;
  draw_cube_times(s, p, 0, 2, t); // round 2: cycles 3 and 4 of the session
  EXPECT_DOUBLE_EQ(t[0], 2.0 * std::pow(3.0, -0.5));
  EXPECT_DOUBLE_EQ(t[4], 2.0 * std::pow(4.0, -0.5));
}
