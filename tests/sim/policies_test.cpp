// Policies driven directly with observations, decisions and state checked against hand values.
#include "sim/adaptive_policy.hpp"
#include "sim/sensor_policy.hpp"
#include "sim/timing_policy.hpp"

#include "../support/scenarios.hpp"

#include <gtest/gtest.h>

using namespace hrcsim::sim;
using hrcsim::testing::deterministic;

namespace {
Observation at(Trigger trigger, double now, int cycle, int placed, bool free = false) {
  Observation o;
  o.trigger = trigger;
  o.now = now;
  o.cycle = cycle;
  o.placed_in_cycle = placed;
  o.deliveries_started = cycle;
  o.robot_free = free;
  return o;
}
} // namespace

TEST(TimingPolicy, FitsChunksBeforeTheClockThenDelivers) {
  const Scenario s = deterministic(); // interval 12, chunk 4
  TimingPolicy p(s.timing, s.robot, s.task.cycles);
  Observation o = at(Trigger::robot_free, 6, 1, 0, true);
  EXPECT_EQ(p.decide(o).action, Decision::Action::secondary); // 6 + 4 <= 12
  o.now = 8.5;
  const Decision d = p.decide(o);
  EXPECT_EQ(d.action, Decision::Action::wait);
  EXPECT_EQ(d.wake_at, 12.0);
  o.now = 12;
  EXPECT_EQ(p.decide(o).action, Decision::Action::deliver);
  o.deliveries_started = 2; // no cube left
  EXPECT_EQ(p.decide(o).action, Decision::Action::secondary);
}

TEST(TimingPolicy, HandoverAnchorCountsFromTheLastHandover) {
  const Scenario s = deterministic({"timing.anchor=handover", "timing.interval=20"});
  TimingPolicy p(s.timing, s.robot, s.task.cycles);
  Observation o = at(Trigger::robot_free, 6, 1, 0, true);
  o.cycle_start_time = 7.5;
  EXPECT_EQ(p.next_start(o), 7.5 + 20 - 3);
}

TEST(SensorPolicy, OnlyTheTriggerPickOfTheCurrentCycleCallsTheCube) {
  SensorPolicy p(13, 5);
  Observation o = at(Trigger::cube_picked, 10, 1, 0);
  for (int pick = 1; pick <= 12; ++pick) {
    o.picks_in_cycle = pick;
    p.decide(o);
  }
  EXPECT_EQ(p.state().requested_after_cycle, 0);
  o.picks_in_cycle = 13;
  p.decide(o);
  EXPECT_EQ(p.state().requested_after_cycle, 1);
  Observation free = at(Trigger::robot_free, 30, 1, 13, true);
  EXPECT_EQ(p.decide(free).action, Decision::Action::deliver);
  free.cycle = 2;
  free.deliveries_started = 2; // cycle 2 began; its trigger not seen yet
  EXPECT_EQ(p.decide(free).action, Decision::Action::secondary);
  p.reset();
  EXPECT_EQ(p.state(), SensorState{});
}

TEST(AdaptivePolicy, PredictionFollowsTheFormula) {
  // D_T = 3 (given), 2 cubes per cycle, weights 1:1:1 and 1:1:1 (normalised to 1/3 each).
  const Scenario s = deterministic(
      {"task.cubes_per_cycle=2", "sensor.trigger_pick=1", "adaptive.population_mean_s=3",
       "adaptive.weights.alpha=1", "adaptive.weights.beta=1", "adaptive.weights.gamma=1",
       "adaptive.weights.delta=1", "adaptive.weights.epsilon=1", "adaptive.weights.theta=1"});
  AdaptivePolicy p(s);
  Observation o = at(Trigger::cycle_start, 0, 1, 0);
  p.decide(o);
  EXPECT_DOUBLE_EQ(p.predicted_ready(), 0 + 1 + 1 + 2 * 3.0); // take + attach + C x D_T
  p.decide(at(Trigger::picking_start, 2, 1, 0));
  EXPECT_DOUBLE_EQ(p.predicted_ready(), 2 + 2 * 3.0);
  Observation placed = at(Trigger::cube_placed, 4, 1, 1);
  placed.last_cube_s = 2;
  p.decide(placed);
  // D_S = 2, P = (2, D_S, D_S) = (2, 2, 2): unit = (3 + 2 + 2) / 3 = 7/3; one cube left.
  EXPECT_DOUBLE_EQ(p.predicted_ready(), 4 + 7.0 / 3.0);
}

