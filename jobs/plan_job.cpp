#include "jobs/plan_job.hpp"

#include "common/atomic_file.hpp"
#include "common/format.hpp"
#include "common/hash.hpp"
#include "common/numbers.hpp"
#include "common/text_file.hpp"
#include "lab/cluster.hpp"
#include "jobs/farm.hpp"
#include "lab/json_number.hpp"
#include "lab/limits.hpp"
#include "lab/particles.hpp"
#include "jobs/replicate_job.hpp"
#include "lab/replication.hpp"
#include "lab/streams.hpp"
#include "lab/sweep.hpp"
#include "sim/random.hpp"
#include "stats/descriptive.hpp"
#include "stats/paired_tests.hpp"

#include <boost/math/distributions/students_t.hpp>
#include <boost/random/normal_distribution.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>
#include <sstream>

namespace hrcsim::lab {

namespace {

// The paired-t check's draws: a side round apart from every study stream (lab/streams.hpp).
constexpr std::uint64_t paired_t_round = streams::paired_t_round;

std::vector<int> subject_counts(const std::string& spec) {
  if (spec.empty())
    throw OptionError("--subjects: expected the numbers of subjects, from:to:step or a,b,c (e.g. 20:200:20)");
  const SweepAxis axis = parse_axis("study.subjects=" + spec);
  std::vector<int> out;
  for (const auto& v : axis.values) {
    const double x = v.is_number() ? v.get<double>() : nan;
    if (!(x >= 2) || x > 1000000 || x != std::floor(x))
      throw OptionError("--subjects " + spec + ": expected whole numbers of subjects in [2, 1000000], got " +
                        (v.is_string() ? v.get<std::string>() : v.dump()));
    out.push_back(static_cast<int>(x));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// Per study, per claim: reproduced or not.
using Outcomes = std::vector<std::vector<bool>>;
// Per study, per claim: the half-width of its percentage's 95 % interval in pp (NaN: no percentage).
using HalfWidths = std::vector<std::vector<double>>;

// The half-width, in percentage points, of Tukey's simultaneous 95 % interval for the difference
// of a percent claim, over the reference model's mean: what a study of this size would report
// as the precision of that percentage (the reference mean's own noise left out). NaN for a claim
// without a percentage.
// Under ClaimJudge::rm the interval is the paired t test's (95 %, unadjusted, as the Holm pairs
// are reported with it).
double percent_half_width(const ReplicationOutcome& outcome, const PaperTargets& targets, const ClaimRow& row,
                          ClaimJudge judge) {
  if (row.kind != ClaimRow::Kind::percent)
    return nan;
  const DifferenceClaim& d = targets.differences[row.source];
  const stats::MeasureAnalysis& a = outcome.analyses.at(d.measure);
  double reference = nan;
  for (const auto& g : a.groups)
    if (g.level == d.b)
      reference = g.mean;
  if (judge == ClaimJudge::rm) {
    for (const auto& p : a.within->pairwise)
      if ((p.a == d.a && p.b == d.b) || (p.a == d.b && p.b == d.a)) {
        if (p.t.t == 0 || !std::isfinite(p.t.t))
          return nan;
        const double se = std::abs(p.t.mean_diff / p.t.t);
        return boost::math::quantile(boost::math::students_t(p.t.df), 0.975) * se / std::abs(reference) * 100;
      }
    return nan;
  }
  for (const auto& p : a.tukey.pairs)
    if ((p.a == d.a && p.b == d.b) || (p.a == d.b && p.b == d.a))
      return (p.upr - p.lwr) / 2 / std::abs(reference) * 100;
  return nan;
}

std::vector<bool> paired_t_study(const PlanOptions& o, int n, std::uint64_t study) {
  // Study r draws its differences from one stream, so the first n of a larger study are the
  // smaller study's (common random numbers across n).
  sim::Rng rng = sim::make_stream(o.seed, study, 0, paired_t_round);
  boost::random::normal_distribution<double> normal(o.effect, o.sd);
  double sum = 0, sum2 = 0;
  std::vector<double> x(static_cast<std::size_t>(n));
  for (auto& v : x) {
    v = normal(rng);
    sum += v;
  }
  const double mean = sum / n;
  for (double v : x)
    sum2 += (v - mean) * (v - mean);
  const double se = std::sqrt(sum2 / (n - 1) / n);
  const double t = mean / se;
  const double p = stats::t_two_sided_p(t, n - 1);
  return {p < o.alpha};
}

} // namespace

double first_crossing(const std::vector<int>& subjects, const std::vector<double>& p, double target) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p[i] >= target) {
      if (i == 0)
        return subjects[0];
      const double f = (target - p[i - 1]) / (p[i] - p[i - 1]);
      return subjects[i - 1] + f * (subjects[i] - subjects[i - 1]);
    }
  }
  return nan;
}

