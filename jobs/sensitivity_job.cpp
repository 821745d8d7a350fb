#include "jobs/sensitivity_job.hpp"

#include "common/atomic_file.hpp"
#include "common/format.hpp"
#include "common/hash.hpp"
#include "jobs/calibrate_job.hpp"
#include "lab/cluster.hpp"
#include "lab/experiment.hpp"
#include "jobs/farm.hpp"
#include "lab/job.hpp"
#include "lab/limits.hpp"
#include "lab/particles.hpp"
#include "lab/streams.hpp"
#include "lab/study_summary.hpp"
#include "sim/error.hpp"
#include "stats/descriptive.hpp"
#include "stats/morris.hpp"
#include "stats/shapley.hpp"
#include "stats/sobol_indices.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <limits>
#include <map>
#include <set>
#include <memory>
#include <sstream>

namespace hrcsim::lab {

namespace {

// Extra studies for noise_share use replications far above every sample row's (lab/streams.hpp).
constexpr std::uint64_t noise_replication = streams::sensitivity_noise_first;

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
  std::shared_ptr<const ParticleSet> posterior; ///< shapley's inputs (else independent --vary)
  std::vector<std::string> held_overrides;      ///< --set of a path the shipped posterior draws
};

const std::vector<double> sobol_g_a = {0, 1, 4.5, 9, 99, 99, 99, 99};

double input_value(const FreeParameter& p, double u) {
  if (!p.integer)
    return p.lower + u * (p.upper - p.lower);
  const double lo = std::ceil(p.lower), hi = std::floor(p.upper);
  return std::min(hi, lo + std::floor(u * (hi - lo + 1)));
}

std::vector<double> evaluate_values(const Problem& p, const std::vector<double>& x, std::uint64_t first, int count);

// The outputs at unit point u, averaged over the studies of replications first .. first + count - 1.
std::vector<double> evaluate(const Problem& p, const std::vector<double>& u, std::uint64_t first, int count) {
  if (p.function == "ishigami")
    return {stats::ishigami(u)};
  if (p.function == "sobol-g")
    return {stats::sobol_g(u, sobol_g_a)};
  std::vector<double> x;
  for (std::size_t i = 0; i < p.inputs.size(); ++i)
    x.push_back(input_value(p.inputs[i], u[i]));
  return evaluate_values(p, x, first, count);
}

// The same at the inputs' values themselves (Shapley's points, drawn from their joint law).
std::vector<double> evaluate_values(const Problem& p, const std::vector<double>& x, std::uint64_t first, int count) {
  if (p.function == "correlated-linear")
    return {stats::correlated_linear(x)};
  std::vector<std::string> overrides = p.overrides;
  for (std::size_t i = 0; i < p.inputs.size(); ++i)
    overrides.push_back(value_override(p.inputs[i].path, p.inputs[i].integer ? std::round(x[i]) : x[i],
                                       p.inputs[i].integer));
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

// The simulator's outputs for the scenario's models: every (model, measure) mean, every Tukey
// comparison's percent difference and its 0/1 significance.
void add_simulator_outputs(Problem& p) {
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
}

// The options alone, in the order the messages have always come: the method and its inputs'
// source, then the counts and alpha.
void check_options(const SensitivityOptions& o, const std::string& posterior) {
  check_choice(limits::method, o.method);
  if (o.method == "shapley") {
    if (o.function.empty() && posterior.empty())
      throw OptionError("--method shapley takes its dependent inputs from --posterior particles.csv (the "
                        "shipped posterior describes the shipped scenario only; or --function "
                        "correlated-linear); for independent --vary inputs use --method sobol");
    if (!o.vary.empty())
      throw OptionError("--method shapley: the inputs are the posterior's unknowns (or the function's); "
                        "leave out --vary");
    const auto& budget = limits::shapley_samples;
    if (o.samples < budget.lo || o.samples > budget.hi)
      throw OptionError("--samples: expected an evaluation budget in [" + std::to_string(budget.lo) + ", " +
                        std::to_string(budget.hi) + "] for --method shapley, got " + std::to_string(o.samples));
  } else if (!o.posterior.empty()) {
    throw OptionError("--posterior goes with --method shapley (Sobol' and Morris assume independent inputs)");
  }
  if (o.function == "correlated-linear" && o.method != "shapley")
    throw OptionError("--function correlated-linear has dependent inputs: use --method shapley");
  if (o.method == "shapley" && !o.function.empty() && o.function != "correlated-linear")
    throw OptionError("--method shapley --function: expected correlated-linear, got '" + o.function + "'");
  if (!(o.rho > -1 && o.rho < 1))
    throw OptionError("--rho: expected a correlation strictly between -1 and 1, got " + format_number(o.rho));
  check_count(limits::sensitivity_reps, o.reps);
  check_count(limits::bootstrap, o.bootstrap);
  check_count(limits::trajectories, o.trajectories);
  check_count(limits::noise_points, o.noise_points);
  check_count(limits::noise_studies, o.noise_studies);
  check_count(limits::levels, o.levels);
  if (o.levels % 2 != 0)
    throw OptionError("--levels: expected an even number (Morris' step is half the grid), got " +
                      std::to_string(o.levels));
  if (o.method == "sobol") {
    // The range first: the nearest powers of two below are then within long long.
    check_count(limits::sobol_samples, o.samples);
    if ((o.samples & (o.samples - 1)) != 0) {
      const auto below = 1LL << static_cast<int>(std::floor(std::log2(static_cast<double>(o.samples))));
      throw OptionError("--samples: expected a power of two (the Sobol' sequence is balanced only then), got " +
                        std::to_string(o.samples) + "; the nearest are " + std::to_string(below) + " and " +
                        std::to_string(2 * below));
    }
  }
  if (!(o.alpha >= 1e-12 && o.alpha <= 0.5))
    throw OptionError("--alpha: expected a number in [1e-12, 0.5], got " + format_number(o.alpha));
  thread_count(o.threads);
}

// A test function's inputs (x1, x2, ... on [0, 1]) and its one output.
void add_function_inputs(const SensitivityOptions& o, Problem& p) {
  check_choice(limits::test_function, o.function);
  if (!o.vary.empty())
    throw OptionError("--function " + o.function + " has its own inputs; leave out --vary");
  const std::size_t d = o.function == "sobol-g" ? sobol_g_a.size() : 3;
  for (std::size_t i = 0; i < d; ++i) {
    std::string input = "x"; // (not "x" + ...: GCC 12 warns falsely of an overlapping copy there)
    input += std::to_string(i + 1);
    p.inputs.push_back({input, 0, 1, false});
  }
  p.outputs.push_back({"function", o.function, "f"});
}

// Shapley over the simulator: the posterior's unknowns are the inputs, over their particles'
// ranges, with the particles kept for their joint law.
void add_posterior_inputs(const SensitivityOptions& o, const std::string& posterior, Problem& p) {
  const std::string file = scenario_file_or_shipped(o.scenario_file);
  p.document = sim::read_scenario_document(file, default_scenario_base());
  p.source = file;
  p.base_dir = std::filesystem::path(file).parent_path().string();
  p.overrides = o.overrides;
  if (!o.models.empty())
    p.overrides.push_back("study.models=" + nlohmann::json(o.models).dump());
  const Scenario s = sim::scenario_from_json(p.document, p.source, p.overrides, p.base_dir);
  // The shipped posterior holds a --set of a path it draws at the value set (that path is then
  // no input: the others keep their joint posterior), as sweep and plan do; a named one refuses.
  AnswerPosterior answer = answer_posterior(o.posterior, false, o.scenario_file, s, o.overrides, o.allow_unconverged);
  auto particles = std::make_shared<ParticleSet>(without_held_paths(*answer.particles, answer.held_overrides));
  p.held_overrides = answer.held_overrides;
  for (std::size_t k = 0; k < particles->paths.size(); ++k) {
    double lo = particles->values.front()[k], hi = lo;
    for (const auto& v : particles->values) {
      lo = std::min(lo, v[k]);
      hi = std::max(hi, v[k]);
    }
    p.inputs.push_back({particles->paths[k], lo, hi, particles->integer[k]});
  }
  if (p.inputs.size() < 2)
    throw OptionError("--method shapley: " + posterior + " has one unknown; Shapley effects share among two or more");
  p.posterior = std::move(particles);
  add_simulator_outputs(p);
}

// Sobol' and Morris over the simulator: the --vary inputs, independent and uniform.
void add_box_inputs(const SensitivityOptions& o, Problem& p) {
  if (o.vary.empty())
    throw OptionError("--vary: at least one input is required (key.path=lo:hi), or --function");
  std::string targets_path;
  CalibrationProblem base = calibration_problem(o.scenario_file, o.overrides, "", o.vary, "", targets_path, "--vary");
  p.inputs = base.parameters;
  p.document = base.scenario;
  p.source = base.source;
  p.base_dir = base.base_dir;
  p.overrides = base.overrides;
  if (!o.models.empty())
    p.overrides.push_back("study.models=" + nlohmann::json(o.models).dump());
  add_simulator_outputs(p);
  // Both corners of the box, so a range the scenario rejects fails before any simulation.
  for (double corner : {0.0, 1.0 - 1e-12}) {
    std::vector<std::string> overrides = p.overrides;
    for (const auto& in : p.inputs)
      overrides.push_back(value_override(in.path, input_value(in, corner), in.integer));
    sim::scenario_from_json(p.document, p.source, overrides, p.base_dir);
  }
}

Problem make_problem(const SensitivityOptions& o) {
  // Shapley over the simulator takes its dependent inputs from a posterior: the shipped one for
  // the shipped scenario unless --posterior names another.
  const std::string posterior = o.method == "shapley" && o.function.empty()
                                    ? answer_posterior_file(o.posterior, false, o.scenario_file)
                                    : o.posterior;
  check_options(o, posterior);
  Problem p;
  p.function = o.function;
  p.reps = o.reps;
  p.alpha = o.alpha;
  if (!o.function.empty())
    add_function_inputs(o, p);
  else if (!posterior.empty())
    add_posterior_inputs(o, posterior, p);
  else
    add_box_inputs(o, p);
  return p;
}

struct Point {
  std::vector<double> u;
  std::size_t row = 0; ///< which studies it runs: the CRN key
};

} // namespace

Table sensitivity_table(const std::string& method, bool second_order) {
  std::vector<std::string> indices;
  if (method == "shapley")
    indices = {"shapley", "shapley_low", "shapley_high"};
  else if (method == "morris")
    indices = {"mu_star", "mu", "sigma"};
  else
    indices = {"S1", "S1_lwr", "S1_upr", "ST", "ST_lwr", "ST_upr"};
  indices.emplace_back("noise_share");
  if (method == "sobol" && second_order)
    for (const char* name : {"S2", "S2_lwr", "S2_upr"})
      indices.emplace_back(name);
  std::vector<std::pair<std::string, Table::Type>> columns;
  for (const char* name : {"method", "kind", "level", "measure", "input"})
    columns.emplace_back(name, Table::Type::text);
  for (auto& name : indices)
    columns.emplace_back(std::move(name), Table::Type::real);
  columns.emplace_back("reliable", Table::Type::boolean);
  return Table(columns);
}

namespace {

// One index with its bootstrap interval, as the reliability rules read it.
struct IndexEstimate {
  const char* name;
  double value, lower, upper;
};

// Why a row's indices cannot be read as they stand: each reason in words (for the JSON), and the
// rules they break ("noise_share", "S1 interval", "ST range", ...; for the warning's counts).
struct Unreliable {
  std::vector<std::string> reasons;
  std::set<std::string> rules;

