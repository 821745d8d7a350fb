#include "lab/calibrate_job.hpp"

#include "common/atomic_file.hpp"
#include "lab/job.hpp"
#include "sim/error.hpp"

#include <filesystem>

namespace hrcsim::lab {

FreeParameter parse_free_parameter(const std::string& text) {
  const auto eq = text.find('='), colon = text.rfind(':');
  if (eq == std::string::npos || colon == std::string::npos || colon < eq)
    throw ScenarioError("--free " + text + ": expected key.path=lower:upper");
  FreeParameter p;
  p.path = text.substr(0, eq);
  try {
    p.lower = std::stod(text.substr(eq + 1, colon - eq - 1));
    p.upper = std::stod(text.substr(colon + 1));
  } catch (const std::exception&) {
    throw ScenarioError("--free " + text + ": expected numbers in lower:upper");
  }
  if (!(p.lower < p.upper))
    throw ScenarioError("--free " + text + ": expected lower < upper");
  return p;
}

CalibrationRun run_calibration(const CalibrateJobOptions& o) {
  const std::string scenario_path =
      o.scenario_file.empty() ? shipped_file("scenarios/paper.json") : o.scenario_file;
  const nlohmann::json document = sim::read_scenario_document(scenario_path);
  for (const std::string* path : {&o.out, &o.report})
    if (!path->empty())
      check_writable(*path);
  CalibrationRun run;
  CalibrationProblem& problem = run.problem;
  problem.scenario = document;
  problem.source = scenario_path;
  problem.base_dir = std::filesystem::path(scenario_path).parent_path().string();
  problem.overrides = o.overrides;
  const std::string targets_path =
      o.targets_file.empty() ? shipped_file("data/paper_targets.json") : o.targets_file;
  problem.targets = paper_calibration_targets(load_targets(targets_path));
  if (o.free.empty())
    problem.parameters = default_free_parameters();
  for (const auto& f : o.free)
    problem.parameters.push_back(parse_free_parameter(f));
  problem.replications = o.replications;
  problem.max_evaluations = o.max_evaluations;
  problem.starts = o.starts;
  problem.global_evaluations = o.global_evaluations;
  problem.threads = thread_count(o.threads);

  run.fit = calibrate(problem);
  const CalibrationFit& fit = run.fit;
  run.fitted = calibrated_document(problem, fit);
  nlohmann::json& report = run.report;
  report["algorithm"] = fit.algorithm;
  report["evaluations"] = fit.evaluations;
  report["starts"] = o.starts;
  report["global_evaluations"] = o.global_evaluations;
  report["best_start"] = fit.best_start;
  report["objective"] = fit.objective;
  report["scenario"] = scenario_path;
  report["targets_file"] = targets_path;
  report["replications"] = o.replications;
  for (std::size_t i = 0; i < problem.parameters.size(); ++i)
    report["parameters"].push_back({{"path", problem.parameters[i].path},
                                    {"lower", problem.parameters[i].lower},
                                    {"upper", problem.parameters[i].upper},
                                    {"start", fit.start[i]},
                                    {"fitted", fit.values[i]}});
  for (std::size_t i = 0; i < problem.targets.size(); ++i)
    report["targets"].push_back({{"name", problem.targets[i].name},
                                 {"target", problem.targets[i].value},
                                 {"simulated", fit.simulated[i]},
                                 {"scale", problem.targets[i].scale},
                                 {"residual", fit.residuals[i]}});
  if (!o.out.empty())
    write_file_atomically(o.out, run.fitted.dump(2) + "\n");
  if (!o.report.empty())
    write_file_atomically(o.report, report.dump(2) + "\n");
  return run;
}

} // namespace hrcsim::lab
