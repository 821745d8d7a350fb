#include "sim/adaptive_policy.hpp"

#include <cmath>
#include <limits>

namespace hrcsim::sim {

AdaptivePolicy::AdaptivePolicy(const Scenario& s)
    : initial_weights_(s.adaptive.weights), correction_(s.adaptive.correction),
      d_t_(s.adaptive.population_mean_s), lead_s_(s.adaptive.lead_s),
      handling_s_(s.human.take_s + s.human.attach_s), deliver_s_(s.robot.deliver_s),
      chunk_s_(s.robot.secondary_chunk_s), cubes_per_cycle_(s.task.cubes_per_cycle),
      cycles_(s.task.cycles) {
  reset();
}

void AdaptivePolicy::reset() {
  state_ = AdaptiveState{};
  state_.weights = initial_weights_;
  state_.cycle_predictions.reserve(static_cast<std::size_t>(cubes_per_cycle_));
}

AdaptivePrediction AdaptivePolicy::snapshot(double now, int remaining) const {
  AdaptivePrediction p;
  p.time = now;
  p.remaining = remaining;
  p.d_t = d_t_;
  p.d_s = state_.cubes_seen > 0 ? state_.cubes_sum_s / state_.cubes_seen : d_t_;
  for (int j = 0; j < 3; ++j)
    p.lags[j] = j < state_.cubes_seen ? state_.last_cubes[j] : p.d_s;
  return p;
}

namespace {
double lag_mix(const AdaptiveWeights& w, const std::array<double, 3>& lags) {
  return w.delta * lags[0] + w.epsilon * lags[1] + w.theta * lags[2];
}
double unit(const AdaptiveWeights& w, const AdaptivePrediction& p) {
  return w.alpha * p.d_t + w.beta * p.d_s + w.gamma * lag_mix(w, p.lags);
}
} // namespace

double AdaptivePolicy::predicted_cube_s() const {
  return unit(state_.weights, snapshot(0, 0));
}

void AdaptivePolicy::learn(const Observation& o) {
  switch (o.trigger) {
  case Trigger::cycle_start:
    // Before the first B pick the cycle still holds the handling of A.
    state_.ready_prediction = o.cycle_start_time + handling_s_ +
                              cubes_per_cycle_ * predicted_cube_s();
    state_.cycle_predictions.clear();
    break;
  case Trigger::picking_start:
  case Trigger::cube_placed:
  case Trigger::cycle_end: {
    if (o.trigger != Trigger::picking_start) {
      state_.cubes_sum_s += o.last_cube_s;
      ++state_.cubes_seen;
      state_.last_cubes = {o.last_cube_s, state_.last_cubes[0], state_.last_cubes[1]};
    }
    if (o.trigger == Trigger::cycle_end) {
      correct_weights(o.now);
      state_.ready_prediction = o.now;
      break;
    }
    const int remaining = cubes_per_cycle_ - o.placed_in_cycle;
    const AdaptivePrediction p = snapshot(o.now, remaining);
    state_.cycle_predictions.push_back(p);
    state_.ready_prediction = o.now + remaining * unit(state_.weights, p);
    break;
  }
  default:
    break;
  }
}

void AdaptivePolicy::correct_weights(double end) {
  const auto& preds = state_.cycle_predictions;
  if (preds.empty())
    return;
  AdaptiveWeights& w = state_.weights;
  double actual_sum = 0, combined_err = 0;
  std::array<double, 3> outer_err{}, lag_err{};
  for (const auto& p : preds) {
    const double actual = end - p.time;
    const double r = p.remaining;
    actual_sum += actual;
    combined_err += std::abs(r * unit(w, p) - actual);
    outer_err[0] += std::abs(r * p.d_t - actual);
    outer_err[1] += std::abs(r * p.d_s - actual);
    outer_err[2] += std::abs(r * lag_mix(w, p.lags) - actual);
    for (int j = 0; j < 3; ++j)
      lag_err[j] += std::abs(r * p.lags[j] - actual);
  }
  const double rel = combined_err / actual_sum;
  state_.last_cycle_error = rel;
  double rate = 0;
  if (rel >= correction_.large_error)
    rate = correction_.rate_large;
  else if (rel >= correction_.small_error)
    rate = correction_.rate_medium;
  if (rate == 0)
    return;
  // A term that predicted perfectly must not divide by zero; relative to the actual time left,
  // 1e-12 is far below any error a real cycle makes.
  const double floor = 1e-12 * actual_sum;
  auto move = [rate, floor](std::array<double*, 3> weights, const std::array<double, 3>& err) {
    const double inv[3] = {1 / (err[0] + floor), 1 / (err[1] + floor), 1 / (err[2] + floor)};
    const double total = inv[0] + inv[1] + inv[2];
    for (int j = 0; j < 3; ++j)
      *weights[j] = (1 - rate) * *weights[j] + rate * inv[j] / total;
  };
  move({&w.alpha, &w.beta, &w.gamma}, outer_err);
  move({&w.delta, &w.epsilon, &w.theta}, lag_err);
  ++state_.corrections;
}

Decision AdaptivePolicy::decide(const Observation& o) {
  learn(o);
  if (o.deliveries_started >= cycles_)
    return Decision::secondary(std::numeric_limits<double>::infinity()); // no cube left
  const double start = state_.ready_prediction - deliver_s_ - lead_s_;
  if (!o.robot_free)
    return Decision::secondary(start); // the prediction changes only at the human's events
  return plan_delivery_at(o.now, start, chunk_s_);
}

} // namespace hrcsim::sim
