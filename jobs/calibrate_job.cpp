#include "jobs/calibrate_job.hpp"

#include "common/atomic_file.hpp"
#include "common/hash.hpp"
#include "common/text_file.hpp"
#include "jobs/farm.hpp"
#include "jobs/posterior_job.hpp"
#include "lab/cluster.hpp"
#include "lab/job.hpp"
#include "lab/limits.hpp"
#include "lab/priors.hpp"
#include "lab/unit_farm.hpp"
#include "sim/error.hpp"
#include "stats/error.hpp"

#include <cmath>
#include <filesystem>
#include <map>

namespace hrcsim::lab {

FreeParameter parse_free_parameter(const std::string& text, const std::string& option) {
  const auto eq = text.find('='), colon = text.rfind(':');
  if (eq == std::string::npos || colon == std::string::npos || colon < eq)
    throw ScenarioError(option + " " + text + ": expected key.path=lower:upper");
  FreeParameter p;
  p.path = text.substr(0, eq);
  try {
    p.lower = std::stod(text.substr(eq + 1, colon - eq - 1));
    p.upper = std::stod(text.substr(colon + 1));
  } catch (const std::exception&) {
    throw ScenarioError(option + " " + text + ": expected numbers in lower:upper");
  }
  if (!(p.lower < p.upper))
    throw ScenarioError(option + " " + text + ": expected lower < upper");
  return p;
}

CalibrationProblem calibration_problem(const std::string& scenario_file,
                                       const std::vector<std::string>& overrides,
                                       const std::string& targets_file,
                                       const std::vector<std::string>& free,
                                       const std::string& priors_file,
                                       std::string& targets_path, const std::string& option) {
  if (!free.empty() && !priors_file.empty())
    throw OptionError(option + " and --priors both given: " + option +
                      " sets uniform priors on its boxes, --priors reads them from a file; give one");
  CalibrationProblem problem;
  problem.source = scenario_file_or_shipped(scenario_file);
  problem.scenario = sim::read_scenario_document(problem.source, default_scenario_base());
  problem.base_dir = std::filesystem::path(problem.source).parent_path().string();
  problem.overrides = overrides;
  targets_path = targets_file.empty() ? shipped_file("data/paper_targets.json") : targets_file;
  problem.targets = paper_calibration_targets(load_targets(targets_path));
  if (free.empty()) {
    const PriorSet priors = priors_file.empty() ? shipped_priors() : load_priors(priors_file);
    problem.priors_file = priors.file;
    for (const auto& e : priors.entries)
      problem.parameters.push_back({e.path, e.prior.lower(), e.prior.upper(), false, e.prior.shape(), e.source});
  }
  for (const auto& f : free)
    problem.parameters.push_back(parse_free_parameter(f, option));
  const Scenario base = sim::scenario_from_json(problem.scenario, problem.source, problem.overrides,
                                                problem.base_dir);
  for (auto& fp : problem.parameters) {
    const nlohmann::json* value = sim::numeric_value(base, fp.path);
    if (!value && !problem.priors_file.empty())
      throw ScenarioError(problem.priors_file + ": " + fp.path + ": not a numeric value of the scenario " +
                          problem.source);
    if (!value)
      throw ScenarioError(problem.source + ": " + option + " " + fp.path + ": not a numeric scenario value");
    fp.integer = value->is_number_integer();
  }
  return problem;
}

namespace {
struct Interval90 {
  double q05 = 0, q95 = 0;
};

// Per unknown, [q05, q95] of a posterior.json ("free": [{path, q05, q95}, ...]).
std::map<std::string, Interval90> posterior_intervals_90(const std::string& path) {
  std::string problem;
  const auto text = read_text_file(path, "posterior summary", problem);
  if (!text)
    throw stats::DataError(path + ": " + problem);
  std::map<std::string, Interval90> intervals;
  try {
    const nlohmann::json j = nlohmann::json::parse(*text);
    for (const auto& f : j.at("free"))
      intervals[f.at("path").get<std::string>()] = {f.at("q05").get<double>(), f.at("q95").get<double>()};
  } catch (const nlohmann::json::exception& e) {
    throw stats::DataError(path + ": expected hrcsim posterior's posterior.json with free[].path, q05, q95 (" +
                           std::string(e.what()) + ")");
  }
  return intervals;
}

// The problem whose search box is each unknown's posterior 90 % interval cut to its support.
// An unknown the posterior does not cover, or an interval that misses the support, is an error:
// the fit would otherwise search a box nobody asked for.
CalibrationProblem inside_intervals(const CalibrationProblem& problem, const std::string& path,
                                    const std::map<std::string, Interval90>& intervals) {
  CalibrationProblem box = problem;
  for (auto& fp : box.parameters) {
    const auto it = intervals.find(fp.path);
    if (it == intervals.end())
      throw stats::DataError(path + ": no posterior interval for " + fp.path +
                             "; --inside-posterior needs a posterior over the unknowns the fit moves");
    const double lower = std::max(fp.lower, it->second.q05), upper = std::min(fp.upper, it->second.q95);
    if (!(lower < upper))
      throw stats::DataError(path + ": " + fp.path + ": its 90 % interval [" + std::to_string(it->second.q05) +
                             ", " + std::to_string(it->second.q95) + "] leaves nothing of the support [" +
                             std::to_string(fp.lower) + ", " + std::to_string(fp.upper) + "]");
    fp.lower = lower;
    fp.upper = upper;
  }
  return box;
}
// The search's sizes from the options, each checked against its row of lab/limits.hpp.
void apply_search_options(const CalibrateJobOptions& o, CalibrationProblem& problem) {
  check_count(limits::replications, o.replications);
  check_count(limits::max_evaluations, o.max_evaluations);
  check_count(limits::starts, o.starts);
  check_count(limits::global_evaluations, o.global_evaluations);
  problem.replications = o.replications;
  problem.max_evaluations = o.max_evaluations;
  problem.starts = o.starts;
  problem.global_evaluations = o.global_evaluations;
  check_count(limits::global_replications, o.global_replications);
  problem.global_replications = o.global_replications;
  check_count(limits::polish_replications, o.polish_replications);
  check_count(limits::polish_evaluations, o.polish_evaluations);
  problem.polish_replications = o.polish_replications;
  problem.polish_evaluations = o.polish_evaluations;
  problem.threads = thread_count(o.threads);
  check_count(limits::holdout, o.holdout);
  check_count(limits::profile_points, o.profile_points);
  check_count(limits::profile_evaluations, o.profile_evaluations);
}

// The report's identifiability section: the local Jacobian's weak directions and every
// unknown's profile interval with its status, beside the posterior's 90 % width where known.
nlohmann::json identifiability_json(const CalibrationProblem& problem, const CalibrationFit& fit,
                                    const Identifiability& id, const std::map<std::string, Interval90>& intervals,
                                    const std::string& summary_file) {
  std::map<std::string, double> posterior_widths;
  for (const auto& [path, interval] : intervals)
    posterior_widths[path] = interval.q95 - interval.q05;
  nlohmann::json j;
  j["step_fraction"] = id.step_fraction;
  j["jacobian"] = id.jacobian;
  j["parameters"] = nlohmann::json::array();
  for (const auto& fp : problem.parameters)
    j["parameters"].push_back(fp.path);
  j["targets"] = nlohmann::json::array();
  for (const auto& t : problem.targets)
    j["targets"].push_back(t.name);
  j["singular_values"] = id.singular_values;
  j["directions"] = id.directions;
  const double largest = id.singular_values.empty() ? 0 : id.singular_values.front();
  j["weakly_identified"] = nlohmann::json::array();
  for (std::size_t k = 0; k < id.singular_values.size(); ++k)
    if (id.singular_values[k] < 0.1 * largest) {
      nlohmann::json direction;
      for (std::size_t p = 0; p < problem.parameters.size(); ++p)
        if (std::abs(id.directions[k][p]) >= 0.05 * (problem.parameters[p].upper - problem.parameters[p].lower))
          direction[problem.parameters[p].path] = id.directions[k][p];
      j["weakly_identified"].push_back({{"singular_value", id.singular_values[k]}, {"per_unit", direction}});
    }
  j["profile_margin"] = id.profile_margin;
  j["profile_method"] = "from the fit outward in steps of range / (profile_points - 1), the others re-fitted at each "
                        "point, until the objective exceeds the fit's by the margin, then 4 bisections and linear "
                        "interpolation; status: identified, bounded by the prior, or not moved (no probe but the "
                        "fit within the margin)";
  if (!summary_file.empty())
    j["posterior_summary"] = summary_file;
  j["profile_points"] = id.profile_points;
  j["profile_evaluations"] = id.profile_evaluations;
  for (std::size_t k = 0; k < id.profiles.size(); ++k) {
    const auto& pr = id.profiles[k];
    const auto& fp = problem.parameters[k];
    nlohmann::json row = {{"path", fp.path},
                          {"fitted", fit.values[k]},
                          {"lower", pr.lower},
                          {"upper", pr.upper},
                          {"status", pr.status},
                          {"identified", pr.identified},
                          {"lower_bounded", pr.lower_bounded},
                          {"upper_bounded", pr.upper_bounded},
                          {"prior_width", fp.upper - fp.lower},
                          {"profile_width", pr.upper - pr.lower},
                          {"grid", pr.grid},
                          {"objective", pr.objective}};
    // What the posterior (the paper's evidence, one study) leaves: its 90 % width against the
    // prior's.
    if (posterior_widths.count(fp.path)) {
      row["posterior_width_90"] = posterior_widths.at(fp.path);
      row["posterior_to_prior"] = posterior_widths.at(fp.path) / (fp.upper - fp.lower);
    }
    j["profiles"].push_back(row);
  }
  return j;
}
// The report's fit: how it was searched (and inside which box), every unknown's start and fit,
// every target's simulated value and residual.
nlohmann::json fit_report(const CalibrateJobOptions& o, const CalibrationProblem& problem, const CalibrationFit& fit,
                          const CalibrationProblem* box, const std::string& scenario_base,
                          const std::string& targets_path) {
  nlohmann::json report;
  report["algorithm"] = fit.algorithm;
  report["evaluations"] = fit.evaluations;
  report["starts"] = o.starts;
  report["global_evaluations"] = o.global_evaluations;
  if (o.global_replications > 0)
    report["global_replications"] = o.global_replications;
  report["best_start"] = fit.best_start;
  report["objective"] = fit.objective;
  report["hrcsim"] = provenance();
  report["scenario"] = problem.source;
  report["scenario_base"] = scenario_base;
  report["targets_file"] = targets_path;
  report["replications"] = o.replications;
  if (o.polish_replications > 0) {
    report["polish_replications"] = o.polish_replications;
    report["polish_evaluations"] = o.polish_evaluations;
  }
  if (box != nullptr)
    report["search"] = {{"inside_posterior", o.inside_posterior},
                        {"meaning", "each unknown searched only inside its posterior 90 % interval [q05, q95], cut to "
                                    "the prior's support (search_lower, search_upper)"}};
  for (std::size_t i = 0; i < problem.parameters.size(); ++i) {
    nlohmann::json row = {{"path", problem.parameters[i].path},
                          {"lower", problem.parameters[i].lower},
                          {"upper", problem.parameters[i].upper},
                          {"start", fit.start[i]},
                          {"fitted", fit.values[i]}};
    if (box != nullptr) {
      const FreeParameter& searched = box->parameters[i];
      row["search_lower"] = searched.lower;
      row["search_upper"] = searched.upper;
      // A fit on an edge of the box wanted to leave it: the paper's figures pull beyond what the
      // posterior finds credible there.
      row["at_search_edge"] = fit.values[i] <= searched.lower ? "lower"
                              : fit.values[i] >= searched.upper ? "upper"
                                                                : "no";
    }
    report["parameters"].push_back(row);
  }
  for (std::size_t i = 0; i < problem.targets.size(); ++i)
    report["targets"].push_back({{"name", problem.targets[i].name},
                                 {"target", problem.targets[i].value},
                                 {"simulated", fit.simulated[i]},
                                 {"scale", problem.targets[i].scale},
                                 {"residual", fit.residuals[i]}});
  return report;
}

} // namespace

namespace {

// Everything a start's search depends on: its journal is refused for another problem. The
// posterior's fingerprint of the problem, and the resolved scenario's hash besides, since the
// starting point is the scenario's own values of the unknowns (which that fingerprint leaves out).
nlohmann::json search_identity(const CalibrationProblem& p) {
  const Scenario base = sim::scenario_from_json(p.scenario, p.source, p.overrides, p.base_dir);
  nlohmann::json identity = problem_fingerprint(p);
  identity["command"] = "calibrate";
  identity["resolved_scenario_hash"] = fnv1a_hex(base.resolved.dump());
  identity["replications"] = p.replications;
  identity["max_evaluations"] = p.max_evaluations;
  identity["starts"] = p.starts;
  identity["global_evaluations"] = p.global_evaluations;
  identity["global_replications"] = p.global_replications;
  return identity;
}

// What the farmed tasks share: their journals' place, whether to keep them, and the job's
// control. Calibration's tasks run one at a time on one process, each over every thread.
// Progress counts the starts and the profiles as one run (`before` tasks came before a farm's
// first, of `all`), so the bar does not begin again between them.
struct CalibrationFarm {
  std::string journal_base; ///< the first of --report and --out; empty: no journal
  bool resume = false;
  const JobControl& control;
  std::size_t all = 0; ///< the starts, and the profiles when there are any

