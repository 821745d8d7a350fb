#include "app/analysis_report.hpp"
#include "common/format.hpp"

#include <cmath>
#include <cstdio>
#include <string>

namespace hrcsim::app {

namespace {

// p-values the way a report reads them: 4 decimals, "<0.0001" below that.
std::string p_text(double p) {
  if (std::isnan(p))
    return "NA";
  return p < 1e-4 ? "<0.0001" : format_printf("%.4f", p);
}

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
    std::snprintf(line, sizeof line, "  %-10s %5g %14.4f %14.4f %10s %9s\n", name.c_str(), r.df,
                  r.ss, r.ms, residual ? "" : format_printf("%.4f", r.F).c_str(),
                  residual ? "" : p_text(r.p).c_str());
    out << line;
  }
}

} // namespace

void print_report(std::ostream& out, const stats::MeasureAnalysis& a,
                  const std::string& treatment) {
  char line[200];
  out << "== " << a.measure << " ==\n";
  for (const auto& note : a.notes)
    out << "note: " << note << '\n';
  out << "Descriptives\n";
  std::snprintf(line, sizeof line, "  %-12s %6s %14s %14s\n", "level", "n", "mean", "sd");
  out << line;
  for (const auto& g : a.groups) {
    std::snprintf(line, sizeof line, "  %-12s %6zu %14.4f %14.4f\n", g.level.c_str(), g.n, g.mean,
                  g.sd);
    out << line;
  }
  if (a.block_anova) {
    out << "Randomized block ANOVA (" << a.measure << " ~ " << treatment << " + subject)\n";
    print_anova(out, *a.block_anova, treatment);
  }
  out << "One-way ANOVA (" << a.measure << " ~ " << treatment << ")\n";
  print_anova(out, a.oneway_anova, treatment);
  out << "Design: " << a.design_reason << '\n';
  const auto& t = a.tukey;
  std::snprintf(line, sizeof line,
                "Tukey HSD on the %s model (df=%g, MSE=%.4f, q_crit(%g; k=%zu)=%.6f)\n",
                t.design.c_str(), t.df, t.mse, t.conf_level, a.groups.size(), t.q_crit);
  out << line;
  std::snprintf(line, sizeof line, "  %-24s %12s %12s %12s %9s %9s %9s\n", "comparison", "diff",
                "lwr", "upr", "q", "p adj", "percent");
  out << line;
  for (std::size_t i = 0; i < t.pairs.size(); ++i) {
    const auto& p = t.pairs[i];
    const std::string name = p.a + " - " + p.b;
    std::snprintf(line, sizeof line, "  %-24s %12.4f %12.4f %12.4f %9.4f %9s %8.2f%%\n",
                  name.c_str(), p.diff, p.lwr, p.upr, p.q, p_text(p.p_adj).c_str(),
                  a.percent_differences[i].percent);
    out << line;
  }
  out << "  (percent = (mean_a - mean_b) / mean_b)\n";
}

} // namespace hrcsim::app
