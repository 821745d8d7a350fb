// Adaptive model: predicts when the human will be ready for the next cube from a weighted mix of
// the population's pace, the subject's own pace and the last three cubes, fills the wait with
// secondary chunks that fit, and corrects its weights online after every cycle.
//
// Prediction after n of C cubes (paper, section III.C):
//   F = (C - n)(alpha D_T + beta D_S + gamma (delta P_n + epsilon P_n-1 + theta P_n-2))
// D_T: population mean per cube; D_S: this subject's mean so far in the round (D_T before the
// first cube); P_n, P_n-1, P_n-2: the last three cube times, across cycle boundaries (D_S stands in
// for the ones not yet seen).
//
// Online correction (the paper names it but not its rule; this is our documented reading): at the
// end of each cycle every prediction made in it (n = 0..C-1) is compared with the time that was
// actually left. The relative error r = sum |F_n - actual_n| / sum actual_n is classified as
// small (r < small_error: no change), medium (rate_medium) or large (r >= large_error:
// rate_large). Each weight group then moves toward weights proportional to 1 / (the summed error
// its own term would have made alone): w <- (1 - rate) w + rate w*, which keeps each group's sum 1.
#pragma once

#include "sim/pacing_policy.hpp"
#include "sim/scenario.hpp"

#include <array>
#include <vector>

namespace hrcsim::sim {

/// One prediction made during a cycle, kept until the cycle ends to score the terms.
struct AdaptivePrediction {
  double time = 0;        ///< when it was made
  int remaining = 0;      ///< cubes left (C - n)
  double d_t = 0, d_s = 0;
  std::array<double, 3> lags{}; ///< P_n, P_n-1, P_n-2
};

/// Everything the policy remembers (a plain struct: printable, comparable, easy to snapshot).
struct AdaptiveState {
  AdaptiveWeights weights;
  double cubes_sum_s = 0;
  int cubes_seen = 0;
  std::array<double, 3> last_cubes{}; ///< most recent first
  double ready_prediction = 0;        ///< predicted time the human will be ready for a cube
  std::vector<AdaptivePrediction> cycle_predictions;
  double last_cycle_error = 0;        ///< relative error r of the last completed cycle
  int corrections = 0;                ///< cycles whose error changed the weights
};

class AdaptivePolicy final : public PacingPolicy {
public:
  explicit AdaptivePolicy(const Scenario& scenario);
  void reset() override;
  Decision decide(const Observation& observation) override;
  double predicted_ready() const override { return state_.ready_prediction; }
  const AdaptiveWeights* weights() const override { return &state_.weights; }
  const AdaptiveState& state() const { return state_; }

  /// Per-cube time the formula predicts from the current state (the bracket in F).
  double predicted_cube_s() const;

private:
  AdaptivePrediction snapshot(double now, int remaining) const;
  void learn(const Observation& o);
  void correct_weights(double cycle_end_time);

  AdaptiveWeights initial_weights_;
  AdaptiveCorrection correction_;
  double d_t_;
  double lead_s_;
  double handling_s_; // take + attach: the part of a cycle before the first B pick
  double deliver_s_;
  double chunk_s_;
  int cubes_per_cycle_;
  int cycles_;
  AdaptiveState state_;
};

} // namespace hrcsim::sim
