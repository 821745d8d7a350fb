// The analysis of a measure as the JSON shape `hrcsim analyze --json` documents: what the CLI
// prints, replicate's analysis.json holds, and Python's hrcsim.analyze returns.
#pragma once

#include "stats/analysis.hpp"
#include "stats/factorial_analysis.hpp"

#include <nlohmann/json.hpp>

namespace hrcsim::lab {

/// {"design", "design_reason", "notes", "groups", "block_anova"?, "oneway_anova", "tukey",
///  "percent_differences"}; NaN and infinite values become null.
nlohmann::json to_json(const stats::MeasureAnalysis& analysis);

/// {"design": "factorial", "factors", "notes", "groups" (one per cell), "anova" (one per effect),
///  "emmeans" and "pairwise" (per significant effect), "simple_effects", "two_group"?,
///  "homogeneity", "residual_normality"?}: the schema README.md documents.
nlohmann::json to_json(const stats::FactorialAnalysis& analysis);

/// {"student", "welch", "mann_whitney", "cohens_d", "hedges_g"} of two independent groups.
nlohmann::json to_json(const stats::TwoGroupTests& tests);

} // namespace hrcsim::lab
