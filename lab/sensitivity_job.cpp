#include "lab/sensitivity_job.hpp"

#include "common/format.hpp"
#include "common/parallel.hpp"
#include "lab/calibrate_job.hpp"
#include "lab/cluster.hpp"
#include "lab/experiment.hpp"
#include "lab/job.hpp"
#include "lab/study_summary.hpp"
#include "sim/error.hpp"
#include "stats/descriptive.hpp"
#include "stats/morris.hpp"
#include "stats/sobol_indices.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>

namespace hrcsim::lab {

namespace {

// Extra studies for noise_share use replications far above every sample row's.
constexpr std::uint64_t noise_replication = std::uint64_t{1} << 40;

struct Output {
  std::string kind, level, measure;
};

struct Problem {
  std::vector<FreeParameter> inputs;
  std::vector<Output> outputs;
  // The simulator's side (empty function name):
  nlohmann::json document;
  std::string source, base_dir;
  std::vector<std::string> overrides;
  std::vector<Model> models;
  std::vector<StudyComparison> comparisons;
  int reps = 1;
  double alpha = 0.05;
  std::string function;
};

const std::vector<double> sobol_g_a = {0, 1, 4.5, 9, 99, 99, 99, 99};

double input_value(const FreeParameter& p, double u) {
  if (!p.integer)
    return p.lower + u * (p.upper - p.lower);
  const double lo = std::ceil(p.lower), hi = std::floor(p.upper);
  return std::min(hi, lo + std::floor(u * (hi - lo + 1)));
}

// The outputs at unit point u, averaged over the studies of replications first .. first + count - 1.
std::vector<double> evaluate(const Problem& p, const std::vector<double>& u, std::uint64_t first, int count) {
  if (p.function == "ishigami")
    return {stats::ishigami(u)};
  if (p.function == "sobol-g")
    return {stats::sobol_g(u, sobol_g_a)};
  std::vector<std::string> overrides = p.overrides;
  for (std::size_t i = 0; i < p.inputs.size(); ++i)
    overrides.push_back(value_override(p.inputs[i].path, input_value(p.inputs[i], u[i]), p.inputs[i].integer));
  const Scenario s = sim::scenario_from_json(p.document, p.source, overrides, p.base_dir);
  StudyRunner runner(s);
  std::vector<double> total(p.outputs.size(), 0.0);
  for (int k = 0; k < count; ++k) {
    const StudySummary summary =
        summarize_study(run_replication(runner, s, first + static_cast<std::uint64_t>(k)), p.models,
                        p.comparisons, s.source, p.alpha);
    std::size_t o = 0;
    for (double v : summary.model_means)
      total[o++] += v;
    for (double v : summary.percent)
      total[o++] += v;
    for (char v : summary.significant)
      total[o++] += v;
  }
  for (double& v : total)
    v /= count;
  return total;
}

Problem make_problem(const SensitivityOptions& o) {
  if (o.method != "sobol" && o.method != "morris")
    throw OptionError("--method: expected sobol or morris, got '" + o.method + "'");
  check_option_range("reps", o.reps, 1, 100000);
  check_option_range("bootstrap", o.bootstrap, 0, 100000);
  check_option_range("trajectories", o.trajectories, 2, 10000000);
  check_option_range("noise-points", o.noise_points, 0, 100000);
  check_option_range("noise-studies", o.noise_studies, 2, 100000);
  if (o.levels < 2 || o.levels % 2 != 0 || o.levels > 1000)
    throw OptionError("--levels: expected an even number from 2 to 1000, got " + std::to_string(o.levels));
  if (o.method == "sobol" && (o.samples < 2 || (o.samples & (o.samples - 1)) != 0))
    throw OptionError("--samples: expected a power of two (the Sobol' sequence is balanced only then), got " +
                      std::to_string(o.samples) + "; the nearest are " +
                      std::to_string(1 << static_cast<int>(std::floor(std::log2(std::max(2, o.samples))))) +
                      " and " + std::to_string(1 << static_cast<int>(std::ceil(std::log2(std::max(2, o.samples))))));
  if (!(o.alpha >= 1e-12 && o.alpha <= 0.5))
    throw OptionError("--alpha: expected a number in [1e-12, 0.5], got " + format_number(o.alpha));
  thread_count(o.threads);
  Problem p;
  p.function = o.function;
  p.reps = o.reps;
  p.alpha = o.alpha;
  if (!o.function.empty()) {
    if (o.function != "ishigami" && o.function != "sobol-g")
      throw OptionError("--function: expected ishigami or sobol-g, got '" + o.function + "'");
    if (!o.vary.empty())
      throw OptionError("--function " + o.function + " has its own inputs; leave out --vary");
    const std::size_t d = o.function == "ishigami" ? 3 : sobol_g_a.size();
    for (std::size_t i = 0; i < d; ++i) {
      std::string input = "x"; // (not "x" + ...: GCC 12 warns falsely of an overlapping copy there)
      input += std::to_string(i + 1);
      p.inputs.push_back({input, 0, 1, false});
    }
    p.outputs.push_back({"function", o.function, "f"});
    return p;
  }
  if (o.vary.empty())
    throw OptionError("--vary: at least one input is required (key.path=lo:hi), or --function");
  std::string targets_path;
  CalibrationProblem base = calibration_problem(o.scenario_file, o.overrides, "", o.vary, targets_path, "--vary");
  p.inputs = base.parameters;
  p.document = base.scenario;
  p.source = base.source;
  p.base_dir = base.base_dir;
  p.overrides = base.overrides;
  if (!o.models.empty())
    p.overrides.push_back("study.models=" + nlohmann::json(o.models).dump());
  const Scenario s = sim::scenario_from_json(p.document, p.source, p.overrides, p.base_dir);
  p.models = s.study.models;
  p.comparisons = study_comparisons(p.models);
  for (Model m : p.models)
    for (const auto& measure : measure_names())
      p.outputs.push_back({"model", std::string(to_string(m)), measure});
  for (const auto& c : p.comparisons)
    p.outputs.push_back({"comparison", c.a + "-" + c.b, c.measure});
  for (const auto& c : p.comparisons)
    p.outputs.push_back({"significant", c.a + "-" + c.b, c.measure});
  // Both corners of the box, so a range the scenario rejects fails before any simulation.
  for (double corner : {0.0, 1.0 - 1e-12}) {
    std::vector<std::string> overrides = p.overrides;
    for (const auto& in : p.inputs)
      overrides.push_back(value_override(in.path, input_value(in, corner), in.integer));
    sim::scenario_from_json(p.document, p.source, overrides, p.base_dir);
  }
  return p;
}

struct Point {
  std::vector<double> u;
  std::size_t row = 0; ///< which studies it runs: the CRN key
};

} // namespace

std::string sensitivity_csv_header(const std::string& method, bool second_order) {
  if (method == "morris")
    return "method,kind,level,measure,input,mu_star,mu,sigma,noise_share,reliable\n";
  return std::string("method,kind,level,measure,input,S1,S1_lwr,S1_upr,ST,ST_lwr,ST_upr,noise_share") +
         (second_order ? ",S2,S2_lwr,S2_upr,reliable\n" : ",reliable\n");
}

namespace {

// One index with its bootstrap interval, as the reliability rules read it.
struct IndexEstimate {
  const char* name;
  double value, lower, upper;
};

// Why a row's indices cannot be read as they stand (empty: they can). The study's own noise
// swamps the inputs when noise_share >= 0.5; a bootstrap interval wider than 0.5 spans half the
// unit range; an S1 or ST outside [-0.05, 1.05] is estimator error (the true indices are in
// [0, 1]). SensitivityRules hold the thresholds.
std::vector<std::string> unreliable_reasons(double noise_share, const std::vector<IndexEstimate>& indices,
                                            bool bounded) {
  const SensitivityRules rules;
  std::vector<std::string> reasons;
  if (noise_share >= rules.max_noise_share)
    reasons.push_back("noise_share " + format_rounded(noise_share, 3) + " >= " + format_number(rules.max_noise_share));
  for (const auto& x : indices) {
    if (x.upper - x.lower > rules.max_interval_width)
      reasons.push_back(std::string(x.name) + " interval [" + format_rounded(x.lower, 3) + ", " +
                        format_rounded(x.upper, 3) + "] wider than " + format_number(rules.max_interval_width));
    if (bounded && (x.value < rules.lowest_index || x.value > rules.highest_index))
      reasons.push_back(std::string(x.name) + " " + format_rounded(x.value, 3) + " outside [" +
                        format_number(rules.lowest_index) + ", " + format_number(rules.highest_index) + "]");
  }
  return reasons;
}

const char* csv_bool(bool b) { return b ? "true" : "false"; }

} // namespace

SensitivityRun run_sensitivity(const SensitivityOptions& o, const JobControl& control) {
  const Problem p = make_problem(o);
  const std::size_t d = p.inputs.size();
  if (o.method == "sobol" && d < 2)
    throw OptionError("--method sobol: at least 2 inputs are needed (Morris screens a single one)");
  const int threads = thread_count(o.threads);
  if (o.second_order && o.method != "sobol")
    throw OptionError("--second-order goes with --method sobol");
  const bool second = o.second_order;
  const std::size_t per_row = second ? 2 * d + 2 : d + 2;

  // The design's points, in a fixed order.
  std::vector<Point> points;
  stats::SaltelliDesign saltelli;
  stats::MorrisDesign morris;
  const auto n = static_cast<std::size_t>(o.samples);
  if (o.method == "sobol") {
    saltelli = stats::saltelli_design(n, d);
    for (std::size_t j = 0; j < n; ++j) {
      points.push_back({saltelli.a[j], j});
      points.push_back({saltelli.b[j], j});
      for (std::size_t i = 0; i < d; ++i)
        points.push_back({saltelli.ab(i, j), j});
      for (std::size_t i = 0; second && i < d; ++i)
        points.push_back({saltelli.ba(i, j), j});
    }
  } else {
    morris = stats::morris_design(static_cast<std::size_t>(o.trajectories), d,
                                  static_cast<std::size_t>(o.levels), 20161);
    for (std::size_t t = 0; t < morris.points.size(); ++t)
      for (const auto& x : morris.points[t])
        points.push_back({x, t});
  }
  // Noise: a few rows of the design's first matrix (A, or the trajectories' first points) re-run
  // on studies no row uses.
  const bool simulated = p.function.empty();
  const std::size_t noise_points = simulated ? std::min<std::size_t>(static_cast<std::size_t>(o.noise_points),
                                                                     o.method == "sobol" ? n : morris.points.size())
                                             : 0;
  const std::size_t tasks = points.size() + noise_points;
  const auto reps = static_cast<std::uint64_t>(p.reps);
  const auto compute = [&](std::size_t task) {
    if (task < points.size())
      return evaluate(p, points[task].u, points[task].row * reps, p.reps);
    const std::size_t k = task - points.size();
    const std::vector<double>& u = o.method == "sobol" ? saltelli.a[k] : morris.points[k].front();
    // One output vector per extra study, flattened: the spread among them is the noise.
    std::vector<double> all;
    for (int s = 0; s < o.noise_studies; ++s) {
      const auto v = evaluate(p, u, noise_replication + (k * static_cast<std::uint64_t>(o.noise_studies) + s) * reps, p.reps);
      all.insert(all.end(), v.begin(), v.end());
    }
    return all;
  };
  const auto width = [&](std::size_t task) {
    return task < points.size() ? p.outputs.size() : p.outputs.size() * static_cast<std::size_t>(o.noise_studies);
  };
  std::vector<std::vector<double>> results(tasks);
  SensitivityRun run;
  Cluster& cluster = Cluster::world();
  const auto cancelled = [&] { return control.cancel && control.cancel->load(); };
  if (cluster.distributed()) {
    if (cluster.rank() != 0) {
      cluster.farm({}, [&](std::size_t t) { return exact_numbers_text(compute(t)); }, {});
      run.worker = true;
      return run;
    }
    std::vector<std::size_t> all(tasks);
    for (std::size_t t = 0; t < tasks; ++t)
      all[t] = t;
    std::size_t done = 0;
    cluster.farm(all, {}, [&](std::size_t t, const std::string& text) {
      results[t] = parse_exact_numbers(text, width(t));
      if (control.progress)
        control.progress(++done, tasks);
    });
  } else {
    std::atomic<std::size_t> done{0};
    parallel_for(tasks, threads, [&](std::size_t t) {
      if (cancelled())
        return false;
      results[t] = compute(t);
      if (control.progress)
        control.progress(++done, tasks);
      return true;
    });
    if (cancelled())
      throw Interrupted("interrupted: nothing was written");
  }
  run.evaluations = points.size() * (simulated ? static_cast<std::size_t>(p.reps) : 1) +
                    noise_points * static_cast<std::size_t>(o.noise_studies * p.reps);

  // Per output: the design's values, then the indices. Rows whose indices are noise are counted
  // for one warning line.
  std::size_t unreliable = 0, rows = 0;
  std::map<std::string, std::size_t> reason_counts;
  const auto note = [&](const Output&, const std::string&, const std::vector<std::string>& reasons) {
    ++rows;
    if (reasons.empty())
      return;
    ++unreliable;
    for (const auto& r : reasons)
      ++reason_counts[r.substr(0, r.find(' '))]; // by rule: noise_share, S1, ST, S2
  };
  std::ostringstream csv;
  csv << sensitivity_csv_header(o.method, second);
  nlohmann::json outputs = nlohmann::json::array();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t out = 0; out < p.outputs.size(); ++out) {
    const Output& name = p.outputs[out];
    std::vector<double> design_values;
    for (std::size_t t = 0; t < points.size(); ++t)
      design_values.push_back(results[t][out]);
    // noise_share: the mean within-point variance of the extra studies over the output's variance
    // across the design (1: the inputs explain nothing beyond the study's own noise).
    double noise_share = nan;
    if (noise_points > 0) {
      double within = 0;
      for (std::size_t k = 0; k < noise_points; ++k) {
        std::vector<double> studies; // this output in each extra study at noise point k
        for (int s = 0; s < o.noise_studies; ++s)
          studies.push_back(results[points.size() + k][static_cast<std::size_t>(s) * p.outputs.size() + out]);
        const double sd = stats::summarize("", studies).sd;
        within += sd * sd / static_cast<double>(noise_points);
      }
      const double design_sd = stats::summarize("", design_values).sd;
      const double total = design_sd * design_sd;
      noise_share = total > 0 ? within / total : (within > 0 ? 1.0 : 0.0);
    }
    nlohmann::json indices = nlohmann::json::array(), second_order_json;
    const std::string prefix = o.method + "," + name.kind + "," + name.level + "," + name.measure + ",";
    if (o.method == "sobol") {
      std::vector<double> fa, fb;
      std::vector<std::vector<double>> fab(d), fba(second ? d : 0);
      for (std::size_t j = 0; j < n; ++j) {
        const std::size_t base = j * per_row;
        fa.push_back(design_values[base]);
        fb.push_back(design_values[base + 1]);
        for (std::size_t i = 0; i < d; ++i)
          fab[i].push_back(design_values[base + 2 + i]);
        for (std::size_t i = 0; second && i < d; ++i)
          fba[i].push_back(design_values[base + 2 + d + i]);
      }
      const stats::SobolIndices s = stats::sobol_indices(fa, fb, fab, o.bootstrap, 20161 + out);
      for (std::size_t i = 0; i < d; ++i) {
        const auto& x = s.inputs[i];
        const auto reasons = unreliable_reasons(
            noise_share, {{"S1", x.s1, x.s1_lower, x.s1_upper}, {"ST", x.st, x.st_lower, x.st_upper}}, true);
        csv << prefix << p.inputs[i].path << ',' << format_number(x.s1) << ',' << format_number(x.s1_lower) << ','
            << format_number(x.s1_upper) << ',' << format_number(x.st) << ',' << format_number(x.st_lower) << ','
            << format_number(x.st_upper) << ',' << format_number(noise_share) << (second ? ",NA,NA,NA," : ",")
            << csv_bool(reasons.empty()) << '\n';
        note(name, p.inputs[i].path, reasons);
        indices.push_back({{"input", p.inputs[i].path},
                           {"S1", x.s1},
                           {"S1_ci", {x.s1_lower, x.s1_upper}},
                           {"ST", x.st},
                           {"ST_ci", {x.st_lower, x.st_upper}},
                           {"reliable", reasons.empty()},
                           {"unreliable_because", reasons}});
      }
      if (second) {
        nlohmann::json pairs = nlohmann::json::array();
        for (const auto& pair : stats::sobol_second_order(fa, fb, fab, fba, o.bootstrap, 20161 + out)) {
          const std::string pair_name = p.inputs[pair.i].path + ":" + p.inputs[pair.j].path;
          const auto reasons = unreliable_reasons(noise_share, {{"S2", pair.s2, pair.lower, pair.upper}}, false);
          csv << prefix << pair_name << ",NA,NA,NA,NA,NA,NA," << format_number(noise_share) << ','
              << format_number(pair.s2) << ',' << format_number(pair.lower) << ',' << format_number(pair.upper)
              << ',' << csv_bool(reasons.empty()) << '\n';
          note(name, pair_name, reasons);
          pairs.push_back({{"inputs", {p.inputs[pair.i].path, p.inputs[pair.j].path}},
                           {"S2", pair.s2},
                           {"S2_ci", {pair.lower, pair.upper}},
                           {"reliable", reasons.empty()},
                           {"unreliable_because", reasons}});
        }
        second_order_json = pairs;
      }
    } else {
      std::vector<std::vector<double>> f(morris.points.size());
      std::size_t t = 0;
      for (std::size_t r = 0; r < morris.points.size(); ++r)
        for (std::size_t s = 0; s <= d; ++s)
          f[r].push_back(design_values[t++]);
      const auto m = stats::morris_indices(morris, f);
      for (std::size_t i = 0; i < d; ++i) {
        const auto reasons = unreliable_reasons(noise_share, {}, false); // Morris has no intervals
        csv << prefix << p.inputs[i].path << ',' << format_number(m[i].mu_star) << ',' << format_number(m[i].mu)
            << ',' << format_number(m[i].sigma) << ',' << format_number(noise_share) << ','
            << csv_bool(reasons.empty()) << '\n';
        note(name, p.inputs[i].path, reasons);
        indices.push_back({{"input", p.inputs[i].path}, {"mu_star", m[i].mu_star}, {"mu", m[i].mu},
                           {"sigma", m[i].sigma}, {"reliable", reasons.empty()},
                           {"unreliable_because", reasons}});
      }
    }
    nlohmann::json output = {{"kind", name.kind}, {"measure", name.measure}, {"indices", indices},
                             {"noise_share", noise_share}};
    if (second)
      output["second_order"] = second_order_json;
    if (name.kind == "model" || name.kind == "function") {
      output["model"] = name.level;
    } else {
      const auto dash = name.level.find('-');
      output["a"] = name.level.substr(0, dash);
      output["b"] = name.level.substr(dash + 1);
    }
    outputs.push_back(output);
  }
  nlohmann::json inputs = nlohmann::json::array();
  for (const auto& in : p.inputs)
    inputs.push_back({{"path", in.path}, {"lo", in.lower}, {"hi", in.upper}, {"integer", in.integer}});
  run.report = {{"hrcsim", provenance()}, {"method", o.method}, {"inputs", inputs},
                {"outputs", outputs}, {"evaluations", run.evaluations}};
  if (o.method == "sobol") {
    run.report["samples"] = o.samples;
    run.report["bootstrap"] = o.bootstrap;
    run.report["estimators"] = "Saltelli et al. (2010) first order, Jansen (1999) total order; percentile "
                               "bootstrap 95 % intervals over the N base rows";
  } else {
    run.report["trajectories"] = o.trajectories;
    run.report["levels"] = o.levels;
  }
  if (simulated) {
    run.report["reps"] = o.reps;
    run.report["noise"] = "noise_share: mean variance among " + std::to_string(o.noise_studies) +
                          " extra studies at each of " + std::to_string(noise_points) +
                          " sample points, over the output's variance across the design";
    run.report["scenario_file"] = p.source;
    run.report["scenario_base"] =
        sim::scenario_from_json(p.document, p.source, p.overrides, p.base_dir).base;
  } else {
    run.report["function"] = o.function;
  }
  if (unreliable > 0) {
    std::string which;
    for (const auto& [rule, count] : reason_counts)
      which += (which.empty() ? "" : ", ") + rule + " (" + std::to_string(count) + ")";
    run.warnings.push_back(std::to_string(unreliable) + " of " + std::to_string(rows) +
                           " index rows are not reliable (column reliable = false; reasons: " + which +
                           "): noise_share >= 0.5, an interval wider than 0.5, or S1/ST outside "
                           "[-0.05, 1.05]; raise --samples or --reps");
  }
  run.report["reliability"] = {{"max_noise_share", SensitivityRules{}.max_noise_share},
                               {"max_interval_width", SensitivityRules{}.max_interval_width},
                               {"index_range", {SensitivityRules{}.lowest_index, SensitivityRules{}.highest_index}},
                               {"unreliable_rows", unreliable},
                               {"rows", rows}};
  run.csv = csv.str();
  return run;
}

} // namespace hrcsim::lab
