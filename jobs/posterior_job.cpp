#include "jobs/posterior_job.hpp"

#include "lab/posterior_verdict.hpp"

#include "common/atomic_file.hpp"
#include "common/format.hpp"
#include "jobs/calibrate_job.hpp"
#include "lab/cluster.hpp"
#include "lab/job.hpp"
#include "jobs/journal.hpp"
#include "sim/error.hpp"
#include "stats/bounded_prior.hpp"
#include "stats/descriptive.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <sstream>

namespace hrcsim::lab {

namespace {

// Weighted mean, sd, median and 90 % interval of each parameter, and their correlations, over
// the particles `members` (weights renormalised over them).
struct Marginals {
  nlohmann::json free = nlohmann::json::array(), correlation = nlohmann::json::array();
};
Marginals weighted_marginals(const PosteriorRun& run, const std::vector<std::size_t>& members) {
  const auto& r = run.result;
  const std::size_t d = run.parameters.size();
  double mass = 0;
  for (std::size_t i : members)
    mass += r.weights[i];
  std::vector<double> weights;
  for (std::size_t i : members)
    weights.push_back(r.weights[i] / mass);
  std::vector<std::vector<double>> particles;
  for (std::size_t i : members)
    particles.push_back(r.particles[i]);
  const WeightedMoments moments = weighted_moments(particles, weights);
  const auto& mean = moments.mean;
  const auto& cov = moments.covariance;
  Marginals out;
  for (std::size_t k = 0; k < d; ++k) {
    std::vector<double> values;
    for (std::size_t i : members)
      values.push_back(r.particles[i][k]);
    const AbcParameter& ap = run.parameters[k];
    const stats::BoundedPrior prior(ap.shape, ap.lower, ap.upper);
    out.free.push_back({{"path", ap.name},
                        {"lo", ap.lower},
                        {"hi", ap.upper},
                        {"prior", prior.in_words()},
                        {"prior_q05", prior.q05()},
                        {"prior_q95", prior.q95()},
                        {"mean", mean[k]},
                        {"sd", std::sqrt(cov[k][k])},
                        {"median", weighted_quantile(values, weights, 0.5)},
                        {"q05", weighted_quantile(values, weights, 0.05)},
                        {"q95", weighted_quantile(values, weights, 0.95)}});
    nlohmann::json row = nlohmann::json::array();
    for (std::size_t b = 0; b < d; ++b) {
      const double denom = std::sqrt(cov[k][k] * cov[b][b]);
      row.push_back(denom > 0 ? cov[k][b] / denom : (k == b ? 1.0 : 0.0));
    }
    out.correlation.push_back(row);
  }
  return out;
}

nlohmann::json weighted_summary(const PosteriorRun& run) {
  const auto& r = run.result;
  std::vector<std::size_t> all(r.particles.size());
  std::iota(all.begin(), all.end(), std::size_t{0});
  Marginals marginals = weighted_marginals(run, all);
  const AbcGeneration& last = r.generations.back();
  nlohmann::json summary = {{"free", std::move(marginals.free)},
                            {"correlation", std::move(marginals.correlation)},
                            // the result's (with --recycle, the pooled particles', not the last generation's)
                            {"ess", effective_sample_size(r.weights)},
                            {"tolerance", last.tolerance},
                            {"simulations", r.simulations},
                            {"acceptance_rate", last.acceptance_rate},
                            {"generations", r.generations.size()},
                            {"particles", r.particles.size()},
                            {"stopped", r.stopped}};
  if (run.models.size() > 1) {
    nlohmann::json models = nlohmann::json::array();
    double prior_total = 0;
    for (const auto& m : run.models)
      prior_total += m.prior;
    for (std::size_t m = 0; m < run.models.size(); ++m) {
      std::vector<std::size_t> members;
      std::vector<bool> member(r.particles.size());
      for (std::size_t i = 0; i < r.particles.size(); ++i)
        if (r.models[i] == m) {
          members.push_back(i);
          member[i] = true;
        }
      // The share's 95 % interval: Wilson's on the population's effective sample size. The
      // plug-in standard error is 0 once one model has no particle left, which says nothing;
      // Wilson's bound then is about 3.8 / ESS, the rule of three's kin.
      const double ess = effective_sample_size(r.weights);
      const double share = members.empty() ? 0.0
                           : members.size() == r.particles.size()
                               ? ess
                               : std::clamp(last.model_probabilities[m] * ess, 0.0, ess);
      const auto [low, high] = stats::wilson_interval(share, ess);
      nlohmann::json model = {{"name", run.models[m].name},
                              {"label", run.model_labels[m]},
                              {"prior", run.models[m].prior / prior_total},
                              {"probability", last.model_probabilities[m]},
                              {"probability_low", low},
                              {"probability_high", high},
                              {"se", weighted_share_se(r.weights, member)},
                              {"particles", members.size()}};
      if (!members.empty())
        model["free"] = weighted_marginals(run, members).free;
      models.push_back(model);
    }
    summary["models"] = models;
    summary["model_choice"] =
        "ABC-SMC over (model, parameters) jointly, Toni et al. (2009): a proposal keeps its parent's "
        "model with probability " + format_number(run.model_stay) +
        "; a model's probability is its particles' total weight; probability_low/high are the "
        "Wilson 95 % interval of that share on the population's effective sample size (never "
        "degenerate, unlike se, the self-normalised importance-sampling standard error "
        "sqrt(sum w^2 (1{model} - p)^2), which is 0 once a model has no particle left); read "
        "neither unless diagnostics.converged";
  }
  return summary;
}

// A generation's checkpoint as a journal line holds it (generation 0's tolerance, +inf, as
// null: JSON has no infinity). Doubles are written to their last bit (nlohmann's shortest
// round-trip form), so a replayed generation is the generation that was simulated.
nlohmann::json checkpoint_json(const AbcCheckpoint& c) {
  return {{"index", c.index},
          {"tolerance", std::isfinite(c.tolerance) ? nlohmann::json(c.tolerance) : nlohmann::json(nullptr)},
          {"simulations", c.simulations},
          {"attempts", c.attempts},
          {"particles", c.particles},
          {"weights", c.weights},
          {"distances", c.distances},
          {"models", c.models}};
}

AbcCheckpoint checkpoint_of(const nlohmann::json& j, const std::string& journal) {
  try {
    AbcCheckpoint c;
    c.index = j.at("index").get<int>();
    c.tolerance = j.at("tolerance").is_null() ? std::numeric_limits<double>::infinity()
                                              : j.at("tolerance").get<double>();
    c.simulations = j.at("simulations").get<std::uint64_t>();
    c.attempts = j.at("attempts").get<std::uint64_t>();
    c.particles = j.at("particles").get<std::vector<std::vector<double>>>();
    c.weights = j.at("weights").get<std::vector<double>>();
    c.distances = j.at("distances").get<std::vector<double>>();
    c.models = j.at("models").get<std::vector<std::size_t>>();
    return c;
  } catch (const nlohmann::json::exception& e) {
    throw PartError(journal + ": a generation's line is not a checkpoint (" + e.what() +
                    "); remove the journal or run without --resume");
  }
}

std::string generation_stage(std::size_t t) { return "generation " + std::to_string(t); }

// Everything a posterior's generations depend on (threads do not: the bytes are the same at any
// count).
nlohmann::json posterior_fingerprint(const CalibrationProblem& problem, const PosteriorOptions& o, std::uint64_t seed) {
  nlohmann::json fingerprint = problem_fingerprint(problem);
  fingerprint["abc"] = sampler_fingerprint(o.abc);
  fingerprint["null_model"] = o.null_model;
  fingerprint["seed"] = seed;
  return fingerprint;
}

// The two models of --null-model key.path=value: the one that holds the path at the value, and
// the one that leaves it free.
void set_null_models(PosteriorRun& run, const std::string& null_model) {
  const auto eq = null_model.find('=');
  const std::string path = null_model.substr(0, eq);
  double value = std::numeric_limits<double>::quiet_NaN();
  std::size_t used = 0;
  try {
    if (eq != std::string::npos)
      value = std::stod(null_model.substr(eq + 1), &used);
  } catch (const std::exception&) {
  }
  if (eq == std::string::npos || used + eq + 1 != null_model.size() || !std::isfinite(value))
    throw OptionError("--null-model " + null_model + ": expected key.path=number");
  std::vector<double> fixed(run.parameters.size(), std::numeric_limits<double>::quiet_NaN());
  for (std::size_t k = 0; k < run.parameters.size(); ++k)
    if (run.parameters[k].name == path)
      fixed[k] = value;
  if (std::all_of(fixed.begin(), fixed.end(), [](double x) { return std::isnan(x); }))
    throw OptionError("--null-model " + null_model + ": " + path + " is not one of the --free parameters");
  run.model_labels = {"restricted", "free"};
  run.models = {{"restricted", fixed, 1},
                {"free", std::vector<double>(fixed.size(), std::numeric_limits<double>::quiet_NaN()), 1}};
  run.models[0].name = "restricted (" + path + " = " + format_number(value) + ")";
  run.models[1].name = "free (" + path + " with its prior)";
}

// ABC-SMC on the run's problem, each particle one study of the paper's size at abc.seed (with
// model choice when the run has two models).
AbcResult sample(const PosteriorRun& run, const AbcOptions& abc, const JobControl& control,
                 const std::function<void(const AbcGeneration&)>& on_generation, const AbcCheckpoints& checkpoints) {
  const CalibrationProblem& problem = run.problem;
  const std::uint64_t seed = abc.seed;
  const AbcSimulator simulate = [&problem, seed](const std::vector<double>& theta, std::uint64_t simulation) {
    return target_distance(problem, targets_per_replication(problem, theta, seed, 1, simulation).front());
  };
  if (run.models.empty())
    return abc_smc(run.parameters, simulate, abc, control, on_generation, checkpoints);
  return abc_smc(
      run.parameters, run.models,
      [&simulate](std::size_t, const std::vector<double>& theta, std::uint64_t simulation) {
        return simulate(theta, simulation); // theta already holds the model's fixed value
      },
      abc, control, on_generation, checkpoints);
}

// What an interrupted run says: where it stopped, and whether its journal keeps finished
// generations (a journal file of an earlier run that this one discarded keeps none of its own).
std::string interrupted_text(const std::string& what, const std::string& out_dir, const std::string& journal_path,
                             bool kept) {
  const std::string where = what.substr(0, what.find(';'));
  if (out_dir.empty())
    return where + "; nothing was written";
  if (!kept)
    return where + "; nothing was written to " + out_dir + "; rerun the command to start again";
  return where + "; nothing was written to " + out_dir + ", the finished generations are in " + journal_path +
         " (--resume continues from them)";
}

// particles.csv and generations.csv, as text.
void write_tables(PosteriorRun& run) {
  const bool choice = run.models.size() > 1;
  std::ostringstream particles, generations;
  for (const auto& p : run.parameters)
    particles << p.name << ',';
  particles << (choice ? "model," : "") << "weight,distance\n";
  for (std::size_t i = 0; i < run.result.particles.size(); ++i) {
    for (double v : run.result.particles[i])
      particles << format_number(v) << ',';
    if (choice)
      particles << run.model_labels[run.result.models[i]] << ',';
    particles << format_number(run.result.weights[i]) << ',' << format_number(run.result.distances[i]) << '\n';
  }
  generations << "generation,tolerance,acceptance_rate,simulations,ess" << (choice ? ",p_restricted,p_free" : "") << '\n';
  for (const auto& g : run.result.generations) {
    generations << g.index << ',' << format_number(g.tolerance) << ',' << format_number(g.acceptance_rate)
                << ',' << g.simulations << ',' << format_number(g.ess);
    if (choice)
      generations << ',' << format_number(g.model_probabilities[0]) << ',' << format_number(g.model_probabilities[1]);
    generations << '\n';
  }
  run.particles_csv = particles.str();
  run.generations_csv = generations.str();
}

// The posterior's highest-density particle, and whether it lies in each marginal 90 % interval:
// a point of the posterior (its marginal medians are not one, the unknowns being correlated),
// what a calibrated point should be taken from.
nlohmann::json mode_json(const PosteriorRun& run) {
  const std::size_t mode = highest_density_particle(run.result.particles, run.result.weights);
  nlohmann::json point = nlohmann::json::object(), inside = nlohmann::json::object();
  for (std::size_t k = 0; k < run.parameters.size(); ++k) {
    const double v = run.result.particles[mode][k];
    const auto& f = run.summary["free"][k];
    point[run.parameters[k].name] = v;
    inside[run.parameters[k].name] = v >= f["q05"].get<double>() && v <= f["q95"].get<double>();
  }
  return {{"particle", mode}, {"values", point}, {"inside_90", inside},
          {"meaning", "the particle where a weighted Gaussian kernel density estimate "
                      "of the posterior (Silverman's bandwidth) is highest"}};
}

// posterior.json's account of the run: the verdict, provenance, the priors with their sources,
// the sampler's settings where they are not the defaults, the recycled pool.
void describe_run(PosteriorRun& run, const PosteriorOptions& o, const Scenario& base, const std::string& targets_path) {
  const CalibrationProblem& problem = run.problem;
  const bool choice = run.models.size() > 1;
  run.summary["diagnostics"] = judge_posterior(run.result).to_json();
  run.summary["seed"] = base.study.seed;
  run.summary["hrcsim"] = provenance();
  run.summary["scenario_file"] = problem.source;
  run.summary["scenario_base"] = base.base;
  run.summary["targets_file"] = targets_path;
  nlohmann::json priors = nlohmann::json::array();
  for (const auto& fp : problem.parameters)
    priors.push_back({{"path", fp.path},
                      {"prior", stats::BoundedPrior(fp.shape, fp.lower, fp.upper).in_words()},
                      {"source", fp.source.empty() ? "--free box (uniform)" : fp.source}});
  run.summary["priors"] = {{"file", problem.priors_file.empty() ? nlohmann::json() : nlohmann::json(problem.priors_file)},
                           {"entries", priors}};
  // The sampler's settings beside its defaults, written only when one is changed (so a default
  // run's posterior.json stays what it always was).
  const AbcOptions defaults;
  if (o.abc.kernel_scale != defaults.kernel_scale || o.abc.defensive != defaults.defensive ||
      o.abc.target_tolerance != defaults.target_tolerance || o.abc.recycle != defaults.recycle)
    run.summary["sampler"] = {{"kernel_scale", o.abc.kernel_scale},
                              {"defensive", o.abc.defensive},
                              {"defensive_widen", o.abc.defensive_widen},
                              {"target_tolerance", o.abc.target_tolerance},
                              {"recycle", o.abc.recycle}};
  if (o.abc.recycle) {
    std::size_t from = 0;
    for (std::size_t n : run.result.recycled_per_generation)
      from += n > 0 ? 1 : 0;
    run.summary["recycled"] = {
        {"particles", run.result.particles.size()},
        {"generations_contributing", from},
        {"per_generation", run.result.recycled_per_generation},
        {"meaning", "every generation's accepted particles within the final tolerance, weighted by prior "
                    "over the mixture of all generations' proposals by their shares of the simulations"}};
  }
  run.summary["min_acceptance"] = o.abc.min_acceptance;
  run.summary["max_simulations"] = o.abc.max_simulations;
  if (choice)
    run.summary["null_model"] = o.null_model;
  run.summary["distance"] = "sqrt(sum(((simulated - target) / scale)^2)) over the targets of one "
                            "simulated study; scales 1 pp per percentage, 5 s for the mean time";
}

} // namespace

double target_distance(const CalibrationProblem& p, const std::vector<double>& simulated) {
  double sum = 0;
  for (double r : scaled_residuals(p, simulated))
    sum += r * r;
  return std::sqrt(sum);
}

CalibrationProblem posterior_problem(const PosteriorOptions& o, std::string& targets_path) {
  CalibrationProblem problem =
      calibration_problem(o.scenario_file, o.overrides, o.targets_file, o.free, o.priors_file, targets_path);
  problem.replications = 1;
  problem.threads = 1; // ABC runs the particles in parallel, each study on one thread
  for (const auto& name : o.leave_out) {
    const auto it = std::find_if(problem.targets.begin(), problem.targets.end(),
                                 [&](const CalibrationTarget& t) { return t.name == name; });
    if (it == problem.targets.end())
      throw OptionError("leave out '" + name + "': not one of the targets");
    problem.targets.erase(it);
  }
  if (problem.targets.empty())
    throw OptionError("every target is left out: the posterior would be the prior");
  return problem;
}

std::vector<AbcParameter> abc_parameters(const CalibrationProblem& problem) {
  std::vector<AbcParameter> ps;
  for (const auto& fp : problem.parameters) // integer keys perturbed on their integer lattice
    ps.push_back({fp.path, fp.lower, fp.upper, fp.integer, fp.shape});
  return ps;
}

nlohmann::json problem_fingerprint(const CalibrationProblem& full) {
  nlohmann::json scenario = full.scenario;
  for (const auto& fp : full.parameters) {
    nlohmann::json* node = &scenario;
    std::stringstream path(fp.path);
    std::string key;
    while (node && std::getline(path, key, '.'))
      node = node->is_object() && node->contains(key) ? &(*node)[key] : nullptr;
    if (node)
      *node = nullptr;
  }
  nlohmann::json parameters = nlohmann::json::array();
  for (const auto& fp : full.parameters)
    parameters.push_back({fp.path, fp.lower, fp.upper, fp.integer, stats::BoundedPrior(fp.shape, fp.lower, fp.upper).in_words()});
  nlohmann::json targets = nlohmann::json::array();
  for (const auto& t : full.targets)
    targets.push_back({t.name, t.measure, t.a, t.b, t.value, t.scale});
  return {{"scenario", scenario}, {"overrides", full.overrides}, {"parameters", parameters}, {"targets", targets}};
}

nlohmann::json sampler_fingerprint(const AbcOptions& a) {
  return {{"particles", a.particles},           {"kernel", static_cast<int>(a.kernel)},
          {"kernel_scale", a.kernel_scale},     {"defensive", a.defensive},
          {"defensive_widen", a.defensive_widen}, {"min_acceptance", a.min_acceptance},
          {"target_tolerance", a.target_tolerance}, {"max_simulations", a.max_simulations},
          {"max_generations", a.max_generations}, {"quantile", a.quantile},
          {"model_stay", a.model_stay},         {"recycle", a.recycle}};
}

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
  run.parameters = abc_parameters(problem);
  check_abc_options(run.parameters, o.abc);
  if (!o.null_model.empty()) // checked before anything is written
    set_null_models(run, o.null_model);
  if (o.resume && o.out_dir.empty())
    throw OptionError("--resume: needs --out DIR (the journal it continues is DIR.journal)");
  if (o.abc.recycle && !o.null_model.empty()) // before anything is written
    throw OptionError("--recycle: recycling pools one model's generations; not with --compare-models");
  run.worker = Cluster::world().rank() != 0;
  // The journal, read and checked before the --out folder is made (a foreign one leaves
  // nothing): rank 0 reads it and every rank replays the same generations (workers farm no
  // proposals for them); rank 0 alone writes it.
  const std::string journal_path = journal_path_of(o.out_dir);
  std::string earlier = run.worker ? "" : earlier_journal_text(journal_path, o.resume, control);
  Cluster::world().broadcast(earlier);
  Journal journal(run.worker ? "" : journal_path, posterior_fingerprint(problem, o, base.study.seed), earlier, "posterior");
  AbcCheckpoints checkpoints;
  for (std::size_t t = 0; const nlohmann::json* done = journal.finished(generation_stage(t)); ++t) {
    checkpoints.finished.push_back(checkpoint_of(done->at("result"), journal_path));
    journal.mark_resumed(generation_stage(t));
  }
  if (!run.worker && !journal_path.empty())
    checkpoints.save = [&journal](const AbcCheckpoint& c) {
      journal.record(generation_stage(static_cast<std::size_t>(c.index)), checkpoint_json(c));
    };
  // A folder made here is removed again if the run is interrupted: nothing at --out may look
  // like a posterior that is not there.
  std::optional<OutputFolder> out_folder;
  if (!o.out_dir.empty() && !run.worker)
    out_folder.emplace(o.out_dir, "posterior.json");
  AbcOptions abc = o.abc;
  abc.seed = base.study.seed; // one seed: the study's, which keys the sampler's streams and the studies'
  run.model_stay = abc.model_stay;
  try {
    run.result = sample(run, abc, control, on_generation, checkpoints);
  } catch (const Interrupted& e) {
    if (out_folder)
      out_folder->discard();
    throw Interrupted(interrupted_text(e.what(), o.out_dir, journal_path, journal.holds_stages()));
  } catch (...) { // a journal that does not replay, a failed worker: no folder left either
    if (out_folder)
      out_folder->discard();
    throw;
  }
  write_tables(run);
  run.summary = weighted_summary(run);
  if (run.models.size() < 2)
    run.summary["mode"] = mode_json(run);
  describe_run(run, o, base, targets_path);
  if (!journal.resumed().empty()) // a resume on the same build gives the uninterrupted bytes
    run.summary["generations_from_other_builds"] = journal.resumed();
  if (!o.out_dir.empty() && !run.worker) {
    write_file_atomically(o.out_dir + "/particles.csv", run.particles_csv);
    write_file_atomically(o.out_dir + "/generations.csv", run.generations_csv);
    write_file_atomically(o.out_dir + "/posterior.json", run.summary.dump(2) + "\n");
    journal.remove();
  }
  return run;
}

} // namespace hrcsim::lab
