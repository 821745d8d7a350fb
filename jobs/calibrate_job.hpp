// `calibrate` as a library call: read the starting scenario and targets, fit, and write the
// fitted partial scenario and the fit's report (parameters, residuals), each atomically.
#pragma once

#include "lab/calibration.hpp"
#include "lab/job.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>

#include <string>
#include <vector>

namespace hrcsim::lab {

struct CalibrateJobOptions {
  std::string scenario_file;          ///< empty: the shipped scenarios/paper.json
  std::vector<std::string> overrides; ///< applied before fitting
  std::string targets_file;           ///< empty: the shipped data/paper_targets.json
  std::vector<std::string> free;      ///< "key.path=lower:upper" (uniform); empty: the priors file's
  std::string priors_file;            ///< empty: the shipped data/priors.json (its supports bound the fit)
  int replications = 64; ///< per evaluation: 3.3 pp / sqrt(64) = 0.41 pp of noise on the noisiest target
  int max_evaluations = 300;
  int starts = 8;
  int global_evaluations = 0;
  int global_replications = 0; ///< of the global search (0: `replications`)
  int polish_replications = 0; ///< a last search from the best fit over this many (0: none)
  int polish_evaluations = 100;
  int threads = 0;    ///< 0: all cores
  int holdout = 400;                  ///< held-out replications judging the fit (0: none)
  std::uint64_t holdout_seed = 900001; ///< their seed: never the scenario's, which the fit uses
  bool identifiability = true;        ///< with `report`: the Jacobian, SVD and profile intervals
  int profile_points = 5;
  int profile_evaluations = 24;
  std::string out;    ///< the fitted partial scenario (e.g. data/calibrated.json)
  std::string report; ///< the fit's report (e.g. data/calibration_report.json)
  /// posterior.json of `hrcsim posterior`: the report's profiles then give, per unknown, the
  /// posterior's 90 % width and its ratio to the prior's width.
  std::string posterior_summary;
  /// posterior.json of `hrcsim posterior` over the same unknowns: the fit then searches only each
  /// unknown's central 90 % posterior interval [q05, q95] (cut to the prior's support), so the
  /// fitted point is one the posterior finds credible. The profiles still walk the prior's
  /// support, and the file also serves as `posterior_summary` when that is empty.
  std::string inside_posterior;
  /// Keep the starts and profiles the journals beside the first of `report` and `out` hold
  /// (REPORT.journal, REPORT.profiles.journal) and compute the rest.
  bool resume = false;
};

struct CalibrationRun {
  CalibrationProblem problem;
  CalibrationFit fit;
  nlohmann::json fitted; ///< what `out` holds
  nlohmann::json report; ///< what `report` holds
  Holdout holdout;       ///< empty targets when options.holdout is 0
  std::optional<Identifiability> identifiability;
  bool worker = false; ///< an MPI worker rank: it computed starts and profiles for rank 0, holds nothing
};

/// "key.path=lower:upper" with lower < upper; ScenarioError naming `option` otherwise.
FreeParameter parse_free_parameter(const std::string& text, const std::string& option = "--free");

/// The problem both calibrate and posterior start from: the scenario file (empty: the shipped
/// scenarios/paper.json) with its overrides, the targets of `targets_file` (empty: the shipped
/// data/paper_targets.json; `targets_path` receives the path used), and the unknowns: the `free`
/// boxes with uniform priors when given, else the priors of `priors_file` (empty: the shipped
/// data/priors.json), each marked integer when the scenario's key is an integer.
/// ScenarioError for a free path that is not a number in the scenario or a bad priors file;
/// OptionError when both `free` and `priors_file` are given (one would silently win).
CalibrationProblem calibration_problem(const std::string& scenario_file,
                                       const std::vector<std::string>& overrides,
                                       const std::string& targets_file,
                                       const std::vector<std::string>& free,
                                       const std::string& priors_file,
                                       std::string& targets_path, const std::string& option = "--free");

/// Fits and writes `out` and `report` (when given; checked writable before the fit). The local
/// searches (one per start) and the profiles are tasks of lab::run_farm: under mpirun they go to
/// the ranks, and each finished one is journalled beside the first of `report` and `out`, so a
/// run stopped through `control.cancel` (Interrupted) or killed continues with `resume`. On one
/// process the tasks run one at a time, each over the threads (a few uneven tasks, such as the
/// global search beside short local ones, would leave threads idle); the files are the same
/// bytes either way.
CalibrationRun run_calibration(const CalibrateJobOptions& options, const JobControl& control = {});

} // namespace hrcsim::lab
