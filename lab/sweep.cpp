#include "lab/sweep.hpp"

#include "common/format.hpp"
#include "common/numbers.hpp"
#include "common/parallel.hpp"
#include "common/suggest.hpp"
#include "common/utf8.hpp"
#include "lab/replication.hpp"
#include "lab/study_summary.hpp"
#include "sim/error.hpp"
#include "sim/json_text.hpp"
#include "stats/descriptive.hpp"

#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <mutex>

namespace hrcsim::lab {

namespace {

// Values from a range are rounded to 12 significant digits, so 40 + 3 x 0.1 is labelled 40.3
// (and hashes like a 40.3 typed in a list), not 40.300000000000004.
double tidy(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", x);
  return std::stod(buf);
}

std::string label_of(const nlohmann::json& v) {
  if (v.is_number())
    return format_number(v.get<double>());
  if (v.is_string())
    return v.get<std::string>();
  return v.dump();
}

// Welford's running mean and variance, fed in replication order (so results are identical at
// any thread count).
struct Running {
  int n = 0;
  double mean = 0, m2 = 0;
  void add(double x) {
    ++n;
    const double d = x - mean;
    mean += d / n;
    m2 += d * (x - mean);
  }
  double sd() const { return n > 1 ? std::sqrt(m2 / (n - 1)) : nan; }
  std::pair<double, double> ci() const {
    if (n < 2)
      return {nan, nan};
    const double t = boost::math::quantile(
        boost::math::complement(boost::math::students_t(n - 1), 0.025));
    const double half = t * sd() / std::sqrt(static_cast<double>(n));
    return {mean - half, mean + half};
  }
};

// What one replication of one point contributes.
struct UnitResult {
  std::vector<double> model_means;  // [model slot][measure]
  std::vector<double> percent;      // per comparison
  std::vector<char> significant;    // per comparison
  std::vector<RoundRow> rows;       // kept only for the raw hook
};


// The grid indices to run: `points`, checked to be increasing indices, or every point.
std::vector<std::size_t> selected_points(std::size_t grid_size, const std::vector<std::size_t>& points) {
  std::vector<std::size_t> selected = points;
  if (selected.empty())
    for (std::size_t i = 0; i < grid_size; ++i)
      selected.push_back(i);
  for (std::size_t i = 0; i < selected.size(); ++i)
    if (selected[i] >= grid_size || (i > 0 && selected[i] <= selected[i - 1]))
      throw std::invalid_argument("run_sweep: points must be increasing grid indices");
  return selected;
}

// Every point's scenario (null for a point that is not run, unless every point is to be
// validated), its axis labels and the overrides its axis values make.
struct GridScenarios {
  std::vector<std::unique_ptr<Scenario>> scenarios;
  std::vector<std::vector<std::string>> labels, axis_overrides;
};

GridScenarios grid_scenarios(const SweepProblem& p, const std::vector<std::vector<std::size_t>>& grid,
                             const std::vector<std::size_t>& selected) {
  std::vector<char> runs(grid.size(), 0);
  for (std::size_t i : selected)
    runs[i] = 1;
  GridScenarios g;
  for (const auto& point : grid) {
    std::vector<std::string> overrides = p.overrides;
    std::vector<std::string> point_labels;
    g.axis_overrides.emplace_back();
    for (std::size_t a = 0; a < p.axes.size(); ++a) {
      const auto& axis = p.axes[a];
      overrides.push_back(axis.path + "=" + axis.values[point[a]].dump());
      g.axis_overrides.back().push_back(overrides.back());
      point_labels.push_back(axis.labels[point[a]]);
    }
    const std::size_t index = g.scenarios.size();
    g.scenarios.push_back(p.validate_all || runs[index]
                              ? std::make_unique<Scenario>(sim::scenario_from_json(
                                    p.scenario, p.source, overrides, p.base_dir))
                              : nullptr);
    g.labels.push_back(point_labels);
  }
  return g;
}

// The axes' notes, then one line per scenario key that warns: the first point's message and how
// many points share the problem.
void warn_once_per_key(const SweepProblem& p, const SweepHooks& hooks,
                       const std::vector<std::unique_ptr<Scenario>>& scenarios) {
  if (!hooks.warning)
    return;
  for (const auto& axis : p.axes)
    if (!axis.note.empty())
      hooks.warning(axis.note);
  std::map<std::string, std::pair<std::string, std::size_t>> warned;
  for (const auto& s : scenarios)
    for (const auto& w : s ? s->warnings : std::vector<sim::ScenarioWarning>{}) {
      auto& [first, points] = warned.try_emplace(w.path, w.message, 0).first->second;
      ++points;
    }
  for (const auto& [path, warning] : warned) {
    const auto& [message, points] = warning;
    hooks.warning(points == 1 ? message
                              : message + " (and " + std::to_string(points - 1) + " more of " +
                                    std::to_string(scenarios.size()) + " points)");
  }
}

// One replication of one point (unit = point's position * reps + rep): its rows summarised.
UnitResult run_unit(const SweepProblem& p, const SweepHooks& hooks, const GridScenarios& grid,
                    const std::vector<std::size_t>& selected, const std::vector<Model>& models,
                    const std::vector<StudyComparison>& comparisons, std::size_t unit) {
  const auto& scenarios = grid.scenarios;
  const auto& axis_overrides = grid.axis_overrides;
  const std::size_t point = selected[unit / static_cast<std::size_t>(p.reps)];
  const int rep = static_cast<int>(unit % static_cast<std::size_t>(p.reps));
  std::unique_ptr<Scenario> drawn;
  if (p.posterior) { // the point's scenario with posterior draw `rep` beneath its axis values
    std::vector<std::string> overrides = p.overrides;
    for (auto& o : draw_overrides(*p.posterior, scenarios[point]->study.seed, static_cast<std::uint64_t>(rep)))
      overrides.push_back(std::move(o));
    overrides.insert(overrides.end(), p.held_overrides.begin(), p.held_overrides.end());
    overrides.insert(overrides.end(), axis_overrides[point].begin(), axis_overrides[point].end());
    drawn = std::make_unique<Scenario>(sim::scenario_from_json(p.scenario, p.source, overrides, p.base_dir));
  }
  const Scenario& s = drawn ? *drawn : *scenarios[point];
  StudyRunner runner(s);
  UnitResult u;
  // Common random numbers: replication `rep` of every point draws the same humans (a round's
  // streams are keyed by seed, replication, subject and round only), so the differences
  // between points are the parameters' effect, not sampling noise, and a model that does not
  // read a swept parameter gives identical rows at every point. A point's rows still do not
  // depend on the rest of the grid.
  const auto replication = static_cast<std::uint64_t>(rep);
  u.rows = run_replication(runner, s, replication);
  StudySummary summary = summarize_study(u.rows, models, comparisons, s.source, p.alpha);
  u.model_means = std::move(summary.model_means);
  u.percent = std::move(summary.percent);
  u.significant = std::move(summary.significant);
  if (!hooks.raw)
    u.rows.clear();
  return u;
}

// One point's replications folded in order: running means and CIs of every model-measure and
// comparison, significant and negative shares, and (with a posterior) every value for the
// predictive quantiles; `finish` writes the point's rows and starts the next point afresh.
class PointAccumulator {
public:
  PointAccumulator(std::size_t model_measures, std::size_t comparisons, bool posterior)
      : model_acc_(model_measures), comparison_acc_(comparisons), significant_(comparisons, 0),
        less_(comparisons, 0), model_values_(model_measures), comparison_values_(comparisons),
        posterior_(posterior) {}

