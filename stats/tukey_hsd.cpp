#include "stats/tukey_hsd.hpp"

#include "stats/studentized_range.hpp"

#include <cmath>

namespace hrcsim::stats {

TukeyResult tukey_hsd(const std::vector<GroupSummary>& groups, double mse, double df,
                      double conf_level, const std::string& design) {
  TukeyResult r;
  r.design = design;
  r.df = df;
  r.mse = mse;
  r.conf_level = conf_level;
  const StudentizedRange dist(static_cast<double>(groups.size()), df);
  r.q_crit = quantile(dist, conf_level);
  for (std::size_t i = 0; i < groups.size(); ++i)
    for (std::size_t j = i + 1; j < groups.size(); ++j) {
      TukeyPair p;
      p.a = groups[j].level;
      p.b = groups[i].level;
      p.diff = groups[j].mean - groups[i].mean;
      // Tukey-Kramer: exact Tukey for equal sizes, conservative for unequal ones.
      p.se = std::sqrt(mse / 2 * (1.0 / static_cast<double>(groups[j].n) +
                                  1.0 / static_cast<double>(groups[i].n)));
      p.lwr = p.diff - r.q_crit * p.se;
      p.upr = p.diff + r.q_crit * p.se;
      p.q = std::abs(p.diff) / p.se;
      p.p_adj = p.se > 0 ? sf(dist, p.q) : (p.diff == 0 ? 1.0 : 0.0);
      r.pairs.push_back(p);
    }
  return r;
}

} // namespace hrcsim::stats
