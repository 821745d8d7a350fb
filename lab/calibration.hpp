// Calibration: fit free scenario parameters to target figures (the paper's percentages and mean
// time) with a derivative-free optimizer (NLopt's Subplex), using common random numbers: every
// evaluation simulates the same replications 0..R-1, so the objective is a deterministic
// function of the parameters and differences between evaluations are the parameters' doing.
#pragma once

#include "lab/model_names.hpp"
#include "lab/paper_claims.hpp"
#include "sim/scenario.hpp"
#include "stats/bounded_prior.hpp"

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

namespace hrcsim::lab {

/// A scenario value the fit may move, within bounds.
struct FreeParameter {
  std::string path;
  double lower = 0, upper = 0; ///< the prior's support: the fit stays inside it
  bool integer = false; ///< an integer key: its values are written as integers
  stats::PriorShape shape{};   ///< the prior's density inside the support (uniform from --free)
  std::string source{};        ///< where the prior comes from (empty for a --free box)
};

/// A figure to match: the percent difference (mean_a - mean_b) / mean_b x 100 of a measure, or
/// (b empty) the mean of a measure over the rounds of model a (every round if a is empty too).
struct CalibrationTarget {
  std::string name;
  std::string measure, a, b;
  double value = 0;
  double scale = 1; ///< residual = (simulated - value) / scale
};

/// Targets from the paper: each stated percentage (scale 1 pp) and the mean total time (5 s).
std::vector<CalibrationTarget> paper_calibration_targets(const PaperTargets& targets);


struct CalibrationProblem {
  nlohmann::json scenario; ///< the scenario document (includes are resolved from base_dir)
  std::string source;
  std::string base_dir;
  std::vector<std::string> overrides; ///< applied before the free parameters
  std::vector<FreeParameter> parameters;
  std::string priors_file; ///< the priors file the parameters come from (empty: --free boxes)
  std::vector<CalibrationTarget> targets;
  int replications = 8;
  int max_evaluations = 300; ///< per local search
  int starts = 1;            ///< local searches: the scenario's values, then Halton points
  /// Evaluations of a global search (NLopt's CRS2 with local mutation) run first; its best point
  /// is one more start. 0 = none.
  int global_evaluations = 0;
  /// Replications of the global search's evaluations (0: `replications`). It only has to find
  /// the basin, so few do; the local searches, which set the fitted values, use `replications`.
  int global_replications = 0;
  /// A last Subplex search from the best fit over this many replications (0: none). The local
  /// searches over `replications` tune the fit to those replications' noise (the optimiser finds
  /// it); a short search over many more replications takes that tuning back out.
  int polish_replications = 0;
  int polish_evaluations = 100;
  int threads = 1;
};

struct CalibrationFit {
  std::vector<double> start;
  std::vector<double> values;
  std::vector<double> simulated; ///< per target, at the fitted values
  std::vector<double> residuals; ///< (simulated - value) / scale
  double objective = 0;          ///< sum of squared residuals
  int replications = 0;          ///< of simulated: polish_replications when polished
  int evaluations = 0; ///< over all starts
  int best_start = 0;   ///< which start gave the fit (0 = the scenario's values, -1 = the global
                        ///< search's best point)
  std::string algorithm;
};

/// "path=value" as a scenario override: the value as an integer for an integer key.
std::string value_override(const std::string& path, double value, bool integer);

/// (simulated - value) / scale per target.
std::vector<double> scaled_residuals(const CalibrationProblem& problem, const std::vector<double>& simulated);

/// The sum of squared scaled residuals at `values`: what calibrate minimises.
double objective_at(const CalibrationProblem& problem, const std::vector<double>& values);

/// The simulated figure of every target at `values` (one per free parameter), pooled over the
/// problem's replications 0..R-1 (common random numbers).
std::vector<double> simulate_targets(const CalibrationProblem& problem,
                                     const std::vector<double>& values);

/// Every target's figure in each of replications 0..replications-1 of `seed` separately (one
/// study each): what a held-out check averages, and what one ABC simulation compares.
std::vector<std::vector<double>> targets_per_replication(const CalibrationProblem& problem,
                                                         const std::vector<double>& values,
                                                         std::uint64_t seed, int replications,
                                                         std::uint64_t first_replication = 0);

/// Each target's mean over held-out replications, its standard error and (mean - value) / scale.
struct HoldoutTarget {
  std::string name;
  double target = 0, mean = 0, se = 0, residual = 0;
};
struct Holdout {
  std::uint64_t seed = 0;
  int replications = 0;
  std::vector<HoldoutTarget> targets;
};
/// The fit judged out of sample: replications 0..replications-1 of `seed`, a seed the fit's
/// common random numbers (the scenario's seed) never used.
Holdout holdout_check(const CalibrationProblem& problem, const std::vector<double>& values,
                      std::uint64_t seed, int replications);

/// A profile interval: from the fit, outward on each side in steps, until the profile objective
/// (the others re-fitted) rises by the margin above the best found, then bisected to the
/// crossing; a side that reaches its bound first ends there.
struct ProfileInterval {
  std::vector<double> grid, objective; ///< every point visited, in increasing value
  double lower = 0, upper = 0;
  bool lower_bounded = false, upper_bounded = false; ///< the side ended at the prior's bound
  /// "identified" (both sides crossed the margin, a positive width), "bounded by the prior"
  /// (a side reached its bound still within the margin), or "not moved" (a width of zero: the
  /// objective jumps at the fit, so the interval says nothing). Only "identified" pins it down.
  std::string status;
  bool identified = false; ///< status == "identified"
};

/// The walk and bisection of ProfileInterval on a profile objective `at(value)`: `fitted` in
/// [lower, upper] with objective `fitted_objective`, steps of `step`, `threshold` the objective
/// that ends a side, `refine` bisections of the last step that crossed it. The crossing is then
/// interpolated linearly in the final bracket.
ProfileInterval profile_interval(const std::function<double(double)>& at, double fitted, double lower,
                                 double upper, double step, double threshold, double fitted_objective,
                                 int refine = 4);

/// What the targets pin down at the fit (Jacobian, its singular values, the weakly identified
/// directions, and a profile interval per parameter).
struct Identifiability {
  double step_fraction = 0.01; ///< central-difference step, as a fraction of each range
  std::vector<std::vector<double>> jacobian; ///< [target][parameter]: d residual / d value
  /// Singular values of the Jacobian with each column scaled by its parameter's range (so each
  /// says how many scale units the targets move over a whole range), largest first; one per
  /// parameter, zeros where there are fewer targets than parameters.
  std::vector<double> singular_values;
  /// The right singular vectors in the same order, in each parameter's own units per range.
  std::vector<std::vector<double>> directions;
  double profile_margin = 1;     ///< objective rise that bounds a profile interval
  int profile_points = 0;        ///< steps from the fit to a bound: the walk's step is range / (points - 1)
  int profile_evaluations = 0;   ///< per profile point (the re-fit of the others)
  using Profile = ProfileInterval;
  std::vector<Profile> profiles; ///< one per parameter
};
Identifiability identifiability(const CalibrationProblem& problem, const CalibrationFit& fit,
                                int profile_points = 7, int profile_evaluations = 40,
                                double profile_margin = 1.0);

/// Minimises the sum of squared residuals. The objective has many local minima and steps (discrete
/// robot decisions: how many secondary chunks fit a gap), so Subplex runs from `starts` points:
/// the scenario's current values (clamped into the bounds), then points of the Halton sequence
/// scaled to the bounds, and, with global_evaluations, the best point of a CRS2 search over the
/// whole box; the best fit wins. Deterministic (CRS2's random numbers come from a fixed seed).
/// Throws ScenarioError for a free path the scenario does not have.
CalibrationFit calibrate(const CalibrationProblem& problem);

/// One local search of calibrate, run on its own (jobs/calibrate_job farms them, so a run resumes
/// after its finished starts and spreads them over MPI ranks).
struct StartFit {
  int start = 0;              ///< -1: from the global search's best point; 0: the scenario's values; s: Halton point s
  std::vector<double> values; ///< where its Subplex search ended
  double objective = 0;
  int evaluations = 0; ///< the global search's included (start -1)
};
/// The starts calibrate runs, in the order its best is picked (the first among equals wins):
/// -1 when global_evaluations > 0, then 0..starts-1.
std::vector<int> calibration_starts(const CalibrationProblem& problem);
/// Start `start`'s search; start -1 runs the global search first, from the scenario's values.
StartFit fit_from_start(const CalibrationProblem& problem, int start);
/// The fit from every start's search, given in calibration_starts order: the best of them,
/// polished when the problem asks for it. calibrate(p) is this over every fit_from_start(p, s).
CalibrationFit best_fit(const CalibrationProblem& problem, const std::vector<StartFit>& starts);
/// A start's search as one line that reads back bit for bit (the farm's text), and back.
std::string start_fit_text(const StartFit& fit);
StartFit read_start_fit(const std::string& text, std::size_t parameters);

/// identifiability() in its parts, so each profile can run on its own: the Jacobian with its
/// SVD and no profiles; the objective at the fit a profile's margin counts from (fit.objective
/// unless a polish judged the fit over other replications); and parameter j's profile interval.
Identifiability local_identifiability(const CalibrationProblem& problem, const CalibrationFit& fit,
                                      int profile_points, int profile_evaluations, double profile_margin = 1.0);
double objective_at_fit(const CalibrationProblem& problem, const CalibrationFit& fit);
ProfileInterval profile_of(const CalibrationProblem& problem, const CalibrationFit& fit, std::size_t parameter,
                           int profile_points, int profile_evaluations, double at_fit, double profile_margin = 1.0);
/// A profile interval as one line that reads back bit for bit, and back.
std::string profile_text(const ProfileInterval& profile);
ProfileInterval read_profile(const std::string& text);

/// The scenario with the fitted values, as the partial scenario calibrate writes to
/// data/calibrated.json: population, human, robot, adaptive.weights and adaptive.lead_s.
nlohmann::json calibrated_document(const CalibrationProblem& problem, const CalibrationFit& fit);

} // namespace hrcsim::lab
