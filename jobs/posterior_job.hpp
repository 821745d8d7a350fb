// `hrcsim posterior`: an approximate Bayesian posterior over the scenario's unknowns given the
// paper's figures. Each ABC particle simulates one study of the paper's size on fresh random
// streams (the paper ran one study) and is judged by its distance to the paper's six figures on
// the calibration's scales (1 pp per percentage, 5 s for the mean time). Writes particles.csv,
// generations.csv and posterior.json into one folder, each atomically, at the end.
#pragma once

#include "lab/abc.hpp"
#include "lab/calibration.hpp"
#include "lab/streams.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace hrcsim::lab {

struct PosteriorOptions {
  std::string scenario_file;          ///< empty: the shipped scenarios/paper.json
  std::vector<std::string> overrides; ///< applied before the free parameters
  std::string targets_file;           ///< empty: the shipped data/paper_targets.json
  std::vector<std::string> free;      ///< "key.path=lower:upper" (uniform priors); empty: the priors file's
  std::string priors_file;            ///< empty: the shipped data/priors.json (not with `free`)
  AbcOptions abc; ///< particles, stopping rules, threads (the seed is the scenario's study.seed)
  /// "key.path=value": ABC model choice (Toni et al. 2009) between the model that holds this free
  /// parameter at the value ("restricted") and the one that leaves it free ("free"), equal priors.
  /// Empty: no model choice.
  std::string null_model;
  std::string out_dir;                ///< empty: write nothing (library and Python callers)
  /// Each finished generation goes to the journal `out_dir`.journal as it completes; with
  /// `resume` the generations it holds for the same posterior are taken from it, not simulated
  /// again, and the outputs are the bytes of an uninterrupted run. The journal is removed once
  /// the outputs are written. OptionError without out_dir.
  bool resume = false;
  /// Target names (CalibrationTarget::name) the distance leaves out: the posterior given the
  /// other figures (validate --leave-one-out). OptionError for a name that is not a target.
  std::vector<std::string> leave_out;
};

struct PosteriorRun {
  CalibrationProblem problem;   ///< the scenario, the targets and the free parameters
  std::vector<AbcParameter> parameters;
  AbcResult result;
  nlohmann::json summary;       ///< posterior.json
  bool worker = false;          ///< an MPI worker rank: simulated its share, wrote nothing
  std::vector<AbcModel> models; ///< with null_model: the restricted model, the free one
  /// Per model, its label in particles.csv and generations.csv: "restricted", "free" (words no
  /// CSV reader takes for a missing value, as pandas and R take "null").
  std::vector<std::string> model_labels;
  double model_stay = 0.7;      ///< the model kernel's probability of keeping the parent's model
  std::string particles_csv;    ///< the free paths, [model,] weight, distance; one row per particle
  /// generation, tolerance, acceptance_rate, simulations, ess[, p_restricted, p_free]
  std::string generations_csv;
};

/// The distance of one simulated study's figures to the targets: sqrt(sum(residual^2)) with
/// residual = (simulated - target) / scale.
double target_distance(const CalibrationProblem& problem, const std::vector<double>& simulated);

/// The problem a posterior solves: the scenario, its free parameters with their priors, and the
/// targets (one simulated study each, one thread; the targets of `leave_out` removed).
/// `targets_path` receives the targets file used. OptionError for a leave_out name that is not a
/// target, or none left.
CalibrationProblem posterior_problem(const PosteriorOptions& options, std::string& targets_path);

/// What a posterior's numbers depend on from its problem, for a journal's fingerprint: the
/// scenario (the free paths' own values left out: every simulation draws them), the overrides,
/// the free parameters with their priors, and the targets.
nlohmann::json problem_fingerprint(const CalibrationProblem& problem);

/// Every sampler option a posterior's generations depend on, by name, for a journal's
/// fingerprint (not the threads, which change no byte, nor the seed: a posterior takes the
/// scenario's).
nlohmann::json sampler_fingerprint(const AbcOptions& abc);

/// The problem's free parameters as ABC's unknowns, with their priors.
std::vector<AbcParameter> abc_parameters(const CalibrationProblem& problem);

/// The replication a synthetic study ("known truth") simulates: far from every replication the
/// sampler uses (generation t, proposal a simulate t * 2^32 + a; lab/streams.hpp).
constexpr std::uint64_t truth_replication = streams::truth_replication;

/// A targets document (the format of data/paper_targets.json) whose figures are those of one
/// simulated study of the scenario with its overrides (the truth): the paper's document with
/// each stated percentage and the mean total time replaced. For simulation-based calibration.
nlohmann::json simulated_targets_document(const PosteriorOptions& options);

/// Runs ABC-SMC over the free parameters (their priors: the priors file's, or uniform on --free boxes), with model choice when
/// options.null_model is set. Under mpirun the proposals' studies are farmed to the worker
/// ranks, and rank 0 alone writes (the same bytes as one process).
/// options.null_model is set (posterior.json then has "models": each one's posterior probability
/// with its Wilson 95 % interval on the ESS, and its own parameter summary). ScenarioError for a free path
/// that is not a number in the scenario; OptionError for bad bounds or options or a null model
/// whose path is not one of the free parameters; PartError for a journal of another posterior
/// with `resume`; Interrupted when control.cancel is set (nothing written at out_dir; the
/// finished generations are in its journal).
PosteriorRun run_posterior(const PosteriorOptions& options, const JobControl& control = {},
                           const std::function<void(const AbcGeneration&)>& on_generation = {});

} // namespace hrcsim::lab
