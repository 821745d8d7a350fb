#include "sim/detail/key_prose.hpp"

#include <map>

namespace hrcsim::sim::detail {

const KeyProse* key_prose(const std::string& path) {
  // Paper quotations are from Sayfeld, Peretz, Someshwar, Edan (see scenarios/README.md).
  static const std::map<std::string, KeyProse> prose = {
    {"study.subjects", {"-", "virtual subjects", "\"Eighty undergraduate students ... participated\""}},
    {"study.seed", {"-", "seed of every random stream", "reproducibility (not in the paper)"}},
    {"study.models", {"-", "models each subject uses, one round each, order shuffled per subject", "\"three rounds ... Each time a different algorithm was selected randomly\""}},
    {"study.order", {"-", "how each subject's rounds are ordered: `random` (a uniformly random order per subject) or `latin` (counterbalanced: subject i takes row (i - 1) mod k of the cyclic Latin square of the k models, so every model comes equally often in each position)", "\"Each time a different algorithm was selected randomly\" (random); latin is a design lever for planning, not the paper's"}},
    {"task.cycles", {"-", "cubes A per tower (one handover each)", "\"fetching 5 bigger cubes (A) from the robot in 5 different cycles\""}},
    {"task.cubes_per_cycle", {"-", "B cubes picked and placed after each A", "\"fetching 20 cubes of size (B)\"; `(20-n)` in the prediction formula"}},
    {"population.cube_median_s", {"s", "median pick+place time of one B cube at speed factor 1", "fitted: \"The total cycle time was 317 seconds (average)\""}},
    {"population.cube_cv", {"-", "coefficient of variation of one cube's time (log-normal)", "fitted; \"the uneven pace of the human\""}},
    {"population.subject_cv", {"-", "CV of the per-subject speed factor (log-normal, median 1)", "fitted: the block (subject) effect on assembly time was significant"}},
    {"population.learning_exponent", {"-", "power law of practice: times x (1 + cycles done in the session)^-b", "off by default: model order is randomized, so practice is balanced"}},
    {"human.take_s", {"s", "taking cube A from the gripper (human and robot both busy)", "\"fetching the cube (A) from the robotic arm\""}},
    {"human.attach_s", {"s", "attaching A on top of the tower", "\"connecting it on top of the preceding cube\""}},
    {"human.pick_fraction", {"-", "where in a B cube's pick+place time the IR sensor sees the pick (0 = start, 1 = end)", "\"This sensor sends a signal for every time the human picks up a small cube (B)\""}},
    {"human.proximity_slowdown", {"-", "a B cube begun while the robot waits at the handover point, next to the tower, takes (1 + this) times as long", "not in the paper; fitted (see [docs/human_model.md](../docs/human_model.md))"}},
    {"robot.deliver_s", {"s", "fetch A from the buffer and move it to the handover point", "\"The robotic arm is responsible for delivering the bigger cube (A)\""}},
    {"robot.return_s", {"s", "move back after the handover", "(robot kinematics; not in the paper)"}},
    {"robot.secondary_chunk_s", {"s", "one uninterruptible piece of the secondary task (refilling the A buffer)", "\"the robot finishes the immediate secondary task at hand\""}},
    {"timing.interval", {"s", "time between deliveries", "\"a fixed cycle time with time intervals set at 70 sec\""}},
    {"timing.anchor", {"-", "what the interval counts from: `task_start` (cube k reaches the handover point at k x interval + deliver time: a fixed clock) or `handover` (each cube arrives `interval` after the previous handover began)", "\"the robot repeats actions defined in advance at specific time intervals\""}},
    {"sensor.trigger_pick", {"-", "the B pick of a cycle (1-based) that calls for the next cube", "\"The action-triggering signal is the one that is sent when the human picks up the 13th cube\""}},
    {"adaptive.weights.alpha", {"-", "weight of D_T, the population mean per cube", "F = (20-n)(alpha D_T + beta D_S + gamma(delta P_n + epsilon P_n-1 + theta P_n-2))"}},
    {"adaptive.weights.beta", {"-", "weight of D_S, this subject's mean so far", "same"}},
    {"adaptive.weights.gamma", {"-", "weight of the last-three moving average", "\"providing a larger weight to the three last parts\""}},
    {"adaptive.weights.delta", {"-", "weight of the last cube, P_n", "same"}},
    {"adaptive.weights.epsilon", {"-", "weight of P_n-1", "same"}},
    {"adaptive.weights.theta", {"-", "weight of P_n-2", "same"}},
    {"adaptive.correction.small_error", {"-", "relative cycle forecast error below which weights stay", "\"classifies the size of the error\""}},
    {"adaptive.correction.large_error", {"-", "error at or above which `rate_large` applies", "same"}},
    {"adaptive.correction.rate_medium", {"-", "step toward the better terms after a medium error", "\"tries to repair it by changing the weights\""}},
    {"adaptive.correction.rate_large", {"-", "step after a large error", "same"}},
    {"adaptive.population_mean_s", {"s", "D_T; absent = derived from the population (median x sqrt(1+cv^2) x sqrt(1+subject_cv^2))", "\"general mean of population for assembly of one cube\""}},
    {"adaptive.lead_s", {"s", "deliver this much earlier than the prediction requires", "a safety margin; not in the paper; fitted by `calibrate`"}},
    {"limits.max_events_per_round", {"-", "a round that runs more events is stopped with an error", "guard against runaway models"}},
    {"limits.horizon_s", {"s", "a round still running at this simulated time is stopped with an error", "same"}},
  };
  const auto found = prose.find(path);
  return found == prose.end() ? nullptr : &found->second;
}

} // namespace hrcsim::sim::detail
