// PacingPolicy: the one decision a robot control model makes, when to start the primary task
// (delivering cube A), and what the work cell tells it so it can decide.
#pragma once

#include "sim/scenario.hpp"

#include <limits>
#include <memory>

namespace hrcsim::sim {

/// What happened just before the work cell asks the policy.
enum class Trigger {
  robot_free,    ///< the robot finished its return motion or a secondary chunk
  wake,          ///< a wake-up time the policy asked for has come
  cycle_start,   ///< the human took cube A (the handover began): a new cycle
  picking_start, ///< the human attached A and starts picking B cubes (0 placed)
  cube_picked,   ///< the IR sensor saw a B pick (picks_in_cycle counts it)
  cube_placed,   ///< a B cube was placed (placed_in_cycle counts it; last_cube_s is its time)
  cycle_end      ///< the cycle's last B cube was placed (also a cube_placed for that cube)
};

/// The work cell as the policy sees it. Cycles are 1-based; cycle 0 = before the first handover.
struct Observation {
  Trigger trigger = Trigger::robot_free;
  double now = 0;
  int cycle = 0;
  int picks_in_cycle = 0;
  int placed_in_cycle = 0;
  int deliveries_started = 0;    ///< cubes the robot has set off with, this round
  double cycle_start_time = 0;   ///< when the human took the current cycle's cube
  double last_cube_s = 0;        ///< duration of the B cube just placed (cube_placed, cycle_end)
  bool robot_free = false;       ///< true: the returned decision is acted on now
};

/// What the robot should do now (only acted on when Observation::robot_free).
struct Decision {
  enum class Action { deliver, secondary, wait };
  Action action = Action::wait;
  /// For wait: when to ask again (+infinity: at the next observation only).
  double wake_at = std::numeric_limits<double>::infinity();
  /// A promise that spares the work cell one question per secondary chunk: until the next
  /// observation, a robot that becomes free at a time t < chunks_until with
  /// t + secondary_chunk_s <= chunks_until would be given a secondary chunk, and being asked
  /// would change nothing in the policy. It holds whatever the action (also when the robot is
  /// busy and the action is ignored). -infinity promises nothing: the cell asks at every chunk end.
  double chunks_until = -std::numeric_limits<double>::infinity();

  static Decision deliver() { return {Action::deliver}; }
  static Decision secondary(double chunks_until = -std::numeric_limits<double>::infinity()) {
    return {Action::secondary, std::numeric_limits<double>::infinity(), chunks_until};
  }
  static Decision wait_until(double t) { return {Action::wait, t}; }
};

/// The rule Timing and Adaptive share once they know when the next delivery should start:
/// deliver if that time has come, else run a secondary chunk if it ends by then, else wait for it.
inline Decision plan_delivery_at(double now, double start, double chunk_s) {
  if (now >= start)
    return Decision::deliver();
  if (now + chunk_s <= start)
    return Decision::secondary(start); // and so at every free moment that fits before start
  return Decision::wait_until(start);
}

/// A robot pacing model. The work cell calls decide() after every event in Trigger, in time
/// order, once per round from a fresh state (reset()). When the robot is busy (robot_free false)
/// the policy only learns; the returned decision is ignored. The work cell never asks for a
/// delivery when no cube is left; it delivers the first cube at task start by itself.
class PacingPolicy {
public:
  virtual ~PacingPolicy() = default;
  /// Back to the state at the start of a round.
  virtual void reset() = 0;
  virtual Decision decide(const Observation& observation) = 0;
  /// The ready time the policy currently expects for the human (NaN if it does not predict).
  virtual double predicted_ready() const { return std::numeric_limits<double>::quiet_NaN(); }
  /// The prediction weights in force (nullptr if the policy has none).
  virtual const AdaptiveWeights* weights() const { return nullptr; }
  /// Whether decide() reads the B pick number `pick` of a cycle (1-based; Trigger::cube_picked).
  /// A policy is not asked at the picks it does not read, and an untraced round schedules no
  /// event for them: its decisions there could only repeat the one in force, and it learns
  /// nothing (work_cell_impl.hpp). Observation::picks_in_cycle then counts the observed picks
  /// and those of the cubes already placed.
  virtual bool observes_pick(int /*pick*/) const { return false; }
  /// Whether decide() learns from B placements (Trigger::cube_placed). A policy that does not
  /// is asked at a placement only when the robot is free (its answer is acted on then); while
  /// the robot is busy its answer would be ignored, and its Decision::chunks_until must not
  /// depend on placements. The end of a cycle (Trigger::cycle_end) is always asked.
  virtual bool observes_placements() const { return true; }
};

/// The policy for `model` with the scenario's parameters.
std::unique_ptr<PacingPolicy> make_policy(Model model, const Scenario& scenario);

} // namespace hrcsim::sim
