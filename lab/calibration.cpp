#include "lab/calibration.hpp"

#include "lab/cluster.hpp"

#include "common/parallel.hpp"
#include "sim/error.hpp"
#include "lab/experiment.hpp"

#include <Eigen/SVD>
#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hrcsim::lab {

namespace {

// The problem's scenario with the free parameters at `values` (with no values, as given), after
// `extra` overrides (a held-out or per-simulation seed).
Scenario scenario_at(const CalibrationProblem& p, const std::vector<double>& values,
                     const std::vector<std::string>& extra = {}) {
  std::vector<std::string> overrides = p.overrides;
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  for (std::size_t i = 0; i < values.size(); ++i)
    overrides.push_back(value_override(p.parameters[i].path, values[i], p.parameters[i].integer));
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

} // namespace

std::string value_override(const std::string& path, double value, bool integer) {
  return path + "=" + (integer ? std::to_string(std::llround(value)) : nlohmann::json(value).dump());
}

std::vector<double> scaled_residuals(const CalibrationProblem& p, const std::vector<double>& simulated) {
  std::vector<double> r;
  for (std::size_t i = 0; i < simulated.size(); ++i)
    r.push_back((simulated[i] - p.targets[i].value) / p.targets[i].scale);
  return r;
}

double objective_at(const CalibrationProblem& p, const std::vector<double>& values) {
  double sum = 0;
  for (double r : scaled_residuals(p, simulate_targets(p, values)))
    sum += r * r;
  return sum;
}

std::vector<CalibrationTarget> paper_calibration_targets(const PaperTargets& t) {
  std::vector<CalibrationTarget> out;
  for (const auto& d : t.differences)
    if (d.percent)
      out.push_back({d.measure + ": " + d.a + " vs " + d.b + " (%)", d.measure, d.a, d.b,
                     *d.percent, 1.0});
  out.push_back({"mean total assembly time (s)", "assembly_time", "", "", t.mean_total_time_s, 5.0});
  return out;
}

namespace {

// Every target's figure from pooled rounds.
std::vector<double> figures(const CalibrationProblem& p, const Pooled& total) {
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

// The rounds of replications first..first+count-1 of `s`, pooled per replication. Deterministic
// at any thread count: each replication pools into its own slot.
std::vector<Pooled> pooled_replications(const Scenario& s, std::uint64_t first, int count, int threads) {
  std::vector<Pooled> per_replication(static_cast<std::size_t>(count));
  parallel_for(per_replication.size(), threads, [&](std::size_t r) {
    StudyRunner runner(s);
    runner.run(first + r, [&](const SubjectRound& round) { per_replication[r].add(to_row(round)); });
    return true;
  });
  return per_replication;
}

} // namespace

std::vector<double> simulate_targets(const CalibrationProblem& p, const std::vector<double>& values) {
  if (values.size() != p.parameters.size())
    throw std::invalid_argument("simulate_targets: one value per free parameter expected");
  Pooled total;
  for (const auto& slot : pooled_replications(scenario_at(p, values), 0, p.replications, p.threads))
    total.merge(slot); // in replication order
  return figures(p, total);
}

std::vector<std::vector<double>> targets_per_replication(const CalibrationProblem& p,
                                                         const std::vector<double>& values,
                                                         std::uint64_t seed, int replications,
                                                         std::uint64_t first_replication) {
  std::vector<std::vector<double>> out;
  for (const auto& slot : pooled_replications(scenario_at(p, values, {"study.seed=" + std::to_string(seed)}),
                                              first_replication, replications, p.threads))
    out.push_back(figures(p, slot));
  return out;
}

Holdout holdout_check(const CalibrationProblem& p, const std::vector<double>& values,
                      std::uint64_t seed, int replications) {
  Holdout h;
  h.seed = seed;
  h.replications = replications;
  const auto per = targets_per_replication(p, values, seed, replications);
  // A plain sum, not stats::summarize's corrected two-pass mean: the shipped report's bytes
  // (which calibrate reproduces) come from this rounding.
  for (std::size_t t = 0; t < p.targets.size(); ++t) {
    double sum = 0, sum2 = 0;
    for (const auto& r : per)
      sum += r[t];
    const double n = static_cast<double>(per.size()), mean = sum / n;
    for (const auto& r : per)
      sum2 += (r[t] - mean) * (r[t] - mean);
    const double se = per.size() > 1 ? std::sqrt(sum2 / (n - 1) / n) : 0.0;
    h.targets.push_back({p.targets[t].name, p.targets[t].value, mean, se,
                         (mean - p.targets[t].value) / p.targets[t].scale});
  }
  return h;
}

namespace {
// One Subplex search (NLopt's LN_SBPLX; relative x tolerance `xtol_rel`, 0 for none: the budget
// alone stops it) from `point`, which receives its best point; returns the best objective value.
double subplex(nlopt::vfunc objective, void* data, const std::vector<double>& lower,
               const std::vector<double>& upper, const std::vector<double>& step, int max_evaluations,
               std::vector<double>& point, double xtol_rel = 1e-4) {
  nlopt::opt opt(nlopt::LN_SBPLX, static_cast<unsigned>(point.size()));
  opt.set_lower_bounds(lower);
  opt.set_upper_bounds(upper);
  opt.set_min_objective(objective, data);
  opt.set_maxeval(max_evaluations);
  opt.set_xtol_rel(xtol_rel);
  opt.set_initial_step(step);
  double value = 0;
  try {
    opt.optimize(point, value);
  } catch (const nlopt::roundoff_limited&) {
    // The optimizer stopped at the precision it could reach; point holds its best.
    value = opt.last_optimum_value();
  }
  return value;
}
} // namespace

namespace {
// The fit's method in words, for the report.
std::string algorithm_words(const CalibrationProblem& p) {
  return (p.global_evaluations > 0
              ? "NLopt GN_CRS2_LM (" + std::to_string(p.global_evaluations) + " evaluations" +
                    (p.global_replications > 0 ? " over " + std::to_string(p.global_replications) + " replications"
                                               : std::string()) +
                    "), then LN_SBPLX (Subplex) from its best point and "
              : std::string("NLopt LN_SBPLX (Subplex) from ")) +
         std::to_string(std::max(1, p.starts)) + " start(s), common random numbers over " +
         std::to_string(p.replications) + " replications" +
         (p.polish_replications > 0
              ? ", then LN_SBPLX from the best fit over " + std::to_string(p.polish_replications) +
                    " replications (at most " + std::to_string(p.polish_evaluations) + " evaluations)"
              : std::string());
}

// The objective as NLopt calls it, counting its evaluations.
struct CountedProblem {
  const CalibrationProblem* problem;
  int evaluations = 0;
};

double counted_objective(const std::vector<double>& v, std::vector<double>&, void* data) {
  auto* c = static_cast<CountedProblem*>(data);
  ++c->evaluations;
  return objective_at(*c->problem, v);
}

// NLopt's GN_CRS2_LM over the box from x, on the coarse problem: its best point.
std::vector<double> global_search(CountedProblem& coarse, const std::vector<double>& lower,
                                  const std::vector<double>& upper, const std::vector<double>& x) {
  nlopt::srand(20161); // CRS2 draws its population: a fixed seed keeps the fit reproducible
  nlopt::opt global(nlopt::GN_CRS2_LM, static_cast<unsigned>(x.size()));
  global.set_lower_bounds(lower);
  global.set_upper_bounds(upper);
  global.set_min_objective(counted_objective, &coarse);
  global.set_maxeval(coarse.problem->global_evaluations);
  std::vector<double> best = x;
  double value = 0;
  try {
    global.optimize(best, value);
  } catch (const nlopt::roundoff_limited&) {
  }
  return best;
}
} // namespace

namespace {
// The box of the search and the scenario's values clamped into it: where start 0 begins.
struct SearchBox {
  std::vector<double> lower, upper, x;
};

SearchBox search_box(const CalibrationProblem& p) {
  const Scenario base = scenario_at(p, {});
  SearchBox box;
  for (const auto& fp : p.parameters) {
    const nlohmann::json* value = sim::numeric_value(base, fp.path);
    if (!value)
      throw ScenarioError(p.source + ": " + fp.path + ": not a numeric scenario value to calibrate");
    box.lower.push_back(fp.lower);
    box.upper.push_back(fp.upper);
    box.x.push_back(std::clamp(value->get<double>(), fp.lower, fp.upper));
  }
  return box;
}
} // namespace

std::vector<int> calibration_starts(const CalibrationProblem& p) {
  std::vector<int> starts;
  for (int start = p.global_evaluations > 0 ? -1 : 0; start < std::max(1, p.starts); ++start)
    starts.push_back(start);
  return starts;
}

StartFit fit_from_start(const CalibrationProblem& p, int start) {
  const SearchBox box = search_box(p);
  const std::size_t n = p.parameters.size();
  StartFit fit;
  fit.start = start;
  std::vector<double> point = box.x;
  if (start < 0) {
    CalibrationProblem coarse = p;
    if (p.global_replications > 0)
      coarse.replications = p.global_replications;
    CountedProblem coarse_ctx{&coarse};
    point = global_search(coarse_ctx, box.lower, box.upper, box.x);
    fit.evaluations += coarse_ctx.evaluations;
  } else if (start > 0) {
    for (std::size_t i = 0; i < n; ++i)
      point[i] = box.lower[i] + halton(static_cast<unsigned>(start), i) * (box.upper[i] - box.lower[i]);
  }
  // A first step of a tenth of each range: big enough to leave a flat spot of the objective.
  std::vector<double> step(n);
  for (std::size_t i = 0; i < n; ++i)
    step[i] = 0.1 * (box.upper[i] - box.lower[i]);
  CountedProblem ctx{&p};
  fit.objective = subplex(counted_objective, &ctx, box.lower, box.upper, step, p.max_evaluations, point);
  fit.values = std::move(point);
  fit.evaluations += ctx.evaluations;
  return fit;
}

CalibrationFit best_fit(const CalibrationProblem& p, const std::vector<StartFit>& starts) {
  const SearchBox box = search_box(p);
  const std::size_t n = p.parameters.size();
  CalibrationFit fit;
  fit.algorithm = algorithm_words(p);
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_x = box.x;
  int evaluations = 0;
  for (const StartFit& s : starts) {
    evaluations += s.evaluations;
    if (s.objective < best) {
      best = s.objective;
      best_x = s.values;
      fit.best_start = s.start;
    }
  }
  CalibrationProblem fine = p;
  CountedProblem fine_ctx{&fine};
  if (p.polish_replications > 0) {
    fine.replications = p.polish_replications;
    // A small first step: the fit is near; only the noise it was tuned to is to be taken out.
    std::vector<double> fine_step(n);
    for (std::size_t i = 0; i < n; ++i)
      fine_step[i] = 0.02 * (box.upper[i] - box.lower[i]);
    subplex(counted_objective, &fine_ctx, box.lower, box.upper, fine_step, p.polish_evaluations, best_x);
  }
  fit.start = box.x;
  fit.values = best_x;
  fit.evaluations = evaluations + fine_ctx.evaluations;
  fit.replications = fine.replications;
  fit.simulated = simulate_targets(fine, fit.values);
  fit.residuals = scaled_residuals(fine, fit.simulated);
  fit.objective = 0;
  for (double r : fit.residuals)
    fit.objective += r * r;
  return fit;
}

CalibrationFit calibrate(const CalibrationProblem& p) {
  std::vector<StartFit> starts;
  for (int start : calibration_starts(p))
    starts.push_back(fit_from_start(p, start));
  return best_fit(p, starts);
}

std::string start_fit_text(const StartFit& fit) {
  std::vector<double> values{static_cast<double>(fit.start), fit.objective, static_cast<double>(fit.evaluations)};
  values.insert(values.end(), fit.values.begin(), fit.values.end());
  return exact_numbers_text(values);
}

StartFit read_start_fit(const std::string& text, std::size_t parameters) {
  const std::vector<double> values = parse_exact_numbers(text, 3 + parameters);
  StartFit fit;
  fit.start = static_cast<int>(values[0]);
  fit.objective = values[1];
  fit.evaluations = static_cast<int>(values[2]);
  fit.values.assign(values.begin() + 3, values.end());
  return fit;
}

ProfileInterval profile_interval(const std::function<double(double)>& at, double fitted, double lower,
                                 double upper, double step, double threshold, double fitted_objective,
                                 int refine) {
  ProfileInterval out;
  std::vector<std::pair<double, double>> visited{{fitted, fitted_objective}};
  // One side: returns where it ends and whether a probe other than the fit stayed within the
  // margin; sets `bounded` when the bound came first.
  const auto side = [&](double direction, double bound, bool& bounded, bool& moved) {
    double inside = fitted, inside_objective = fitted_objective;
    bounded = false;
    moved = false;
    if (fitted == bound) {
      bounded = true;
      return bound;
    }
    double outside = 0, outside_objective = 0;
    for (;;) {
      double next = inside + direction * step;
      if (direction < 0 ? next <= bound : next >= bound)
        next = bound;
      const double f = at(next);
      visited.push_back({next, f});
      if (f > threshold) {
        outside = next;
        outside_objective = f;
        break;
      }
      inside = next;
      inside_objective = f;
      moved = true;
      if (next == bound) {
        bounded = true;
        return bound;
      }
    }
    for (int r = 0; r < refine; ++r) {
      const double mid = 0.5 * (inside + outside);
      const double f = at(mid);
      visited.push_back({mid, f});
      if (f > threshold) {
        outside = mid;
        outside_objective = f;
      } else {
        inside = mid;
        inside_objective = f;
        moved = true;
      }
    }
    return inside + (outside - inside) * (threshold - inside_objective) / (outside_objective - inside_objective);
  };
  bool lower_moved = false, upper_moved = false;
  out.lower = side(-1, lower, out.lower_bounded, lower_moved);
  out.upper = side(+1, upper, out.upper_bounded, upper_moved);
  std::sort(visited.begin(), visited.end());
  for (const auto& [value, objective] : visited) {
    out.grid.push_back(value);
    out.objective.push_back(objective);
  }
  if (!lower_moved && !upper_moved && !out.lower_bounded && !out.upper_bounded)
    out.status = "not moved"; // no probe but the fit itself within the margin
  else if (out.lower_bounded || out.upper_bounded)
    out.status = "bounded by the prior";
  else
    out.status = "identified";
  out.identified = out.status == "identified";
  return out;
}

namespace {
// The scaled residuals' Jacobian at the fit by central differences on common random numbers (the
// same replications at every point; one sided where a step would leave the bounds), and its
// singular values and directions, into `id`.
void local_sensitivity(const CalibrationProblem& p, const CalibrationFit& fit, Identifiability& id) {
  const std::size_t n = p.parameters.size(), m = p.targets.size();
  id.jacobian.assign(m, std::vector<double>(n, 0.0));
  Eigen::MatrixXd scaled(m, n);
  for (std::size_t j = 0; j < n; ++j) {
    const auto& fp = p.parameters[j];
    const double range = fp.upper - fp.lower, h = id.step_fraction * range;
    std::vector<double> up = fit.values, down = fit.values;
    up[j] = std::min(fp.upper, fit.values[j] + h);
    down[j] = std::max(fp.lower, fit.values[j] - h);
    const auto r_up = scaled_residuals(p, simulate_targets(p, up));
    const auto r_down = scaled_residuals(p, simulate_targets(p, down));
    for (std::size_t i = 0; i < m; ++i) {
      id.jacobian[i][j] = (r_up[i] - r_down[i]) / (up[j] - down[j]);
      scaled(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = id.jacobian[i][j] * range;
    }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  for (std::size_t k = 0; k < n; ++k) {
    id.singular_values.push_back(k < static_cast<std::size_t>(sv.size()) ? sv(static_cast<Eigen::Index>(k)) : 0.0);
    std::vector<double> direction;
    for (std::size_t j = 0; j < n; ++j) {
      const double range = p.parameters[j].upper - p.parameters[j].lower;
      direction.push_back(svd.matrixV()(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(k)) * range);
    }
    // Sign convention: the largest component positive, so the report does not flip between runs.
    const auto big = std::max_element(direction.begin(), direction.end(),
                                      [](double a, double b) { return std::abs(a) < std::abs(b); });
    if (*big < 0)
      for (double& d : direction)
        d = -d;
    id.directions.push_back(direction);
  }
}

// One parameter held at a value, the others free: the objective as NLopt calls it.
struct Fixed {
  const CalibrationProblem* problem;
  std::size_t index;
  double value;

  std::vector<double> full(const std::vector<double>& rest) const {
    std::vector<double> v(rest.begin(), rest.end());
    v.insert(v.begin() + static_cast<std::ptrdiff_t>(index), value);
    return v;
  }
};

double fixed_objective(const std::vector<double>& rest, std::vector<double>&, void* data) {
  const auto* fixed = static_cast<const Fixed*>(data);
  return objective_at(*fixed->problem, fixed->full(rest));
}

// The profile objective of parameter j at `value`: the others re-fitted by a short Subplex
// search from the optimum.
double profile_objective(const CalibrationProblem& p, const CalibrationFit& fit, std::size_t j, double value,
                         int profile_evaluations) {
  std::vector<double> others, lower, upper, step;
  for (std::size_t k = 0; k < p.parameters.size(); ++k)
    if (k != j) {
      others.push_back(fit.values[k]);
      lower.push_back(p.parameters[k].lower);
      upper.push_back(p.parameters[k].upper);
      step.push_back(0.05 * (p.parameters[k].upper - p.parameters[k].lower));
    }
  if (others.empty())
    return objective_at(p, {value});
  Fixed fixed{&p, j, value};
  // The profile's short searches stop at their budget, not at an x tolerance.
  const double best = subplex(fixed_objective, &fixed, lower, upper, step, profile_evaluations, others, 0);
  return std::min(best, objective_at(p, fixed.full(others)));
}
} // namespace

Identifiability local_identifiability(const CalibrationProblem& p, const CalibrationFit& fit, int profile_points,
                                      int profile_evaluations, double margin) {
  Identifiability id;
  id.profile_margin = margin;
  id.profile_points = profile_points;
  id.profile_evaluations = profile_evaluations;
  local_sensitivity(p, fit, id);
  return id;
}

double objective_at_fit(const CalibrationProblem& p, const CalibrationFit& fit) {
  return fit.replications == p.replications ? fit.objective : objective_at(p, fit.values);
}

ProfileInterval profile_of(const CalibrationProblem& p, const CalibrationFit& fit, std::size_t j, int profile_points,
                           int profile_evaluations, double at_fit, double margin) {
  // Parameter j on a grid over its bounds, the others re-fitted from the optimum.
  const auto& fp = p.parameters.at(j);
  const auto at = [&](double value) { return profile_objective(p, fit, j, value, profile_evaluations); };
  const double step = (fp.upper - fp.lower) / std::max(1, profile_points - 1);
  return profile_interval(at, fit.values[j], fp.lower, fp.upper, step, at_fit + margin, at_fit);
}

Identifiability identifiability(const CalibrationProblem& p, const CalibrationFit& fit,
                                int profile_points, int profile_evaluations, double margin) {
  Identifiability id = local_identifiability(p, fit, profile_points, profile_evaluations, margin);
  // The margin counts from the objective at the fit over these replications.
  const double at_fit = objective_at_fit(p, fit);
  for (std::size_t j = 0; j < p.parameters.size(); ++j)
    id.profiles.push_back(profile_of(p, fit, j, profile_points, profile_evaluations, at_fit, margin));
  return id;
}

namespace {
const std::vector<std::string> profile_statuses = {"not moved", "bounded by the prior", "identified"};
}

std::string profile_text(const ProfileInterval& pr) {
  const auto status = std::find(profile_statuses.begin(), profile_statuses.end(), pr.status);
  std::vector<double> values{static_cast<double>(status - profile_statuses.begin()),
                             pr.lower,
                             pr.upper,
                             pr.lower_bounded ? 1.0 : 0.0,
                             pr.upper_bounded ? 1.0 : 0.0,
                             static_cast<double>(pr.grid.size())};
  values.insert(values.end(), pr.grid.begin(), pr.grid.end());
  values.insert(values.end(), pr.objective.begin(), pr.objective.end());
  return exact_numbers_text(values);
}

ProfileInterval read_profile(const std::string& text) {
  const std::vector<double> head = parse_exact_numbers(text, 6);
  const auto points = static_cast<std::size_t>(head[5]);
  const std::vector<double> values = parse_exact_numbers(text, 6 + 2 * points);
  ProfileInterval pr;
  pr.status = profile_statuses.at(static_cast<std::size_t>(head[0]));
  pr.identified = pr.status == "identified";
  pr.lower = head[1];
  pr.upper = head[2];
  pr.lower_bounded = head[3] != 0;
  pr.upper_bounded = head[4] != 0;
  pr.grid.assign(values.begin() + 6, values.begin() + 6 + static_cast<std::ptrdiff_t>(points));
  pr.objective.assign(values.begin() + 6 + static_cast<std::ptrdiff_t>(points), values.end());
  return pr;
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