  void add(const UnitResult& u) {
    for (std::size_t i = 0; i < u.model_means.size(); ++i) {
      model_acc_[i].add(u.model_means[i]);
      if (posterior_)
        model_values_[i].push_back(u.model_means[i]);
    }
    for (std::size_t c = 0; c < comparison_acc_.size(); ++c) {
      comparison_acc_[c].add(u.percent[c]);
      significant_[c] += u.significant[c];
      less_[c] += u.percent[c] < 0 ? 1 : 0;
      if (posterior_)
        comparison_values_[c].push_back(u.percent[c]);
    }
  }

  void finish(PointResult& result, const std::vector<Model>& models, const std::vector<std::string>& measures,
              const std::vector<StudyComparison>& comparisons, int reps) {
    for (std::size_t slot = 0; slot < models.size(); ++slot)
      for (std::size_t m = 0; m < measures.size(); ++m) {
        const std::size_t slot_measure = slot * measures.size() + m;
        const Running& r = model_acc_[slot_measure];
        const auto [lo, hi] = r.ci();
        const auto [q05, q95] = quantiles(model_values_[slot_measure]);
        result.models.push_back({models[slot], measures[m], r.n, r.mean, r.sd(), lo, hi, q05, q95});
      }
    for (std::size_t c = 0; c < comparisons.size(); ++c) {
      const Running& r = comparison_acc_[c];
      const auto [lo, hi] = r.ci();
      const auto [q05, q95] = quantiles(comparison_values_[c]);
      result.comparisons.push_back({comparisons[c].measure, comparisons[c].a, comparisons[c].b,
                                    r.n, r.mean, r.sd(), lo, hi,
                                    static_cast<double>(significant_[c]) / reps, q05, q95,
                                    posterior_ ? static_cast<double>(less_[c]) / reps : nan});
    }
    std::fill(model_acc_.begin(), model_acc_.end(), Running{});
    std::fill(comparison_acc_.begin(), comparison_acc_.end(), Running{});
    std::fill(significant_.begin(), significant_.end(), 0);
    std::fill(less_.begin(), less_.end(), 0);
    for (auto& v : model_values_)
      v.clear();
    for (auto& v : comparison_values_)
      v.clear();
  }

private:
  std::pair<double, double> quantiles(std::vector<double>& v) const {
    if (!posterior_)
      return {nan, nan};
    std::sort(v.begin(), v.end());
    return {stats::sorted_quantile(v, 0.05), stats::sorted_quantile(v, 0.95)};
  }