namespace {

// What a plan's outcome depends on beyond its studies' texts: the identity of its journal and
// part files, from which the table is summarised (so a merged plan is the unsharded one).
struct PlanDesign {
  std::vector<int> counts;
  std::vector<std::string> claims;
  std::vector<bool> satisfiable; // per claim, the audit's word
  std::vector<std::string> not_judged;
  std::string mode, analysis;
  int reps = 0;
  std::uint64_t seed = 0;
  nlohmann::json posterior; // its provenance; null in power mode

  nlohmann::json to_json() const {
    return {{"counts", counts}, {"claims", claims}, {"satisfiable", satisfiable}, {"not_judged", not_judged},
            {"mode", mode},     {"analysis", analysis}, {"reps", reps},           {"seed", seed},
            {"posterior", posterior}};
  }
  static PlanDesign from_json(const nlohmann::json& j) {
    PlanDesign d;
    d.counts = j.at("counts").get<std::vector<int>>();
    d.claims = j.at("claims").get<std::vector<std::string>>();
    d.satisfiable = j.at("satisfiable").get<std::vector<bool>>();
    d.not_judged = j.at("not_judged").get<std::vector<std::string>>();
    d.mode = j.at("mode").get<std::string>();
    d.analysis = j.at("analysis").get<std::string>();
    d.reps = j.at("reps").get<int>();
    d.seed = j.at("seed").get<std::uint64_t>();
    d.posterior = j.at("posterior");
    return d;
  }
};

// Study r's text: per number of subjects, one line "<0/1 per claim> <half-widths, exact>".
std::string study_text(const Outcomes& reproduced, const HalfWidths& widths) {
  std::string text;
  for (std::size_t k = 0; k < reproduced.size(); ++k) {
    for (bool b : reproduced[k])
      text += b ? '1' : '0';
    text += ' ' + exact_numbers_text(widths[k]) + '\n';
  }
  return text;
}

void read_study_text(const std::string& text, std::size_t claims, std::size_t counts, std::size_t study,
                     std::vector<Outcomes>& reproduced, std::vector<HalfWidths>& widths) {
  std::istringstream in(text);
  for (std::size_t k = 0; k < counts; ++k) {
    std::string line;
    if (!std::getline(in, line) || line.size() < claims + 1 || line[claims] != ' ')
      throw PartError("plan study " + std::to_string(study) + ": malformed result text");
    std::vector<bool> bits;
    for (std::size_t c = 0; c < claims; ++c)
      bits.push_back(line[c] == '1');
    reproduced[k][study] = std::move(bits);
    widths[k][study] = parse_exact_numbers(line.substr(claims + 1), claims);
  }
}

// The claims file's bytes, hashed: a journal of a run against other targets is not continued.
std::string targets_hash(const std::string& targets_file) {
  std::string problem;
  const auto text =
      read_text_file(targets_file.empty() ? shipped_file("data/paper_targets.json") : targets_file, "targets file", problem);
  return fnv1a_hex(text ? *text : problem);
}

// The joint rows: every claim, and (when the audit finds some that cannot hold together) every
// satisfiable claim, whose probability is the one a design can raise.
struct JointRows {
  std::vector<std::string> names;
  std::vector<std::vector<bool>> masks; ///< the claims each joint row needs
};

JointRows joint_rows(const PlanDesign& d) {
  JointRows joint;
  if (d.claims.size() > 1) {
    joint.names.push_back("all claims");
    joint.masks.push_back(std::vector<bool>(d.claims.size(), true));
    if (std::find(d.satisfiable.begin(), d.satisfiable.end(), false) != d.satisfiable.end()) {
      joint.names.push_back("all satisfiable claims");
      joint.masks.push_back(d.satisfiable);
    }
  }
  return joint;
}

// The plan's rows as they are added: into the run, the CSV and the JSON, and per curve (each
// claim, then each joint row) over the numbers of subjects, the estimate and its Wilson bounds
// for the crossings.
class PlanRows {
public:
  PlanRows(const PlanDesign& d, PlanRun& run, std::size_t curves)
      : d_(d), run_(run), curves_(curves), lows_(curves), highs_(curves) {
    csv_ << "subjects,claim,probability,low,high,reps,mode,ci_half_width_pp\n";
  }

