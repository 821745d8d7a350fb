// A posterior as `hrcsim posterior` writes it (particles.csv: one column per free scenario path,
// then weight and distance; a `model` column of --compare-models is passed over) read back,
// checked against the scenario it will be applied to and against its own verdict, and drawn
// from: what `replicate --posterior` and `sweep --posterior` integrate over.
#pragma once

#include "lab/model_names.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace hrcsim::lab {

/// Which posterior an answer was drawn from and whether it may be used: every output made from
/// draws of it carries this (JSON, a CSV comment line, the HTML report).
struct PosteriorProvenance {
  std::string file;                 ///< particles.csv as given
  std::string sha256;               ///< of particles.csv's bytes (`sha256sum` prints the same)
  std::size_t particles = 0;
  double ess = 0;                   ///< of the weights in particles.csv
  double final_tolerance = 0;       ///< NaN when posterior.json is absent
  bool converged = false;
  std::vector<std::string> reasons; ///< the rules failed, in words (empty when converged)
  /// "posterior.json" (the sampler's own verdict) or "weights only" (no posterior.json beside
  /// particles.csv: the ESS and largest-weight rules, judged here).
  std::string judged_from;

  /// {file, sha256, particles, ess, final_tolerance (null when unknown), converged, reasons,
  /// judged_from, draws}.
  nlohmann::json to_json(std::size_t draws) const;
  /// One line: "posterior FILE (sha256 1a2b3c4d5e6f), 1000 particles, ESS 226, final tolerance
  /// 2.521, converged; 400 draws" (NOT converged: with its reasons).
  std::string in_words(std::size_t draws) const;
};

struct ParticleSet {
  std::string source;
  std::vector<std::string> paths;           ///< the free scenario paths, in column order
  std::vector<bool> integer;                ///< per path: an integer key of the scenario
  std::vector<std::vector<double>> values;  ///< [particle][path]
  std::vector<double> weights;              ///< normalised to sum 1
  PosteriorProvenance provenance;
};

/// Reads particles.csv, and the verdict of the posterior.json beside it (that of the same run:
/// `hrcsim posterior --out` writes both), or judges the weights alone when there is none.
/// DataError naming the file, line or column for: a missing file, no `weight` or `distance`
/// column, no parameter column, a cell that is not a finite number, a negative weight, all
/// weights zero, a posterior.json that is not JSON or describes other particles (another count
/// or ESS); ScenarioError for a column that is not a numeric path of `scenario`.
ParticleSet read_particles(const std::string& path, const Scenario& scenario);

/// OptionError (exit 2), one line naming the file, the reasons and --allow-unconverged, when the
/// posterior did not converge and `allow_unconverged` is false: an answer drawn from a
/// degenerate posterior is a few particles' say.
void require_converged(const ParticleSet& particles, bool allow_unconverged);

/// OptionError (exit 2) naming both options when an override ("path=value", from --set) sets a
/// path the posterior draws: one of the two would silently win.
void refuse_overridden_draws(const ParticleSet& particles, const std::vector<std::string>& overrides);

/// The overrides ("path=value") among `overrides` whose path the posterior draws: what a job
/// answering over the shipped posterior by default holds at the value set, after the draws.
std::vector<std::string> overrides_of_draws(const ParticleSet& particles, const std::vector<std::string>& overrides);

/// data/posterior/particles.csv: the shipped posterior, which describes the shipped scenario.
std::string shipped_posterior_file();

/// The posterior an answer (a sweep, a plan) draws its unknowns from.
struct AnswerPosterior {
  std::shared_ptr<const ParticleSet> particles; ///< null: the answer is at the scenario's point
  /// The --set overrides of paths the default posterior draws, applied after the draws (held at
  /// the value set); an explicit posterior refuses them instead.
  std::vector<std::string> held_overrides;
};

/// The particles.csv answer_posterior reads: `posterior` when given; else, unless `point`, the
/// shipped one when `scenario_file` is the shipped scenario; else "" (no posterior).
std::string answer_posterior_file(const std::string& posterior, bool point, const std::string& scenario_file);

/// `posterior` when given; else, unless `point`, the shipped posterior when `scenario_file` is the
/// shipped scenario; else none. `scenario` is the scenario with `overrides` applied (the
/// particles' columns are checked against it). OptionError for `point` with `posterior`, a --set
/// of a path an explicit posterior draws, or an unconverged posterior without
/// `allow_unconverged`.
AnswerPosterior answer_posterior(const std::string& posterior, bool point, const std::string& scenario_file,
                                 const Scenario& scenario, const std::vector<std::string>& overrides,
                                 bool allow_unconverged);

/// The particles without the columns of the paths `held` ("path=value" overrides) sets: the
/// marginal posterior of the rest, what an answer that holds those paths draws from.
ParticleSet without_held_paths(const ParticleSet& particles, const std::vector<std::string>& held);

/// The paths among `held` (a sweep's axes) that the posterior draws: held at the grid value at
/// each point, the rest drawn; the output says so.
std::vector<std::string> held_draws(const ParticleSet& particles, const std::vector<std::string>& held);

/// The scenario overrides ("path=value") of draw `draw` from the weighted particles (multinomial,
/// from a stream keyed by the scenario's seed and `draw`, apart from every study stream).
std::vector<std::string> draw_overrides(const ParticleSet& particles, std::uint64_t seed,
                                        std::uint64_t draw);

} // namespace hrcsim::lab