  bool empty() const { return reasons.empty(); }
  void add(const std::string& rule, std::string reason) {
    rules.insert(rule);
    reasons.push_back(std::move(reason));
  }
};

// Why a row's indices cannot be read (empty: they can). The study's own noise swamps the inputs
// when noise_share >= 0.5; a bootstrap interval wider than 0.5 spans half the unit range; an S1 or
// ST outside [-0.05, 1.05] is estimator error (the true indices are in [0, 1]).
// SensitivityRules hold the thresholds.
Unreliable unreliable_reasons(double noise_share, const std::vector<IndexEstimate>& indices, bool bounded) {
  const SensitivityRules rules;
  Unreliable u;
  if (noise_share >= rules.max_noise_share)
    u.add("noise_share",
          "noise_share " + format_rounded(noise_share, 3) + " >= " + format_number(rules.max_noise_share));
  for (const auto& x : indices) {
    const std::string index = x.name;
    if (x.upper - x.lower > rules.max_interval_width)
      u.add(index + " interval", index + " interval [" + format_rounded(x.lower, 3) + ", " +
                                     format_rounded(x.upper, 3) + "] wider than " +
                                     format_number(rules.max_interval_width));
    if (bounded && (x.value < rules.lowest_index || x.value > rules.highest_index))
      u.add(index + " range", index + " " + format_rounded(x.value, 3) + " outside [" +
                                  format_number(rules.lowest_index) + ", " + format_number(rules.highest_index) +
                                  "]");
  }
  return u;
}

const double none = std::numeric_limits<double>::quiet_NaN(); // written NA

// One row: the output's names, the input, its index values in the table's order (the index
// columns after them NA: a first-order row of a table with S2 columns), reliable.
void add_index_row(Table& table, const std::string& method, const Output& output, const std::string& input,
                   std::initializer_list<double> values, bool reliable) {
  std::size_t c = 0;
  for (const std::string* text : {&method, &output.kind, &output.level, &output.measure, &input})
    table.add(c++, std::string_view(*text));
  for (double v : values)
    table.add(c++, v);
  const std::size_t reliable_column = table.columns().size() - 1;
  while (c < reliable_column)
    table.add(c++, none);
  table.add(c, reliable);
}

} // namespace

namespace {

// What the tasks' results depend on (the bootstrap and the thread count do not): a journal
// with another identity is refused.
nlohmann::json farm_identity(const SensitivityOptions& o, const Problem& p) {
  nlohmann::json identity = {{"command", "sensitivity"},   {"method", o.method},
                             {"function", o.function},     {"rho", o.rho},
                             {"vary", o.vary},             {"samples", o.samples},
                             {"trajectories", o.trajectories}, {"levels", o.levels},
                             {"reps", o.reps},             {"second_order", o.second_order},
                             {"noise_points", o.noise_points}, {"noise_studies", o.noise_studies},
                             {"models", o.models},         {"alpha", o.alpha},
                             {"overrides", p.overrides},   {"held", p.held_overrides},
                             {"scenario_hash", fnv1a_hex(p.document.dump())}};
  if (p.posterior)
    identity["posterior_hash"] =
        fnv1a_hex(nlohmann::json{p.posterior->paths, p.posterior->values, p.posterior->weights}.dump());
  return identity;
}

// The options a merge redoes the analysis from, each field with its name, once (the part header
// and the merge read the same list): everything the bytes depend on, not threads, out, resume or
// shard. Files by the paths as given, as the report names them: shards that ran in different
// directories on a cluster are still parts of one run.
template <typename Options, typename Visit> void visit_request(Options& o, Visit&& visit) {
  visit("method", o.method);
  visit("function", o.function);
  visit("rho", o.rho);
  visit("posterior", o.posterior);
  visit("allow_unconverged", o.allow_unconverged);
  visit("scenario_file", o.scenario_file);
  visit("overrides", o.overrides);
  visit("vary", o.vary);
  visit("samples", o.samples);
  visit("trajectories", o.trajectories);
  visit("levels", o.levels);
  visit("reps", o.reps);
  visit("bootstrap", o.bootstrap);
  visit("second_order", o.second_order);
  visit("noise_points", o.noise_points);
  visit("noise_studies", o.noise_studies);
  visit("models", o.models);
  visit("alpha", o.alpha);
  visit("out_json", o.out_json);
}

nlohmann::json sensitivity_request(const SensitivityOptions& o) {
  nlohmann::json request = nlohmann::json::object();
  visit_request(o, [&](const char* name, const auto& value) { request[name] = value; });
  return request;
}

SensitivityOptions options_of_request(const nlohmann::json& request) {
  SensitivityOptions o;
  visit_request(o, [&](const char* name, auto& value) { request.at(name).get_to(value); });
  return o;
}

// How the tasks ended: every result at hand, a shard written to its part file, or an MPI
// worker's share computed for rank 0.
enum class TasksDone { all, part_written, worker };

// Runs tasks 0..n-1 into `results` on lab::run_farm: the threads, or the ranks under mpirun;
// with --out, a journal that --resume continues; with --shard, only the shard's tasks, into the
// part file. With `parts` (a merge) nothing runs: the results are the parts' tasks, once their
// identity is the one this analysis would write. Interrupted when control.cancel is set.
TasksDone run_tasks(const SensitivityOptions& o, const Problem& p, std::size_t tasks,
                    const std::function<std::vector<double>(std::size_t)>& compute,
                    const std::function<std::size_t(std::size_t)>& width, int threads, const JobControl& control,
                    const std::vector<Part>* parts, std::vector<std::vector<double>>& results) {
  FarmOptions farm;
  farm.identity = farm_identity(o, p);
  const bool sharded = !o.shard.empty();
  std::vector<std::string> texts(tasks);
  if (parts) {
    const Part& first = parts->front();
    farm.identity["request"] = first.header.identity.at("request");
    if (first.header.identity != farm.identity || first.header.points_total != tasks)
      throw PartError(first.source + ": the scenario or posterior file is no longer the one the shards read (the "
                      "analysis it names has another identity); run the shards again");
    texts = join_parts(*parts);
  } else {
    if (sharded) // what a merge needs to redo the analysis: the parts of one run share it
      farm.identity["request"] = sensitivity_request(o);
    farm.tasks = tasks;
    farm.shard = shard_option(o.shard, o.out);
    farm.journal = o.out.empty() ? "" : o.out + ".journal";
    farm.resume = o.resume;
    farm.threads = threads;
    const FarmRun done = run_farm(farm, [&](std::size_t t) { return exact_numbers_text(compute(t)); }, control);
    if (done.worker)
      return TasksDone::worker;
    if (!done.complete)
      throw interrupted_run(done.texts.size(), done.wanted, "points", farm.journal, o.out,
                            " (nothing was written; --out keeps them in a journal)");
    if (sharded) {
      write_part_file(o.out, done.header, done.texts);
      return TasksDone::part_written;
    }
    for (const auto& [t, text] : done.texts)
      texts[t] = text;
  }
  results.assign(tasks, {});
  for (std::size_t t = 0; t < tasks; ++t)
    results[t] = parse_exact_numbers(texts[t], width(t));
  return TasksDone::all;
}

// The run's flags for tasks that did not all end here (a part file, a worker); false when the
// analysis goes on.
bool stopped_before_analysis(TasksDone done, SensitivityRun& run) {
  run.worker = done == TasksDone::worker;
  run.part = done == TasksDone::part_written;
  return done != TasksDone::all;
}

// noise_share of output `out`: the mean variance among the extra studies of the noise tasks
// (from `first` on, `studies` studies of every output each) over the output's variance across
// the design (1: the inputs explain nothing beyond the study's own noise); NaN without noise.
double noise_share_of(const std::vector<std::vector<double>>& results, std::size_t first, std::size_t noise_points,
                      int studies, std::size_t outputs, std::size_t out, const std::vector<double>& design_values) {
  if (noise_points == 0)
    return std::numeric_limits<double>::quiet_NaN();
  double within = 0;
  for (std::size_t k = 0; k < noise_points; ++k) {
    std::vector<double> at_point; // this output in each extra study at noise point k
    for (int st = 0; st < studies; ++st)
      at_point.push_back(results[first + k][static_cast<std::size_t>(st) * outputs + out]);
    const double sd = stats::summarize("", at_point).sd;
    within += sd * sd / static_cast<double>(noise_points);
  }
  const double design_sd = stats::summarize("", design_values).sd;
  const double total = design_sd * design_sd;
  return total > 0 ? within / total : (within > 0 ? 1.0 : 0.0);
}

// Counts the index rows and, per rule, the rows that fail it, for one warning line.
struct ReliabilityTally {
  std::size_t rows = 0, unreliable = 0;
  std::map<std::string, std::size_t> by_rule; ///< "noise_share", "S1 interval", "ST range", ...