  void add(int n, std::size_t curve, const std::string& claim, double hits, double half_width) {
    PlanRow row{n, claim, hits / d_.reps, 0, 0, d_.reps, half_width};
    std::tie(row.low, row.high) = stats::wilson_interval(hits, d_.reps);
    run_.rows.push_back(row);
    curves_[curve].push_back(row.probability);
    lows_[curve].push_back(row.low);
    highs_[curve].push_back(row.high);
    const std::string quoted = claim.find_first_of(",\"") == std::string::npos
                                   ? claim
                                   : "\"" + claim + "\""; // claims hold no quote; a comma is quoted
    csv_ << n << ',' << quoted << ',' << format_number(row.probability) << ',' << format_number(row.low) << ','
         << format_number(row.high) << ',' << d_.reps << ',' << run_.mode << ','
         << (std::isnan(half_width) ? std::string() : format_number(half_width)) << '\n';
    rows_.push_back({{"subjects", n}, {"claim", claim}, {"probability", row.probability}, {"low", row.low},
                     {"high", row.high}, {"reps", d_.reps}, {"mode", run_.mode},
                     {"ci_half_width_pp", json_number(half_width)}});
  }

  /// For 0.8 and 0.9: the crossing of the estimate, and of its Wilson bounds (where the upper
  /// bound crosses is the fewest subjects the data allow, where the lower bound crosses the most).
  nlohmann::json add_targets(std::size_t curve, const std::string& claim) {
    nlohmann::json n_for = nlohmann::json::array();
    for (double target : {0.8, 0.9}) {
      PlanTarget t{claim, target, first_crossing(d_.counts, curves_[curve], target),
                   first_crossing(d_.counts, highs_[curve], target), first_crossing(d_.counts, lows_[curve], target),
                   curves_[curve].front() >= target};
      run_.n_for.push_back(t);
      n_for.push_back({{"claim", claim}, {"target", target}, {"subjects", json_number(t.subjects)},
                       {"low", json_number(t.low)}, {"high", json_number(t.high)}, {"at_smallest", t.at_smallest}});
    }
    return n_for;
  }

