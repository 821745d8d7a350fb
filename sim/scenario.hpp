// Scenario: every parameter of a simulated study, validated, with units in the names.
// load_scenario() reads the JSON form (see scenarios/README.md for every key and its source).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace hrcsim::sim {

/// The three robot pacing models compared in the paper.
enum class Model { timing, sensor, adaptive };

std::string_view to_string(Model model);
/// Parses "timing" / "sensor" / "adaptive"; std::nullopt otherwise.
std::optional<Model> parse_model(std::string_view name);

/// What the Timing model's interval counts from.
enum class TimingAnchor {
  task_start, ///< cube k reaches the handover point at k*interval + deliver time (a fixed clock)
  handover    ///< each cube reaches the handover point `interval` after the previous handover
};

/// How each subject's rounds are ordered.
enum class ModelOrder {
  random, ///< a uniformly random order per subject (the paper's "selected randomly")
  latin   ///< counterbalanced: the cyclic Latin square of the models, subject i takes row i mod k
};

struct StudyParams {
  int subjects = 80;
  std::uint64_t seed = 20161;
  std::vector<Model> models{Model::timing, Model::sensor, Model::adaptive}; ///< one round each
  ModelOrder order = ModelOrder::random;
};

struct TaskParams {
  int cycles = 5;           ///< big cubes A per tower (one handover each)
  int cubes_per_cycle = 20; ///< small cubes B placed after each A
};

/// Human task-time population (log-normal per-cube times, log-normal subject speed factors).
struct PopulationParams {
  double cube_median_s = 2.7;     ///< median pick+place time of one B cube, at speed factor 1
  double cube_cv = 0.3;           ///< coefficient of variation of one cube's time
  double subject_cv = 0.15;       ///< CV of the per-subject speed factor (median 1)
  double learning_exponent = 0.0; ///< power law of practice: time x (1 + cycles done)^-exponent
};

struct HumanParams {
  double take_s = 1.0;        ///< taking cube A from the gripper (robot and human both busy)
  double attach_s = 3.0;      ///< attaching A on top of the tower
  double pick_fraction = 0.5; ///< where in a B cube's pick+place time the IR sensor sees the pick
  /// A B cube begun while the robot waits at the handover point, beside the tower, takes
  /// (1 + this) times as long: people slow down working next to a stationary robot arm. 0 = the
  /// paper's silence read literally (see docs/human_model.md).
  double proximity_slowdown = 0.0;
};

struct RobotParams {
  double deliver_s = 6.0;          ///< fetch A from the buffer and move to the handover point
  double return_s = 4.0;           ///< move back after the handover
  double secondary_chunk_s = 10.0; ///< one uninterruptible piece of the secondary (refill) task
};

struct TimingParams {
  double interval_s = 70.0;
  TimingAnchor anchor = TimingAnchor::task_start;
};

struct SensorParams {
  int trigger_pick = 13; ///< the B pick (1-based, within the cycle) that triggers the delivery
};

/// Prediction weights of F = (C-n)(alpha D_T + beta D_S + gamma(delta P_n + epsilon P_n-1 +
/// theta P_n-2)). Each group is normalised to sum 1 when loaded.
struct AdaptiveWeights {
  double alpha = 0.2, beta = 0.3, gamma = 0.5;
  double delta = 0.5, epsilon = 0.3, theta = 0.2;
};

/// The online correction: the cycle's relative forecast error classifies as small / medium /
/// large; medium and large errors move the weights toward the better-predicting terms.
struct AdaptiveCorrection {
  double small_error = 0.05; ///< relative error below this: weights unchanged
  double large_error = 0.15; ///< relative error at or above this: rate_large
  double rate_medium = 0.1;
  double rate_large = 0.3;
};

struct AdaptiveParams {
  AdaptiveWeights weights;
  AdaptiveCorrection correction;
  double population_mean_s = 0.0; ///< D_T; resolved from the population when not given
  double lead_s = 0.0;            ///< safety margin: deliver this much before the prediction
};

struct Limits {
  std::uint64_t max_events_per_round = 1'000'000;
  double horizon_s = 86'400.0; ///< a round still running at this simulated time is an error
};

struct ScenarioWarning {
  std::string path;    ///< the dotted key to look at
  std::string message; ///< "file: path: reason"
};

