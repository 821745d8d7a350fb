#include "lab/posterior_verdict.hpp"

#include "common/format.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hrcsim::lab {

PosteriorVerdict judge_posterior(const AbcResult& r, const ConvergenceRules& rules) {
  PosteriorVerdict v;
  v.particles = r.particles.size();
  v.generations = r.generations.size();
  v.simulations = r.simulations;
  v.stopped = r.stopped;
  v.rules = rules;
  // The ESS rule's basis is the sampler's population: with recycling the last generation's size
  // (all of it lies within its own tolerance), not the pool's, which recycling fills with
  // low-weight particles of earlier generations (judged by the pool, adding particles could
  // turn a converged run into an unconverged one with more effective samples).
  v.population = r.recycled_per_generation.empty() ? v.particles : r.recycled_per_generation.back();
  v.ess = effective_sample_size(r.weights);
  v.ess_fraction = v.population ? v.ess / static_cast<double>(v.population) : 0;
  v.max_weight = r.weights.empty() ? 0 : *std::max_element(r.weights.begin(), r.weights.end());
  v.final_tolerance = r.generations.empty() ? std::numeric_limits<double>::infinity()
                                            : r.generations.back().tolerance;
  v.acceptance_rate = r.generations.empty() ? 0 : r.generations.back().acceptance_rate;
  v.tolerance_trend = std::numeric_limits<double>::quiet_NaN();
  if (r.generations.size() >= 2) {
    const double before = r.generations[r.generations.size() - 2].tolerance;
    if (std::isfinite(before) && before > 0)
      v.tolerance_trend = (before - v.final_tolerance) / before;
  }
  const double min_ess = std::max(rules.min_ess, rules.min_ess_fraction * static_cast<double>(v.population));
  const bool pooled = v.population != v.particles;
  if (v.ess < min_ess)
    v.reasons.push_back("ESS " + format_rounded(v.ess, 3) + " of " + std::to_string(v.particles) +
                        (pooled ? " pooled" : "") + " particles is below " + format_rounded(min_ess, 3) + " (" +
                        format_number(100 * rules.min_ess_fraction) +
                        (pooled ? " % of the " + std::to_string(v.population) + " per generation" : " % of the particles") +
                        ", and at least " + format_number(rules.min_ess) + ")");
  if (v.max_weight > rules.max_weight)
    v.reasons.push_back("one particle holds " + format_rounded(100 * v.max_weight, 3) +
                        " % of the weight (more than " + format_number(100 * rules.max_weight) + " %)");
  if (r.budget_exhausted && std::isfinite(v.tolerance_trend) && v.tolerance_trend > rules.max_tolerance_drop)
    v.reasons.push_back("the simulation budget ran out while the tolerance still fell by " +
                        format_rounded(100 * v.tolerance_trend, 3) + " % a generation (more than " +
                        format_number(100 * rules.max_tolerance_drop) + " %): raise --max-simulations");
  if (v.generations < rules.min_generations)
    v.reasons.push_back("only " + std::to_string(v.generations) + " generation(s), fewer than " +
                        std::to_string(rules.min_generations) + ": barely past the prior");
  v.converged = v.reasons.empty();
  return v;
}

std::string reasons_text(const std::vector<std::string>& reasons) {
  std::string text;
  for (const auto& reason : reasons)
    text += (text.empty() ? "" : "; ") + reason;
  return text;
}

PosteriorVerdict judge_weights(const std::vector<double>& weights, const ConvergenceRules& rules) {
  AbcResult r;
  r.weights = weights;
  r.particles.assign(weights.size(), {});
  ConvergenceRules weights_only = rules;
  weights_only.min_generations = 0; // unknown without the schedule
  PosteriorVerdict v = judge_posterior(r, weights_only);
  v.final_tolerance = std::numeric_limits<double>::quiet_NaN();
  v.generations = 0;
  v.stopped = "unknown (no posterior.json)";
  return v;
}

nlohmann::json PosteriorVerdict::to_json() const {
  const auto number = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  nlohmann::json out = {{"converged", converged},
          {"reasons", reasons},
          {"ess", number(ess)},
          {"ess_fraction", number(ess_fraction)},
          {"max_weight", number(max_weight)},
          {"final_tolerance", number(final_tolerance)},
          {"tolerance_trend", number(tolerance_trend)},
          {"acceptance_rate", number(acceptance_rate)},
          {"simulations", simulations},
          {"generations", generations},
          {"particles", particles},
          {"stopped", stopped},
          {"rules",
           {{"min_ess_fraction", rules.min_ess_fraction},
            {"min_ess", rules.min_ess},
            {"max_weight", rules.max_weight},
            {"max_tolerance_drop", rules.max_tolerance_drop},
            {"min_generations", rules.min_generations}}}};
  if (population != particles) // recycled: the basis of ess_fraction
    out["population"] = population;
  return out;
}

std::string PosteriorVerdict::in_words() const {
  const std::string facts = "ESS " + format_rounded(ess, 4) + " of " + std::to_string(particles) +
                            (population != particles
                                 ? " pooled particles (" +
                                       (ess_fraction > 1 ? format_rounded(ess_fraction, 3) + " times"
                                                         : format_rounded(100 * ess_fraction, 3) + " % of") +
                                       " the " + std::to_string(population) + " per generation"
                                 : " particles (" + format_rounded(100 * ess_fraction, 3) + " %") +
                            "), largest weight " + format_rounded(100 * max_weight, 3) + " %, " +
                            std::to_string(generations) + " generations, final tolerance " +
                            format_rounded(final_tolerance, 4);
  if (converged)
    return "verdict: converged (" + facts + ")";
  return "verdict: NOT converged: " + reasons_text(reasons) + " (" + facts +
         "); its intervals and probabilities are not to be used as they are";
}

} // namespace hrcsim::lab
