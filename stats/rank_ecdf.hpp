// Are these ranks uniform? The ECDF of the ranks of simulation-based calibration (Talts, Betancourt,
// Simpson, Vehtari & Gelman 2018) against the uniform, with the simultaneous confidence band of
// Säilynoja, Bürkner & Vehtari (2022), "Graphical test for discrete uniformity and its
// applications in goodness-of-fit evaluation and multiple sample comparison", Statistics and
// Computing 32:32, computed by their simulation method. One band for all the points at once: a
// calibrated procedure leaves it at any point with probability 1 - level, however many points
// are drawn (pointwise bands would be left somewhere almost always).
#pragma once

#include <cstdint>
#include <vector>

namespace hrcsim::stats {

struct RankEcdf {
  int max_rank = 0;               ///< L: ranks take the L + 1 values 0..L
  std::vector<double> z;          ///< the points i / (L + 1), i = 1..L
  std::vector<double> difference; ///< ECDF - z at each point: the share of ranks below i, minus z
  std::vector<double> lower, upper; ///< the band's ends, on the same scale as difference
  double level = 0.95;            ///< simultaneous coverage of the band
  /// The pointwise two-sided binomial level that makes the band simultaneous (below 1 - level).
  double gamma = 0;
  bool inside = true;             ///< every point within the band
  double mean_fraction = 0;       ///< the mean of rank / L: 0.5 when centred, low when the truth sits low
};

/// The ECDF-difference of `ranks` (each in 0..max_rank; N = ranks.size() >= 1) and its band.
/// Under uniformity the count of ranks below i is Binomial(N, z_i). The band holds the counts
/// whose two-sided binomial tail probability is at least gamma, gamma chosen from `simulations`
/// sets of N uniform ranks (a fixed seed, so the band is the same every run) as the (1 - level)
/// quantile of each set's smallest tail probability. std::invalid_argument for no ranks, a rank
/// outside 0..max_rank, max_rank < 1, a level outside (0, 1) or fewer than 100 simulations.
RankEcdf rank_ecdf(const std::vector<int>& ranks, int max_rank, double level = 0.95,
                   int simulations = 4000, std::uint64_t seed = 20220);

} // namespace hrcsim::stats
