// The analysis of a measure as the JSON shape `hrcsim analyze --json` documents, and as a compact
// SPSS/R-style text report. Shared by `analyze` and `replicate`.
#pragma once

#include "stats/analysis.hpp"

#include <nlohmann/json.hpp>

#include <ostream>

namespace hrcsim::app {

/// {"design", "design_reason", "notes", "groups", "block_anova"?, "oneway_anova", "tukey",
///  "percent_differences"}; NaN values become null.
nlohmann::json to_json(const stats::MeasureAnalysis& analysis);

/// Descriptives, the ANOVA table(s), the design decision, the Tukey table and the percent
/// differences between group means.
void print_report(std::ostream& out, const stats::MeasureAnalysis& analysis,
                  const std::string& treatment_name);

} // namespace hrcsim::app
