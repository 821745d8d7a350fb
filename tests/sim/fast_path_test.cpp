// The fast path against the full one: an untraced round on the work cell's flat queue with its
// shortcuts (no events for the picks a policy ignores, no question at a chunk end the policy's
// promise covers) must give the same round, bit for bit, as the same round traced (every pick
// scheduled), as the round without shortcuts, and as that round on the general engine (a heap).
// A property test over many seeds and scenario variations, ties included: the deterministic
// scenarios (CVs 0, binary-exact times) put events at the very same times.
#include "sim/pacing_policy.hpp"
#include "sim/random.hpp"
#include "sim/study.hpp"
#include "sim/work_cell.hpp"

#include "../support/scenarios.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

using namespace hrcsim::sim;

namespace {

class NullSink final : public TraceSink {
public:
  void begin_round(int, int, Model) override {}
  void on_event(const TraceEvent&) override { ++events; }
  std::uint64_t events = 0;
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every measured value of the two rounds, compared bit for bit (NaN predictions included).
void expect_same_round(const RoundResult& a, const RoundResult& b, const std::string& where) {
  for (auto [x, y, name] : {std::tuple{a.assembly_time, b.assembly_time, "assembly_time"},
                            std::tuple{a.human_idle, b.human_idle, "human_idle"},
                            std::tuple{a.robot_idle, b.robot_idle, "robot_idle"},
                            std::tuple{a.robot_hold, b.robot_hold, "robot_hold"},
                            std::tuple{a.robot_wait, b.robot_wait, "robot_wait"},
                            std::tuple{a.human_busy, b.human_busy, "human_busy"},
                            std::tuple{a.robot_busy, b.robot_busy, "robot_busy"},
                            std::tuple{a.concurrent_activity, b.concurrent_activity, "c_act"},
                            std::tuple{a.functional_delay, b.functional_delay, "f_del"}})
    EXPECT_TRUE(same_bits(x, y)) << where << ": " << name << " " << x << " vs " << y;
  EXPECT_EQ(a.secondary_chunks, b.secondary_chunks) << where;
  ASSERT_EQ(a.cycles.size(), b.cycles.size()) << where;
  for (std::size_t c = 0; c < a.cycles.size(); ++c) {
    const CycleRecord &p = a.cycles[c], &q = b.cycles[c];
    for (auto [x, y] : {std::pair{p.ready_time, q.ready_time}, std::pair{p.arrival_time, q.arrival_time},
                        std::pair{p.handover_time, q.handover_time}, std::pair{p.end_time, q.end_time},
                        std::pair{p.predicted_end, q.predicted_end}})
      EXPECT_TRUE(same_bits(x, y)) << where << ": cycle " << c + 1 << " " << x << " vs " << y;
    ASSERT_EQ(p.weights.has_value(), q.weights.has_value()) << where;
    if (p.weights) {
      EXPECT_TRUE(same_bits(p.weights->alpha, q.weights->alpha) && same_bits(p.weights->theta, q.weights->theta))
          << where << ": cycle " << c + 1 << " weights";
    }
  }
}

// Counts the questions a policy is asked, passing each on.
class CountingPolicy final : public PacingPolicy {
public:
  explicit CountingPolicy(std::unique_ptr<PacingPolicy> inner) : inner_(std::move(inner)) {}
  void reset() override { inner_->reset(); }
  Decision decide(const Observation& o) override {
    ++asked;
    return inner_->decide(o);
  }
  double predicted_ready() const override { return inner_->predicted_ready(); }
  const AdaptiveWeights* weights() const override { return inner_->weights(); }
  bool observes_pick(int pick) const override { return inner_->observes_pick(pick); }
  bool observes_placements() const override { return inner_->observes_placements(); }
  std::uint64_t asked = 0;

private:
  std::unique_ptr<PacingPolicy> inner_;
};

// One scenario variation: runs every model's rounds for `subjects` subjects four ways.
// Returns the questions the shortcuts saved.
std::uint64_t check_scenario(const Scenario& s, int subjects, const std::string& label) {
  WorkCell fast(s), traced(s), reference(s);
  BasicWorkCell<Simulation> heap(s);
  reference.set_shortcuts(false);
  heap.set_shortcuts(false);
  std::vector<double> cubes;
  std::uint64_t saved = 0;
  for (int subject = 1; subject <= subjects; ++subject) {
    const SubjectProfile profile = draw_subject(s, 0, subject);
    for (std::size_t r = 0; r < profile.order.size(); ++r) {
      draw_cube_times(s, profile, 0, static_cast<int>(r) + 1, cubes);
      const Model model = profile.order[r];
      CountingPolicy p1(make_policy(model, s)), p2(make_policy(model, s)), p3(make_policy(model, s)),
          p4(make_policy(model, s));
      NullSink sink;
      const RoundResult a = fast.run_round(p1, cubes);
      const RoundResult b = traced.run_round(p2, cubes, &sink);
      const RoundResult c = reference.run_round(p3, cubes);
      const RoundResult d = heap.run_round(p4, cubes);
      const std::string where = label + ", subject " + std::to_string(subject) + ", " +
                                std::string(to_string(model));
      expect_same_round(a, b, where + " (traced)");
      expect_same_round(a, c, where + " (no shortcuts)");
      expect_same_round(a, d, where + " (heap engine, no shortcuts)");
      EXPECT_GE(sink.events, b.events) << where; // some events trace twice (chunk_done + chunk_start)
      // Only Sensor hears picks, and only its trigger pick: the untraced round skips the others.
      const int heard = model == Model::sensor ? 1 : 0;
      const auto skipped = static_cast<std::uint64_t>(s.task.cycles * (s.task.cubes_per_cycle - heard));
      EXPECT_EQ(a.events + skipped, b.events) << where;
      EXPECT_EQ(b.events, c.events) << where;
      EXPECT_EQ(c.events, d.events) << where;
      // Every question saved is a skipped pick, a promised chunk or (Timing and Sensor, which
      // do not learn from them) a placement but a cycle's last, never more.
      EXPECT_EQ(p3.asked, p4.asked) << where;
      EXPECT_LE(p1.asked + skipped, p3.asked) << where;
      const auto placements = model == Model::adaptive ? 0 : static_cast<std::uint64_t>(s.task.cycles * (s.task.cubes_per_cycle - 1));
      EXPECT_LE(p3.asked - p1.asked, skipped + placements + static_cast<std::uint64_t>(a.secondary_chunks)) << where;
      saved += p3.asked - p1.asked - skipped;
    }
  }
  return saved;
}

} // namespace

TEST(FastPath, RandomScenariosGiveTheTracedRoundsBitForBit) {
  const Scenario paper = load_scenario(hrcsim::testing::source_path("scenarios/paper.json"));
  int variations = 0;
  std::uint64_t questions_saved = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed)
    for (const char* chunk : {"2.0167427702693668", "0.25", "9"})
      for (const char* anchor : {"task_start", "handover"})
        for (int trigger : {1, 7, 20}) {
          const Scenario s = load_scenario(
              hrcsim::testing::source_path("scenarios/paper.json"),
              {"study.seed=" + std::to_string(seed), std::string("robot.secondary_chunk_s=") + chunk,
               std::string("timing.anchor=") + anchor, "sensor.trigger_pick=" + std::to_string(trigger),
               "timing.interval=" + std::to_string(40 + 10 * seed), "human.pick_fraction=" +
               std::string(seed % 3 == 0 ? "0" : seed % 3 == 1 ? "1" : "0.37"),
               "adaptive.lead_s=" + std::to_string(seed % 2 ? 0.0 : 7.5)});
          questions_saved += check_scenario(s, 3, "seed " + std::to_string(seed) + ", chunk " + chunk + ", " + anchor +
                                   ", trigger " + std::to_string(trigger));
          ++variations;
        }
  EXPECT_EQ(variations, 108);
  EXPECT_GT(questions_saved, 1000u) << "the shortcuts are taken";
  EXPECT_GT(paper.human.proximity_slowdown, 0) << "the slowdown is exercised";
}

// Exact binary times put wake-ups, picks and placements at the same instants: the fast path must
// break those ties as the traced one does.
TEST(FastPath, DeterministicScenariosWithTiesGiveTheTracedRounds) {
  int variations = 0;
  std::uint64_t questions_saved = 0;
  for (int trigger = 1; trigger <= 4; ++trigger)
    for (const char* chunk : {"0.5", "1", "2", "4", "8"})
      for (const char* interval : {"4", "6", "8", "10", "12"})
        for (const char* lead : {"0", "1", "3"}) {
          const Scenario s = hrcsim::testing::deterministic(
              {"sensor.trigger_pick=" + std::to_string(trigger), std::string("robot.secondary_chunk_s=") + chunk,
               std::string("timing.interval=") + interval, std::string("adaptive.lead_s=") + lead,
               "human.proximity_slowdown=0.5"});
          questions_saved += check_scenario(s, 1, std::string("deterministic: trigger ") + std::to_string(trigger) +
                                   ", chunk " + chunk + ", interval " + interval + ", lead " + lead);
          ++variations;
        }
  EXPECT_EQ(variations, 300);
  EXPECT_GT(questions_saved, 100u) << "the shortcuts are taken";
}
