#include "lab/validate_job.hpp"

#include "common/atomic_file.hpp"
#include "common/parallel.hpp"
#include "lab/calibrate_job.hpp"
#include "lab/calibration.hpp"
#include "lab/parts.hpp"
#include "lab/particles.hpp"
#include "lab/posterior_verdict.hpp"
#include "lab/replicate_job.hpp"
#include "stats/bounded_prior.hpp"
#include "stats/descriptive.hpp"

#include <boost/random/mersenne_twister.hpp>
#include <boost/random/uniform_01.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace hrcsim::lab {

namespace {

// Left-out figure t's predictive studies simulate replications 2^61 + 2^50 (t + 1) + i: apart
// from every seed study, ABC proposal, truth and replicate --posterior draw.
std::uint64_t predictive_replication(std::size_t target, std::size_t draw) {
  return (std::uint64_t{1} << 61) + (std::uint64_t{1} << 50) * (target + 1) + draw;
}

// Particle i of `run` with probability its weight, for draw `draw` of stream `key`.
std::size_t draw_particle(const AbcResult& r, std::uint64_t key, std::size_t draw) {
  boost::random::mt19937_64 rng(key * 1000003 + draw);
  const double u = boost::random::uniform_01<double>()(rng);
  double cumulative = 0;
  for (std::size_t i = 0; i < r.weights.size(); ++i) {
    cumulative += r.weights[i];
    if (u < cumulative)
      return i;
  }
  return r.weights.size() - 1;
}

// A posterior run as the particle set replicate --posterior draws from.
ParticleSet particles_of(const PosteriorRun& run) {
  ParticleSet set;
  set.source = "(the posterior given every figure, in memory)";
  for (const auto& p : run.parameters) {
    set.paths.push_back(p.name);
    set.integer.push_back(p.integer);
  }
  set.values = run.result.particles;
  set.weights = run.result.weights;
  const PosteriorVerdict v = judge_posterior(run.result);
  set.provenance = {set.source, "", set.weights.size(), v.ess, v.final_tolerance, v.converged, v.reasons,
                    "posterior.json"};
  return set;
}

nlohmann::json verdict_json(const PosteriorRun& run) {
  const PosteriorVerdict v = judge_posterior(run.result);
  return {{"converged", v.converged}, {"reasons", v.reasons}, {"ess", v.ess},
          {"final_tolerance", v.final_tolerance}, {"simulations", v.simulations}};
}

// Everything loo.json's numbers depend on. The scenario's values of the free paths are left out:
// every simulation draws them (from the prior or a particle), so a refitted default point does
// not invalidate the finished stages.
nlohmann::json validation_fingerprint(const CalibrationProblem& full, const ValidateOptions& o) {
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
  const AbcOptions& abc = o.posterior.abc;
  nlohmann::json abc_options = {abc.particles, static_cast<int>(abc.kernel), abc.min_acceptance,
                                abc.max_simulations, abc.max_generations, abc.quantile, abc.seed};
  // Only when set, so that the journals of runs without them keep their fingerprint.
  if (abc.recycle)
    abc_options.push_back("recycle");
  if (abc.kernel_scale != 1)
    abc_options.push_back({{"kernel_scale", abc.kernel_scale}});
  return {{"scenario", scenario},
          {"overrides", full.overrides},
          {"parameters", parameters},
          {"targets", targets},
          {"abc", abc_options},
          {"draws", o.draws}};
}

// The journal of finished stages: a first line with the fingerprint, then one line per stage
// {"stage": name, "result": ..., "hrcsim": provenance}. A last line cut off by a kill is dropped.
class StageJournal {
public:
  StageJournal(std::string path, nlohmann::json fingerprint, bool resume, const JobControl& control)
      : path_(std::move(path)), fingerprint_(std::move(fingerprint)) {
    if (path_.empty() || !std::filesystem::exists(path_))
      return;
    if (!resume) {
      if (control.warning)
        control.warning(path_ + ": discarding the journal of an earlier run (--resume would continue it)");
      return;
    }
    std::ifstream in(path_, std::ios::binary);
    std::string line;
    bool first = true;
    while (std::getline(in, line)) {
      const nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
      if (j.is_discarded())
        break; // the line a kill cut off, and anything after it
      if (first) {
        if (!j.contains("fingerprint") || j["fingerprint"] != fingerprint_)
          throw PartError(path_ + ": the journal belongs to a different validation (scenario, targets, priors "
                                  "or sampler options); remove it or run without --resume");
        first = false;
        continue;
      }
      if (j.contains("stage") && j.contains("result"))
        done_[j["stage"].get<std::string>()] = j;
    }
  }

  const nlohmann::json* finished(const std::string& stage) const {
    const auto it = done_.find(stage);
    return it == done_.end() ? nullptr : &it->second;
  }