  void note(const Unreliable& u) {
    ++rows;
    if (u.empty())
      return;
    ++unreliable;
    for (const auto& rule : u.rules)
      ++by_rule[rule];
  }
  void warn(std::vector<std::string>& warnings, const std::string& index_rule) const {
    if (unreliable == 0)
      return;
    std::string which;
    for (const auto& [rule, count] : by_rule)
      which += (which.empty() ? "" : ", ") + rule + " (" + std::to_string(count) + ")";
    warnings.push_back(std::to_string(unreliable) + " of " + std::to_string(rows) +
                       " index rows are not reliable (column reliable = false; rows per rule, a row may fail "
                       "several: " + which + "): noise_share >= 0.5, an interval wider than 0.5, or " +
                       index_rule + " outside [-0.05, 1.05]; raise --samples or --reps");
  }
};

// An output's name fields of the JSON: its model, or the comparison's a and b.
void name_output(nlohmann::json& output, const Output& name) {
  if (name.kind == "model" || name.kind == "function") {
    output["model"] = name.level;
  } else {
    const auto dash = name.level.find('-');
    output["a"] = name.level.substr(0, dash);
    output["b"] = name.level.substr(dash + 1);
  }
}

// Shapley effects of every output over the inputs' joint law. Common random numbers within each
// outer sample: its inner points run the same studies, so their spread is the inputs' effect;
// each joint draw and each outer sample has studies of its own. The study's own noise then
// enters Var(Y) but no inner variance, and the permutations share it out equally among the
// inputs (noise_share / d each): an input near that is indistinguishable from none.
// Output `out`'s Shapley effects: its rows of the table and its entry of the report.
nlohmann::json shapley_output(const SensitivityOptions& o, const Problem& p, const stats::ShapleyDesign& design,
                              const std::vector<std::vector<double>>& results, std::size_t noise_points,
                              std::size_t out, Table& table, ReliabilityTally& tally) {
  const Output& name = p.outputs[out];
  std::vector<double> y;
  for (std::size_t t = 0; t < design.points.size(); ++t)
    y.push_back(results[t][out]);
  const double noise_share =
      noise_share_of(results, design.points.size(), noise_points, o.noise_studies, p.outputs.size(), out, y);
  const stats::ShapleyEffects e = stats::shapley_effects(design, y, o.bootstrap, 20161 + out);
  nlohmann::json indices = nlohmann::json::array();
  for (std::size_t i = 0; i < p.inputs.size(); ++i) {
    const auto& x = e.inputs[i];
    const auto reasons = unreliable_reasons(noise_share, {{"shapley", x.effect, x.lower, x.upper}}, true);
    tally.note(reasons);
    add_index_row(table, "shapley", name, p.inputs[i].path, {x.effect, x.lower, x.upper, noise_share}, reasons.empty());
    indices.push_back({{"input", p.inputs[i].path},
                       {"shapley", x.effect},
                       {"shapley_low", std::isfinite(x.lower) ? nlohmann::json(x.lower) : nlohmann::json(nullptr)},
                       {"shapley_high", std::isfinite(x.upper) ? nlohmann::json(x.upper) : nlohmann::json(nullptr)},
                       {"reliable", reasons.empty()},
                       {"unreliable_because", reasons.reasons}});
  }
  nlohmann::json output = {{"kind", name.kind}, {"measure", name.measure}, {"indices", indices},
                           {"noise_share", std::isfinite(noise_share) ? nlohmann::json(noise_share) : nlohmann::json(nullptr)},
                           {"variance", e.variance}};
  name_output(output, name);
  return output;
}

// The report's list of inputs with their ranges.
nlohmann::json inputs_json(const Problem& p) {
  nlohmann::json inputs = nlohmann::json::array();
  for (const auto& in : p.inputs)
    inputs.push_back({{"path", in.path}, {"lo", in.lower}, {"hi", in.upper}, {"integer", in.integer}});
  return inputs;
}

// The Shapley run's report: its inputs and their correlation, each output, the design's sizes and
// the estimator; the posterior's provenance or the test function's exact effects.
nlohmann::json shapley_report(const SensitivityOptions& o, const Problem& p, const stats::GaussianCopula& inputs,
                              nlohmann::json outputs, std::size_t evaluations, const stats::ShapleyDesign& design,
                              std::size_t variance_points, std::size_t n_inner, std::size_t noise_points) {
  const bool simulated = p.function.empty();
  nlohmann::json report = {{"hrcsim", provenance()},
                           {"method", "shapley"},
                           {"inputs", inputs_json(p)},
                           {"correlation", inputs.correlation()},
                           {"outputs", outputs},
                           {"evaluations", evaluations},
                           {"samples", o.samples},
                           {"permutations", design.permutations},
                           {"variance_points", variance_points},
                           {"inner_points", n_inner},
                           {"bootstrap", o.bootstrap},
                           {"estimator", "Shapley effects (Owen 2014) by the random-permutation algorithm of Song, Nelson & "
                                         "Staum (2016), cost E[Var(Y | X_-J)], N_O = 1, N_I = 3; inputs from a Gaussian copula "
                                         "(marginals kept, correlation of normal scores); percentile bootstrap 95 % intervals "
                                         "over permutations and joint draws"}};
  if (p.posterior) {
    report["posterior"] = p.posterior->provenance.to_json(variance_points);
    if (!p.held_overrides.empty())
      report["posterior"]["held_at_set_value"] = p.held_overrides;
  }
  if (simulated) {
    report["reps"] = o.reps;
    report["noise"] = "noise_share: mean variance among " + std::to_string(o.noise_studies) + " extra studies at each of " +
                      std::to_string(noise_points) + " joint draws, over the output's variance; the permutations share "
                      "the noise out equally, noise_share / d per input";
    report["scenario_file"] = p.source;
  } else {
    report["function"] = o.function;
    report["rho"] = o.rho;
    report["exact"] = stats::correlated_linear_effects(o.rho);
  }
  return report;
}

SensitivityRun run_shapley(const SensitivityOptions& o, const Problem& p, const JobControl& control,
                           const std::vector<Part>* parts) {
  const std::size_t d = p.inputs.size();
  const int threads = thread_count(o.threads);
  const bool simulated = p.function.empty();
  const stats::GaussianCopula inputs =
      p.posterior ? stats::GaussianCopula::from_sample(p.posterior->values, p.posterior->weights)
                  : stats::GaussianCopula::normal(stats::correlated_linear_correlation(o.rho));
  // The budget: a tenth for Var(Y), the rest for permutations of (d - 1) prefixes x 3 inner
  // points (N_O = 1, N_I = 3: Song, Nelson & Staum's recommendation).
  const auto budget = static_cast<std::size_t>(o.samples);
  const std::size_t variance_points = std::max<std::size_t>(2, budget / 10);
  const std::size_t n_inner = 3, per_permutation = (d - 1) * n_inner;
  const std::size_t permutations = std::max<std::size_t>(1, (budget - variance_points) / per_permutation);
  const stats::ShapleyDesign design = stats::shapley_design(inputs, permutations, 1, n_inner, variance_points, 20161);
  const auto reps = static_cast<std::uint64_t>(p.reps);
  // Point i's studies: a joint draw's own, or its outer sample's (shared by its inner points).
  const auto group_of = [&](std::size_t i) {
    return i < variance_points ? i : variance_points + (i - variance_points) / n_inner;
  };
  const std::size_t noise_points = simulated ? std::min<std::size_t>(static_cast<std::size_t>(o.noise_points), variance_points) : 0;
  const std::size_t tasks = design.points.size() + noise_points;
  const auto compute = [&](std::size_t task) {
    if (task < design.points.size())
      return evaluate_values(p, design.points[task], group_of(task) * reps, p.reps);
    const std::size_t k = task - design.points.size();
    std::vector<double> all;
    for (int st = 0; st < o.noise_studies; ++st) {
      const auto v = evaluate_values(p, design.points[k],
                                     noise_replication + (k * static_cast<std::uint64_t>(o.noise_studies) + st) * reps, p.reps);
      all.insert(all.end(), v.begin(), v.end());
    }
    return all;
  };
  const auto width = [&](std::size_t task) {
    return task < design.points.size() ? p.outputs.size() : p.outputs.size() * static_cast<std::size_t>(o.noise_studies);
  };
  std::vector<std::vector<double>> results;
  SensitivityRun run;
  if (stopped_before_analysis(run_tasks(o, p, tasks, compute, width, threads, control, parts, results), run))
    return run;
  run.evaluations = design.points.size() * (simulated ? static_cast<std::size_t>(p.reps) : 1) +
                    noise_points * static_cast<std::size_t>(o.noise_studies * p.reps);

  run.table = sensitivity_table("shapley");
  nlohmann::json outputs = nlohmann::json::array();
  ReliabilityTally tally;
  for (std::size_t out = 0; out < p.outputs.size(); ++out)
    outputs.push_back(shapley_output(o, p, design, results, noise_points, out, run.table, tally));
  run.report = shapley_report(o, p, inputs, std::move(outputs), run.evaluations, design, variance_points, n_inner,
                              noise_points);
  tally.warn(run.warnings, "an effect");
  return run;
}

// One output's index rows (into the table and the tally) and their JSON.
struct OutputIndices {
  nlohmann::json indices = nlohmann::json::array();
  nlohmann::json second_order; ///< with --second-order: the pairs
};

// Sobol' first and total order of output `out` (and with --second-order every pair) from the
// Saltelli design's values, row by row: A, B, then AB_i (and BA_i).
OutputIndices sobol_output(const SensitivityOptions& o, const Problem& p, std::size_t out,
                           const std::vector<double>& design_values, double noise_share, Table& table,
                           ReliabilityTally& tally) {
  const std::size_t d = p.inputs.size();
  const auto n = static_cast<std::size_t>(o.samples);
  const bool second = o.second_order;
  const std::size_t per_row = second ? 2 * d + 2 : d + 2;
  const Output& name = p.outputs[out];
  OutputIndices result;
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
    add_index_row(table, o.method, name, p.inputs[i].path,
                  {x.s1, x.s1_lower, x.s1_upper, x.st, x.st_lower, x.st_upper, noise_share}, reasons.empty());
    tally.note(reasons);
    result.indices.push_back({{"input", p.inputs[i].path},
                              {"S1", x.s1},
                              {"S1_ci", {x.s1_lower, x.s1_upper}},
                              {"ST", x.st},
                              {"ST_ci", {x.st_lower, x.st_upper}},
                              {"reliable", reasons.empty()},
                              {"unreliable_because", reasons.reasons}});
  }
  if (!second)
    return result;
  result.second_order = nlohmann::json::array();
  for (const auto& pair : stats::sobol_second_order(fa, fb, fab, fba, o.bootstrap, 20161 + out)) {
    const std::string pair_name = p.inputs[pair.i].path + ":" + p.inputs[pair.j].path;
    const auto reasons = unreliable_reasons(noise_share, {{"S2", pair.s2, pair.lower, pair.upper}}, false);
    add_index_row(table, o.method, name, pair_name,
                  {none, none, none, none, none, none, noise_share, pair.s2, pair.lower, pair.upper}, reasons.empty());
    tally.note(reasons);
    result.second_order.push_back({{"inputs", {p.inputs[pair.i].path, p.inputs[pair.j].path}},
                                   {"S2", pair.s2},
                                   {"S2_ci", {pair.lower, pair.upper}},
                                   {"reliable", reasons.empty()},
                                   {"unreliable_because", reasons.reasons}});
  }
  return result;
}

// Morris' elementary effects of output `out` from the trajectories' values (d + 1 per trajectory).
OutputIndices morris_output(const SensitivityOptions& o, const Problem& p, std::size_t out,
                            const stats::MorrisDesign& morris, const std::vector<double>& design_values,
                            double noise_share, Table& table, ReliabilityTally& tally) {
  const std::size_t d = p.inputs.size();
  OutputIndices result;
  std::vector<std::vector<double>> f(morris.points.size());
  std::size_t t = 0;
  for (std::size_t r = 0; r < morris.points.size(); ++r)
    for (std::size_t s = 0; s <= d; ++s)
      f[r].push_back(design_values[t++]);
  const auto m = stats::morris_indices(morris, f);
  for (std::size_t i = 0; i < d; ++i) {
    const auto reasons = unreliable_reasons(noise_share, {}, false); // Morris has no intervals
    add_index_row(table, o.method, p.outputs[out], p.inputs[i].path, {m[i].mu_star, m[i].mu, m[i].sigma, noise_share},
                  reasons.empty());
    tally.note(reasons);
    result.indices.push_back({{"input", p.inputs[i].path}, {"mu_star", m[i].mu_star}, {"mu", m[i].mu},
                              {"sigma", m[i].sigma}, {"reliable", reasons.empty()},
                              {"unreliable_because", reasons.reasons}});
  }
  return result;
}

// The --json document of a Sobol' or Morris run, less its reliability tally: what was run, on
// what, and every output's indices.
nlohmann::json sobol_morris_report(const SensitivityOptions& o, const Problem& p, const nlohmann::json& outputs,
                                   std::size_t evaluations, std::size_t noise_points) {
  nlohmann::json report = {{"hrcsim", provenance()}, {"method", o.method}, {"inputs", inputs_json(p)},
                           {"outputs", outputs}, {"evaluations", evaluations}};
  if (o.method == "sobol") {
    report["samples"] = o.samples;
    report["bootstrap"] = o.bootstrap;
    report["estimators"] = "Saltelli et al. (2010) first order, Jansen (1999) total order; percentile "
                           "bootstrap 95 % intervals over the N base rows";
  } else {
    report["trajectories"] = o.trajectories;
    report["levels"] = o.levels;
  }
  if (p.function.empty()) {
    report["reps"] = o.reps;
    report["noise"] = "noise_share: mean variance among " + std::to_string(o.noise_studies) +
                      " extra studies at each of " + std::to_string(noise_points) +
                      " sample points, over the output's variance across the design";
    report["scenario_file"] = p.source;
    report["scenario_base"] = sim::scenario_from_json(p.document, p.source, p.overrides, p.base_dir).base;
  } else {
    report["function"] = o.function;
  }
  return report;
}

// The design's points in a fixed order (the task order): Sobol' base row by base row (A, B,
// then AB_i and with --second-order BA_i), Morris trajectory by trajectory.
struct Design {
  std::vector<Point> points;
  stats::SaltelliDesign saltelli;
  stats::MorrisDesign morris;
};

Design sensitivity_design(const SensitivityOptions& o, std::size_t d) {
  Design design;
  if (o.method == "sobol") {
    const auto n = static_cast<std::size_t>(o.samples);
    design.saltelli = stats::saltelli_design(n, d);
    const auto& saltelli = design.saltelli;
    for (std::size_t j = 0; j < n; ++j) {
      design.points.push_back({saltelli.a[j], j});
      design.points.push_back({saltelli.b[j], j});
      for (std::size_t i = 0; i < d; ++i)
        design.points.push_back({saltelli.ab(i, j), j});
      for (std::size_t i = 0; o.second_order && i < d; ++i)
        design.points.push_back({saltelli.ba(i, j), j});
    }
  } else {
    design.morris = stats::morris_design(static_cast<std::size_t>(o.trajectories), d,
                                         static_cast<std::size_t>(o.levels), 20161);
    for (std::size_t t = 0; t < design.morris.points.size(); ++t)
      for (const auto& x : design.morris.points[t])
        design.points.push_back({x, t});
  }
  return design;
}

} // namespace

