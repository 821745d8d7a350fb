#include "lab/calibration.hpp"

#include "common/parallel.hpp"
#include "sim/error.hpp"
#include "lab/experiment.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hrcsim::lab {

namespace {

std::string number_text(double x) {
  nlohmann::json j = x;
  return j.dump();
}

// The problem's scenario with the free parameters at `values`; with no values, as given.
Scenario scenario_at(const CalibrationProblem& p, const std::vector<double>& values) {
  std::vector<std::string> overrides = p.overrides;
  for (std::size_t i = 0; i < values.size(); ++i)
    overrides.push_back(p.parameters[i].path + "=" + number_text(values[i]));
  return sim::scenario_from_json(p.scenario, p.source, overrides, p.base_dir);
}

// Per model: sums of each measure over rounds, pooled across replications.
struct Pooled {
  std::vector<std::string> measures = measure_names();
  std::vector<std::vector<double>> sum; // [model][measure]
  std::vector<double> count;            // [model]
  Pooled() : sum(3, std::vector<double>(measure_names().size(), 0.0)), count(3, 0.0) {}
  void add(const RoundRow& r) {
    const auto m = static_cast<std::size_t>(r.model);
    for (std::size_t i = 0; i < measures.size(); ++i)
      sum[m][i] += measure_value(r, measures[i]);
    count[m] += 1;
  }
  void merge(const Pooled& o) {
    for (std::size_t m = 0; m < 3; ++m) {
      for (std::size_t i = 0; i < measures.size(); ++i)
        sum[m][i] += o.sum[m][i];
      count[m] += o.count[m];
    }
  }
  double mean(const std::string& model, const std::string& measure) const {
    const std::size_t i =
        static_cast<std::size_t>(std::find(measures.begin(), measures.end(), measure) - measures.begin());
    if (i == measures.size())
      throw std::invalid_argument("unknown measure " + measure);
    if (model.empty()) {
      double s = 0, n = 0;
      for (std::size_t m = 0; m < 3; ++m) {
        s += sum[m][i];
        n += count[m];
      }
      return s / n;
    }
    const auto m = static_cast<std::size_t>(*sim::parse_model(model));
    return sum[m][i] / count[m];
  }
};

// The i-th coordinate of point `index` of the Halton sequence (radical inverse in the i-th prime
// base): evenly spread, deterministic starting points.
double halton(unsigned index, std::size_t coordinate) {
  static constexpr unsigned primes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37};
  const unsigned base = primes[coordinate % 12];
  double f = 1, r = 0;
  for (unsigned i = index; i > 0; i /= base) {
    f /= base;
    r += f * (i % base);
  }
  return r;
}

// (simulated - value) / scale per target: what the fit minimises the squares of.
std::vector<double> scaled_residuals(const CalibrationProblem& p, const std::vector<double>& simulated) {
  std::vector<double> r;
  for (std::size_t i = 0; i < simulated.size(); ++i)
    r.push_back((simulated[i] - p.targets[i].value) / p.targets[i].scale);
  return r;
}

} // namespace

std::vector<CalibrationTarget> paper_calibration_targets(const PaperTargets& t) {
  std::vector<CalibrationTarget> out;
  for (const auto& d : t.differences)
    if (d.percent)
      out.push_back({d.measure + ": " + d.a + " vs " + d.b + " (%)", d.measure, d.a, d.b,
                     *d.percent, 1.0});
  out.push_back({"mean total assembly time (s)", "assembly_time", "", "", t.mean_total_time_s, 5.0});
  return out;
}

std::vector<FreeParameter> default_free_parameters() {
  // subject_cv is bounded below by 0.05: the percentages barely constrain it and a fit drives it
  // to its bound, but the paper's significant block effect on assembly time (a decision, not a
  // figure, so not a target) needs a between-subject spread; at 0.02 it shows in only half the
  // replications.
  return {{"population.cube_median_s", 1.5, 4.0}, {"population.cube_cv", 0.05, 0.8},
          {"population.subject_cv", 0.05, 0.4},   {"robot.deliver_s", 1.0, 25.0},
          {"robot.return_s", 1.0, 15.0},          {"robot.secondary_chunk_s", 2.0, 60.0},
          {"human.proximity_slowdown", 0.0, 1.0}, {"adaptive.lead_s", 0.0, 10.0}};
}

std::vector<double> simulate_targets(const CalibrationProblem& p, const std::vector<double>& values) {
  if (values.size() != p.parameters.size())
    throw std::invalid_argument("simulate_targets: one value per free parameter expected");
  const Scenario s = scenario_at(p, values);
  // Deterministic at any thread count: each replication pools into its own slot, and the slots
  // are merged in replication order.
  std::vector<Pooled> per_replication(static_cast<std::size_t>(p.replications));
  parallel_for(per_replication.size(), p.threads, [&](std::size_t r) {
    StudyRunner runner(s);
    runner.run(r, [&](const SubjectRound& round) { per_replication[r].add(to_row(round)); });
    return true;
  });
  Pooled total;
  for (const auto& slot : per_replication)
    total.merge(slot);

  std::vector<double> simulated;
  for (const auto& t : p.targets) {
    if (t.b.empty()) {
      simulated.push_back(total.mean(t.a, t.measure));
    } else {
      const double ma = total.mean(t.a, t.measure), mb = total.mean(t.b, t.measure);
      simulated.push_back((ma - mb) / mb * 100);
    }
  }
  return simulated;
}

