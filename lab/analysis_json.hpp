// The analysis of a measure as the JSON shape `hrcsim analyze --json` documents: what the CLI
// prints, replicate's analysis.json holds, and Python's hrcsim.analyze returns.
#pragma once

#include "stats/analysis.hpp"

#include <nlohmann/json.hpp>

namespace hrcsim::lab {

/// {"design", "design_reason", "notes", "groups", "block_anova"?, "oneway_anova", "tukey",
///  "percent_differences"}; NaN and infinite values become null.
nlohmann::json to_json(const stats::MeasureAnalysis& analysis);

} // namespace hrcsim::lab
