// Morris screening (Morris 1991, "Factorial sampling plans for preliminary computational
// experiments", Technometrics 33:161-174): r random one-at-a-time trajectories on a p-level grid
// of the unit cube, each input's elementary effects along them, and their mean absolute value
// mu* (Campolongo, Cariboni & Saltelli 2007), mean mu and standard deviation sigma. Effects are
// in units of the output per whole input range (the cube is the inputs' ranges scaled to 1), so
// inputs of different units compare. The model is the caller's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace hrcsim::stats {

struct MorrisDesign {
  std::size_t d = 0, levels = 0;
  double delta = 0; ///< the step, levels / (2 (levels - 1))
  /// [trajectory][point][input]: d + 1 points per trajectory; point s + 1 differs from point s
  /// in input moved[trajectory][s] alone, by step[trajectory][s] (+-delta).
  std::vector<std::vector<std::vector<double>>> points;
  std::vector<std::vector<std::size_t>> moved;
  std::vector<std::vector<double>> step;
};

/// r trajectories over d inputs on a `levels`-level grid (levels even, at least 2), from a
/// generator seeded with `seed`. std::invalid_argument for r < 2, d < 1 or a bad level count.
MorrisDesign morris_design(std::size_t r, std::size_t d, std::size_t levels = 4, std::uint64_t seed = 1);

struct MorrisIndex {
  double mu_star = 0, mu = 0, sigma = 0;
};

/// The indices from the model's outputs at every point ([trajectory][point], as in the design).
/// std::invalid_argument for outputs of the wrong shape.
std::vector<MorrisIndex> morris_indices(const MorrisDesign& design, const std::vector<std::vector<double>>& outputs);

} // namespace hrcsim::stats
