// Tukey's honestly significant difference: all pairwise comparisons of treatment means on a
// fitted model's residual mean square, with the Tukey-Kramer standard error for unequal sizes.
#pragma once

#include "stats/descriptive.hpp"

#include <string>
#include <vector>

namespace hrcsim::stats {

struct TukeyPair {
  std::string a, b;   ///< the comparison is mean(a) - mean(b); a comes later in level order
  double diff = 0;
  double se = 0;      ///< sqrt(MSE / 2 (1/n_a + 1/n_b)), the studentizing scale
  double lwr = 0, upr = 0; ///< simultaneous interval diff -/+ q_crit se
  double q = 0;       ///< |diff| / se
  double p_adj = 0;   ///< P(Q > q) for k means and df
  double d = 0;       ///< diff / sqrt(MSE): Cohen's d on the model's residual sd (JASP's post hoc d)
};

struct TukeyResult {
  std::string design; ///< which model's residual was used ("block" or "oneway")
  double df = 0;
  double mse = 0;
  double conf_level = 0.95;
  double q_crit = 0;  ///< the studentized range quantile at conf_level
  std::vector<TukeyPair> pairs; ///< in R's TukeyHSD order: 2-1, 3-1, ..., 3-2, ...
};

/// Compares every pair of `groups` on residual mean square `mse` with `df` degrees of freedom.
/// q_crit and p_adj are exact to ~1e-12, unlike R's TukeyHSD, whose intervals carry qtukey's
/// ~1e-4 error; the differences, q and (where R's ptukey is accurate) p agree with R.
TukeyResult tukey_hsd(const std::vector<GroupSummary>& groups, double mse, double df,
                      double conf_level, const std::string& design, bool p_values = true);

} // namespace hrcsim::stats
