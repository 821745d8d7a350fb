#include "app/analysis_report.hpp"
#include "common/format.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace hrcsim::app {

namespace {

// Report numbers with significant digits, so data in small units keep theirs ("0.0001234",
// "1235"); "NA" when undefined.
// Plain notation for large numbers (800000, not 8e+05), as a table in a paper shows them.
std::string sig(double x, int digits) {
  if (!std::isfinite(x))
    return "NA";
  if (std::abs(x) >= std::pow(10.0, digits) && std::abs(x) < 1e15)
    return format_printf("%.0f", x);
  return format_printf(("%." + std::to_string(digits) + "g").c_str(), x);
}
std::string g4(double x) { return sig(x, 4); }

void print_anova(std::ostream& out, const stats::AnovaTable& t, const std::string& treatment) {
  char line[160];
  std::snprintf(line, sizeof line, "  %-10s %5s %14s %14s %10s %9s\n", "source", "df", "SS", "MS",
                "F", "p");
  out << line;
  for (const auto& r : t.rows) {
    const bool residual = &r == &t.rows.back();
    const std::string name = r.source == "treatment" ? treatment
                             : r.source == "block"   ? "subject"
                                                     : "Residual";
    // An F whose sums of squares are at round-off level is not a result.
    const bool no_variation = !residual && std::isnan(r.F);
    std::snprintf(line, sizeof line, "  %-10s %5g %14s %14s %10s %9s\n", name.c_str(), r.df,
                  sig(r.ss, 7).c_str(), sig(r.ms, 7).c_str(),
                  residual ? "" : no_variation ? "no variation" : g4(r.F).c_str(),
                  residual || no_variation ? "" : format_p_value(r.p).c_str());
    out << line;
  }
}


std::string f_text(double F, double df1, double df2, double p) {
  return "F(" + g4(df1) + ", " + g4(df2) + ") = " + g4(F) + ", p " +
         (std::isnan(p) ? "NA" : p < 0.001 ? "< 0.001" : "= " + format_p_value(p));
}

std::string p_apa(double p) {
  return std::isnan(p) ? "p NA" : p < 0.001 ? "p < 0.001" : "p = " + format_p_value(p);
}

void print_within(std::ostream& out, const stats::MeasureAnalysis& a, const std::string& treatment,
                  double alpha) {
  const stats::WithinSubjectAnalysis& w = *a.within;
  const stats::RmAnova& r = w.rm_anova;
  out << "Repeated-measures ANOVA (" << a.measure << " ~ " << treatment << ", within subjects)\n";
  if (std::isnan(r.F)) {
    out << "  undefined: no variation within subjects\n";
  } else {
    out << "  uncorrected: " << f_text(r.F, r.df1, r.df2, r.p) << "; ges = " << g4(r.ges)
        << ", pes = " << g4(r.pes) << '\n';
    if (r.mauchly_W)
      out << "  Mauchly's test: W = " << g4(*r.mauchly_W) << ", " << p_apa(*r.mauchly_p) << '\n';
    out << "  epsilon: Greenhouse-Geisser " << g4(r.gg_epsilon) << ", Huynh-Feldt "
        << g4(r.hf_epsilon) << ", lower bound " << g4(r.lb_epsilon) << '\n';
    out << "  Greenhouse-Geisser: " << f_text(r.F, r.gg.df1, r.gg.df2, r.gg.p) << '\n';
    out << "  Huynh-Feldt:        " << f_text(r.F, r.hf.df1, r.hf.df2, r.hf.p) << '\n';
    out << "  -> " << r.correction_reason << "; " << treatment << " effect "
        << (r.reported_p() < alpha ? "significant" : "not significant") << " ("
        << p_apa(r.reported_p()) << ")\n";
  }
  const auto& f = w.friedman;
  out << "Friedman test: chi2(" << g4(f.df) << ") = " << g4(f.chi2) << ", " << p_apa(f.p)
      << ", Kendall's W = " << g4(f.kendall_w) << '\n';
  out << "Pairwise paired comparisons (a - b per subject)\n";
  char line[240];
  std::snprintf(line, sizeof line, "  %-24s %11s %9s %5s %9s %9s %9s %8s %8s %9s %9s  %s\n",
                "comparison", "mean diff", "t", "df", "p", "p holm", "p bonf", "d_z", "V",
                "p (W)", "holm (W)", "Wilcoxon");
  out << line;
  for (const auto& p : w.pairwise) {
    const std::string name = p.a + " - " + p.b;
    std::snprintf(line, sizeof line, "  %-24s %11s %9s %5s %9s %9s %9s %8s %8s %9s %9s  %s\n",
                  name.c_str(), g4(p.t.mean_diff).c_str(), g4(p.t.t).c_str(), g4(p.t.df).c_str(),
                  format_p_value(p.t.p).c_str(), format_p_value(p.p_holm).c_str(),
                  format_p_value(p.p_bonferroni).c_str(), g4(p.t.d_z).c_str(),
                  g4(p.wilcoxon.V).c_str(), format_p_value(p.wilcoxon.p).c_str(),
                  format_p_value(p.wilcoxon_p_holm).c_str(), p.wilcoxon.method.c_str());
    out << line;
  }
}

void print_between(std::ostream& out, const stats::BetweenSubjectAnalysis& b, double alpha) {
  out << "Welch's ANOVA (unequal variances): " << f_text(b.welch.F, b.welch.df1, b.welch.df2, b.welch.p)
      << '\n';
  out << "Levene's test: mean-centred " << f_text(b.levene_mean.F, b.levene_mean.df1,
                                                  b.levene_mean.df2, b.levene_mean.p)
      << "; median-centred (Brown-Forsythe) "
      << f_text(b.levene_median.F, b.levene_median.df1, b.levene_median.df2, b.levene_median.p)
      << '\n';
  if (b.levene_median.p < alpha)
    out << "  -> variances differ (Brown-Forsythe " << p_apa(b.levene_median.p)
        << "): read Welch's ANOVA and Games-Howell rather than the classic F and Tukey\n";
  else
    out << "  -> no evidence that variances differ (Brown-Forsythe " << p_apa(b.levene_median.p)
        << ")\n";
  out << "Games-Howell pairs\n";
  char line[200];
  std::snprintf(line, sizeof line, "  %-24s %11s %11s %11s %9s %8s %9s %8s\n", "comparison", "diff",
                "lwr", "upr", "t", "df", "p adj", "d");
  out << line;
  for (const auto& p : b.games_howell) {
    const std::string name = p.a + " - " + p.b;
    std::snprintf(line, sizeof line, "  %-24s %11s %11s %11s %9s %8s %9s %8s\n", name.c_str(),
                  g4(p.diff).c_str(), g4(p.lwr).c_str(), g4(p.upr).c_str(), g4(p.t).c_str(),
                  g4(p.df).c_str(), format_p_value(p.p_adj).c_str(), g4(p.d).c_str());
    out << line;
  }
  out << "Kruskal-Wallis: chi2(" << g4(b.kruskal.df) << ") = " << g4(b.kruskal.chi2) << ", "
      << p_apa(b.kruskal.p) << '\n';
  out << "Effect size: eta squared = " << g4(b.eta2) << ", omega squared = " << g4(b.omega2) << '\n';
}

void print_normality(std::ostream& out, const stats::MeasureAnalysis& a, double alpha) {
  if (!a.residual_normality)
    return;
  const auto& sw = *a.residual_normality;
  out << "Residual normality (Shapiro-Wilk on the " << a.design << " model's residuals): W = "
      << g4(sw.W) << ", " << p_apa(sw.p) << '\n';
  const std::string rank_test = a.within ? "the Friedman and Wilcoxon tests" : "the Kruskal-Wallis test";
  if (sw.p < alpha)
    out << "  -> residuals depart from normality (W = " << g4(sw.W) << ", " << p_apa(sw.p)
        << "): see " << rank_test << '\n';
  else
    out << "  -> no evidence against normal residuals\n";
}


void print_two_groups(std::ostream& out, const stats::TwoGroupTests& t) {
  const std::string diff = t.a + " - " + t.b;
  out << "Two groups (" << diff << "; n = " << t.n_a << ", " << t.n_b << ")\n";
  for (const auto& [name, x] : {std::pair{"Student's t", t.student}, std::pair{"Welch's t  ", t.welch}})
    out << "  " << name << ": t(" << g4(x.df) << ") = " << g4(x.t) << ", " << p_apa(x.p)
        << "; difference " << g4(x.mean_diff) << ", 95 % CI [" << g4(x.ci_low) << ", "
        << g4(x.ci_high) << "]\n";
  out << "  Mann-Whitney: W = " << g4(t.mann_whitney.W) << ", " << p_apa(t.mann_whitney.p) << " ("
      << t.mann_whitney.method << ")\n";
  out << "  Cohen's d = " << g4(t.cohens_d.estimate) << " [" << g4(t.cohens_d.ci_low) << ", "
      << g4(t.cohens_d.ci_high) << "], Hedges' g = " << g4(t.hedges_g.estimate) << " ["
      << g4(t.hedges_g.ci_low) << ", " << g4(t.hedges_g.ci_high) << "]\n";
}

template <class... Args> std::string fmt(const char* format, Args... args) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, format, args...);
  return buffer;
}

