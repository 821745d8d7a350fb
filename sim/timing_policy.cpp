#include "sim/timing_policy.hpp"

#include <limits>

namespace hrcsim::sim {

TimingPolicy::TimingPolicy(const TimingParams& timing, const RobotParams& robot, int cycles)
    : timing_(timing), robot_(robot), cycles_(cycles) {}

double TimingPolicy::next_start(const Observation& o) const {
  if (timing_.anchor == TimingAnchor::task_start)
    return o.deliveries_started * timing_.interval_s;
  return o.cycle_start_time + timing_.interval_s - robot_.deliver_s;
}

Decision TimingPolicy::decide(const Observation& o) {
  constexpr double forever = std::numeric_limits<double>::infinity();
  if (o.deliveries_started >= cycles_)
    return Decision::secondary(forever); // no cube left: only secondary work
  const double start = next_start(o);
  if (!o.robot_free)
    return Decision::secondary(start); // what it reads changes only when the robot moves
  return plan_delivery_at(o.now, start, robot_.secondary_chunk_s);
}

} // namespace hrcsim::sim
