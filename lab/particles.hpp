// A posterior as `hrcsim posterior` writes it (particles.csv: one column per free scenario path,
// then weight and distance; a `model` column of --compare-models is passed over) read back, checked against the scenario it will be applied to, and
// drawn from: what `replicate --posterior` and `sweep --posterior` integrate over.
#pragma once

#include "lab/model_names.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace hrcsim::lab {

struct ParticleSet {
  std::string source;
  std::vector<std::string> paths;           ///< the free scenario paths, in column order
  std::vector<bool> integer;                ///< per path: an integer key of the scenario
  std::vector<std::vector<double>> values;  ///< [particle][path]
  std::vector<double> weights;              ///< normalised to sum 1
};

/// Reads particles.csv. DataError naming the file, line or column for: a missing file, no
/// `weight` or `distance` column, no parameter column, a cell that is not a finite number, a
/// negative weight, all weights zero; ScenarioError for a column that is not a numeric path of
/// `scenario`.
ParticleSet read_particles(const std::string& path, const Scenario& scenario);

/// The scenario overrides ("path=value") of draw `draw` from the weighted particles (multinomial,
/// from a stream keyed by the scenario's seed and `draw`, apart from every study stream).
std::vector<std::string> draw_overrides(const ParticleSet& particles, std::uint64_t seed,
                                        std::uint64_t draw);

} // namespace hrcsim::lab
