// Follow-ups of a factorial ANOVA as emmeans gives them on afex's multivariate model: estimated
// marginal means (cells averaged with equal weights), their Holm-adjusted pairwise comparisons,
// and joint tests of the other factors' terms at each level of one factor (simple effects).
// The model's estimates are the cell means, with covariance Sigma / n_g for the within cells of
// between cell g (Sigma the residual covariance) and error_df degrees of freedom.
#pragma once

#include "stats/factorial_anova.hpp"
#include "stats/factorial_data.hpp"

#include <string>
#include <vector>

namespace hrcsim::stats {

/// A factor of the design by its place: between factors first, then within (afex's name order).
struct FactorRef {
  bool within = false;
  std::size_t index = 0;
};

struct MarginalMean {
  std::vector<std::string> levels; ///< one per factor of the effect, in the effect's order
  double emmean = 0, se = 0, df = 0, lower = 0, upper = 0;
};

/// emmean(first) - emmean(second), as pairs(): "a - b", levels of several factors joined by ' '.
struct MarginalPair {
  std::string contrast;
  double estimate = 0, se = 0, df = 0, t = 0, p = 0, p_holm = 0;
  double lower = 0, upper = 0; ///< the unadjusted conf interval, as confint(pairs(em), adjust = "none")
  /// estimate / sqrt(the average of the two means' residual variances): a standardized
  /// difference on the scale of one observation, as JASP reports beside post hoc tests.
  double d = 0;
};

struct MarginalMeans {
  std::string effect;
  std::vector<MarginalMean> means;  ///< emmeans' grid order: the effect's first factor fastest
  std::vector<MarginalPair> pairs;  ///< every pair i < j of that order, Holm over the family
};

/// One joint test: `term` (factors other than `by`) at `by` = `level`.
struct JointTest {
  std::string by, level, term;
  double df1 = 0, df2 = 0, F = 0, p = 0;
};

/// The factors of an effect in afex's order.
std::vector<FactorRef> effect_factors(const FactorialEffect& effect);

MarginalMeans marginal_means(const FactorialData& data, const FactorialAnova& anova,
                             const FactorialEffect& effect, double conf);

/// joint_tests(fit, by = factor): every term of the other factors at each level of `by`.
std::vector<JointTest> joint_tests(const FactorialData& data, const FactorialAnova& anova,
                                   FactorRef by);

} // namespace hrcsim::stats