std::string joined(const std::vector<std::string>& parts, const char* sep) {
  std::string s;
  for (const auto& p : parts)
    s += (s.empty() ? "" : sep) + p;
  return s;
}
} // namespace

namespace {

void print_cell_descriptives(std::ostream& out, const stats::FactorialAnalysis& a) {
  out << "Descriptives\n  ";
  for (const auto& f : a.factors)
    out << fmt("%-12s ", f.c_str());
  out << fmt("%6s %12s %12s %12s %25s\n", "n", "mean", "sd", "SE", "95% CI");
  for (const auto& c : a.cells) {
    out << "  ";
    for (const auto& l : c.levels)
      out << fmt("%-12s ", l.c_str());
    out << fmt("%6zu %12s %12s %12s %25s\n", c.n, sig(c.mean, 6).c_str(),
                         sig(c.sd, 6).c_str(), sig(c.se, 6).c_str(),
                         (std::string("[") + sig(c.ci_low, 6) + ", " + sig(c.ci_high, 6) + "]").c_str());
  }
}

void print_effects_table(std::ostream& out, const stats::FactorialAnalysis& a) {
  char line[240];
  out << "ANOVA (type III sums of squares, as afex's aov_ez; ges = generalized eta squared)\n";
  std::snprintf(line, sizeof line, "  %-28s %-18s %9s %9s %10s %9s %8s %8s\n", "effect", "sphericity",
                "df1", "df2", "F", "p", "ges", "pes");
  out << line;
  for (const auto& e : a.anova.effects) {
    const stats::RmAnova& r = e.test;
    const bool corrections = e.is_within() && e.within_df > 1;
    std::snprintf(line, sizeof line, "  %-28s %-18s %9s %9s %10s %9s %8s %8s\n", e.name.c_str(),
                  corrections ? "None" : "", g4(r.df1).c_str(), g4(r.df2).c_str(), g4(r.F).c_str(),
                  format_p_value(r.p).c_str(), g4(r.ges).c_str(), g4(r.pes).c_str());
    out << line;
    if (!corrections)
      continue;
    for (const auto& [name, c] : {std::pair{"Greenhouse-Geisser", r.gg}, std::pair{"Huynh-Feldt", r.hf}}) {
      std::snprintf(line, sizeof line, "  %-28s %-18s %9s %9s %10s %9s %8s %8s\n", "", name,
                    g4(c.df1).c_str(), g4(c.df2).c_str(), g4(r.F).c_str(),
                    format_p_value(c.p).c_str(), "", "");
      out << line;
    }
  }
}

void print_mauchly(std::ostream& out, const stats::FactorialAnalysis& a) {
  char line[240];
  bool any_mauchly = false;
  for (const auto& e : a.anova.effects)
    any_mauchly = any_mauchly || e.test.mauchly_W.has_value();
  if (any_mauchly) {
    out << "Mauchly's test of sphericity\n";
    std::snprintf(line, sizeof line, "  %-28s %9s %10s %6s %9s %9s %9s\n", "effect", "W", "chi2", "df",
                  "p", "GG eps", "HF eps");
    out << line;
    for (const auto& e : a.anova.effects)
      if (e.test.mauchly_W) {
        std::snprintf(line, sizeof line, "  %-28s %9s %10s %6s %9s %9s %9s\n", e.name.c_str(),
                      g4(*e.test.mauchly_W).c_str(), g4(e.test.mauchly_chi2).c_str(),
                      g4(e.test.mauchly_df).c_str(), format_p_value(*e.test.mauchly_p).c_str(),
                      g4(e.test.gg_epsilon).c_str(), g4(e.test.hf_epsilon).c_str());
        out << line;
      }
  }
}

// Each effect's test as reported, with why its correction was chosen.
void print_effect_readings(std::ostream& out, const stats::FactorialAnalysis& a, double alpha) {
  out << "Test read per effect (alpha = " << g4(alpha) << ")\n";
  for (const auto& e : a.anova.effects) {
    const stats::RmAnova& r = e.test;
    const double p = r.reported_p();
    const double df1 = r.correction == "gg" ? r.gg.df1 : r.correction == "hf" ? r.hf.df1 : r.df1;
    const double df2 = r.correction == "gg" ? r.gg.df2 : r.correction == "hf" ? r.hf.df2 : r.df2;
    out << "  " << e.name << ": " << f_text(r.F, df1, df2, p) << " -> "
        << (std::isnan(p) ? "undefined" : p < alpha ? "significant" : "not significant") << " ("
        << r.correction_reason << ")\n";
  }
}

// Levene / Brown-Forsythe across the between groups, and Shapiro-Wilk on the residuals.
void print_assumption_checks(std::ostream& out, const stats::FactorialAnalysis& a) {
  if (!a.homogeneity.empty()) {
    out << "Levene's test across the between groups (mean-centred; median-centred = Brown-Forsythe)\n";
    for (const auto& h : a.homogeneity)
      out << "  " << (h.cell.empty() ? std::string("all") : h.cell) << ": "
          << f_text(h.levene_mean.F, h.levene_mean.df1, h.levene_mean.df2, h.levene_mean.p)
          << "; Brown-Forsythe " << p_apa(h.levene_median.p) << '\n';
  }
  if (a.residual_normality)
    out << "Residual normality (Shapiro-Wilk on y - cell mean): W = " << g4(a.residual_normality->W)
        << ", " << p_apa(a.residual_normality->p) << '\n';
}

void print_marginal_means(std::ostream& out, const stats::FactorialAnalysis& a) {
  char line[240];
  for (const auto& m : a.follow_ups) {
    out << "Marginal means of " << m.effect << " (equal weights; the multivariate model, as emmeans on afex)\n";
    for (const auto& e : m.means)
      out << "  " << fmt("%-24s", joined(e.levels, " ").c_str())
          << fmt(" %12s  SE %-10s df %-5s [%s, %s]\n", sig(e.emmean, 6).c_str(),
                           g4(e.se).c_str(), g4(e.df).c_str(), sig(e.lower, 6).c_str(),
                           sig(e.upper, 6).c_str());
    std::snprintf(line, sizeof line, "  %-34s %11s %10s %6s %23s %9s %9s %9s %8s\n", "contrast",
                  "estimate", "SE", "df", "95% CI (unadjusted)", "t", "p", "p holm", "d");
    out << line;
    for (const auto& p : m.pairs) {
      // Appended piece by piece: GCC 12 at -O2 reports a false overflow in "[" + std::string&&.
      std::string interval = "[";
      interval += g4(p.lower);
      interval += ", ";
      interval += g4(p.upper);
      interval += "]";
      std::snprintf(line, sizeof line, "  %-34s %11s %10s %6s %23s %9s %9s %9s %8s\n", p.contrast.c_str(),
                    g4(p.estimate).c_str(), g4(p.se).c_str(), g4(p.df).c_str(), interval.c_str(), g4(p.t).c_str(),
                    format_p_value(p.p).c_str(), format_p_value(p.p_holm).c_str(), g4(p.d).c_str());
      out << line;
    }
  }
}

} // namespace

