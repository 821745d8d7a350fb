#include "jobs/analysis_json.hpp"

#include "lab/json_number.hpp"

#include <cmath>
#include <tuple>

namespace hrcsim::lab {

using nlohmann::json;

namespace {

std::vector<std::string> split_effect(const std::string& effect) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const auto colon = effect.find(':', start);
    parts.push_back(effect.substr(start, colon - start));
    if (colon == std::string::npos)
      return parts;
    start = colon + 1;
  }
}


json row_json(const stats::AnovaRow& r, bool effect) {
  json j = {{"df", r.df}, {"ss", json_number(r.ss)}, {"ms", json_number(r.ms)}};
  if (effect) {
    j["F"] = json_number(r.F);
    j["p"] = json_number(r.p);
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

// A repeated-measures F test: F, df, p, SS, ges, pes and, with `sphericity`, Mauchly's test,
// the epsilons and the corrected tests; then the correction read and why.
void put_rm_test(json& rm, const stats::RmAnova& r, bool sphericity) {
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
    put(rm, "mauchly_chi2", r.mauchly_chi2);
    put(rm, "mauchly_df", r.mauchly_df);
  }
  if (sphericity) {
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
  }
  rm["correction"] = r.correction;
  rm["correction_reason"] = r.correction_reason;
}

void within_json(const stats::WithinSubjectAnalysis& w, json& out) {
  const stats::RmAnova& r = w.rm_anova;
  json rm;
  put_rm_test(rm, r, true);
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
    put(x, "d", p.d);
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
    groups.push_back({{"level", g.level}, {"n", g.n}, {"mean", json_number(g.mean)}, {"sd", json_number(g.sd)}});
  j["groups"] = groups;
  if (a.block_anova)
    j["block_anova"] = {{"treatment", row_json(a.block_anova->treatment(), true)},
                        {"block", row_json(*a.block_anova->block(), true)},
                        {"residual", row_json(a.block_anova->residual(), false)}};
  j["oneway_anova"] = {{"treatment", row_json(a.oneway_anova.treatment(), true)},
                       {"residual", row_json(a.oneway_anova.residual(), false)}};
  json pairs = json::array();
  for (const auto& p : a.tukey.pairs)
    pairs.push_back({{"a", p.a}, {"b", p.b}, {"diff", json_number(p.diff)}, {"lwr", json_number(p.lwr)},
                     {"upr", json_number(p.upr)}, {"q", json_number(p.q)}, {"p_adj", json_number(p.p_adj)},
                     {"se", json_number(p.se)}, {"d", json_number(p.d)}});
  j["tukey"] = {{"design", a.tukey.design}, {"df", a.tukey.df}, {"mse", json_number(a.tukey.mse)},
                {"conf_level", a.tukey.conf_level}, {"q_crit", json_number(a.tukey.q_crit)},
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
  if (a.two_group)
    j["two_group"] = to_json(*a.two_group);
  return j;
}


json to_json(const stats::TwoGroupTests& t) {
  json j = {{"a", t.a}, {"b", t.b}, {"n_a", t.n_a}, {"n_b", t.n_b}};
  for (const auto& [key, test] : {std::pair{"student", t.student}, std::pair{"welch", t.welch}}) {
    json x;
    put(x, "mean_diff", test.mean_diff);
    put(x, "t", test.t);
    put(x, "df", test.df);
    put(x, "p", test.p);
    put(x, "ci_low", test.ci_low);
    put(x, "ci_high", test.ci_high);
    j[key] = x;
  }
  json mw;
  put(mw, "W", t.mann_whitney.W);
  put(mw, "p", t.mann_whitney.p);
  mw["method"] = t.mann_whitney.method;
  j["mann_whitney"] = mw;
  for (const auto& [key, name, e] : {std::tuple{"cohens_d", "d", t.cohens_d}, std::tuple{"hedges_g", "g", t.hedges_g}}) {
    json x;
    put(x, name, e.estimate);
    put(x, "ci_low", e.ci_low);
    put(x, "ci_high", e.ci_high);
    j[key] = x;
  }
  return j;
}

namespace {

json levels_json(const std::vector<std::string>& names, const std::vector<std::string>& levels,
                 std::size_t offset = 0) {
  json x = json::object();
  for (std::size_t i = 0; i < levels.size(); ++i)
    x[names[offset + i]] = levels[i];
  return x;
}

// A followed-up effect's marginal means, as emmeans prints them.
json emmeans_json(const stats::MarginalMeans& m) {
  json means = json::array();
  std::vector<std::string> names;
  for (const auto& part : split_effect(m.effect))
    names.push_back(part);
  for (const auto& e : m.means) {
    json x = {{"levels", levels_json(names, e.levels)}};
    put(x, "emmean", e.emmean);
    put(x, "se", e.se);
    put(x, "df", e.df);
    put(x, "lower", e.lower);
    put(x, "upper", e.upper);
    means.push_back(x);
  }
  return means;
}

// Its pairs, Holm-adjusted, with Cohen's d.
json pairs_json(const stats::MarginalMeans& m) {
  json pairs = json::array();
  for (const auto& p : m.pairs) {
    json x = {{"contrast", p.contrast}};
    put(x, "estimate", p.estimate);
    put(x, "se", p.se);
    put(x, "df", p.df);
    put(x, "t", p.t);
    put(x, "p", p.p);
    put(x, "p_holm", p.p_holm);
    put(x, "lower", p.lower);
    put(x, "upper", p.upper);
    put(x, "d", p.d);
    pairs.push_back(x);
  }
  return pairs;
}

} // namespace

json to_json(const stats::FactorialAnalysis& a) {
  json j;
  j["design"] = "factorial";
  j["factors"] = a.factors;
  j["notes"] = a.notes;
  json groups = json::array();
  for (const auto& c : a.cells) {
    json x = {{"levels", levels_json(a.factors, c.levels)}, {"n", c.n}};
    put(x, "mean", c.mean);
    put(x, "sd", c.sd);
    put(x, "se", c.se);
    put(x, "ci_low", c.ci_low);
    put(x, "ci_high", c.ci_high);
    groups.push_back(x);
  }
  j["groups"] = groups;
  json anova = json::array();
  for (const auto& e : a.anova.effects) {
    json x = {{"effect", e.name}};
    put_rm_test(x, e.test, e.is_within() && e.within_df > 1);
    anova.push_back(x);
  }
  j["anova"] = anova;
  j["emmeans"] = json::object();
  j["pairwise"] = json::object();
  for (const auto& m : a.follow_ups) {
    j["emmeans"][m.effect] = emmeans_json(m);
    j["pairwise"][m.effect] = pairs_json(m);
  }
  json simple = json::array();
  for (const auto& t : a.simple_effects) {
    json x = {{"by", t.by}, {"level", t.level}, {"effect", t.term}};
    put(x, "df1", t.df1);
    put(x, "df2", t.df2);
    put(x, "F", t.F);
    put(x, "p", t.p);
    simple.push_back(x);
  }
  j["simple_effects"] = simple;
  if (a.two_group)
    j["two_group"] = to_json(*a.two_group);
  json homogeneity = json::array();
  for (const auto& h : a.homogeneity)
    homogeneity.push_back({{"cell", h.cell}, {"levene_mean", f_test_json(h.levene_mean)},
                           {"levene_median", f_test_json(h.levene_median)}});
  j["homogeneity"] = homogeneity;
  if (a.residual_normality) {
    json sw;
    put(sw, "W", a.residual_normality->W);
    put(sw, "p", a.residual_normality->p);
    j["residual_normality"] = sw;
  }
  return j;
}

} // namespace hrcsim::lab
