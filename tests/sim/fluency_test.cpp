// Hoffman's fluency metrics: on hand-built timelines with known answers, on deterministic rounds
// computed by hand (the same rounds as work_cell_test.cpp), and the work cell's running totals
// against the timeline rebuilt from its trace.
#include "sim/fluency.hpp"
#include "sim/pacing_policy.hpp"
#include "sim/study.hpp"
#include "sim/timeline.hpp"
#include "sim/work_cell.hpp"

#include "../support/scenarios.hpp"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

using namespace hrcsim::sim;
using hrcsim::testing::deterministic;

namespace {

struct Traced {
  RoundResult result;
  std::vector<Interval> timeline;
};

struct Event {
  double time;
  std::string kind;
  int cycle, cube;
};

// Records the trace as well, for the numbering checks.
class TraceCopy final : public TraceSink {
public:
  explicit TraceCopy(TraceSink& next) : next_(next) {}
  void begin_round(int subject, int round, Model model) override {
    next_.begin_round(subject, round, model);
  }
  void on_event(const TraceEvent& e) override {
    events.push_back({e.time, std::string(e.kind), e.cycle, e.cube});
    next_.on_event(e);
  }
  std::vector<Event> events;

private:
  TraceSink& next_;
};

Traced run_traced(const Scenario& s, Model model, std::vector<Event>* events = nullptr) {
  WorkCell cell(s);
  auto policy = make_policy(model, s);
  Traced t;
  TimelineRecorder recorder(
      [&t](int, int, Model, const std::vector<Interval>& timeline) { t.timeline = timeline; },
      s.human.proximity_slowdown > 0);
  TraceCopy copy(recorder);
  copy.begin_round(1, 1, model);
  const std::vector<double> cubes(static_cast<std::size_t>(s.task.cycles * s.task.cubes_per_cycle), 2.0);
  t.result = cell.run_round(*policy, cubes, &copy);
  if (events)
    *events = copy.events;
  return t;
}

} // namespace

TEST(Fluency, HandBuiltTimelineWithOneHandover) {
  // Human waits 0-2 for the cube, takes it 2-3, attaches 3-4, places cubes 4-10. Robot delivers
  // 0-2, hands over 2-3, returns 3-5, a secondary chunk 5-8, then waits 8-10.
  // H-IDLE 2/10; R-IDLE 2/10; both active over [2, 8): 6/10; F-DEL: arrival 2 - ready 0 = 2/10.
  const std::vector<Interval> t = {
      {"human", "waiting", 0, 2, 1},     {"human", "taking", 2, 3, 1},
      {"human", "attaching", 3, 4, 1},   {"human", "cubes", 4, 10, 1},
      {"robot", "delivering", 0, 2, 1},  {"robot", "handover", 2, 3, 1},
      {"robot", "returning", 3, 5, 1},   {"robot", "secondary", 5, 8, 1},
      {"robot", "waiting", 8, 10, 1}};
  const Fluency f = fluency_of(t);
  EXPECT_DOUBLE_EQ(f.h_idle, 0.2);
  EXPECT_DOUBLE_EQ(f.r_idle, 0.2);
  EXPECT_DOUBLE_EQ(f.c_act, 0.6);
  EXPECT_DOUBLE_EQ(f.f_del, 0.2);
}

TEST(Fluency, ADeliveryThatOverlapsTheHumansWorkGivesANegativeDelay) {
  // Cycle 1 as above but 0-1 waiting; the second cube is delivered 5-7, while the human still
  // places cubes until 9, so the robot holds 7-9. Handover delays: (1 - 0) + (7 - 9) = -1; T = 12.
  const std::vector<Interval> t = {
      {"human", "waiting", 0, 1, 1},     {"human", "taking", 1, 2, 1},
      {"human", "cubes", 2, 9, 1},       {"human", "taking", 9, 10, 2},
      {"human", "cubes", 10, 12, 2},     {"robot", "delivering", 0, 1, 1},
      {"robot", "handover", 1, 2, 1},    {"robot", "returning", 2, 5, 1},
      {"robot", "delivering", 5, 7, 2},  {"robot", "holding", 7, 9, 2},
      {"robot", "handover", 9, 10, 2},   {"robot", "waiting", 10, 12, 2}};
  const Fluency f = fluency_of(t);
  EXPECT_DOUBLE_EQ(f.f_del, -1.0 / 12);
  EXPECT_DOUBLE_EQ(f.h_idle, 1.0 / 12);
  EXPECT_DOUBLE_EQ(f.r_idle, 4.0 / 12);
  // Both active: [1, 7) and [9, 10): 7 s.
  EXPECT_DOUBLE_EQ(f.c_act, 7.0 / 12);
}

