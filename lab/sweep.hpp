// Parameter sweeps: a full grid over scenario paths, each point replicated `reps` times and
// summarised over its replications. Deterministic at any thread count, and a point's result
// depends only on its own parameter values and the seed, not on the rest of the grid.
#pragma once

#include "lab/model_names.hpp"
#include "lab/experiment.hpp"
#include "lab/particles.hpp"

#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace hrcsim::lab {

/// One swept scenario path and its values (JSON values, and their canonical text labels).
struct SweepAxis {
  std::string path;
  std::vector<nlohmann::json> values;
  std::vector<std::string> labels;
  std::string note; ///< e.g. a range whose step stops short of its end; SweepGrid warns with it
};

/// Parses "path=from:to:step" (numbers, inclusive of `to` up to rounding) or "path=a,b,c".
/// ScenarioError for an unknown path (nearest suggested), an empty or reversed range, a step of
/// 0 or a malformed value.
SweepAxis parse_axis(const std::string& spec);

/// Every combination of axis values, the last axis varying fastest.
std::vector<std::vector<std::size_t>> expand_grid(const std::vector<SweepAxis>& axes);

/// Mean over replications of one model's mean of one measure.
struct ModelStats {
  Model model = Model::timing;
  std::string measure;
  int n = 0; ///< replications
  double mean = 0, sd = 0, ci_low = 0, ci_high = 0; ///< sd across replications; t-based 95 % CI
  /// With a posterior: the 5 % and 95 % quantiles (R's type 7) of the replications' means, a
  /// 90 % posterior predictive interval for one study; NaN otherwise.
  double q05 = 0, q95 = 0;
};

/// One Tukey comparison (mean_a - mean_b) / mean_b over replications, and how often it was
/// significant at alpha.
struct ComparisonStats {
  std::string measure, a, b;
  int n = 0;
  double mean = 0, sd = 0, ci_low = 0, ci_high = 0; ///< of the percent difference
  double significant_share = 0;
  double q05 = 0, q95 = 0; ///< as ModelStats's, of the percent difference
  /// With a posterior: the share of replications whose mean of a is below b's, the posterior
  /// predictive probability that one study finds a below b; NaN otherwise.
  double prob_less = 0;
};

struct PointResult {
  std::size_t index = 0;
  std::vector<std::string> labels; ///< one per axis
  std::vector<ModelStats> models;
  std::vector<ComparisonStats> comparisons;
};

struct SweepProblem {
  nlohmann::json scenario;
  std::string source;
  std::string base_dir;
  std::vector<std::string> overrides; ///< applied to every point before its axis values
  std::vector<SweepAxis> axes;
  /// Grid indices to run, increasing (one shard, or what a resumed sweep has left); empty: all.
  /// Every point is still validated, so a bad grid fails the same way in every shard.
  std::vector<std::size_t> points;
  /// false: validate only `points`.
  bool validate_all = true;
  int reps = 20;
  double alpha = 0.05;
  /// Parameters drawn from a posterior: replication r of every point draws draw r (the same
  /// parameters at every point, so points are compared on common draws), applied after
  /// `overrides` and before the point's axis values (a swept parameter stays on its grid value).
  std::shared_ptr<const ParticleSet> posterior;
  /// "path=value" of the --set paths the default posterior draws: applied after the draws, so
  /// those paths are held at the value set (an explicit --posterior refuses them instead).
  std::vector<std::string> held_overrides;
};

/// What one replication of one grid point contributes to the point's rows.
struct SweepReplication {
  std::vector<double> model_means; ///< [model slot][measure]
  std::vector<double> percent;     ///< per comparison
  std::vector<char> significant;   ///< per comparison
  std::vector<RoundRow> rows;      ///< its subject-rounds, when asked for
};

/// A sweep's grid, validated and ready to run one replication of one point at a time, anywhere:
/// the job (jobs/sweep_job.hpp) farms the (point, replication) units and folds each point's
/// replications in replication order, so a point's rows are the same bytes on any thread or rank
/// count, and depend only on its own parameter values and the seed, not on the rest of the grid.
class SweepGrid {
public:
  /// Validates every point's scenario (only `points` when !validate_all) before anything runs,
  /// so bad values fail before any simulation; `warning` (optional) gets the axes' notes, then
  /// each scenario warning once with how many points raise it. ScenarioError for a bad point or
  /// points that do not all use the same models; std::invalid_argument for `points` that are not
  /// increasing grid indices.
  SweepGrid(const SweepProblem& problem, const std::function<void(const std::string&)>& warning);
  ~SweepGrid();
  SweepGrid(SweepGrid&&) noexcept;

  std::size_t size() const;                      ///< points in the whole grid
  const std::vector<std::size_t>& points() const; ///< the grid indices to run, increasing
  int reps() const;
  const std::vector<std::string>& labels(std::size_t point) const; ///< one per axis

  /// Replication `rep` of grid point `point`. Common random numbers: replication r of every
  /// point draws the same humans (a round's streams are keyed by seed, replication, subject and
  /// round only), and with a posterior the same draw r, so the differences between points are the
  /// parameters' effect, not sampling noise. With a posterior the replication's scenario (its
  /// draw beneath the point's values) is validated here.
  SweepReplication replicate(std::size_t point, int rep, bool keep_rows) const;
  /// The point's rows from all its replications, in replication order.
  PointResult summarize(std::size_t point, const std::vector<SweepReplication>& replications) const;

  /// A replication's figures as one line that reads back bit for bit (its rows are not in it):
  /// what a rank sends back.
  std::string text_of(const SweepReplication& replication) const;
  SweepReplication read(const std::string& text) const;

private:
  struct State;
  std::unique_ptr<State> state_;
};

} // namespace hrcsim::lab
