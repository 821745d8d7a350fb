#include "jobs/analysis_tables.hpp"

#include "common/atomic_file.hpp"
#include "common/format.hpp"

#include <boost/math/distributions/students_t.hpp>

#include <cmath>
#include <filesystem>
#include <sstream>

namespace hrcsim::lab {

namespace {

// A CSV cell: text quoted when it needs it, numbers shortest round-trip, NaN as NA.
std::string cell(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos)
    return text;
  std::string quoted = "\"";
  for (char c : text)
    quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}
std::string cell(double x) { return format_number(x); }

class CsvText {
public:
  explicit CsvText(const std::vector<std::string>& header) { row(header); }
  template <class... Cells> void add(const Cells&... cells) {
    std::vector<std::string> text{cell(cells)...};
    row(text);
  }
  std::string str() const { return out_.str(); }
  void raw(const std::string& line) { out_ << line << '\n'; }

private:
  void row(const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i)
      out_ << (i ? "," : "") << cells[i];
    out_ << '\n';
  }
  std::ostringstream out_;
};

constexpr double na = std::numeric_limits<double>::quiet_NaN();

std::string significant(double p, double alpha) {
  return std::isnan(p) ? "NA" : p < alpha ? "TRUE" : "FALSE";
}

void add_anova(CsvText& t, const std::string& measure, const std::string& analysis,
               const std::string& treatment, const stats::AnovaTable& table) {
  for (const auto& r : table.rows) {
    const bool residual = &r == &table.rows.back();
    const std::string term = r.source == "treatment" ? treatment
                             : r.source == "block"   ? "subject"
                                                     : "Residual";
    t.add(measure, analysis, term, r.df, residual ? na : table.residual().df, r.ss, r.ms,
          residual ? na : r.F, residual ? na : r.p);
  }
}

} // namespace

