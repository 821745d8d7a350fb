// The analysis of a measure as a compact SPSS/R-style text report, shared by `analyze` and
// `replicate` (its JSON shape is jobs/analysis_json.hpp).
#pragma once

#include "stats/analysis.hpp"
#include "stats/factorial_analysis.hpp"

#include <ostream>

namespace hrcsim::app {

/// Descriptives, the ANOVA table(s), the design decision, the Tukey table and the percent
/// differences between group means; then, where the analysis has them, the repeated-measures
/// ANOVA with its sphericity decision, Friedman and pairwise tests (within subjects) or Welch,
/// Levene, Games-Howell and Kruskal-Wallis (between), and the residual normality check, each with
/// a one-line plain reading at `alpha`.
void print_report(std::ostream& out, const stats::MeasureAnalysis& analysis,
                  const std::string& treatment_name, double alpha);

/// A declared factorial design, laid out as JASP does: descriptives per cell, the ANOVA with
/// None / Greenhouse-Geisser / Huynh-Feldt rows per within effect, Mauchly's test, the test read
/// per effect and why, Levene per within cell, Shapiro-Wilk, marginal means and Holm pairs of each
/// significant effect, simple effects of each significant interaction, the two-group tests.
void print_factorial_report(std::ostream& out, const stats::FactorialAnalysis& analysis, double alpha);

} // namespace hrcsim::app
