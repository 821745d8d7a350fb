#include "lab/sweep.hpp"

#include "common/format.hpp"
#include "common/numbers.hpp"
#include "common/suggest.hpp"
#include "common/utf8.hpp"
#include "lab/cluster.hpp"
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
#include <stdexcept>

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
void warn_once_per_key(const SweepProblem& p, const std::function<void(const std::string&)>& warn,
                       const std::vector<std::unique_ptr<Scenario>>& scenarios) {
  if (!warn)
    return;
  for (const auto& axis : p.axes)
    if (!axis.note.empty())
      warn(axis.note);
  std::map<std::string, std::pair<std::string, std::size_t>> warned;
  for (const auto& s : scenarios)
    for (const auto& w : s ? s->warnings : std::vector<sim::ScenarioWarning>{}) {
      auto& [first, points] = warned.try_emplace(w.path, w.message, 0).first->second;
      ++points;
    }
  for (const auto& [path, warning] : warned) {
    const auto& [message, points] = warning;
    warn(points == 1 ? message
                              : message + " (and " + std::to_string(points - 1) + " more of " +
                                    std::to_string(scenarios.size()) + " points)");
  }
}

// One point's replications folded in order: running means and CIs of every model-measure and
// comparison, significant and negative shares, and (with a posterior) every value for the
// predictive quantiles; `finish` writes the point's rows.
class PointAccumulator {
public:
  PointAccumulator(std::size_t model_measures, std::size_t comparisons, bool posterior)
      : model_acc_(model_measures), comparison_acc_(comparisons), significant_(comparisons, 0),
        less_(comparisons, 0), model_values_(model_measures), comparison_values_(comparisons),
        posterior_(posterior) {}

  void add(const SweepReplication& u) {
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

struct SweepGrid::State {
  SweepProblem problem;
  std::vector<std::size_t> selected;
  // grid_scenarios' result, in the three parts (its type is this file's own)
  std::vector<std::unique_ptr<Scenario>> scenarios;
  std::vector<std::vector<std::string>> labels, axis_overrides;
  std::vector<Model> models;
  std::vector<StudyComparison> comparisons;
};

SweepGrid::SweepGrid(const SweepProblem& p, const std::function<void(const std::string&)>& warning)
    : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.problem = p;
  const auto grid = expand_grid(p.axes);
  s.selected = selected_points(grid.size(), p.points);
  GridScenarios validated = grid_scenarios(p, grid, s.selected);
  s.scenarios = std::move(validated.scenarios);
  s.labels = std::move(validated.labels);
  s.axis_overrides = std::move(validated.axis_overrides);
  warn_once_per_key(p, warning, s.scenarios);
  s.models = s.scenarios[s.selected.front()]->study.models;
  for (const auto& scenario : s.scenarios)
    if (scenario && scenario->study.models != s.models)
      throw ScenarioError("--vary study.models: every point must use the same models");
  s.comparisons = study_comparisons(s.models);
}

SweepGrid::~SweepGrid() = default;
SweepGrid::SweepGrid(SweepGrid&&) noexcept = default;

std::size_t SweepGrid::size() const { return state_->scenarios.size(); }
const std::vector<std::size_t>& SweepGrid::points() const { return state_->selected; }
int SweepGrid::reps() const { return state_->problem.reps; }
const std::vector<std::string>& SweepGrid::labels(std::size_t point) const { return state_->labels.at(point); }

SweepReplication SweepGrid::replicate(std::size_t point, int rep, bool keep_rows) const {
  const State& st = *state_;
  const SweepProblem& p = st.problem;
  const Scenario* point_scenario = st.scenarios.at(point).get();
  if (!point_scenario)
    throw std::invalid_argument("SweepGrid::replicate: point " + std::to_string(point) + " was not validated");
  std::unique_ptr<Scenario> drawn;
  if (p.posterior) { // the point's scenario with posterior draw `rep` beneath its axis values
    std::vector<std::string> overrides = p.overrides;
    for (auto& o : draw_overrides(*p.posterior, point_scenario->study.seed, static_cast<std::uint64_t>(rep)))
      overrides.push_back(std::move(o));
    overrides.insert(overrides.end(), p.held_overrides.begin(), p.held_overrides.end());
    const auto& axis = st.axis_overrides[point];
    overrides.insert(overrides.end(), axis.begin(), axis.end());
    drawn = std::make_unique<Scenario>(sim::scenario_from_json(p.scenario, p.source, overrides, p.base_dir));
  }
  const Scenario& s = drawn ? *drawn : *point_scenario;
  StudyRunner runner(s);
  SweepReplication r;
  // A point's rows do not depend on the rest of the grid: the streams are the replication's.
  r.rows = run_replication(runner, s, static_cast<std::uint64_t>(rep));
  StudySummary summary = summarize_study(r.rows, st.models, st.comparisons, s.source, p.alpha);
  r.model_means = std::move(summary.model_means);
  r.percent = std::move(summary.percent);
  r.significant = std::move(summary.significant);
  if (!keep_rows)
    r.rows.clear();
  return r;
}

PointResult SweepGrid::summarize(std::size_t point, const std::vector<SweepReplication>& replications) const {
  const State& st = *state_;
  const auto& measures = measure_names();
  PointAccumulator accumulator(st.models.size() * measures.size(), st.comparisons.size(),
                               st.problem.posterior != nullptr);
  for (const auto& r : replications)
    accumulator.add(r);
  PointResult result;
  result.index = point;
  result.labels = labels(point);
  accumulator.finish(result, st.models, measures, st.comparisons, st.problem.reps);
  return result;
}

std::string SweepGrid::text_of(const SweepReplication& r) const {
  std::vector<double> values = r.model_means;
  values.insert(values.end(), r.percent.begin(), r.percent.end());
  for (char significant : r.significant)
    values.push_back(significant ? 1.0 : 0.0);
  return exact_numbers_text(values);
}

SweepReplication SweepGrid::read(const std::string& text) const {
  const std::size_t means = state_->models.size() * measure_names().size();
  const std::size_t comparisons = state_->comparisons.size();
  const std::vector<double> values = parse_exact_numbers(text, means + 2 * comparisons);
  SweepReplication r;
  r.model_means.assign(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(means));
  r.percent.assign(values.begin() + static_cast<std::ptrdiff_t>(means),
                   values.begin() + static_cast<std::ptrdiff_t>(means + comparisons));
  for (std::size_t c = 0; c < comparisons; ++c)
    r.significant.push_back(values[means + comparisons + c] != 0 ? 1 : 0);
  return r;
}

} // namespace hrcsim::lab