namespace {

// A table's file name in the --tables folder and its text.
using NamedTables = std::vector<std::pair<std::string, std::string>>;

// The one-factor analysis: descriptives per level, every ANOVA row, every pairwise test.
NamedTables one_factor_tables(const AnalyzeReport& report) {
  const double alpha = report.request.analysis.alpha;
  const double conf = report.request.analysis.conf_level;
  const std::string& treatment = report.request.treatment;
  CsvText descriptives({"measure", "level", "n", "mean", "sd", "se", "ci_low", "ci_high"});
  CsvText anova({"measure", "analysis", "term", "df", "df_residual", "ss", "ms", "F", "p"});
  CsvText pairwise({"measure", "test", "a", "b", "estimate", "lwr", "upr", "statistic", "df", "p",
                    "p_adj", "significant"});
  for (const auto& a : report.results) {
    for (const auto& g : a.groups) {
      const double n = static_cast<double>(g.n);
      const double se = g.sd / std::sqrt(n);
      const double half =
          g.n > 1 ? boost::math::quantile(boost::math::students_t(n - 1), 0.5 + conf / 2) * se : na;
      descriptives.add(a.measure, g.level, n, g.mean, g.sd, se, g.mean - half, g.mean + half);
    }
    if (a.block_anova)
      add_anova(anova, a.measure, "block", treatment, *a.block_anova);
    add_anova(anova, a.measure, "oneway", treatment, a.oneway_anova);
    if (a.within) {
      const auto& r = a.within->rm_anova;
      anova.add(a.measure, "repeated_measures", treatment, r.df1, r.df2, r.ss_effect,
                r.ss_effect / r.df1, r.F, r.p);
      anova.add(a.measure, "repeated_measures_gg", treatment, r.gg.df1, r.gg.df2, r.ss_effect,
                r.ss_effect / r.gg.df1, r.F, r.gg.p);
      anova.add(a.measure, "repeated_measures_hf", treatment, r.hf.df1, r.hf.df2, r.ss_effect,
                r.ss_effect / r.hf.df1, r.F, r.hf.p);
      anova.add(a.measure, "repeated_measures", "Residual", r.df2, na, r.ss_error,
                r.ss_error / r.df2, na, na);
    }
    if (a.between) {
      const auto& w = a.between->welch;
      anova.add(a.measure, "welch", treatment, w.df1, w.df2, na, na, w.F, w.p);
    }
    for (const auto& p : a.tukey.pairs)
      pairwise.add(a.measure, "tukey_" + a.tukey.design, p.a, p.b, p.diff, p.lwr, p.upr, p.q,
                   a.tukey.df, na, p.p_adj, significant(p.p_adj, alpha));
    if (a.within)
      for (const auto& p : a.within->pairwise) {
        pairwise.add(a.measure, "paired_t", p.a, p.b, p.t.mean_diff, na, na, p.t.t, p.t.df, p.t.p,
                     p.p_holm, significant(p.p_holm, alpha));
        pairwise.add(a.measure, "wilcoxon_" + p.wilcoxon.method, p.a, p.b, na, na, na, p.wilcoxon.V,
                     na, p.wilcoxon.p, p.wilcoxon_p_holm, significant(p.wilcoxon_p_holm, alpha));
      }
    if (a.between)
      for (const auto& p : a.between->games_howell)
        pairwise.add(a.measure, "games_howell", p.a, p.b, p.diff, p.lwr, p.upr, p.t, p.df, na,
                     p.p_adj, significant(p.p_adj, alpha));
  }
  return {{"descriptives.csv", descriptives.str()}, {"anova.csv", anova.str()}, {"pairwise.csv", pairwise.str()}};
}

// Declared designs: one column per factor in the descriptives, one row per effect and
// correction in the ANOVA, the emmeans pairs and the simple effects.
NamedTables factorial_tables(const AnalyzeReport& report) {
  const double alpha = report.request.analysis.alpha;
  std::vector<std::string> factors;
  for (const auto& a : report.factorial)
    factors = a.factors; // the same factors for every measure
  std::vector<std::string> header{"measure"};
  header.insert(header.end(), factors.begin(), factors.end());
  for (const char* c : {"n", "mean", "sd", "se", "ci_low", "ci_high"})
    header.emplace_back(c);
  CsvText cells(header);
  CsvText effects({"measure", "effect", "correction", "df1", "df2", "F", "p", "ges", "pes",
                   "reported"});
  CsvText contrasts({"measure", "effect", "contrast", "estimate", "se", "df", "ci_low", "ci_high",
                     "t", "p", "p_holm", "d", "significant"});
  CsvText simple({"measure", "by", "level", "effect", "df1", "df2", "F", "p", "significant"});
  for (const auto& a : report.factorial) {
    for (const auto& c : a.cells) {
      std::ostringstream row;
      row << cell(a.measure);
      for (const auto& l : c.levels)
        row << ',' << cell(l);
      for (double x : {static_cast<double>(c.n), c.mean, c.sd, c.se, c.ci_low, c.ci_high})
        row << ',' << cell(x);
      cells.raw(row.str());
    }
    for (const auto& e : a.anova.effects) {
      const auto& r = e.test;
      effects.add(a.measure, e.name, std::string("none"), r.df1, r.df2, r.F, r.p, r.ges, r.pes,
                  std::string(r.correction == "none" ? "TRUE" : "FALSE"));
      if (e.is_within() && e.within_df > 1) {
        effects.add(a.measure, e.name, std::string("gg"), r.gg.df1, r.gg.df2, r.F, r.gg.p, r.ges,
                    r.pes, std::string(r.correction == "gg" ? "TRUE" : "FALSE"));
        effects.add(a.measure, e.name, std::string("hf"), r.hf.df1, r.hf.df2, r.F, r.hf.p, r.ges,
                    r.pes, std::string(r.correction == "hf" ? "TRUE" : "FALSE"));
      }
    }
    for (const auto& m : a.follow_ups)
      for (const auto& p : m.pairs)
        contrasts.add(a.measure, m.effect, p.contrast, p.estimate, p.se, p.df, p.lower, p.upper, p.t,
                      p.p, p.p_holm, p.d, significant(p.p_holm, alpha));
    for (const auto& t : a.simple_effects)
      simple.add(a.measure, t.by, t.level, t.term, t.df1, t.df2, t.F, t.p, significant(t.p, alpha));
  }
  return {{"descriptives.csv", cells.str()},
          {"anova.csv", effects.str()},
          {"pairwise.csv", contrasts.str()},
          {"simple_effects.csv", simple.str()}};
}

} // namespace

void write_analysis_tables(const AnalyzeReport& report, const std::string& dir) {
  // Made before the folder, so a table that cannot be made leaves no folder behind.
  const NamedTables tables = report.factorial.empty() ? one_factor_tables(report) : factorial_tables(report);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir))
    throw OutputError("--tables " + dir + ": cannot create the directory" +
                      (ec ? " (" + ec.message() + ")" : std::string(" (a file is in the way)")));
  for (const auto& [file, text] : tables)
    write_file_atomically(dir + "/" + file, text);
}

} // namespace hrcsim::lab
