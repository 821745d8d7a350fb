// Sensor model: the IR sensor's k-th B pick of a cycle (paper: the 13th) calls for the next cube;
// the robot finishes the secondary chunk in hand and delivers at once.
#pragma once

#include "sim/pacing_policy.hpp"

namespace hrcsim::sim {

/// State: the last cycle whose trigger pick has been seen (plain, printable, comparable).
struct SensorState {
  int requested_after_cycle = 0;
  bool operator==(const SensorState&) const = default;
};

class SensorPolicy final : public PacingPolicy {
public:
  SensorPolicy(int trigger_pick, int cycles);
  void reset() override { state_ = {}; }
  Decision decide(const Observation& observation) override;
  /// Only the trigger pick calls for a cube.
  bool observes_pick(int pick) const override { return pick == trigger_pick_; }
  bool observes_placements() const override { return false; }
  const SensorState& state() const { return state_; }

private:
  int trigger_pick_;
  int cycles_;
  SensorState state_;
};

} // namespace hrcsim::sim