  std::vector<Running> model_acc_, comparison_acc_;
  std::vector<int> significant_, less_;
  std::vector<std::vector<double>> model_values_, comparison_values_;
  bool posterior_;
};

} // namespace

SweepAxis parse_axis(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ScenarioError("--vary " + spec + ": expected key.path=from:to:step or key.path=a,b,c");
  SweepAxis axis;
  axis.path = spec.substr(0, eq);
  const std::string values = spec.substr(eq + 1);
  if (const auto bad = first_invalid_utf8(values))
    throw ScenarioError("--vary " + axis.path + ": byte " + std::to_string(*bad + 1) +
                        " of the values is not UTF-8; expected UTF-8 text");
  const auto paths = sim::scenario_key_paths();
  if (std::find(paths.begin(), paths.end(), axis.path) == paths.end()) {
    std::string msg = "--vary " + axis.path + ": unknown scenario path";
    if (auto best = nearest(axis.path, paths))
      msg += " (did you mean '" + *best + "'?)";
    throw ScenarioError(msg);
  }
  const bool range = values.find(':') != std::string::npos;
  if (range) {
    double from = 0, to = 0, step = 0;
    char extra = 0;
    if (std::sscanf(values.c_str(), "%lf:%lf:%lf%c", &from, &to, &step, &extra) != 3)
      throw ScenarioError("--vary " + spec + ": expected numbers from:to:step");
    if (step == 0)
      throw ScenarioError("--vary " + spec + ": step must not be 0");
    if ((to - from) / step < 0)
      throw ScenarioError("--vary " + spec + ": the range from " + format_number(from) + " to " +
                          format_number(to) + " is reversed for step " + format_number(step));
    // Inclusive of `to` up to rounding: 40:120:1 has 81 values, 0:1:0.1 has 11.
    const auto count = static_cast<std::size_t>(std::floor((to - from) / step + 1e-9)) + 1;
    if (count > 1'000'000)
      throw ScenarioError("--vary " + spec + ": more than a million values");
    const double last = tidy(from + static_cast<double>(count - 1) * step);
    if (std::abs(last - to) > 1e-9 * std::max(1.0, std::abs(to)))
      axis.note = "--vary " + spec + ": the last point is " + format_number(last) + ", not " +
                  format_number(to) + " (" + format_number(to) + " is not a whole number of " +
                  "steps from " + format_number(from) + ")";
    for (std::size_t i = 0; i < count; ++i) {
      const double v = tidy(from + static_cast<double>(i) * step);
      axis.values.emplace_back(v == std::floor(v) && std::abs(v) < 1e15
                                   ? nlohmann::json(static_cast<std::int64_t>(v))
                                   : nlohmann::json(v));
    }
  } else {
    // "40-120" is a range written the wrong way, not the value 40-120.
    const auto dash = values.find('-', 1);
    if (values.find(',') == std::string::npos && dash != std::string::npos &&
        std::isdigit(static_cast<unsigned char>(values[dash - 1])) && dash + 1 < values.size() &&
        std::isdigit(static_cast<unsigned char>(values[dash + 1])))
      throw ScenarioError("--vary " + spec + ": a range is written from:to:step (e.g. " +
                          values.substr(0, dash) + ":" + values.substr(dash + 1) +
                          ":1), a list as a,b,c");
    std::size_t start = 0;
    while (start <= values.size()) {
      const auto comma = values.find(',', start);
      const std::string item = values.substr(start, comma == std::string::npos ? comma : comma - start);
      if (item.empty())
        throw ScenarioError("--vary " + spec + ": empty value in the list");
      nlohmann::json v;
      try {
        v = sim::parse_json_value_or_word(item);
      } catch (const sim::JsonTextError& e) {
        throw ScenarioError("--vary " + spec + ": " + e.what());
      }
      if (v.is_number_float())
        v = tidy(v.get<double>());
      axis.values.push_back(v);
      if (comma == std::string::npos)
        break;
      start = comma + 1;
    }
  }
  if (axis.values.empty())
    throw ScenarioError("--vary " + spec + ": no values");
  for (const auto& v : axis.values)
    axis.labels.push_back(label_of(v));
  return axis;
}

std::vector<std::vector<std::size_t>> expand_grid(const std::vector<SweepAxis>& axes) {
  std::vector<std::vector<std::size_t>> grid{{}};
  for (const auto& axis : axes) {
    std::vector<std::vector<std::size_t>> next;
    for (const auto& partial : grid)
      for (std::size_t i = 0; i < axis.values.size(); ++i) {
        auto point = partial;
        point.push_back(i);
        next.push_back(std::move(point));
      }
    grid = std::move(next);
  }
  return grid;
}

SweepOutcome run_sweep(const SweepProblem& p, const SweepHooks& hooks) {
  const auto grid = expand_grid(p.axes);
  const std::vector<std::size_t> selected = selected_points(grid.size(), p.points);
  // Every point's scenario, validated before anything runs (or only the points to run).
  const GridScenarios scenarios = grid_scenarios(p, grid, selected);
  warn_once_per_key(p, hooks, scenarios.scenarios);
  const std::vector<Model> models = scenarios.scenarios[selected.front()]->study.models;
  for (const auto& s : scenarios.scenarios)
    if (s && s->study.models != models)
      throw ScenarioError("--vary study.models: every point must use the same models");
  const std::vector<StudyComparison> comparisons = study_comparisons(models);
  const auto& measures = measure_names();

  const std::size_t units = selected.size() * static_cast<std::size_t>(p.reps);
  SweepOutcome outcome;
  outcome.points_total = selected.size();
  std::mutex mutex;
  std::map<std::size_t, UnitResult> pending; // finished but not yet folded in, by unit
  std::size_t next_to_fold = 0, done = 0;
  PointAccumulator point_acc(models.size() * measures.size(), comparisons.size(), p.posterior != nullptr);

  // Folds finished units in unit order (caller holds the mutex); emits each completed point.
  auto fold = [&] {
    while (true) {
      auto it = pending.find(next_to_fold);
      if (it == pending.end())
        return;
      UnitResult u = std::move(it->second);
      pending.erase(it);
      const std::size_t point = selected[next_to_fold / static_cast<std::size_t>(p.reps)];
      const int rep = static_cast<int>(next_to_fold % static_cast<std::size_t>(p.reps));
      PointResult result;
      result.index = point;
      result.labels = scenarios.labels[point];
      if (hooks.raw)
        hooks.raw(result, rep, u.rows);
      point_acc.add(u);
      ++next_to_fold;
      if (rep + 1 == p.reps) {
        point_acc.finish(result, models, measures, comparisons, p.reps);
        hooks.point(result);
        ++outcome.points_done;
      }
    }
  };

  parallel_for(units, p.threads, [&](std::size_t unit) {
    if (hooks.stop && hooks.stop->load())
      return false;
    UnitResult u = run_unit(p, hooks, scenarios, selected, models, comparisons, unit);
    std::lock_guard<std::mutex> lock(mutex);
    pending.emplace(unit, std::move(u));
    ++done;
    fold();
    if (hooks.progress)
      hooks.progress(done, units);
    return true;
  });
  outcome.interrupted = outcome.points_done < outcome.points_total;
  return outcome;
}

} // namespace hrcsim::lab
