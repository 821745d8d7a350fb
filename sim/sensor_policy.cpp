#include "sim/sensor_policy.hpp"

#include <limits>

namespace hrcsim::sim {

SensorPolicy::SensorPolicy(int trigger_pick, int cycles)
    : trigger_pick_(trigger_pick), cycles_(cycles) {}

Decision SensorPolicy::decide(const Observation& o) {
  if (o.trigger == Trigger::cube_picked && o.picks_in_cycle == trigger_pick_)
    state_.requested_after_cycle = o.cycle;
  // The cube for cycle c + 1 is the (c + 1)-th delivery: due once cycle c's trigger was seen.
  const bool due = o.deliveries_started < cycles_ &&
                   state_.requested_after_cycle == o.deliveries_started &&
                   o.deliveries_started == o.cycle;
  if (o.robot_free && due)
    return Decision::deliver();
  // Not due: nothing but the trigger pick changes that, so every free moment gets a chunk.
  return Decision::secondary(due ? -std::numeric_limits<double>::infinity()
                                 : std::numeric_limits<double>::infinity());
}

} // namespace hrcsim::sim
