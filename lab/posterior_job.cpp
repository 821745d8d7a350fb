#include "lab/posterior_job.hpp"

#include "common/atomic_file.hpp"
#include "common/format.hpp"
#include "lab/calibrate_job.hpp"
#include "sim/error.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>

namespace hrcsim::lab {

namespace {

nlohmann::json weighted_summary(const PosteriorRun& run) {
  const auto& r = run.result;
  const std::size_t d = run.parameters.size(), n = r.particles.size();
  std::vector<double> mean(d, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < d; ++k)
      mean[k] += r.weights[i] * r.particles[i][k];
  std::vector<std::vector<double>> cov(d, std::vector<double>(d, 0.0));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t a = 0; a < d; ++a)
      for (std::size_t b = 0; b < d; ++b)
        cov[a][b] += r.weights[i] * (r.particles[i][a] - mean[a]) * (r.particles[i][b] - mean[b]);
  nlohmann::json free = nlohmann::json::array(), correlation = nlohmann::json::array();
  for (std::size_t k = 0; k < d; ++k) {
    std::vector<double> values;
    for (const auto& p : r.particles)
      values.push_back(p[k]);
    free.push_back({{"path", run.parameters[k].name},
                    {"lo", run.parameters[k].lower},
                    {"hi", run.parameters[k].upper},
                    {"mean", mean[k]},
                    {"sd", std::sqrt(cov[k][k])},
                    {"median", weighted_quantile(values, r.weights, 0.5)},
                    {"q05", weighted_quantile(values, r.weights, 0.05)},
                    {"q95", weighted_quantile(values, r.weights, 0.95)}});
    nlohmann::json row = nlohmann::json::array();
    for (std::size_t b = 0; b < d; ++b) {
      const double denom = std::sqrt(cov[k][k] * cov[b][b]);
      row.push_back(denom > 0 ? cov[k][b] / denom : (k == b ? 1.0 : 0.0));
    }
    correlation.push_back(row);
  }
  const AbcGeneration& last = r.generations.back();
  return {{"free", free},
          {"correlation", correlation},
          {"ess", last.ess},
          {"tolerance", last.tolerance},
          {"simulations", r.simulations},
          {"acceptance_rate", last.acceptance_rate},
          {"generations", r.generations.size()},
          {"particles", n},
          {"stopped", r.stopped}};
}

} // namespace

double target_distance(const CalibrationProblem& p, const std::vector<double>& simulated) {
  double sum = 0;
  for (double r : scaled_residuals(p, simulated))
    sum += r * r;
  return std::sqrt(sum);
}

namespace {
CalibrationProblem posterior_problem(const PosteriorOptions& o, std::string& targets_path) {
  CalibrationProblem problem =
      calibration_problem(o.scenario_file, o.overrides, o.targets_file, o.free, targets_path);
  problem.replications = 1;
  problem.threads = 1; // ABC runs the particles in parallel, each study on one thread
  return problem;
}
} // namespace

nlohmann::json simulated_targets_document(const PosteriorOptions& o) {
  std::string targets_path;
  CalibrationProblem problem = posterior_problem(o, targets_path);
  problem.parameters.clear(); // the truth is the scenario with its overrides
  const Scenario truth = sim::scenario_from_json(problem.scenario, problem.source, problem.overrides,
                                                 problem.base_dir);
  const std::vector<double> figures =
      targets_per_replication(problem, {}, truth.study.seed, 1, truth_replication).front();
  nlohmann::json doc = load_targets(targets_path).document;
  doc["source"] = "one study simulated by hrcsim (replication 2^62 of seed " +
                  std::to_string(truth.study.seed) + ") of " + problem.source;
  std::size_t next = 0;
  for (auto& d : doc["differences"])
    if (d.contains("percent") && d["percent"].is_number())
      d["percent"] = figures[next++];
  doc["mean_total_time_s"] = figures[next];
  doc["truth"] = truth.resolved;
  return doc;
}

PosteriorRun run_posterior(const PosteriorOptions& o, const JobControl& control,
                           const std::function<void(const AbcGeneration&)>& on_generation) {
  PosteriorRun run;
  std::string targets_path;
  run.problem = posterior_problem(o, targets_path);
  CalibrationProblem& problem = run.problem;
  const Scenario base = sim::scenario_from_json(problem.scenario, problem.source, problem.overrides,
                                                problem.base_dir);
  for (const auto& fp : problem.parameters) // integer keys perturbed on their integer lattice
    run.parameters.push_back({fp.path, fp.lower, fp.upper, fp.integer});
  check_abc_options(run.parameters, o.abc);
  if (!o.out_dir.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_directory(o.out_dir, ec))
      std::filesystem::create_directories(o.out_dir, ec);
    check_writable(o.out_dir + "/posterior.json");
  }
  const std::uint64_t seed = base.study.seed;
  const AbcSimulator simulate = [&problem, seed](const std::vector<double>& theta, std::uint64_t simulation) {
    return target_distance(problem, targets_per_replication(problem, theta, seed, 1, simulation).front());
  };
  AbcOptions abc = o.abc;
  abc.seed = seed; // one seed: the study's, which keys the sampler's streams and the studies'
  run.result = abc_smc(run.parameters, simulate, abc, control, on_generation);

  std::ostringstream particles, generations;
  for (const auto& p : run.parameters)
    particles << p.name << ',';
  particles << "weight,distance\n";
  for (std::size_t i = 0; i < run.result.particles.size(); ++i) {
    for (double v : run.result.particles[i])
      particles << format_number(v) << ',';
    particles << format_number(run.result.weights[i]) << ',' << format_number(run.result.distances[i]) << '\n';
  }
  generations << "generation,tolerance,acceptance_rate,simulations,ess\n";
  for (const auto& g : run.result.generations)
    generations << g.index << ',' << format_number(g.tolerance) << ',' << format_number(g.acceptance_rate)
                << ',' << g.simulations << ',' << format_number(g.ess) << '\n';
  run.particles_csv = particles.str();
  run.generations_csv = generations.str();
  run.summary = weighted_summary(run);
  run.summary["seed"] = seed;
  run.summary["scenario_file"] = problem.source;
  run.summary["targets_file"] = targets_path;
  run.summary["min_acceptance"] = o.abc.min_acceptance;
  run.summary["max_simulations"] = o.abc.max_simulations;
  run.summary["distance"] = "sqrt(sum(((simulated - target) / scale)^2)) over the targets of one "
                            "simulated study; scales 1 pp per percentage, 5 s for the mean time";
  if (!o.out_dir.empty()) {
    write_file_atomically(o.out_dir + "/particles.csv", run.particles_csv);
    write_file_atomically(o.out_dir + "/generations.csv", run.generations_csv);
    write_file_atomically(o.out_dir + "/posterior.json", run.summary.dump(2) + "\n");
  }
  return run;
}

} // namespace hrcsim::lab
