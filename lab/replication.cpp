#include "lab/replication.hpp"

#include "common/parallel.hpp"
#include "sim/error.hpp"
#include "stats/descriptive.hpp"
#include "stats/repeated_measures.hpp"

#include <algorithm>
#include <cmath>

namespace hrcsim::lab {

const std::vector<std::string>& paper_measures() {
  static const std::vector<std::string> names = {"assembly_time", "total_idle"};
  return names;
}

const std::vector<std::string>& fluency_measures() {
  static const std::vector<std::string> names = {"h_idle", "r_idle", "c_act", "f_del"};
  return names;
}

void check_replicable(const Scenario& s) {
  for (Model m : {Model::timing, Model::sensor, Model::adaptive})
    if (!uses_model(s, m))
      throw ScenarioError(s.source + ": study.models: replicate compares the paper's three models, "
                          "so it needs timing, sensor and adaptive; " + std::string(to_string(m)) +
                          " is missing (sweep and run take any subset)");
  if (s.study.subjects < 2)
    throw ScenarioError(s.source + ": study.subjects: replicate needs at least 2 subjects (the "
                        "ANOVA estimates variance between them), got " +
                        std::to_string(s.study.subjects));
}

ReplicationOutcome replicate_once(StudyRunner& runner, const Scenario& scenario,
                                  const PaperTargets& targets, const std::vector<ClaimRow>& rows,
                                  std::uint64_t replication, const StudyRunner::Sink* also,
                                  bool with_fluency, ClaimJudge judge) {
  ReplicationOutcome out;
  out.rows = run_replication(runner, scenario, replication, also);
  stats::AnalysisOptions options;
  options.design = stats::DesignChoice::paper; // the paper's analysis, as it ran it
  options.alpha = targets.alpha;
  std::vector<std::string> measures = paper_measures();
  if (with_fluency)
    measures.insert(measures.end(), fluency_measures().begin(), fluency_measures().end());
  for (const auto& measure : measures) {
    const stats::LongTable table = to_long_table(out.rows, measure, scenario.study.models, scenario.source);
    stats::MeasureAnalysis& analysis = out.analyses.emplace(measure, stats::analyze_measure(table, options)).first->second;
    if (judge == ClaimJudge::rm && std::find(paper_measures().begin(), paper_measures().end(), measure) !=
                                       paper_measures().end())
      analysis.within = stats::within_subject_analysis(table, targets.alpha, stats::SphericityCorrection::automatic);
  }
  double sum = 0;
  for (const auto& r : out.rows)
    sum += r.assembly_time;
  out.mean_total_time_s = sum / static_cast<double>(out.rows.size());
  out.checks = check_claims(targets, rows, out.analyses, out.mean_total_time_s, judge);
  return out;
}

std::vector<std::vector<ClaimCheck>> seed_checks(const Scenario& scenario,
                                                 const PaperTargets& targets,
                                                 const std::vector<ClaimRow>& rows,
                                                 const std::vector<std::size_t>& replications,
                                                 int threads) {
  std::vector<std::vector<ClaimCheck>> checks(replications.size());
  // Results land at their replication's index, so completion order never matters.
  parallel_for(replications.size(), threads, [&](std::size_t i) {
    StudyRunner runner(scenario);
    checks[i] = replicate_once(runner, scenario, targets, rows, replications[i]).checks;
    return true;
  });
  return checks;
}

std::vector<ClaimSummary> summarize_seeds(const std::vector<std::vector<ClaimCheck>>& checks) {
  const std::size_t claims = checks.empty() ? 0 : checks.front().size();
  const auto seeds = static_cast<double>(checks.size());
  std::vector<ClaimSummary> summary(claims);
  for (std::size_t i = 0; i < claims; ++i) {
    std::vector<double> values;
    double reproduced = 0, sum = 0;
    for (const auto& c : checks) {
      values.push_back(c[i].simulated);
      sum += c[i].simulated;
      reproduced += c[i].reproduced ? 1 : 0;
    }
    std::sort(values.begin(), values.end());
    ClaimSummary& s = summary[i];
    s.mean_simulated = sum / seeds;
    s.median_simulated = stats::sorted_quantile(values, 0.5);
    s.simulated_lo = stats::sorted_quantile(values, 0.025);
    s.simulated_hi = stats::sorted_quantile(values, 0.975);
    s.fraction_reproduced = reproduced / seeds;
    std::tie(s.fraction_lo, s.fraction_hi) = stats::wilson_interval(reproduced, seeds);
  }
  return summary;
}

std::vector<ClaimSummary> replicate_seeds(const Scenario& scenario, const PaperTargets& targets,
                                          const std::vector<ClaimRow>& rows, int seeds,
                                          int threads) {
  std::vector<std::size_t> all(static_cast<std::size_t>(seeds));
  for (std::size_t r = 0; r < all.size(); ++r)
    all[r] = r;
  return summarize_seeds(seed_checks(scenario, targets, rows, all, threads));
}

std::map<std::string, double> paper_design_df(const PaperTargets& targets, int subjects,
                                              int models) {
  std::map<std::string, double> df;
  for (const auto& d : targets.differences)
    df[d.measure] = static_cast<double>(subjects * models - models); // one-way
  for (const auto& b : targets.blocks)
    if (b.significant)
      df[b.measure] = static_cast<double>((models - 1) * (subjects - 1));
  return df;
}

} // namespace hrcsim::lab
