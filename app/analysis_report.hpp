// The analysis of a measure as a compact SPSS/R-style text report, shared by `analyze` and
// `replicate` (its JSON shape is lab/analysis_json.hpp).
#pragma once

#include "stats/analysis.hpp"

#include <ostream>

namespace hrcsim::app {

/// Descriptives, the ANOVA table(s), the design decision, the Tukey table and the percent
/// differences between group means.
void print_report(std::ostream& out, const stats::MeasureAnalysis& analysis,
                  const std::string& treatment_name);

} // namespace hrcsim::app