  std::string csv() const { return csv_.str(); }
  const nlohmann::json& json_rows() const { return rows_; }

private:
  const PlanDesign& d_;
  PlanRun& run_;
  std::ostringstream csv_;
  nlohmann::json rows_ = nlohmann::json::array();
  std::vector<std::vector<double>> curves_, lows_, highs_;
};

PlanRun summarize_plan(const PlanDesign& d, const std::vector<std::string>& texts) {
  const std::size_t reps = static_cast<std::size_t>(d.reps);
  if (texts.size() != reps)
    throw PartError("plan: " + std::to_string(texts.size()) + " studies, expected " + std::to_string(reps));
  // outcomes[k][r]: the claims of study r at counts[k].
  std::vector<Outcomes> outcomes(d.counts.size(), Outcomes(reps));
  std::vector<HalfWidths> half_widths(d.counts.size(), HalfWidths(reps));
  for (std::size_t r = 0; r < reps; ++r)
    read_study_text(texts[r], d.claims.size(), d.counts.size(), r, outcomes, half_widths);
  PlanRun run;
  run.mode = d.mode;
  run.analysis = d.analysis;
  run.not_judged = d.not_judged;
  run.posterior = d.posterior;
  run.seed = d.seed;
  const auto& claims = d.claims;
  const JointRows joint = joint_rows(d);
  PlanRows table(d, run, claims.size() + joint.names.size());
  for (std::size_t k = 0; k < d.counts.size(); ++k) {
    for (std::size_t c = 0; c < claims.size(); ++c) {
      double hits = 0;
      for (const auto& study : outcomes[k])
        hits += study[c] ? 1 : 0;
      // The expected half-width: its mean over the studies (NaN for a claim without a percentage).
      double width_sum = 0;
      for (const auto& study : half_widths[k])
        width_sum += study[c];
      table.add(d.counts[k], c, claims[c], hits, width_sum / d.reps);
    }
    for (std::size_t j = 0; j < joint.names.size(); ++j) {
      double all = 0;
      for (const auto& study : outcomes[k]) {
        bool every = true;
        for (std::size_t c = 0; c < claims.size(); ++c)
          every = every && (!joint.masks[j][c] || study[c]);
        all += every ? 1 : 0;
      }
      table.add(d.counts[k], claims.size() + j, joint.names[j], all, nan);
    }
  }
  nlohmann::json n_for = nlohmann::json::array();
  for (std::size_t c = 0; c < claims.size() + joint.names.size(); ++c)
    for (auto& t : table.add_targets(c, c < claims.size() ? claims[c] : joint.names[c - claims.size()]))
      n_for.push_back(std::move(t));
  run.csv = table.csv();
  run.report = {{"rows", table.json_rows()},
                {"n_for", n_for},
                {"mode", run.mode},
                {"analysis", run.analysis},
                {"not_judged", run.not_judged},
                {"seed", d.seed},
                {"posterior", run.posterior},
                {"hrcsim", provenance()}};
  return run;
}

// --function paired-t: study r's outcome at every number of subjects, from the closed-form test.
std::function<std::string(std::size_t)> paired_t_studies(PlanOptions& o, PlanDesign& design, nlohmann::json& inputs) {
  check_choice(limits::plan_function, o.function);
  if (!o.posterior.empty())
    throw OptionError("--function paired-t has no unknowns to draw: leave out --posterior");
  if (!(o.sd > 0) || !std::isfinite(o.sd) || !std::isfinite(o.effect))
    throw OptionError("--sd: expected a positive number, --effect a finite one");
  if (!(o.alpha > 0 && o.alpha < 1))
    throw OptionError("--alpha: expected a number strictly between 0 and 1, got " + format_number(o.alpha));
  if (!o.seed_given)
    o.seed = 1;
  design.mode = "power";
  design.claims = {"paired t significant"};
  design.satisfiable = {true};
  inputs = {{"function", o.function}, {"effect", o.effect}, {"sd", o.sd}, {"alpha", o.alpha}};
  return [&o, counts = design.counts](std::size_t r) {
    Outcomes reproduced;
    HalfWidths widths;
    for (int n : counts) {
      reproduced.push_back(paired_t_study(o, n, r));
      widths.push_back({nan});
    }
    return study_text(reproduced, widths);
  };
}

// Simulated studies of the scenario: study r is replication r of the seed at every number of
// subjects (so its first subjects are the same people), with draw r of the posterior beneath the
// --set values that hold; its text holds each judged claim's outcome and half-width.
class SimulatedStudies {
public:
  SimulatedStudies(PlanOptions& o, PlanDesign& design, nlohmann::json& inputs) : o_(o), counts_(design.counts) {
    judge_ = o.analysis == "rm" ? ClaimJudge::rm : ClaimJudge::paper;
    const std::string file = scenario_file_or_shipped(o.scenario_file);
    base_ = sim::load_scenario(file, o.overrides, default_scenario_base());
    o.seed = o.seed_given ? o.seed : default_seed_study_seed(base_);
    overrides_ = o.overrides;
    overrides_.push_back("study.seed=" + std::to_string(o.seed));
    base_ = sim::load_scenario(file, overrides_, default_scenario_base());
    setup_ = std::make_shared<ReplicationSetup>(prepare_replication(base_, o.targets_file));
    // The rows this analysis judges: all under the paper's; no block row under rm.
    for (std::size_t r = 0; r < setup_->rows.size(); ++r) {
      if (judge_ == ClaimJudge::rm && setup_->rows[r].kind == ClaimRow::Kind::block) {
        design.not_judged.push_back(setup_->rows[r].claim);
        continue;
      }
      judged_.push_back(r);
      design.claims.push_back(setup_->rows[r].claim);
      design.satisfiable.push_back(setup_->audit.satisfiable[r]);
    }
    const AnswerPosterior drawn =
        answer_posterior(o.posterior, o.point, o.scenario_file, base_, o.overrides, o.allow_unconverged);
    particles_ = drawn.particles;
    held_ = drawn.held_overrides;
    if (particles_) {
      design.posterior = particles_->provenance.to_json(static_cast<std::size_t>(o.reps));
      design.posterior["held_at_set_value"] = held_;
      design.posterior["common_draws"] = "study r at every number of subjects uses draw r";
    }
    design.mode = particles_ ? "assurance" : "power";
    document_ = sim::overridable_document(base_);
    inputs = {{"scenario_hash", fnv1a_hex(base_.resolved.dump())},
              {"targets_hash", targets_hash(o.targets_file)},
              {"held", held_},
              {"streams", "study r: replication r of the seed"}};
  }

