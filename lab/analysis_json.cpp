#include "lab/analysis_json.hpp"

#include <cmath>

namespace hrcsim::lab {

using nlohmann::json;

namespace {

json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json row_json(const stats::AnovaRow& r, bool effect) {
  json j = {{"df", r.df}, {"ss", number(r.ss)}, {"ms", number(r.ms)}};
  if (effect) {
    j["F"] = number(r.F);
    j["p"] = number(r.p);
  }
  return j;
}

} // namespace

json to_json(const stats::MeasureAnalysis& a) {
  json j;
  j["design"] = a.design;
  j["design_reason"] = a.design_reason;
  j["notes"] = a.notes;
  json groups = json::array();
  for (const auto& g : a.groups)
    groups.push_back({{"level", g.level}, {"n", g.n}, {"mean", number(g.mean)}, {"sd", number(g.sd)}});
  j["groups"] = groups;
  if (a.block_anova)
    j["block_anova"] = {{"treatment", row_json(a.block_anova->treatment(), true)},
                        {"block", row_json(*a.block_anova->block(), true)},
                        {"residual", row_json(a.block_anova->residual(), false)}};
  j["oneway_anova"] = {{"treatment", row_json(a.oneway_anova.treatment(), true)},
                       {"residual", row_json(a.oneway_anova.residual(), false)}};
  json pairs = json::array();
  for (const auto& p : a.tukey.pairs)
    pairs.push_back({{"a", p.a}, {"b", p.b}, {"diff", number(p.diff)}, {"lwr", number(p.lwr)},
                     {"upr", number(p.upr)}, {"q", number(p.q)}, {"p_adj", number(p.p_adj)},
                     {"se", number(p.se)}});
  j["tukey"] = {{"design", a.tukey.design}, {"df", a.tukey.df}, {"mse", number(a.tukey.mse)},
                {"conf_level", a.tukey.conf_level}, {"q_crit", number(a.tukey.q_crit)},
                {"pairs", pairs}};
  json percent = json::array();
  for (const auto& d : a.percent_differences)
    percent.push_back({{"a", d.a}, {"b", d.b}, {"percent", number(d.percent)}});
  j["percent_differences"] = percent;
  return j;
}

} // namespace hrcsim::lab
