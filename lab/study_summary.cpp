#include "lab/study_summary.hpp"

#include "lab/paper_claims.hpp"
#include "lab/replication.hpp"
#include "stats/analysis.hpp"

#include <algorithm>

namespace hrcsim::lab {

std::vector<StudyComparison> study_comparisons(const std::vector<Model>& models) {
  std::vector<StudyComparison> comparisons;
  for (const auto& measure : paper_measures())
    for (std::size_t i = 0; i < models.size(); ++i)
      for (std::size_t j = i + 1; j < models.size(); ++j)
        comparisons.push_back({measure, std::string(to_string(models[j])), std::string(to_string(models[i]))});
  return comparisons;
}

StudySummary summarize_study(const std::vector<RoundRow>& rows, const std::vector<Model>& models,
                             const std::vector<StudyComparison>& comparisons, const std::string& source,
                             double alpha) {
  const auto& measures = measure_names();
  StudySummary u;
  std::vector<double> sums(models.size() * measures.size(), 0.0), counts(models.size(), 0.0);
  for (const auto& r : rows) {
    const auto slot = static_cast<std::size_t>(std::find(models.begin(), models.end(), r.model) - models.begin());
    counts[slot] += 1;
    for (std::size_t m = 0; m < measures.size(); ++m)
      sums[slot * measures.size() + m] += measure_value(r, measures[m]);
  }
  u.model_means.resize(sums.size());
  for (std::size_t i = 0; i < sums.size(); ++i)
    u.model_means[i] = sums[i] / counts[i / measures.size()];
  stats::AnalysisOptions options;
  options.design = stats::DesignChoice::paper; // the paper's analysis, as it ran it
  options.alpha = alpha;
  options.conf_level = 1 - alpha; // then q > q_crit is exactly p_adj < alpha
  options.tukey_p_values = false;
  options.full_report = false;
  // A single model has nothing to compare (and no ANOVA to fit).
  for (const auto& measure : comparisons.empty() ? std::vector<std::string>{} : paper_measures()) {
    const auto a = stats::analyze_measure(to_long_table(rows, measure, models, source), options);
    for (const auto& c : comparisons) {
      if (c.measure != measure)
        continue;
      for (const auto& pair : a.tukey.pairs)
        if (pair.a == c.a && pair.b == c.b) {
          u.percent.push_back(percent_difference(a, c.a, c.b));
          u.significant.push_back(pair.q > a.tukey.q_crit ? 1 : 0);
        }
    }
  }
  return u;
}

} // namespace hrcsim::lab