  std::string operator()(std::size_t r) const {
    Outcomes reproduced;
    HalfWidths widths;
    for (int n : counts_) {
      std::vector<std::string> layers = overrides_;
      if (particles_)
        for (auto& d : draw_overrides(*particles_, o_.seed, r))
          layers.push_back(std::move(d));
      layers.insert(layers.end(), held_.begin(), held_.end());
      layers.push_back("study.subjects=" + std::to_string(n));
      const Scenario s = sim::scenario_from_json(document_, base_.source, layers, "");
      StudyRunner runner(s);
      const ReplicationOutcome outcome =
          replicate_once(runner, s, setup_->targets, setup_->rows, r, nullptr, false, judge_);
      std::vector<bool> claim_reproduced;
      std::vector<double> claim_widths;
      for (std::size_t c : judged_) {
        claim_reproduced.push_back(outcome.checks[c].reproduced);
        claim_widths.push_back(percent_half_width(outcome, setup_->targets, setup_->rows[c], judge_));
      }
      reproduced.push_back(std::move(claim_reproduced));
      widths.push_back(std::move(claim_widths));
    }
    return study_text(reproduced, widths);
  }

private:
  const PlanOptions& o_;
  std::vector<int> counts_;
  ClaimJudge judge_ = ClaimJudge::paper;
  Scenario base_;
  std::vector<std::string> overrides_, held_;
  std::shared_ptr<const ReplicationSetup> setup_;
  std::vector<std::size_t> judged_;
  std::shared_ptr<const ParticleSet> particles_;
  nlohmann::json document_;
};

} // namespace

PlanRun run_plan(const PlanOptions& o_in, const JobControl& control) {
  PlanOptions o = o_in;
  check_count(limits::study_reps, o.reps);
  check_choice(limits::plan_analysis, o.analysis);
  if (o.analysis != "paper" && !o.function.empty())
    throw OptionError("--analysis " + o.analysis + " judges simulated studies; --function paired-t has its own test");
  const Shard shard = shard_option(o.shard, o.out);
  if (o.resume && o.out.empty())
    throw PartError("--resume needs --out: the journal of finished studies lives beside it");
  if (!o.out.empty())
    check_writable(o.out);
  PlanDesign design;
  design.counts = subject_counts(o.subjects);
  design.analysis = o.analysis;
  design.reps = o.reps;
  // Everything else a study's text depends on, for the identity of journals and parts.
  nlohmann::json inputs;
  const std::function<std::string(std::size_t)> study =
      o.function.empty() ? std::function<std::string(std::size_t)>(SimulatedStudies(o, design, inputs))
                         : paired_t_studies(o, design, inputs);
  design.seed = o.seed;

  FarmOptions farm;
  farm.identity = {{"command", "plan"}, {"plan", design.to_json()}, {"inputs", inputs}};
  farm.tasks = static_cast<std::size_t>(o.reps);
  farm.shard = shard;
  farm.journal = o.out.empty() ? "" : o.out + ".journal";
  farm.resume = o.resume;
  farm.threads = thread_count(o.threads);
  const FarmRun done = run_farm(farm, study, control);
  if (done.worker) {
    PlanRun worker;
    worker.worker = true;
    return worker;
  }
  if (!done.complete)
    throw interrupted_run(done.texts.size(), done.wanted, "studies", farm.journal, o.out);
  PlanRun run;
  if (!o.shard.empty()) {
    write_part_file(o.out, done.header, done.texts);
    run.part = true;
  } else {
    std::vector<std::string> texts;
    for (const auto& [r, text] : done.texts)
      texts.push_back(text);
    run = summarize_plan(design, texts);
    if (!o.out.empty())
      write_file_atomically(o.out, run.csv);
  }
  if (!farm.journal.empty())
    std::filesystem::remove(farm.journal);
  run.studies_resumed = done.resumed;
  return run;
}

PlanRun merge_plan_parts(const std::vector<Part>& parts) {
  return summarize_plan(PlanDesign::from_json(parts.at(0).header.identity.at("plan")), join_parts(parts));
}

} // namespace hrcsim::lab
