// Everything `analyze` reports for a measure of a declared factorial design, as a JASP or afex
// user expects it: descriptives per cell, the factorial ANOVA with its sphericity decisions,
// marginal means and Holm-adjusted pairs for each significant effect, simple effects (joint
// tests) for each significant interaction, the two-group tests when the design is two
// independent groups, Levene's test per within cell across the between groups, and Shapiro-Wilk
// on the model's residuals.
#pragma once

#include "stats/between_subjects.hpp"
#include "stats/factorial_anova.hpp"
#include "stats/factorial_data.hpp"
#include "stats/marginal_means.hpp"
#include "stats/shapiro_wilk.hpp"
#include "stats/two_groups.hpp"

#include <optional>
#include <string>
#include <vector>

namespace hrcsim::stats {

struct FactorialAnalysisOptions {
  double alpha = 0.05;
  double conf_level = 0.95;
  SphericityCorrection correction = SphericityCorrection::automatic;
};

/// One cell of the design: its levels (between factors, then within), n, mean, sd, SE and the
/// t interval of the mean at conf_level.
struct CellSummary {
  std::vector<std::string> levels;
  std::size_t n = 0;
  double mean = 0, sd = 0, se = 0, ci_low = 0, ci_high = 0;
};

/// Levene's test across the between cells, in one within cell (JASP's homogeneity table).
struct HomogeneityTest {
  std::string cell; ///< "phase=pre", or "" without within factors
  FTest levene_mean, levene_median;
};

struct FactorialAnalysis {
  std::string measure;
  std::vector<std::string> notes;
  std::vector<std::string> factors; ///< between factors, then within (afex's order)
  std::vector<CellSummary> cells;   ///< between cells (first factor slowest), within cells inside
  FactorialAnova anova;
  std::vector<MarginalMeans> follow_ups; ///< the effects whose reported p < alpha
  std::vector<JointTest> simple_effects; ///< by each factor of each significant interaction
  /// One between factor with two levels and no within factor: t, Welch, Mann-Whitney, d, g.
  std::optional<TwoGroupTests> two_group;
  std::vector<HomogeneityTest> homogeneity; ///< with between factors and >= 2 subjects per cell
  std::optional<ShapiroWilk> residual_normality; ///< of y - cell mean (the multivariate model)
  std::string residual_normality_note;
};

FactorialAnalysis analyze_factorial(const FactorialData& data, const FactorialAnalysisOptions& options);

} // namespace hrcsim::stats
