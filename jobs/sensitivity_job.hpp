// `hrcsim sensitivity`: global sensitivity of every finding to the scenario's unknowns, varied
// together over uniform ranges. Sobol' first and total indices (Saltelli design, stats/
// sobol_indices.hpp) or Morris screening (stats/morris.hpp) of each (model, measure) mean, each
// Tukey comparison's percent difference and its 0/1 significance. Common random numbers: the
// studies of sample row j use replications j * reps .. j * reps + reps - 1 whichever matrix (A, B,
// AB_i) or trajectory point the row belongs to, so an input an output ignores gets ST = 0 exactly
// and the study's own noise is reported apart (noise_share). Deterministic at any thread count;
// under mpirun the sample points are farmed to the ranks.
#pragma once

#include "lab/job.hpp"
#include "jobs/parts.hpp"
#include "jobs/tables.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace hrcsim::lab {

struct SensitivityOptions {
  /// sobol, morris, or shapley (Shapley effects of dependent inputs: stats/shapley.hpp, with the
  /// inputs drawn from `posterior` or, for `function` correlated-linear, correlated normals)
  std::string method = "sobol";
  /// ishigami, sobol-g or correlated-linear instead of the simulator; empty: the simulator
  std::string function;
  double rho = 0.5;                   ///< correlated-linear: corr(x1, x2)
  /// shapley: particles.csv of `hrcsim posterior`, whose unknowns are the inputs (a Gaussian
  /// copula fitted to the weighted particles keeps their marginals and correlations)
  std::string posterior;
  bool allow_unconverged = false;     ///< use an unconverged posterior (else OptionError)
  std::string scenario_file;          ///< empty: the shipped scenarios/paper.json
  std::vector<std::string> overrides; ///< applied to every sample point first
  std::vector<std::string> vary;      ///< "key.path=lo:hi", uniform (integer keys: on the integers)
  /// Sobol' base samples N (a power of two); shapley: the evaluation budget (a tenth for the
  /// output's variance, the rest for the permutations' inner points)
  int samples = 1024;
  int trajectories = 50;              ///< Morris r
  int levels = 4;                     ///< Morris grid levels
  int reps = 1;                       ///< studies averaged per sample point
  int bootstrap = 200;                ///< Sobol' percentile-bootstrap resamples
  bool second_order = false;          ///< Sobol': also S2 of every pair (n d more evaluations)
  int noise_points = 8;               ///< sample points (rows of A) re-run for noise_share
  int noise_studies = 8;              ///< extra studies at each of them
  std::vector<std::string> models;    ///< empty: the scenario's
  double alpha = 0.05;
  int threads = 0; ///< 0: all cores
  /// Written when the analysis completes (the CSV, or with out_json the --json document); its
  /// journal of finished points, `out`.journal, is what `resume` continues after Ctrl-C or a kill.
  std::string out;
  bool out_json = false;
  bool resume = false;
  /// "K/N": compute the K-th of N shards of the design's points into the part file `out` (no
  /// analysis); `hrcsim merge` of the N parts writes what the unsharded run writes (the CSV, or
  /// with `out_json` the JSON document). Empty: every point.
  std::string shard;
};

/// When an index row is marked reliable = false: the study's own noise is at least half the
/// output's variance over the design (the inputs cannot be told from replication noise), a
/// bootstrap interval spans more than half the unit range, or a first or total index lies
/// outside [-0.05, 1.05] (true indices are in [0, 1]; beyond the margin is estimator error at
/// this sample size).
struct SensitivityRules {
  double max_noise_share = 0.5;
  double max_interval_width = 0.5;
  double lowest_index = -0.05, highest_index = 1.05;
};

struct SensitivityRun {
  nlohmann::json report;  ///< the --json document
  Table table;            ///< the tidy table (its last column: reliable, true or false)
  std::vector<std::string> warnings; ///< one line when some index rows are not reliable
  std::size_t evaluations = 0;
  bool worker = false;    ///< an MPI worker rank: computed points, holds no result
  bool part = false;      ///< a shard: its points went to the part file `out`; no analysis
};

/// The empty tidy table for a method ("sobol", "morris" or "shapley"; Sobol' with second order
/// adds S2, S2_lwr, S2_upr, filled on the pair rows, whose input is "a:b"): method, kind, level,
/// measure and input as text, the indices as reals (NA where a row has none), reliable as a
/// boolean.
Table sensitivity_table(const std::string& method, bool second_order = false);

/// Runs the analysis. OptionError for an unknown method or function, a bad --samples (not a power
/// of two), fewer than 2 inputs for Sobol', options out of range; ScenarioError for a --vary that
/// is not key.path=lo:hi with lo < hi or whose path is not a numeric scenario value; Interrupted
/// when control.cancel is set (with `out`, the finished points kept in its journal); PartError
/// for `resume` without `out` or a journal of another analysis. The points run on lab::run_farm.
SensitivityRun run_sensitivity(const SensitivityOptions& options, const JobControl& control = {});

/// What the run writes: the --json document with `as_json`, else the tidy CSV.
std::string sensitivity_output(const SensitivityRun& run, bool as_json);

/// The analysis of the parts of a `--shard K/N` run, as the unsharded run makes it. The parts
/// carry the options; the scenario and posterior files are read again by the paths the shards
/// were given (relative ones from where merge runs), and PartError says so when one is missing
/// or no longer the file the shards read. Also returns the `out_json` the shards were given.
SensitivityRun merge_sensitivity_parts(const std::vector<Part>& parts, bool& out_json);

} // namespace hrcsim::lab
