// Timing model: the robot delivers on a fixed clock (paper: every 70 s), whatever the human does.
#pragma once

#include "sim/pacing_policy.hpp"
#include "sim/scenario.hpp"

namespace hrcsim::sim {

/// Delivery k (0-based) is due to start at k*interval (anchor task_start), or at the previous
/// handover + interval - deliver time (anchor handover), so the cube reaches the handover point
/// on the clock. In between the robot runs secondary chunks that end before the next start.
class TimingPolicy final : public PacingPolicy {
public:
  TimingPolicy(const TimingParams& timing, const RobotParams& robot, int cycles);
  void reset() override {}
  Decision decide(const Observation& observation) override;
  /// The clock alone paces it.
  bool observes_placements() const override { return false; }
  /// When delivery number `deliveries_started` (0-based) is due to start.
  double next_start(const Observation& observation) const;

private:
  TimingParams timing_;
  RobotParams robot_;
  int cycles_;
};

} // namespace hrcsim::sim