  FarmRun run(const nlohmann::json& identity, std::size_t tasks, std::size_t before, const char* units,
              const std::string& suffix, const std::function<std::string(std::size_t)>& compute) const {
    const std::string journal = journal_base.empty() ? "" : journal_base + suffix;
    JobControl counted = control;
    if (control.progress)
      counted.progress = [this, before](std::size_t done, std::size_t) { control.progress(before + done, all); };
    const FarmRun done = run_farm(FarmOptions{identity, tasks, Shard{}, journal, resume, 1, "calibration"}, compute,
                                  counted);
    if (!done.worker && !done.complete)
      throw interrupted_run(done.kept, done.wanted, units, journal,
                            journal_base);
    return done;
  }
  void finished() const {
    for (const char* suffix : {".journal", ".profiles.journal"})
      if (!journal_base.empty())
        std::filesystem::remove(journal_base + suffix);
  }
};

// Every start's search on the farm, then the best of them polished (on rank 0; every rank gets
// the fit's values and the objective its profiles count from).
struct FarmedFit {
  CalibrationFit fit;
  double at_fit = 0;
  bool worker = false;
};

FarmedFit farmed_fit(const CalibrationProblem& search, const CalibrationProblem& problem, const CalibrationFarm& farm,
                     bool profiles) {
  const std::vector<int> starts = calibration_starts(search);
  const FarmRun done = farm.run(search_identity(search), starts.size(), 0, "starts", ".journal", [&](std::size_t t) {
    return start_fit_text(fit_from_start(search, starts[t]));
  });
  FarmedFit out;
  out.worker = done.worker;
  const std::size_t n = search.parameters.size();
  const std::string shared = made_on_rank_0([&] {
    std::vector<StartFit> fits;
    for (const auto& [task, text] : done.texts)
      fits.push_back(read_start_fit(text, n));
    out.fit = best_fit(search, fits);
    out.at_fit = profiles ? objective_at_fit(problem, out.fit) : 0.0;
    std::vector<double> values{out.at_fit};
    values.insert(values.end(), out.fit.values.begin(), out.fit.values.end());
    return exact_numbers_text(values);
  });
  if (out.worker) {
    const std::vector<double> values = parse_exact_numbers(shared, 1 + n);
    out.at_fit = values[0];
    out.fit.values.assign(values.begin() + 1, values.end());
  }
  return out;
}

// Each unknown's profile interval on the farm (the Jacobian beside them, on rank 0).
std::vector<ProfileInterval> farmed_profiles(const CalibrationProblem& problem, const FarmedFit& fitted,
                                             const CalibrateJobOptions& o, const CalibrationFarm& farm) {
  nlohmann::json identity = search_identity(problem);
  identity["stage"] = "profiles";
  std::vector<double> fit{fitted.at_fit};
  fit.insert(fit.end(), fitted.fit.values.begin(), fitted.fit.values.end());
  identity["fit"] = exact_numbers_text(fit);
  identity["profile_points"] = o.profile_points;
  identity["profile_evaluations"] = o.profile_evaluations;
  const FarmRun done = farm.run(identity, problem.parameters.size(), calibration_starts(problem).size(),
                                "profiles", ".profiles.journal", [&](std::size_t j) {
    return profile_text(
        profile_of(problem, fitted.fit, j, o.profile_points, o.profile_evaluations, fitted.at_fit));
  });
  std::vector<ProfileInterval> profiles;
  for (const auto& [j, text] : done.texts)
    profiles.push_back(read_profile(text));
  return profiles;
}

} // namespace

CalibrationRun run_calibration(const CalibrateJobOptions& o, const JobControl& control) {
  for (const std::string* path : {&o.out, &o.report})
    if (!path->empty())
      check_writable(*path);
  if (o.resume && o.out.empty() && o.report.empty())
    throw OptionError("--resume needs --report or --out: the journal of finished starts lives beside it");
  CalibrationRun run;
  std::string targets_path;
  run.problem = calibration_problem(o.scenario_file, o.overrides, o.targets_file, o.free, o.priors_file, targets_path);
  CalibrationProblem& problem = run.problem;
  apply_search_options(o, problem);
  const Scenario base = sim::scenario_from_json(problem.scenario, problem.source, problem.overrides,
                                                problem.base_dir);
  if (o.holdout > 0 && o.holdout_seed == base.study.seed)
    throw OptionError("--holdout-seed: " + std::to_string(o.holdout_seed) +
                      " is the scenario's seed, whose replications the fit uses; choose another");

  const std::string& summary_file = o.posterior_summary.empty() ? o.inside_posterior : o.posterior_summary;
  std::map<std::string, Interval90> intervals;
  if (!summary_file.empty())
    intervals = posterior_intervals_90(summary_file);
  std::optional<CalibrationProblem> box;
  if (!o.inside_posterior.empty())
    box = inside_intervals(problem,
                           o.inside_posterior,
                           o.inside_posterior == summary_file ? intervals : posterior_intervals_90(o.inside_posterior));
  const bool profiles = o.identifiability && !o.report.empty();
  const CalibrationFarm farm{o.report.empty() ? o.out : o.report, o.resume, control,
                             calibration_starts(box ? *box : problem).size() +
                                 (profiles ? problem.parameters.size() : 0)};
  FarmedFit fitted = farmed_fit(box ? *box : problem, problem, farm, profiles);
  if (fitted.worker) {
    if (profiles)
      farmed_profiles(problem, fitted, o, farm);
    run.worker = true;
    return run;
  }
  run.fit = std::move(fitted.fit);
  const CalibrationFit& fit = run.fit;
  run.fitted = calibrated_document(problem, fit);
  nlohmann::json& report = run.report;
  report = fit_report(o, problem, fit, box ? &*box : nullptr, base.base, targets_path);
  if (o.holdout > 0) {
    run.holdout = holdout_check(problem, fit.values, o.holdout_seed, o.holdout);
    nlohmann::json targets = nlohmann::json::array();
    for (const auto& t : run.holdout.targets)
      targets.push_back({{"name", t.name}, {"target", t.target}, {"mean", t.mean}, {"se", t.se},
                         {"residual", t.residual}});
    report["holdout"] = {{"seed", o.holdout_seed},
                         {"replications", o.holdout},
                         {"fit_seed", base.study.seed},
                         {"fit_replications", std::max(o.replications, o.polish_replications)},
                         {"targets", targets}};
  }
  if (profiles) {
    fitted.fit = fit; // the profiles' farm reads the values rank 0 has shared
    run.identifiability = local_identifiability(problem, fit, o.profile_points, o.profile_evaluations);
    run.identifiability->profiles = farmed_profiles(problem, fitted, o, farm);
    report["identifiability"] = identifiability_json(problem, fit, *run.identifiability, intervals, summary_file);
  }
  if (!o.out.empty())
    write_file_atomically(o.out, run.fitted.dump(2) + "\n");
  if (!o.report.empty())
    write_file_atomically(o.report, report.dump(2) + "\n");
  farm.finished();
  return run;
}

} // namespace hrcsim::lab
