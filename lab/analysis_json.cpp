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

// Sets j[key] = x only when x is a finite number: a statistic that does not apply (an undefined
// test, Mauchly with 2 levels) is absent, never null.
void put(json& j, const char* key, double x) {
  if (std::isfinite(x))
    j[key] = x;
}

json f_test_json(const stats::FTest& f) {
  json j;
  put(j, "F", f.F);
  put(j, "df1", f.df1);
  put(j, "df2", f.df2);
  put(j, "p", f.p);
  return j;
}

void within_json(const stats::WithinSubjectAnalysis& w, json& out) {
  const stats::RmAnova& r = w.rm_anova;
  json rm;
  put(rm, "F", r.F);
  put(rm, "df1", r.df1);
  put(rm, "df2", r.df2);
  put(rm, "p", r.p);
  put(rm, "ss_effect", r.ss_effect);
  put(rm, "ss_error", r.ss_error);
  put(rm, "ges", r.ges);
  put(rm, "pes", r.pes);
  if (r.mauchly_W) {
    put(rm, "mauchly_W", *r.mauchly_W);
    put(rm, "mauchly_p", *r.mauchly_p);
  }
  put(rm, "gg_epsilon", r.gg_epsilon);
  put(rm, "hf_epsilon", r.hf_epsilon);
  put(rm, "lb_epsilon", r.lb_epsilon);
  for (const auto& [key, c] : {std::pair{"gg", r.gg}, std::pair{"hf", r.hf}}) {
    json corrected;
    put(corrected, "df1", c.df1);
    put(corrected, "df2", c.df2);
    put(corrected, "p", c.p);
    rm[key] = corrected;
  }
  rm["correction"] = r.correction;
  rm["correction_reason"] = r.correction_reason;
  out["rm_anova"] = rm;
  json friedman;
  put(friedman, "chi2", w.friedman.chi2);
  put(friedman, "df", w.friedman.df);
  put(friedman, "p", w.friedman.p);
  put(friedman, "kendall_w", w.friedman.kendall_w);
  out["friedman"] = friedman;
  json pairs = json::array();
  for (const auto& p : w.pairwise) {
    json x = {{"a", p.a}, {"b", p.b}};
    put(x, "mean_diff", p.t.mean_diff);
    put(x, "t", p.t.t);
    put(x, "df", p.t.df);
    put(x, "p", p.t.p);
    put(x, "p_holm", p.p_holm);
    put(x, "p_bonferroni", p.p_bonferroni);
    put(x, "d_z", p.t.d_z);
    put(x, "wilcoxon_V", p.wilcoxon.V);
    put(x, "wilcoxon_p", p.wilcoxon.p);
    put(x, "wilcoxon_p_holm", p.wilcoxon_p_holm);
    x["wilcoxon_method"] = p.wilcoxon.method;
    pairs.push_back(x);
  }
  out["pairwise"] = pairs;
}

void between_json(const stats::BetweenSubjectAnalysis& b, json& out) {
  out["welch"] = f_test_json(b.welch);
  out["levene"] = {{"mean", f_test_json(b.levene_mean)}, {"median", f_test_json(b.levene_median)}};
  json pairs = json::array();
  for (const auto& p : b.games_howell) {
    json x = {{"a", p.a}, {"b", p.b}};
    put(x, "diff", p.diff);
    put(x, "lwr", p.lwr);
    put(x, "upr", p.upr);
    put(x, "t", p.t);
    put(x, "df", p.df);
    put(x, "p_adj", p.p_adj);
    pairs.push_back(x);
  }
  out["games_howell"] = pairs;
  json kruskal;
  put(kruskal, "chi2", b.kruskal.chi2);
  put(kruskal, "df", b.kruskal.df);
  put(kruskal, "p", b.kruskal.p);
  out["kruskal"] = kruskal;
  json effect;
  put(effect, "eta2", b.eta2);
  put(effect, "omega2", b.omega2);
  out["effect"] = effect;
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
  {
    json x = {{"a", d.a}, {"b", d.b}};
    put(x, "percent", d.percent); // absent where no percentage applies (see percent_difference)
    percent.push_back(x);
  }
  j["percent_differences"] = percent;
  if (a.within)
    within_json(*a.within, j);
  if (a.between)
    between_json(*a.between, j);
  if (a.residual_normality) {
    json sw;
    put(sw, "W", a.residual_normality->W);
    put(sw, "p", a.residual_normality->p);
    j["residual_normality"] = sw;
  }
  return j;
}

} // namespace hrcsim::lab
