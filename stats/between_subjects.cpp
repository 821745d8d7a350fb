#include "stats/between_subjects.hpp"

#include "common/numbers.hpp"
#include "stats/anova.hpp"
#include "stats/descriptive.hpp"
#include "stats/paired_tests.hpp"
#include "stats/studentized_range.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/fisher_f.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hrcsim::stats {

namespace {

FTest from_row(const AnovaTable& t) {
  return FTest{t.treatment().F, t.treatment().df, t.residual().df, t.treatment().p};
}

FTest welch_anova(const std::vector<GroupSummary>& groups) {
  const auto k = static_cast<double>(groups.size());
  double total_weight = 0, weighted_mean = 0;
  for (const auto& g : groups) {
    const double w = static_cast<double>(g.n) / (g.sd * g.sd);
    total_weight += w;
    weighted_mean += w * g.mean;
  }
  weighted_mean /= total_weight;
  double between = 0, tmp = 0;
  for (const auto& g : groups) {
    const double w = static_cast<double>(g.n) / (g.sd * g.sd);
    between += w * (g.mean - weighted_mean) * (g.mean - weighted_mean);
    tmp += (1 - w / total_weight) * (1 - w / total_weight) / static_cast<double>(g.n - 1);
  }
  tmp /= k * k - 1;
  FTest r;
  r.df1 = k - 1;
  r.df2 = 1 / (3 * tmp);
  r.F = between / (k - 1) / (1 + 2 * (k - 2) * tmp);
  r.p = boost::math::cdf(boost::math::complement(boost::math::fisher_f(r.df1, r.df2), r.F));
  return r;
}

KruskalWallis kruskal_wallis(const LongTable& table) {
  const std::vector<double> ranks = average_ranks(table.values);
  const auto n = static_cast<double>(table.size());
  std::vector<double> rank_sum(table.levels.size(), 0.0), count(table.levels.size(), 0.0);
  for (std::size_t i = 0; i < table.size(); ++i) {
    rank_sum[table.level_of[i]] += ranks[i];
    count[table.level_of[i]] += 1;
  }
  double h = 0;
  for (std::size_t j = 0; j < rank_sum.size(); ++j)
    h += rank_sum[j] * rank_sum[j] / count[j];
  const double ties = tie_term(table.values);
  KruskalWallis r;
  r.df = static_cast<double>(table.levels.size()) - 1;
  const double denominator = 1 - ties / (n * n * n - n);
  if (!(denominator > 0)) { // every value equal
    r.chi2 = r.p = nan;
    return r;
  }
  r.chi2 = (12 * h / (n * (n + 1)) - 3 * (n + 1)) / denominator;
  r.p = boost::math::cdf(boost::math::complement(boost::math::chi_squared(r.df), r.chi2));
  return r;
}

} // namespace

FTest levene_test(const LongTable& table, bool median) {
  std::vector<std::vector<double>> by_level(table.levels.size());
  for (std::size_t i = 0; i < table.size(); ++i)
    by_level[table.level_of[i]].push_back(table.values[i]);
  std::vector<double> centre;
  for (auto& values : by_level) {
    if (median) {
      std::sort(values.begin(), values.end());
      centre.push_back(sorted_quantile(values, 0.5));
    } else {
      centre.push_back(summarize("", values).mean);
    }
  }
  LongTable deviations = table;
  for (std::size_t i = 0; i < table.size(); ++i)
    deviations.values[i] = std::abs(table.values[i] - centre[table.level_of[i]]);
  return from_row(one_way_anova(deviations));
}

BetweenSubjectAnalysis between_subject_analysis(const LongTable& table, double conf_level) {
  BetweenSubjectAnalysis a;
  const AnovaTable classic = one_way_anova(table); // checks n >= 2 per level
  const std::vector<GroupSummary> groups = summarize_groups(table);
  const bool every_level_varies =
      std::all_of(groups.begin(), groups.end(), [](const GroupSummary& g) { return g.sd > 0; });
  if (every_level_varies) {
    a.welch = welch_anova(groups);
  } else {
    a.welch = FTest{nan, static_cast<double>(groups.size()) - 1, nan, nan};
    a.notes.push_back("Welch's ANOVA and Games-Howell are undefined: a level has no variance");
  }
  a.levene_mean = levene_test(table, false);
  a.levene_median = levene_test(table, true);
  a.kruskal = kruskal_wallis(table);
  const double ss_between = classic.treatment().ss, ss_within = classic.residual().ss;
  const double ms_within = classic.residual().ms;
  a.eta2 = ss_between / (ss_between + ss_within);
  a.omega2 =
      (ss_between - classic.treatment().df * ms_within) / (ss_between + ss_within + ms_within);
  const auto k = static_cast<double>(groups.size());
  for (std::size_t j = 0; j + 1 < groups.size(); ++j)
    for (std::size_t i = j + 1; i < groups.size(); ++i) {
      const GroupSummary &ga = groups[i], &gb = groups[j];
      GamesHowellPair p;
      p.a = ga.level;
      p.b = gb.level;
      p.diff = ga.mean - gb.mean;
      const double average_variance = (ga.sd * ga.sd + gb.sd * gb.sd) / 2;
      p.d = average_variance > 0 ? p.diff / std::sqrt(average_variance) : nan;
      const double va = ga.sd * ga.sd / static_cast<double>(ga.n);
      const double vb = gb.sd * gb.sd / static_cast<double>(gb.n);
      const double s2 = va + vb;
      if (!(s2 > 0)) {
        p.lwr = p.upr = p.t = p.df = p.p_adj = nan;
      } else {
        p.df = s2 * s2 /
               (va * va / static_cast<double>(ga.n - 1) + vb * vb / static_cast<double>(gb.n - 1));
        p.t = std::abs(p.diff) / std::sqrt(s2);
        const StudentizedRange range(k, p.df);
        const double half = quantile(range, conf_level) * std::sqrt(s2 / 2);
        p.lwr = p.diff - half;
        p.upr = p.diff + half;
        p.p_adj = sf(range, p.t * std::sqrt(2.0));
      }
      a.games_howell.push_back(p);
    }
  return a;
}

} // namespace hrcsim::stats