  void record(const std::string& stage, const nlohmann::json& result) {
    if (path_.empty())
      return;
    if (!out_.is_open()) {
      // A fresh journal starts with its fingerprint and whatever a resumed one held.
      std::ostringstream s;
      s << nlohmann::json{{"fingerprint", fingerprint_}}.dump() << '\n';
      for (const auto& [name, line] : done_)
        s << line.dump() << '\n';
      write_file_atomically(path_, s.str());
      out_.open(path_, std::ios::binary | std::ios::app);
    }
    const nlohmann::json line = {{"stage", stage}, {"result", result}, {"hrcsim", provenance()}};
    out_ << line.dump() << '\n';
    out_.flush();
    done_[stage] = line;
  }

  /// The stages taken from an earlier run of another build: [{stage, hrcsim}]. A run resumed on
  /// the same build gives the bytes of an uninterrupted one, so those are not listed.
  nlohmann::json resumed() const { return resumed_; }
  void mark_resumed(const std::string& stage) {
    const nlohmann::json made_by = done_.at(stage).value("hrcsim", nlohmann::json());
    if (made_by != provenance())
      resumed_.push_back({{"stage", stage}, {"hrcsim", made_by}});
  }

  void remove() {
    out_.close();
    if (!path_.empty()) {
      std::error_code ec;
      std::filesystem::remove(path_, ec);
    }
  }

private:
  std::string path_;
  nlohmann::json fingerprint_;
  std::map<std::string, nlohmann::json> done_;
  std::ofstream out_;
  nlohmann::json resumed_ = nlohmann::json::array();
};

// DIR.journal beside the folder loo.json goes to (a trailing slash is no part of the name).
std::string journal_path_of(const std::string& out_dir) {
  if (out_dir.empty())
    return "";
  std::filesystem::path p(out_dir);
  if (!p.has_filename())
    p = p.parent_path();
  return p.string() + ".journal";
}

std::string interrupted_message(const std::string& journal) {
  return journal.empty() ? "validate: interrupted; nothing was written"
                         : "validate: interrupted; the finished stages are in " + journal + " (--resume continues)";
}

// One stage's posterior; an interruption says where the finished stages are.
PosteriorRun stage_posterior(const PosteriorOptions& options, const JobControl& control, const std::string& journal) {
  try {
    return run_posterior(options, control);
  } catch (const Interrupted&) {
    throw Interrupted(interrupted_message(journal));
  }
}

} // namespace