// The analysis: its tasks run (or, with `parts`, read from a sharded run's parts), then the
// indices of every output.
SensitivityRun compute_sensitivity(const SensitivityOptions& o, const Problem& p, const JobControl& control,
                                   const std::vector<Part>* parts = nullptr) {
  if (o.method == "shapley")
    return run_shapley(o, p, control, parts);
  const std::size_t d = p.inputs.size();
  if (o.method == "sobol" && d < 2)
    throw OptionError("--method sobol: at least 2 inputs are needed (Morris screens a single one)");
  const int threads = thread_count(o.threads);
  if (o.second_order && o.method != "sobol")
    throw OptionError("--second-order goes with --method sobol");
  const bool second = o.second_order;
  const Design design = sensitivity_design(o, d);
  const std::vector<Point>& points = design.points;
  const stats::SaltelliDesign& saltelli = design.saltelli;
  const stats::MorrisDesign& morris = design.morris;
  const auto n = static_cast<std::size_t>(o.samples);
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
  std::vector<std::vector<double>> results;
  SensitivityRun run;
  if (stopped_before_analysis(run_tasks(o, p, tasks, compute, width, threads, control, parts, results), run))
    return run;
  run.evaluations = points.size() * (simulated ? static_cast<std::size_t>(p.reps) : 1) +
                    noise_points * static_cast<std::size_t>(o.noise_studies * p.reps);

  // Per output: the design's values, then the indices. Rows whose indices are noise are counted
  // for one warning line.
  ReliabilityTally tally;
  run.table = sensitivity_table(o.method, second);
  nlohmann::json outputs = nlohmann::json::array();
  for (std::size_t out = 0; out < p.outputs.size(); ++out) {
    const Output& name = p.outputs[out];
    std::vector<double> design_values;
    for (std::size_t t = 0; t < points.size(); ++t)
      design_values.push_back(results[t][out]);
    const double noise_share = noise_share_of(results, points.size(), noise_points, o.noise_studies,
                                              p.outputs.size(), out, design_values);
    const OutputIndices x = o.method == "sobol"
                                ? sobol_output(o, p, out, design_values, noise_share, run.table, tally)
                                : morris_output(o, p, out, morris, design_values, noise_share, run.table, tally);
    nlohmann::json output = {{"kind", name.kind}, {"measure", name.measure}, {"indices", x.indices},
                             {"noise_share", noise_share}};
    if (second)
      output["second_order"] = x.second_order;
    name_output(output, name);
    outputs.push_back(output);
  }
  run.report = sobol_morris_report(o, p, outputs, run.evaluations, noise_points);
  tally.warn(run.warnings, "S1/ST");
  run.report["reliability"] = {{"max_noise_share", SensitivityRules{}.max_noise_share},
                               {"max_interval_width", SensitivityRules{}.max_interval_width},
                               {"index_range", {SensitivityRules{}.lowest_index, SensitivityRules{}.highest_index}},
                               {"unreliable_rows", tally.unreliable},
                               {"rows", tally.rows}};
  return run;
}