CalibrationFit calibrate(const CalibrationProblem& p) {
  const Scenario base = scenario_at(p, {});
  const std::size_t n = p.parameters.size();
  CalibrationFit fit;
  fit.algorithm = (p.global_evaluations > 0
                       ? "NLopt GN_CRS2_LM (" + std::to_string(p.global_evaluations) +
                             " evaluations), then LN_SBPLX (Subplex) from its best point and "
                       : std::string("NLopt LN_SBPLX (Subplex) from ")) +
                  std::to_string(std::max(1, p.starts)) + " start(s), common random numbers over " +
                  std::to_string(p.replications) + " replications";
  std::vector<double> lower(n), upper(n), x(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& fp = p.parameters[i];
    std::string pointer = "/" + fp.path;
    std::replace(pointer.begin(), pointer.end(), '.', '/');
    const nlohmann::json::json_pointer ptr(pointer);
    if (!base.resolved.contains(ptr) || !base.resolved.at(ptr).is_number())
      throw ScenarioError(p.source + ": " + fp.path + ": not a numeric scenario value to calibrate");
    lower[i] = fp.lower;
    upper[i] = fp.upper;
    x[i] = std::clamp(base.resolved.at(ptr).get<double>(), fp.lower, fp.upper);
  }
  struct Context {
    const CalibrationProblem* problem;
    int evaluations = 0;
  } ctx{&p};
  auto objective = [](const std::vector<double>& v, std::vector<double>&, void* data) {
    auto* c = static_cast<Context*>(data);
    ++c->evaluations;
    double sum = 0;
    for (double r : scaled_residuals(*c->problem, simulate_targets(*c->problem, v)))
      sum += r * r;
    return sum;
  };
  // A first step of a tenth of each range: big enough to leave a flat spot of the objective.
  std::vector<double> step(n);
  for (std::size_t i = 0; i < n; ++i)
    step[i] = 0.1 * (upper[i] - lower[i]);
  std::vector<double> global_best;
  if (p.global_evaluations > 0) {
    nlopt::srand(20161); // CRS2 draws its population: a fixed seed keeps the fit reproducible
    nlopt::opt global(nlopt::GN_CRS2_LM, static_cast<unsigned>(n));
    global.set_lower_bounds(lower);
    global.set_upper_bounds(upper);
    global.set_min_objective(objective, &ctx);
    global.set_maxeval(p.global_evaluations);
    global_best = x;
    double value = 0;
    try {
      global.optimize(global_best, value);
    } catch (const nlopt::roundoff_limited&) {
    }
  }
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_x = x;
  const int first = global_best.empty() ? 0 : -1;
  for (int start = first; start < std::max(1, p.starts); ++start) {
    std::vector<double> point = start < 0 ? global_best : x;
    if (start > 0)
      for (std::size_t i = 0; i < n; ++i)
        point[i] = lower[i] + halton(static_cast<unsigned>(start), i) * (upper[i] - lower[i]);
    nlopt::opt opt(nlopt::LN_SBPLX, static_cast<unsigned>(n));
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_min_objective(objective, &ctx);
    opt.set_maxeval(p.max_evaluations);
    opt.set_xtol_rel(1e-4);
    opt.set_initial_step(step);
    double value = 0;
    try {
      opt.optimize(point, value);
    } catch (const nlopt::roundoff_limited&) {
      // The optimizer stopped at the precision it could reach; point holds its best.
      value = opt.last_optimum_value();
    }
    if (value < best) {
      best = value;
      best_x = point;
      fit.best_start = start;
    }
  }
  fit.start = x;
  x = best_x;
  fit.values = x;
  fit.evaluations = ctx.evaluations;
  fit.simulated = simulate_targets(p, x);
  fit.residuals = scaled_residuals(p, fit.simulated);
  fit.objective = 0;
  for (double r : fit.residuals)
    fit.objective += r * r;
  return fit;
}

nlohmann::json calibrated_document(const CalibrationProblem& p, const CalibrationFit& fit) {
  const Scenario s = scenario_at(p, fit.values);
  nlohmann::json out;
  for (const char* group : {"population", "human", "robot"})
    out[group] = s.resolved[group];
  out["adaptive"]["weights"] = s.resolved["adaptive"]["weights"];
  out["adaptive"]["lead_s"] = s.resolved["adaptive"]["lead_s"];
  return out;
}

} // namespace hrcsim::lab