ValidateRun run_leave_one_out(const ValidateOptions& o, const JobControl& control,
                              const std::function<void(const std::string&)>& on_stage) {
  check_option_range("draws", o.draws, 10, 1000000);
  if (!o.out_dir.empty()) { // a new folder is made at the end, so an interrupted run leaves none
    std::error_code ec;
    const std::string journal = journal_path_of(o.out_dir); // the folder's name without a trailing slash
    check_writable(std::filesystem::is_directory(o.out_dir, ec) ? o.out_dir + "/loo.json"
                                                                : journal.substr(0, journal.size() - 8));
  }
  PosteriorOptions base = o.posterior;
  base.out_dir.clear();
  base.null_model.clear();
  // The targets, from a posterior problem built as the sampler builds it.
  std::string targets_path;
  const CalibrationProblem full =
      calibration_problem(base.scenario_file, base.overrides, base.targets_file, base.free, base.priors_file, targets_path);
  const std::size_t n = full.targets.size();
  if (n < 2)
    throw OptionError("validate --leave-one-out: " + targets_path + " has " + std::to_string(n) +
                      " calibration target(s); leaving one out needs at least 2");
  const Scenario scenario = sim::scenario_from_json(full.scenario, full.source, full.overrides, full.base_dir);
  const auto draws = static_cast<std::size_t>(o.draws);
  const int threads = thread_count(base.abc.threads);

  StageJournal journal(journal_path_of(o.out_dir), validation_fingerprint(full, o), o.resume, control);
  ValidateRun out;
  nlohmann::json rows = nlohmann::json::array();
  std::size_t inside = 0;
  bool all_converged = true;
  const auto count_row = [&](const nlohmann::json& row) {
    inside += row["inside_90"].get<bool>() ? 1 : 0;
    all_converged = all_converged && row["posterior"]["converged"].get<bool>();
    rows.push_back(row);
  };
  // " (K of STAGES)": a posterior per left-out figure, then the one given every figure.
  const std::size_t stages = o.statements ? n + 1 : n;
  const auto stage_of = [stages](std::size_t k) {
    return " (" + std::to_string(k) + " of " + std::to_string(stages) + ")";
  };
  for (std::size_t t = 0; t < n; ++t) {
    const std::string stage = "posterior without " + full.targets[t].name;
    const std::string of = stage_of(t + 1);
    if (const nlohmann::json* done = journal.finished(stage)) {
      if (on_stage)
        on_stage(stage + of + ": kept from the journal");
      journal.mark_resumed(stage);
      count_row(done->at("result"));
      continue;
    }
    if (on_stage)
      on_stage(stage + of);
    PosteriorOptions loo = base;
    loo.leave_out = {full.targets[t].name};
    const PosteriorRun run = stage_posterior(loo, control, journal_path_of(o.out_dir));
    if (run.worker) {
      out.worker = true;
      continue;
    }
    // The left-out figure in `draws` studies of the paper's size, the unknowns drawn from it.
    CalibrationProblem predict = full;
    predict.replications = 1;
    predict.threads = 1;
    std::vector<double> figure(draws);
    parallel_for(draws, threads, [&](std::size_t i) {
      const std::vector<double>& theta = run.result.particles[draw_particle(run.result, t + 1, i)];
      figure[i] = targets_per_replication(predict, theta, scenario.study.seed, 1, predictive_replication(t, i))
                      .front()[t];
      return true;
    });
    if (control.cancel && control.cancel->load())
      throw Interrupted(interrupted_message(journal_path_of(o.out_dir)));
    std::sort(figure.begin(), figure.end());
    const double q05 = stats::sorted_quantile(figure, 0.05), q50 = stats::sorted_quantile(figure, 0.5),
                 q95 = stats::sorted_quantile(figure, 0.95);
    const double paper = full.targets[t].value;
    const nlohmann::json row = {{"target", full.targets[t].name}, {"paper", paper}, {"q05", q05}, {"q50", q50},
                                {"q95", q95}, {"inside_90", paper >= q05 && paper <= q95},
                                {"posterior", verdict_json(run)}};
    journal.record(stage, row);
    count_row(row);
  }
  const std::string all_stage = "posterior given every figure";
  nlohmann::json statements = nlohmann::json::array();
  nlohmann::json all_verdict;
  if (o.statements) { // without them the left-out rows are the whole answer
    if (const nlohmann::json* done = journal.finished(all_stage)) {
      if (on_stage)
        on_stage(all_stage + stage_of(n + 1) + ": kept from the journal");
      journal.mark_resumed(all_stage);
      statements = done->at("result").at("statements");
      all_verdict = done->at("result").at("verdict");
    } else {
      if (on_stage)
        on_stage(all_stage + stage_of(n + 1));
      const PosteriorRun all = stage_posterior(base, control, journal_path_of(o.out_dir));
      if (all.worker || out.worker) {
        out.worker = true;
        return out;
      }
      // The statements that are no calibration target: every significance and block decision.
      const ReplicationSetup setup = prepare_replication(scenario, base.targets_file);
      const PosteriorPredictive predictive =
          posterior_predictive(scenario, setup, particles_of(all), o.draws, base.abc.threads);
      for (std::size_t r = 0; r < setup.rows.size(); ++r) {
        const ClaimRow& row = setup.rows[r];
        if (row.kind != ClaimRow::Kind::significance && row.kind != ClaimRow::Kind::block)
          continue;
        const auto& c = predictive.claims[r];
        statements.push_back({{"claim", row.claim},
                              {"paper", std::isnan(row.paper) ? nlohmann::json(row.paper_significant ? "sig" : "n.s.")
                                                              : nlohmann::json(row.paper)},
                              {"paper_significant", row.paper_significant},
                              {"satisfiable", static_cast<bool>(setup.audit.satisfiable[r])},
                              {"probability", c.fraction_reproduced},
                              {"probability_95", {c.fraction_lo, c.fraction_hi}}});
      }
      all_verdict = verdict_json(all);
      journal.record(all_stage, {{"statements", statements}, {"verdict", all_verdict}});
    }
  }
  if (out.worker)
    return out;
  if (o.statements)
    all_converged = all_converged && all_verdict["converged"].get<bool>();
  out.report = {{"hrcsim", provenance()},
                {"scenario_file", full.source},
                {"targets_file", targets_path},
                {"method", "for each calibration target, ABC-SMC given the other figures, then the left-out "
                           "figure in `draws` studies of the paper's size with the unknowns drawn from that "
                           "posterior; inside_90: the paper's figure within the predictive q05..q95"},
                {"targets", rows},
                {"coverage", {{"inside", inside}, {"of", n}, {"share", static_cast<double>(inside) / static_cast<double>(n)}}},
                {"statements", statements},
                {"posterior_given_all", all_verdict},
                {"all_converged", all_converged},
                {"draws", o.draws},
                {"particles", base.abc.particles},
                {"max_simulations", base.abc.max_simulations}};
  if (base.abc.recycle)
    out.report["recycle"] = true;
  if (base.abc.kernel_scale != 1)
    out.report["kernel_scale"] = base.abc.kernel_scale;
  if (!journal.resumed().empty())
    out.report["stages_from_other_builds"] = journal.resumed();
  if (!o.out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.out_dir, ec);
    write_file_atomically(o.out_dir + "/loo.json", out.report.dump(2) + "\n");
    journal.remove();
  }
  return out;
}

} // namespace hrcsim::lab
