// Shapley effects: the share of an output's variance each input carries when the inputs are
// dependent (Owen 2014, "Sobol' indices and Shapley value", SIAM/ASA J. Uncertainty
// Quantification 2:245-251; Song, Nelson & Staum 2016, "Shapley effects for global sensitivity
// analysis: theory and computation", SIAM/ASA JUQ 4:1060-1083). Sobol' indices assume
// independent inputs; with correlated ones (a posterior's unknowns) they mislead, while Shapley
// effects still add up to 1 and are never negative.
//
// Estimator: Song, Nelson and Staum's random-permutation algorithm with the cost
// c(J) = E[Var(Y | X_{-J})]: for each of m random orderings of the inputs, the increments of c
// as the inputs join one by one are credited to the input that joined; c of all inputs is
// Var(Y). With N_O outer and N_I inner samples per cost (their recommendation: N_O = 1,
// N_I = 3) the estimator is unbiased. The inputs' joint law is a Gaussian copula: marginals of
// any shape (a normal, or a weighted sample such as ABC particles) tied by a correlation matrix
// of normal scores, so conditional draws are exact Gaussian conditionals mapped back through the
// marginals. Like sobol_indices, this module makes the points and turns the caller's outputs at
// them into effects.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hrcsim::stats {

/// A joint law of d inputs: a Gaussian copula with per-input marginals.
class GaussianCopula {
public:
  /// Standard normal marginals with correlation `correlation` (d x d, symmetric, positive
  /// definite): the inputs are then exactly multivariate normal.
  static GaussianCopula normal(const std::vector<std::vector<double>>& correlation);
  /// Marginals and correlation fitted to a weighted sample ([point][input], weights summing to
  /// 1): each marginal is the sample's weighted quantile function; the correlation is the
  /// weighted correlation of the normal scores (van der Waerden's Phi^-1 of the mid-ranks).
  static GaussianCopula from_sample(const std::vector<std::vector<double>>& points,
                                    const std::vector<double>& weights);

  std::size_t dimension() const { return correlation_.size(); }
  const std::vector<std::vector<double>>& correlation() const { return correlation_; }
  /// Input k's value at normal score z.
  double value(std::size_t k, double z) const;

private:
  std::vector<std::vector<double>> correlation_;
  /// Per input: sorted values and their cumulative weights (empty: the standard normal).
  std::vector<std::vector<double>> sorted_, cumulative_;
};

/// The points to evaluate: `variance_points` joint draws, then for each permutation and each of
/// its first d - 1 prefixes J, n_outer x n_inner points whose inputs outside J are an outer draw
/// and whose inputs in J are drawn given them.
struct ShapleyDesign {
  std::size_t d = 0, permutations = 0, n_outer = 0, n_inner = 0, variance_points = 0;
  std::vector<std::vector<std::size_t>> orders;  ///< one permutation of 0..d-1 each
  std::vector<std::vector<double>> points;       ///< [point][input], in evaluation order
};

/// The design: `permutations` random orderings (when d! is no more than that, every ordering
/// floor(permutations / d!) times instead), from a generator seeded with `seed`. std::invalid_argument for d < 2, no permutation,
/// n_outer or variance_points < 1, n_inner < 2, or a copula of another dimension.
ShapleyDesign shapley_design(const GaussianCopula& inputs, std::size_t permutations, std::size_t n_outer,
                             std::size_t n_inner, std::size_t variance_points, std::uint64_t seed);

struct ShapleyEffect {
  double effect = 0;              ///< the input's share of Var(Y)
  double lower = 0, upper = 0;    ///< bootstrap percentile interval (NaN without a bootstrap)
};

struct ShapleyEffects {
  double variance = 0;            ///< Var(Y) over every point (each is a draw of the joint law)
  std::vector<ShapleyEffect> inputs;
};

/// Effects from the outputs at the design's points (`y`, one per point): Sh_i is the mean over
/// permutations of input i's cost increment, over Var(Y). `bootstrap` resamples of the
/// permutations and the joint draws give percentile intervals at `level` (the same seed, the same
/// intervals). An output with zero variance gets effects of 0. std::invalid_argument when `y`
/// does not match the design.
ShapleyEffects shapley_effects(const ShapleyDesign& design, const std::vector<double>& y, int bootstrap = 0,
                               std::uint64_t seed = 1, double level = 0.95);

/// The test function with a closed form: Y = x1 + 2 x2 + 3 x3 with standard normal inputs,
/// corr(x1, x2) = rho, x3 independent. Its Shapley effects, normalised by Var(Y) = 14 + 4 rho,
/// are (2 + 4 rho + 3 rho^2) / 2, (8 + 4 rho - 3 rho^2) / 2 and 9 (worked from Owen's
/// definition: the value of a coalition is the variance of E[Y | its inputs]).
double correlated_linear(const std::vector<double>& x);
std::vector<double> correlated_linear_effects(double rho);
/// Its correlation matrix.
std::vector<std::vector<double>> correlated_linear_correlation(double rho);

} // namespace hrcsim::stats
