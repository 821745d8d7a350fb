#include "stats/tukey_hsd.hpp"

#include "stats/studentized_range.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <tuple>

namespace hrcsim::stats {

namespace {
// A quantile costs ~60 ms and depends only on (k, df, level); repeated analyses (replications,
// sweeps) ask for the same few, so they are computed once per process.
double critical_value(double k, double df, double conf_level) {
  static std::mutex mutex;
  static std::map<std::tuple<double, double, double>, double> cache;
  const auto key = std::make_tuple(k, df, conf_level);
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = cache.find(key); it != cache.end())
      return it->second;
  }
  const double q = quantile(StudentizedRange(k, df), conf_level);
  std::lock_guard<std::mutex> lock(mutex);
  cache.emplace(key, q);
  return q;
}
} // namespace

TukeyResult tukey_hsd(const std::vector<GroupSummary>& groups, double mse, double df,
                      double conf_level, const std::string& design, bool p_values) {
  TukeyResult r;
  r.design = design;
  r.df = df;
  r.mse = mse;
  r.conf_level = conf_level;
  const StudentizedRange dist(static_cast<double>(groups.size()), df);
  r.q_crit = critical_value(static_cast<double>(groups.size()), df, conf_level);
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
      p.d = mse > 0 ? p.diff / std::sqrt(mse) : std::numeric_limits<double>::quiet_NaN();
      if (!p_values)
        p.p_adj = std::numeric_limits<double>::quiet_NaN();
      else
        p.p_adj = p.se > 0 ? sf(dist, p.q) : (p.diff == 0 ? 1.0 : 0.0);
      r.pairs.push_back(p);
    }
  return r;
}

} // namespace hrcsim::stats