TEST(Fluency, TimingRoundComputedByHand) {
  // work_cell_test HumanFasterThanTheClock: T = 25. Human active [3, 13) and [15, 25); robot
  // active [0, 10) and [12, 25) (it waits 10-12). Both: 7 + 1 + 10 = 18. Human waits 3 + 2;
  // robot waits 2, never holds. Handovers: (3 - 0) + (15 - 13) = 5.
  const Traced t = run_traced(deterministic(), Model::timing);
  const Fluency f = fluency_of(t.result);
  EXPECT_DOUBLE_EQ(f.h_idle, 5.0 / 25);
  EXPECT_DOUBLE_EQ(f.r_idle, 2.0 / 25);
  EXPECT_DOUBLE_EQ(f.c_act, 18.0 / 25);
  EXPECT_DOUBLE_EQ(f.f_del, 5.0 / 25);
}

TEST(Fluency, TimingRoundWhereTheCubeWaitsForTheHuman) {
  // work_cell_test ClockFasterThanTheHuman (interval 9): T = 23; the second cube arrives at 12,
  // the human is ready at 13. Handovers: (3 - 0) + (12 - 13) = 2. Human active [3, 23); robot
  // active [0, 6), [9, 12), [13, 23): both 3 + 3 + 10 = 16. Robot idle: wait 3 + hold 1.
  const Traced t = run_traced(deterministic({"timing.interval=9"}), Model::timing);
  const Fluency f = fluency_of(t.result);
  EXPECT_DOUBLE_EQ(f.h_idle, 3.0 / 23);
  EXPECT_DOUBLE_EQ(f.r_idle, 4.0 / 23);
  EXPECT_DOUBLE_EQ(f.c_act, 16.0 / 23);
  EXPECT_DOUBLE_EQ(f.f_del, 2.0 / 23);
}

TEST(Fluency, MetricsAgreeWithTheIdleTotalsAndWithTheTimeline) {
  for (const auto& overrides : std::vector<std::vector<std::string>>{
           {}, {"timing.interval=9"}, {"timing.anchor=handover"}, {"robot.secondary_chunk_s=3"},
           {"adaptive.lead_s=2"}, {"sensor.trigger_pick=4"}}) {
    for (Model m : {Model::timing, Model::sensor, Model::adaptive}) {
      SCOPED_TRACE(std::string(to_string(m)) + (overrides.empty() ? "" : " " + overrides[0]));
      const Traced t = run_traced(deterministic(overrides), m);
      const RoundResult& r = t.result;
      const Fluency f = fluency_of(r);
      const double T = r.assembly_time;
      EXPECT_DOUBLE_EQ(f.h_idle * T, r.human_idle);
      EXPECT_DOUBLE_EQ(f.r_idle * T, r.robot_idle);
      EXPECT_NEAR(f.f_del * T, r.human_idle - r.robot_hold, 1e-12);
      EXPECT_GE(f.c_act, 0.0);
      EXPECT_LE(f.c_act, 1.0 - f.h_idle + 1e-12); // both active only while the human is
      // The running totals and the timeline rebuilt from the trace are independent routes.
      const Fluency g = fluency_of(t.timeline);
      EXPECT_NEAR(g.h_idle, f.h_idle, 1e-12);
      EXPECT_NEAR(g.r_idle, f.r_idle, 1e-12);
      EXPECT_NEAR(g.c_act, f.c_act, 1e-12);
      EXPECT_NEAR(g.f_del, f.f_del, 1e-12);
    }
  }
}

