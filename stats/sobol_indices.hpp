// Variance-based global sensitivity analysis: the sampling design of Saltelli (2002, 2010) on a
// Sobol' low-discrepancy sequence, the first-order estimator of Saltelli, Annoni, Azzini,
// Campolongo, Ratto & Tarantola (2010, "Variance based sensitivity analysis of model output",
// Comput. Phys. Commun. 181:259-270) and Jansen's (1999) total-order estimator, with percentile
// bootstrap intervals. The model is the caller's: this module makes the points (in the unit
// cube) and turns the model's outputs at them into indices. Closed-form test functions with
// known indices (Ishigami, Sobol' G) let anyone check the estimators.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace hrcsim::stats {

/// The Saltelli design: matrices A and B of n rows each over d inputs, in the unit cube. Row j of
/// AB_i is row j of A with column i taken from B. A model evaluated at A, B and every AB_i
/// (n (d + 2) points) gives first and total indices of all d inputs.
struct SaltelliDesign {
  std::size_t n = 0, d = 0;
  std::vector<std::vector<double>> a, b;
  /// Row j of AB_i.
  std::vector<double> ab(std::size_t i, std::size_t j) const;
  /// Row j of BA_i: row j of B with column i taken from A (for second-order indices).
  std::vector<double> ba(std::size_t i, std::size_t j) const;
};

/// Points 1..n of the 2d-dimensional Sobol' sequence (Boost's; its first point is (0.5, ...)):
/// the first d coordinates are A's row, the last d B's. With `shift_seed` != 0 every coordinate
/// is shifted by one uniform draw modulo 1 (a Cranley-Patterson rotation), so that designs of
/// different seeds are independent randomised quasi-Monte Carlo samples and their spread
/// measures the estimators' error. std::invalid_argument unless n is a power of two (the
/// sequence is balanced only then) and 1 <= d <= 1000.
SaltelliDesign saltelli_design(std::size_t n, std::size_t d, std::uint64_t shift_seed = 0);

/// One input's indices with their bootstrap intervals (NaN bounds without a bootstrap).
struct SobolIndex {
  double s1 = 0, s1_lower = 0, s1_upper = 0;
  double st = 0, st_lower = 0, st_upper = 0;
};

struct SobolIndices {
  double variance = 0; ///< of the output over A and B together
  std::vector<SobolIndex> inputs;
};

/// Indices from the outputs at A (`fa`, n values), B (`fb`) and AB_i (`fab[i]`, n values each):
/// S1_i = mean(fB (fAB_i - fA)) / V and ST_i = mean((fA - fAB_i)^2) / 2 / V, V the variance of
/// fA and fB pooled. `bootstrap` resamples of the n rows (0: none) give percentile intervals at
/// `level`, drawn from a generator seeded with `seed` (the same seed, the same intervals). An
/// output with zero variance gets indices of 0. std::invalid_argument for mismatched sizes.
SobolIndices sobol_indices(const std::vector<double>& fa, const std::vector<double>& fb,
                           const std::vector<std::vector<double>>& fab, int bootstrap = 0,
                           std::uint64_t seed = 1, double level = 0.95);

/// A pair's second-order index S2 with its bootstrap interval.
struct SobolPair {
  std::size_t i = 0, j = 0;
  double s2 = 0, lower = 0, upper = 0;
};

/// Second-order indices of every pair i < j (Saltelli 2002, "Making best use of model evaluations
/// to compute sensitivity indices", Comput. Phys. Commun. 145:280-297): with the outputs at BA_i
/// (`fba[i]`) too, S2_ij = mean(fBA_i fAB_j - fA fB) / V - S1_i - S1_j. Costs n d more
/// evaluations; the bootstrap resamples rows as sobol_indices does (the same seed, the same rows).
std::vector<SobolPair> sobol_second_order(const std::vector<double>& fa, const std::vector<double>& fb,
                                          const std::vector<std::vector<double>>& fab,
                                          const std::vector<std::vector<double>>& fba, int bootstrap = 0,
                                          std::uint64_t seed = 1, double level = 0.95);

/// The Ishigami function sin x1 + a sin^2 x2 + b x3^4 sin x1 with x on [-pi, pi]^3, taking its
/// argument in the unit cube.
double ishigami(const std::vector<double>& unit, double a = 7, double b = 0.1);
/// Its exact first and total indices (Ishigami & Homma 1990; Sobol' & Levitan 1999). Its only
/// interaction is x1 with x3: S2_13 = ST_3, the others 0.
std::vector<SobolIndex> ishigami_indices(double a = 7, double b = 0.1);

/// Sobol's G function prod (|4 x_i - 2| + a_i) / (1 + a_i) on the unit cube (Saltelli & Sobol'
/// 1995): a small a_i makes input i important, a large one negligible.
double sobol_g(const std::vector<double>& unit, const std::vector<double>& a);
/// Its exact indices: V_i = 1 / (3 (1 + a_i)^2), V = prod(1 + V_i) - 1, S1_i = V_i / V and
/// ST_i = V_i prod_{j != i}(1 + V_j) / V.
std::vector<SobolIndex> sobol_g_indices(const std::vector<double>& a);

} // namespace hrcsim::stats
