// What one replicated study says, as numbers a sweep or a sensitivity analysis aggregates: each
// (model, measure) mean, and for each Tukey comparison of the paper's measures its percent
// difference (mean_a - mean_b) / mean_b and whether it was significant.
#pragma once

#include "lab/experiment.hpp"
#include "lab/model_names.hpp"

#include <string>
#include <vector>

namespace hrcsim::lab {

/// One Tukey comparison: model a against model b on a measure.
struct StudyComparison {
  std::string measure, a, b;
};

/// Every pair of `models` (later against earlier, as the Tukey table orders them) on each of the
/// paper's measures; none for a single model.
std::vector<StudyComparison> study_comparisons(const std::vector<Model>& models);

struct StudySummary {
  std::vector<double> model_means; ///< [model slot * measure_names().size() + measure]
  std::vector<double> percent;     ///< per comparison
  std::vector<char> significant;   ///< per comparison: q > q_crit at alpha
};

/// The summary of one study's rounds (`source` names the scenario in analysis errors).
StudySummary summarize_study(const std::vector<RoundRow>& rows, const std::vector<Model>& models,
                             const std::vector<StudyComparison>& comparisons, const std::string& source,
                             double alpha);

} // namespace hrcsim::lab