TEST(AdaptivePolicy, LargeErrorShiftsWeightsTowardTheBetterTerms) {
  // Continuing the cycle above, it ends at 6 (second cube also 2 s). Predictions: at 2, 2 cubes
  // left, each term 3 -> F = 6 vs actual 4; at 4, 1 cube left: D_T 3, D_S 2, lag mix 2 -> F 7/3
  // vs actual 2. r = (|6-4| + |7/3-2|) / (4 + 2) = (7/3) / 6 = 0.3889 >= 0.15: rate 0.3.
  // Term errors: D_T |6-4| + |3-2| = 3; D_S |6-4| + |2-2| = 2; lags |6-4| + |2-2| = 2.
  // Targets 1/3 : 1/2 : 1/2 normalised = 0.25, 0.375, 0.375.
  // alpha = 0.7/3 + 0.3 x 0.25 = 0.308333...; beta = gamma = 0.7/3 + 0.3 x 0.375 = 0.345833...
  // Each lag alone errs 2 + 0 = 2: equal targets, so delta = epsilon = theta stay 1/3.
  const Scenario s = deterministic(
      {"task.cubes_per_cycle=2", "sensor.trigger_pick=1", "adaptive.population_mean_s=3",
       "adaptive.weights.alpha=1", "adaptive.weights.beta=1", "adaptive.weights.gamma=1",
       "adaptive.weights.delta=1", "adaptive.weights.epsilon=1", "adaptive.weights.theta=1"});
  AdaptivePolicy p(s);
  p.decide(at(Trigger::cycle_start, 0, 1, 0));
  p.decide(at(Trigger::picking_start, 2, 1, 0));
  Observation placed = at(Trigger::cube_placed, 4, 1, 1);
  placed.last_cube_s = 2;
  p.decide(placed);
  Observation end = at(Trigger::cycle_end, 6, 1, 2);
  end.last_cube_s = 2;
  p.decide(end);
  const auto& st = p.state();
  EXPECT_NEAR(st.last_cycle_error, 7.0 / 18.0, 1e-15);
  EXPECT_EQ(st.corrections, 1);
  EXPECT_NEAR(st.weights.alpha, 0.7 / 3 + 0.3 * 0.25, 1e-12);
  EXPECT_NEAR(st.weights.beta, 0.7 / 3 + 0.3 * 0.375, 1e-12);
  EXPECT_NEAR(st.weights.gamma, 0.7 / 3 + 0.3 * 0.375, 1e-12);
  EXPECT_NEAR(st.weights.delta, 1.0 / 3, 1e-12);
  EXPECT_NEAR(st.weights.alpha + st.weights.beta + st.weights.gamma, 1.0, 1e-15);
  EXPECT_DOUBLE_EQ(p.predicted_ready(), 6.0) << "the human is ready now";
}

TEST(AdaptivePolicy, SmallErrorLeavesWeightsAlone) {
  const Scenario s = deterministic({"adaptive.correction.small_error=0.5",
                                    "adaptive.correction.large_error=0.6",
                                    "adaptive.population_mean_s=2.1"});
  AdaptivePolicy p(s);
  p.decide(at(Trigger::cycle_start, 0, 1, 0));
  p.decide(at(Trigger::picking_start, 2, 1, 0));
  for (int n = 1; n <= 4; ++n) {
    Observation o = at(n < 4 ? Trigger::cube_placed : Trigger::cycle_end, 2 + 2 * n, 1, n);
    o.last_cube_s = 2;
    p.decide(o);
  }
  EXPECT_GT(p.state().last_cycle_error, 0.0);
  EXPECT_EQ(p.state().corrections, 0);
  EXPECT_DOUBLE_EQ(p.state().weights.alpha, 0.2);
}