void print_factorial_report(std::ostream& out, const stats::FactorialAnalysis& a, double alpha) {
  out << "== " << a.measure << " ==\n";
  for (const auto& note : a.notes)
    out << "note: " << note << '\n';
  print_cell_descriptives(out, a);
  print_effects_table(out, a);
  print_mauchly(out, a);
  print_effect_readings(out, a, alpha);
  print_assumption_checks(out, a);
  print_marginal_means(out, a);
  if (!a.simple_effects.empty()) {
    out << "Simple effects (joint tests at each level of one factor, as emmeans::joint_tests)\n";
    for (const auto& t : a.simple_effects)
      out << "  " << t.term << " at " << t.by << " = " << t.level << ": "
          << f_text(t.F, t.df1, t.df2, t.p) << '\n';
  }
  if (a.two_group)
    print_two_groups(out, *a.two_group);
  out << "  (d of a contrast = estimate / pooled within-cell sd, sqrt of the mean residual variance)\n";
}

void print_report(std::ostream& out, const stats::MeasureAnalysis& a,
                  const std::string& treatment, double alpha) {
  char line[200];
  out << "== " << a.measure << " ==\n";
  for (const auto& note : a.notes)
    out << "note: " << note << '\n';
  out << "Descriptives\n";
  std::snprintf(line, sizeof line, "  %-12s %6s %14s %14s\n", "level", "n", "mean", "sd");
  out << line;
  for (const auto& g : a.groups) {
    std::snprintf(line, sizeof line, "  %-12s %6zu %14s %14s\n", g.level.c_str(), g.n,
                  sig(g.mean, 7).c_str(), sig(g.sd, 7).c_str());
    out << line;
  }
  if (a.block_anova) {
    out << "Randomized block ANOVA (" << a.measure << " ~ " << treatment << " + subject)\n";
    print_anova(out, *a.block_anova, treatment);
  }
  // The one-way model beside a within-subject analysis is the wrong model: shown only when used.
  if (a.design == "oneway") {
    out << "One-way ANOVA (" << a.measure << " ~ " << treatment << ")\n";
    print_anova(out, a.oneway_anova, treatment);
  }
  out << "Design: " << a.design_reason << '\n';
  const auto& t = a.tukey;
  std::snprintf(line, sizeof line,
                "Tukey HSD on the %s model (df=%g, MSE=%s, q_crit(%g; k=%zu)=%.6f)\n",
                t.design.c_str(), t.df, sig(t.mse, 7).c_str(), t.conf_level, a.groups.size(), t.q_crit);
  out << line;
  std::snprintf(line, sizeof line, "  %-24s %12s %12s %12s %9s %9s %9s %8s\n", "comparison", "diff",
                "lwr", "upr", "q", "p adj", "percent", "d");
  out << line;
  for (std::size_t i = 0; i < t.pairs.size(); ++i) {
    const auto& p = t.pairs[i];
    const std::string name = p.a + " - " + p.b;
    const double percent = a.percent_differences[i].percent;
    std::snprintf(line, sizeof line, "  %-24s %12s %12s %12s %9s %9s %9s %8s\n", name.c_str(),
                  sig(p.diff, 6).c_str(), sig(p.lwr, 6).c_str(), sig(p.upr, 6).c_str(),
                  g4(p.q).c_str(), format_p_value(p.p_adj).c_str(),
                  std::isnan(percent) ? "NA" : fmt("%.2f%%", percent).c_str(), g4(p.d).c_str());
    out << line;
  }
  out << "  (percent = (mean_a - mean_b) / |mean_b|; NA when mean_b is 0 or the measure takes "
         "both signs; d = diff / sqrt(MSE))\n";
  if (a.within)
    print_within(out, a, treatment, alpha);
  if (a.between)
    print_between(out, *a.between, alpha);
  if (a.two_group)
    print_two_groups(out, *a.two_group);
  print_normality(out, a, alpha);
}

} // namespace hrcsim::app