struct Scenario {
  StudyParams study;
  TaskParams task;
  PopulationParams population;
  HumanParams human;
  RobotParams robot;
  TimingParams timing;
  SensorParams sensor;
  AdaptiveParams adaptive;
  Limits limits;

  std::string source; ///< file it came from (for messages)
  /// What the file's values were layered over, for every report: the shipped calibrated paper
  /// scenario (the default for a file without "include"), its includes, or "none" (the
  /// uncalibrated defaults of this header).
  std::string base;
  /// Values that are valid but make part of the study behave unlike the paper's (the caller
  /// prints them; they never change what is simulated).
  std::vector<ScenarioWarning> warnings;
  nlohmann::json resolved; ///< the complete, validated document (includes merged, defaults filled)
  /// The keys of `resolved` whose values were derived from others because the document did not
  /// set them (adaptive.population_mean_s from the population).
  std::vector<std::string> derived;
};

/// `resolved` without its derived values: the document to layer further overrides on (a
/// posterior draw, a number of subjects). A derived value then follows the overrides, as it does
/// when a file is loaded with them; `resolved` itself would keep the value derived before them
/// (a drawn population with the Adaptive model's D_T of another).
nlohmann::json overridable_document(const Scenario& scenario);

/// Mean per-cube time of the population: median x sqrt(1 + cv^2) for the cube x the mean of the
/// subject factor sqrt(1 + subject_cv^2) (both log-normal). The Adaptive model's default D_T.
double population_mean_cube_s(const PopulationParams& population);

/// Whether `model` is among the study's rounds.
bool uses_model(const Scenario& scenario, Model model);

/// A rough, optimistic length of one round: the first delivery, then every cycle's human work
/// (take + attach + the cubes at the population mean), or for a Timing round the fixed clock if it
/// is slower. A round is at least about this long, so a horizon below it is rejected at load.
double expected_round_s(const Scenario& scenario);

/// Reads, merges includes, applies `overrides` ("dotted.path=value"), validates and converts.
/// Throws ScenarioError with "file: path: expected ..., got ..." on any problem.
/// `default_base`: the scenario a file without "include" layers over (the CLI and Python pass
/// the shipped, calibrated scenarios/paper.json); empty: the uncalibrated defaults. The file's
/// `"base": "none"` starts from the defaults whatever the caller passes.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides = {},
                       const std::string& default_base = "");

/// The same from an already parsed document (`source` names it in messages; includes are
/// resolved relative to `base_dir`).
Scenario scenario_from_json(nlohmann::json document, const std::string& source,
                            const std::vector<std::string>& overrides = {},
                            const std::string& base_dir = ".");

/// The scenario file as a JSON document, unvalidated and with includes unresolved (for callers
/// that apply overrides per run, such as sweeps and calibration). ScenarioError naming the file
/// for a missing file or malformed JSON (with line and column). A top-level document without
/// "include" gets `default_base` (when given) as its include, so that every later
/// scenario_from_json of it sees the same layers; "base" records which base was chosen.
nlohmann::json read_scenario_document(const std::string& path, const std::string& default_base = "");

/// The resolved value at a dotted key path ("robot.deliver_s") if it is a number, else nullptr.
/// Integer keys (sensor.trigger_pick) resolve to JSON integers, every other number to a double.
const nlohmann::json* numeric_value(const Scenario& scenario, const std::string& dotted_path);

/// One key of a resolved scenario and where its value came from: the file that set it (the
/// scenario itself or an include), "--set", "default" (this header's value) or "derived" (from
/// other keys, as adaptive.population_mean_s).
struct ResolvedKey {
  std::string path;
  nlohmann::json value;
  std::string origin;
};

/// load_scenario(), keeping every key's origin, in documentation order (`hrcsim scenario`).
std::vector<ResolvedKey> resolve_with_origins(const std::string& path,
                                              const std::vector<std::string>& overrides = {},
                                              const std::string& default_base = "");

/// The documentation of one key, from the schema itself (default, valid values) and the prose
/// table beside it (sim/key_prose.cpp): `hrcsim scenario --keys` prints these, and the key
/// tables of scenarios/README.md are generated from them, so the two cannot drift apart.
struct ScenarioKeyDoc {
  std::string path, unit, meaning, default_value, valid, source;
};
std::vector<ScenarioKeyDoc> scenario_key_docs();

/// Every valid dotted key path, in documentation order (for suggestions and docs).
std::vector<std::string> scenario_key_paths();

} // namespace hrcsim::sim
