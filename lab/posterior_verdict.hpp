// Whether an ABC-SMC posterior can be used: a verdict from the last population's weights and the
// tolerance schedule, so that no answer is made from a degenerate posterior without a word.
#pragma once

#include "lab/abc.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace hrcsim::lab {

/// The rules a posterior must pass. An importance-weighted population summarises a posterior
/// only while its weights are spread: an ESS below a fifth of the particles (and below 100 in
/// absolute terms) or one particle carrying more than 5 % of the mass means a few particles
/// stand for the whole distribution and its quantiles collapse onto them (Del Moral, Doucet and
/// Jasra 2012 resample below ESS = N/2; pyABC reports ESS per generation for this reason). A
/// sampler stopped by the budget while the tolerance still fell by more than 5 % a generation
/// has not reached its limiting tolerance (the stopping rule of pyABC's minimum epsilon
/// difference; sbi's practice of checking that the schedule has levelled off). Fewer than 3
/// generations is barely past the prior.
struct ConvergenceRules {
  double min_ess_fraction = 0.2;
  double min_ess = 100;
  double max_weight = 0.05;
  double max_tolerance_drop = 0.05;
  std::size_t min_generations = 3;
};

struct PosteriorVerdict {
  bool converged = false;
  std::vector<std::string> reasons; ///< one per rule failed, in words with its numbers
  double ess = 0, ess_fraction = 0, max_weight = 0, final_tolerance = 0;
  /// Relative drop of the tolerance over the last generation, (eps_{t-1} - eps_t) / eps_{t-1};
  /// NaN with fewer than two finite tolerances.
  double tolerance_trend = 0;
  double acceptance_rate = 0;
  std::uint64_t simulations = 0;
  std::size_t generations = 0, particles = 0;
  /// The ESS rule's basis: the particles per generation (with recycling, fewer than `particles`).
  std::size_t population = 0;
  std::string stopped;
  ConvergenceRules rules; ///< the rules judged by

  /// {converged, reasons, ess, ess_fraction, max_weight, final_tolerance, tolerance_trend
  /// (null when undefined), acceptance_rate, simulations, generations, particles, stopped, rules}.
  nlohmann::json to_json() const;
  /// "converged: ESS 226 of 1000 (23 %), ..." or "NOT converged: <reasons>; ...".
  std::string in_words() const;
};

PosteriorVerdict judge_posterior(const AbcResult& result, const ConvergenceRules& rules = {});

/// The reasons of a verdict as one clause: "reason; reason; ...".
std::string reasons_text(const std::vector<std::string>& reasons);

/// The rules that weights alone can judge (ESS, largest weight), for a particles.csv without its
/// posterior.json: generations, tolerances and the budget are unknown and left out.
PosteriorVerdict judge_weights(const std::vector<double>& weights, const ConvergenceRules& rules = {});

} // namespace hrcsim::lab
