#include "sim/pacing_policy.hpp"

#include "sim/adaptive_policy.hpp"
#include "sim/sensor_policy.hpp"
#include "sim/timing_policy.hpp"

namespace hrcsim::sim {

std::unique_ptr<PacingPolicy> make_policy(Model model, const Scenario& s) {
  switch (model) {
  case Model::timing:
    return std::make_unique<TimingPolicy>(s.timing, s.robot, s.task.cycles);
  case Model::sensor:
    return std::make_unique<SensorPolicy>(s.sensor.trigger_pick, s.task.cycles);
  case Model::adaptive:
    return std::make_unique<AdaptivePolicy>(s);
  }
  return nullptr;
}

} // namespace hrcsim::sim