SensitivityRun run_sensitivity(const SensitivityOptions& o, const JobControl& control) {
  if (o.resume && o.out.empty())
    throw PartError("--resume needs --out: the journal of finished points lives beside it");
  shard_option(o.shard, o.out);
  if (!o.out.empty())
    check_writable(o.out);
  const Problem p = make_problem(o);
  SensitivityRun run = compute_sensitivity(o, p, control);
  if (!run.worker && !o.out.empty()) {
    if (!run.part) // a shard's part file is written already
      write_file_atomically(o.out, sensitivity_output(run, o.out_json));
    std::filesystem::remove(o.out + ".journal");
  }
  return run;
}

std::string sensitivity_output(const SensitivityRun& run, bool as_json) {
  return as_json ? run.report.dump(2) + "\n" : run.table.csv();
}

SensitivityRun merge_sensitivity_parts(const std::vector<Part>& parts, bool& out_json) {
  const nlohmann::json& request = parts.at(0).header.identity.at("request");
  const SensitivityOptions o = options_of_request(request);
  for (const std::string* file : {&o.scenario_file, &o.posterior})
    if (!file->empty() && !std::filesystem::exists(*file))
      throw PartError(parts.front().source + ": the analysis reads " + *file + " (the path sensitivity --shard was "
                      "given), which is not there from this directory; run hrcsim merge where the shards ran");
  out_json = o.out_json;
  return compute_sensitivity(o, make_problem(o), {}, &parts);
}

} // namespace hrcsim::lab