TEST(Fluency, RandomStudyRoundsAgreeWithTheirTimelines) {
  const Scenario s = load_scenario(hrcsim::testing::source_path("scenarios/paper.json"),
                                   {"study.subjects=10"});
  StudyRunner runner(s);
  std::vector<Fluency> from_timeline;
  ASSERT_GT(s.human.proximity_slowdown, 0) << "the calibrated scenario slows cubes: tested here";
  TimelineRecorder recorder(
      [&](int, int, Model, const std::vector<Interval>& timeline) {
        from_timeline.push_back(fluency_of(timeline));
      },
      true);
  runner.set_trace(&recorder);
  std::size_t i = 0;
  runner.run(0, [&](const SubjectRound& r) {
    ASSERT_LT(i, from_timeline.size());
    const Fluency f = fluency_of(r.result);
    EXPECT_NEAR(from_timeline[i].c_act, f.c_act, 1e-12);
    EXPECT_NEAR(from_timeline[i].f_del, f.f_del, 1e-12);
    EXPECT_NEAR(from_timeline[i].r_idle, f.r_idle, 1e-12);
    EXPECT_NEAR(from_timeline[i].h_idle, f.h_idle, 1e-12);
    ++i;
  });
  EXPECT_EQ(i, 30u);
}

// Sensor on the first pick, chunks of 2 s, return 1 s, slowdown 0.5, cubes of 2 s. Cycle 1: the
// robot returns at 5, runs a chunk 5-7 (the pick at 6 calls for the cube), delivers 7-10 and
// holds from 10. Cube 3 (9-11) began before that; cube 4 begins at 11 beside the holding robot and
// takes 3 s (11-14). Cycle 2 has no delivery to wait for: its cubes run 16-24 unslowed.
TEST(Timeline, CubesBegunBesideTheHoldingRobotAreAStateOfTheirOwn) {
  const Scenario s = deterministic({"study.models=[\"sensor\"]", "sensor.trigger_pick=1",
                                    "robot.secondary_chunk_s=2", "robot.return_s=1",
                                    "human.proximity_slowdown=0.5"});
  std::vector<Event> events;
  const Traced t = run_traced(s, Model::sensor, &events);
  std::vector<std::pair<double, double>> cubes, slowed;
  for (const Interval& iv : t.timeline) {
    if (iv.actor == "human" && iv.state == "cubes")
      cubes.emplace_back(iv.start, iv.end);
    if (iv.actor == "human" && iv.state == "cubes_slowed") {
      slowed.emplace_back(iv.start, iv.end);
      EXPECT_EQ(iv.cycle, 1);
    }
  }
  using P = std::vector<std::pair<double, double>>;
  EXPECT_EQ(cubes, (P{{5, 11}, {16, 24}}));
  EXPECT_EQ(slowed, (P{{11, 14}}));
  EXPECT_EQ(t.result.assembly_time, 24.0);
  // The metrics count slowed cubes as work and find the cycle's end after them.
  const Fluency f = fluency_of(t.timeline), g = fluency_of(t.result);
  EXPECT_NEAR(f.h_idle, g.h_idle, 1e-12);
  EXPECT_NEAR(f.f_del, g.f_del, 1e-12);
  EXPECT_NEAR(f.c_act, g.c_act, 1e-12);

  // Cycles are numbered alike everywhere: a delivery carries the number of the cube it brings.
  std::vector<std::pair<double, int>> deliveries;
  for (const Event& e : events) {
    if (e.kind == "deliver_start" || e.kind == "arrive")
      deliveries.emplace_back(e.time, e.cycle);
    if (e.kind == "pick" || e.kind == "place")
      EXPECT_GE(e.cube, 1);
    else
      EXPECT_EQ(e.cube, 0) << e.kind << " carries no B cube";
    EXPECT_GE(e.cycle, 1) << e.kind << " at " << e.time;
  }
  EXPECT_EQ(deliveries, (std::vector<std::pair<double, int>>{{0, 1}, {3, 1}, {7, 2}, {10, 2}}));
  for (const Interval& iv : t.timeline)
    if (iv.actor == "robot" && (iv.state == "delivering" || iv.state == "holding")) {
      EXPECT_EQ(iv.cycle, iv.start < 5 ? 1 : 2);
    }
}

TEST(Timeline, WithoutTheSlowdownNoCubeIsMarkedSlowed) {
  const Scenario s = deterministic({"study.models=[\"sensor\"]", "sensor.trigger_pick=1",
                                    "robot.secondary_chunk_s=2", "robot.return_s=1"});
  const Traced t = run_traced(s, Model::sensor);
  for (const Interval& iv : t.timeline)
    EXPECT_NE(iv.state, "cubes_slowed");
  EXPECT_EQ(t.result.assembly_time, 23.0); // cycle 1 cubes 5-13, handover 13-15, cubes 15-23
}
