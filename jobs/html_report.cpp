#include "jobs/html_report.hpp"

#include "common/format.hpp"
#include "lab/job.hpp"
#include "jobs/plan_job.hpp"
#include "lab/posterior_verdict.hpp"
#include "stats/descriptive.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace hrcsim::lab {

namespace {

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
    case '&': out += "&amp;"; break;
    case '<': out += "&lt;"; break;
    case '>': out += "&gt;"; break;
    case '"': out += "&quot;"; break;
    default: out += c;
    }
  }
  return out;
}

std::string num(double x, int digits = 4) { return std::isnan(x) ? "NA" : format_rounded(x, digits); }
// A CSV number for reading (4 significant digits), or the cell as it was.
std::string text_number(const std::string& cell) {
  try {
    std::size_t used = 0;
    const double x = std::stod(cell, &used);
    if (used == cell.size())
      return num(x);
  } catch (const std::exception&) {
  }
  return escape(cell);
}

std::string coord(double x) { return format_printf("%.2f", x); }

// Round tick positions from at or below lo to at or above hi: steps of 1, 2 or 5 times a power of
// ten, so the first and last ticks can bound the plot.
std::vector<double> ticks(double lo, double hi) {
  if (!(hi > lo))
    hi = lo + 1;
  const double raw = (hi - lo) / 5;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  double step = power;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * power >= raw) {
      step = m * power;
      break;
    }
  std::vector<double> t;
  const double last = std::ceil(hi / step - 1e-9) * step;
  for (double v = std::floor(lo / step + 1e-9) * step; v <= last + 1e-9 * step; v += step)
    t.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  return t;
}

// The plot area of every chart, in viewBox units.
constexpr double width = 640, height = 400, left = 70, right = 20, top = 40, bottom = 70;

struct Scale {
  double lo, hi, pixel_lo, pixel_hi;
  double operator()(double v) const { return pixel_lo + (v - lo) / (hi - lo) * (pixel_hi - pixel_lo); }
};

void open_svg(std::ostringstream& s, const std::string& title) {
  s << "<svg class=\"figure\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 " << width << ' '
    << height << "\" role=\"img\"><title>" << escape(title) << "</title>"
    << "<text x=\"" << width / 2 << "\" y=\"22\" text-anchor=\"middle\" class=\"t\">" << escape(title)
    << "</text>";
}

void y_axis(std::ostringstream& s, const Scale& y, const std::vector<double>& t, const std::string& label) {
  for (double v : t)
    s << "<line x1=\"" << left << "\" x2=\"" << width - right << "\" y1=\"" << coord(y(v)) << "\" y2=\""
      << coord(y(v)) << "\" class=\"grid\"/><text x=\"" << left - 6 << "\" y=\"" << coord(y(v) + 4)
      << "\" text-anchor=\"end\">" << format_rounded(v, 6) << "</text>";
  s << "<text transform=\"translate(16," << (top + height - bottom) / 2 << ") rotate(-90)\" "
    << "text-anchor=\"middle\">" << escape(label) << "</text>";
  s << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << width - left - right
    << "\" height=\"" << height - top - bottom << "\" class=\"frame\"/>";
}

void caption_line(std::ostringstream& s, const std::string& caption) {
  s << "<text x=\"" << width / 2 << "\" y=\"" << height - 10 << "\" text-anchor=\"middle\" class=\"c\">"
    << escape(caption) << "</text></svg>";
}

} // namespace

std::string svg_bar_chart(const BarChart& c) {
  std::ostringstream s;
  open_svg(s, c.title);
  double hi = 0;
  for (std::size_t i = 0; i < c.means.size(); ++i)
    hi = std::max(hi, c.means[i] + c.half_widths[i]);
  const auto t = ticks(0, hi);
  const Scale y{0, t.back(), height - bottom, top};
  y_axis(s, y, t, c.y_label);
  const double slot = (width - left - right) / static_cast<double>(c.labels.size());
  for (std::size_t i = 0; i < c.labels.size(); ++i) {
    const double x = left + slot * (static_cast<double>(i) + 0.5);
    const double bar = slot * 0.6;
    s << "<rect class=\"bar\" x=\"" << coord(x - bar / 2) << "\" y=\"" << coord(y(c.means[i]))
      << "\" width=\"" << coord(bar) << "\" height=\"" << coord(y(0) - y(c.means[i])) << "\"/>";
    const double lo = y(c.means[i] - c.half_widths[i]), up = y(c.means[i] + c.half_widths[i]);
    s << "<path class=\"err\" d=\"M" << coord(x) << ' ' << coord(lo) << "V" << coord(up) << "M"
      << coord(x - 8) << ' ' << coord(lo) << "h16M" << coord(x - 8) << ' ' << coord(up) << "h16\"/>";
    s << "<text x=\"" << coord(x) << "\" y=\"" << height - bottom + 18 << "\" text-anchor=\"middle\">"
      << escape(c.labels[i]) << "</text>";
  }
  caption_line(s, c.caption);
  return s.str();
}

std::string svg_line_chart(const LineChart& c) {
  std::ostringstream s;
  open_svg(s, c.title);
  const std::size_t n = c.x_labels.size();
  std::vector<double> xs(n);
  for (std::size_t i = 0; i < n; ++i)
    xs[i] = c.numeric_x ? std::stod(c.x_labels[i]) : static_cast<double>(i);
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& series : c.series)
    for (std::size_t i = 0; i < n; ++i) {
      lo = std::min(lo, std::isnan(series.low[i]) ? series.mean[i] : series.low[i]);
      hi = std::max(hi, std::isnan(series.high[i]) ? series.mean[i] : series.high[i]);
    }
  const auto t = ticks(lo, hi);
  const Scale y{t.front(), t.back(), height - bottom, top};
  y_axis(s, y, t, c.y_label);
  const double x_lo = c.numeric_x ? *std::min_element(xs.begin(), xs.end()) : -0.5;
  const double x_hi = c.numeric_x ? *std::max_element(xs.begin(), xs.end()) : static_cast<double>(n) - 0.5;
  const Scale x{x_lo, x_hi > x_lo ? x_hi : x_lo + 1, left + 10, width - right - 10};
  const auto x_ticks = c.numeric_x ? ticks(x_lo, x_hi) : xs;
  for (std::size_t i = 0; i < x_ticks.size(); ++i)
    s << "<text x=\"" << coord(x(x_ticks[i])) << "\" y=\"" << height - bottom + 18
      << "\" text-anchor=\"middle\">"
      << escape(c.numeric_x ? format_rounded(x_ticks[i], 6) : c.x_labels[i]) << "</text>";
  s << "<text x=\"" << (left + width - right) / 2 << "\" y=\"" << height - bottom + 38
    << "\" text-anchor=\"middle\">" << escape(c.x_label) << "</text>";
  double key_y = top + 16;
  for (const auto& series : c.series) {
    std::ostringstream band, line;
    band << 'M';
    line << 'M';
    for (std::size_t i = 0; i < n; ++i) {
      const double l = std::isnan(series.low[i]) ? series.mean[i] : series.low[i];
      band << (i ? "L" : "") << coord(x(xs[i])) << ' ' << coord(y(l));
      line << (i ? "L" : "") << coord(x(xs[i])) << ' ' << coord(y(series.mean[i]));
    }
    for (std::size_t i = n; i-- > 0;) {
      const double h = std::isnan(series.high[i]) ? series.mean[i] : series.high[i];
      band << 'L' << coord(x(xs[i])) << ' ' << coord(y(h));
    }
    s << "<path d=\"" << band.str() << "Z\" fill=\"" << series.colour << "\" fill-opacity=\"0.2\"/>"
      << "<path d=\"" << line.str() << "\" fill=\"none\" stroke=\"" << series.colour
      << "\" stroke-width=\"2\"/>";
    s << "<rect x=\"" << left + 10 << "\" y=\"" << key_y - 9 << "\" width=\"14\" height=\"10\" fill=\""
      << series.colour << "\"/><text x=\"" << left + 30 << "\" y=\"" << key_y << "\">"
      << escape(series.name) << "</text>";
    key_y += 16;
  }
  caption_line(s, c.caption);
  return s.str();
}

namespace {

const char* style = R"(body{font-family:sans-serif;max-width:64rem;margin:2rem auto;padding:0 1rem;color:#222}
table{border-collapse:collapse;margin:0.5rem 0 1.5rem}th,td{border:1px solid #bbb;padding:0.2rem 0.5rem;text-align:right}
th{background:#eee}td.l,th.l{text-align:left}tr.no td{background:#fde8e8}caption{text-align:left;font-weight:bold;padding:0.3rem 0}
svg.figure{width:100%;max-width:640px;height:auto;display:block;border:1px solid #ddd;margin:0.5rem 0}
svg text{font-size:12px;fill:#222}svg text.t{font-size:14px}svg text.c{font-size:10px}
svg .grid{stroke:#ddd}svg .frame{fill:none;stroke:#444}svg .bar{fill:#4878a8}svg .err{stroke:#111;stroke-width:1.5;fill:none}
figure{margin:1rem 0}figcaption{font-size:0.9rem;color:#444}p.meta{color:#444})";

std::string page(const std::string& title, const std::string& body) {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
         escape(title) + "</title>\n<style>\n" + style + "\n</style>\n</head>\n<body>\n<h1>" +
         escape(title) + "</h1>\n" + body + "</body>\n</html>\n";
}

std::string provenance_line() {
  const nlohmann::json p = provenance();
  return "hrcsim " + p["version"].get<std::string>() + " (source commit " + p["commit"].get<std::string>() + ")";
}

std::string scenario_block(const sim::Scenario& s) {
  std::ostringstream h;
  h << "<p class=\"meta\" id=\"scenario\">Scenario <code>" << escape(s.source) << "</code>; base: "
    << escape(s.base) << "; seed " << s.study.seed << "; " << s.study.subjects
    << " subjects. Written by " << escape(provenance_line()) << ".</p>\n";
  return h.str();
}

std::string cell(const nlohmann::json& v) {
  if (v.is_null())
    return "NA";
  if (v.is_boolean())
    return v.get<bool>() ? "yes" : "no";
  if (v.is_number())
    return num(v.get<double>());
  return escape(v.get<std::string>());
}

// The paper's side of a claim as the CLI prints it: "-7 %", "sig", "n.s. (p = 0.103)", "317 s".
std::string paper_cell(const nlohmann::json& c) {
  const std::string kind = c.value("kind", "");
  if (kind == "significance" || kind == "block") {
    const bool sig = c.value("paper_significant", false);
    return std::string(sig ? "sig" : "n.s.") +
           (c["paper"].is_number() ? " (p = " + num(c["paper"].get<double>(), 3) + ")" : "");
  }
  if (c["paper"].is_null())
    return "not stated";
  if (kind == "percent")
    return num(c["paper"].get<double>(), 3) + " %";
  if (kind == "mean_time")
    return num(c["paper"].get<double>(), 4) + " s";
  return cell(c["paper"]);
}

std::string percent_interval(const nlohmann::json& p, const nlohmann::json& interval) {
  return num(100 * p.get<double>(), 3) + " % [" + num(100 * interval[0].get<double>(), 3) + ", " +
         num(100 * interval[1].get<double>(), 3) + "]";
}

std::string claim_table(const nlohmann::json& claims) {
  std::ostringstream h;
  const bool posterior = !claims.empty() && claims[0].contains("posterior_probability");
  h << "<table id=\"claims\"><caption>Paper vs simulation</caption><thead><tr><th class=\"l\">claim</th>"
       "<th>paper</th><th>simulated</th><th>simulated p</th><th>reproduced</th><th>satisfiable</th>"
    << (posterior ? "<th>posterior P(reproduced) [95 %]</th>" : "") << "</tr></thead><tbody>\n";
  for (const auto& c : claims) {
    h << "<tr" << (c["reproduced"].get<bool>() ? "" : " class=\"no\"") << "><td class=\"l\">"
      << escape(c["claim"].get<std::string>()) << "</td><td>" << escape(paper_cell(c)) << "</td><td>"
      << cell(c["simulated"]) << "</td><td>"
      << (c["simulated_p"].is_number() ? escape(format_p_value(c["simulated_p"].get<double>())) : "NA")
      << "</td><td>" << cell(c["reproduced"]) << "</td><td>" << cell(c["satisfiable"]) << "</td>";
    if (posterior)
      h << "<td>" << escape(percent_interval(c["posterior_probability"], c["posterior_probability_95"])) << "</td>";
    h << "</tr>\n";
  }
  h << "</tbody></table>\n";
  return h.str();
}

// What the claim table's words mean, from the replication's own settings.
std::string claim_legend(const nlohmann::json& replication, bool seeds, bool posterior) {
  std::ostringstream h;
  const double alpha = replication.value("alpha", 0.05);
  h << "<dl id=\"legend\">"
    << "<dt>reproduced</dt><dd>A percent claim: the simulated percent difference, (mean_a - mean_b) / "
       "mean_b, is within &plusmn;"
    << num(replication.value("percent_tolerance_pp", 2.0)) << " pp of the paper's. A significance claim: the "
       "same decision at alpha = " << num(alpha) << " (and, when significant, the same direction). A block "
       "claim: the same decision about the subject (block) effect. The mean total time: within &plusmn;"
    << num(replication.value("mean_total_time_tolerance_s", 10.0)) << " s.</dd>"
    << "<dt>satisfiable</dt><dd>Whether a study of this size can reproduce the claim together with the "
       "paper's other claims at all (the consistency audit below); a claim that is not satisfiable "
       "cannot reproduce whatever the model.</dd>"
    << "<dt>alpha</dt><dd>" << num(alpha) << ", the paper's significance level, for every test here.</dd>";
  if (seeds || posterior)
    h << "<dt>95 % interval of a share</dt><dd>Wilson's score interval for a binomial share: how far "
         "the share of studies could move with more studies (Monte Carlo error), not the spread of "
         "the figure itself.</dd>";
  if (posterior)
    h << "<dt>posterior P(reproduced)</dt><dd>The share of studies of the paper's size, each with its "
         "unknowns drawn from the posterior, that reproduce the claim: the probability, given what "
         "the paper's figures say about the unknowns, that a new study would.</dd>";
  h << "</dl>\n";
  return h.str();
}

std::string list(const std::string& id, const nlohmann::json& items) {
  std::string h = "<ul id=\"" + id + "\">";
  for (const auto& f : items)
    h += "<li>" + escape(f.get<std::string>()) + "</li>";
  return h + "</ul>\n";
}

// An ANOVA table of the JSON form {term: {df, ss, ms, F, p}}.
std::string anova_table(const std::string& caption, const nlohmann::json& table) {
  std::ostringstream h;
  h << "<table class=\"anova\"><caption>" << escape(caption)
    << "</caption><thead><tr><th class=\"l\">term</th><th>df</th><th>SS</th><th>MS</th><th>F</th>"
       "<th>p</th></tr></thead><tbody>";
  for (const char* term : {"treatment", "block", "residual"}) {
    if (!table.contains(term))
      continue;
    const auto& r = table[term];
    h << "<tr><td class=\"l\">" << (std::string(term) == "block" ? "subject (block)" : term) << "</td><td>"
      << cell(r.value("df", nlohmann::json())) << "</td><td>" << cell(r.value("ss", nlohmann::json()))
      << "</td><td>" << cell(r.value("ms", nlohmann::json())) << "</td><td>"
      << cell(r.value("F", nlohmann::json())) << "</td><td>"
      << (r.contains("p") ? escape(format_p_value(r["p"].get<double>())) : "") << "</td></tr>";
  }
  h << "</tbody></table>\n";
  return h.str();
}

std::string tukey_table(const nlohmann::json& tukey) {
  std::ostringstream h;
  h << "<table class=\"tukey\"><caption>Tukey HSD (" << tukey["design"].get<std::string>()
    << " model, " << num(100 * tukey["conf_level"].get<double>(), 3)
    << " % family-wise intervals)</caption><thead><tr><th class=\"l\">pair</th><th>difference</th>"
       "<th>lower</th><th>upper</th><th>q</th><th>adjusted p</th></tr></thead><tbody>";
  for (const auto& p : tukey["pairs"])
    h << "<tr><td class=\"l\">" << escape(p["a"].get<std::string>() + " - " + p["b"].get<std::string>())
      << "</td><td>" << cell(p["diff"]) << "</td><td>" << cell(p["lwr"]) << "</td><td>" << cell(p["upr"])
      << "</td><td>" << cell(p["q"]) << "</td><td>" << escape(format_p_value(p["p_adj"].get<double>()))
      << "</td></tr>";
  h << "</tbody></table>\n";
  return h.str();
}

double RoundRow::*measure_member(const std::string& measure) {
  return measure == "assembly_time" ? &RoundRow::assembly_time : &RoundRow::total_idle;
}

std::string replication_figure(const sim::Scenario& s, const std::vector<RoundRow>& rows,
                               const std::string& measure, const std::string& title) {
  const auto& models = s.study.models;
  std::map<int, std::vector<double>> by_subject;
  for (const RoundRow& r : rows) {
    auto& values = by_subject[r.subject];
    values.resize(models.size(), NAN);
    const auto at = std::find(models.begin(), models.end(), r.model) - models.begin();
    values[static_cast<std::size_t>(at)] = r.*measure_member(measure);
  }
  std::vector<std::vector<double>> complete;
  for (const auto& [subject, values] : by_subject)
    if (std::none_of(values.begin(), values.end(), [](double v) { return std::isnan(v); }))
      complete.push_back(values);
  BarChart chart;
  chart.title = title + ": mean, 95% within-subject CI";
  chart.y_label = measure + " (s)";
  chart.caption = "n = " + std::to_string(complete.size()) + " subjects; seed " +
                  std::to_string(s.study.seed) + "; Cousineau-Morey intervals";
  chart.half_widths = stats::within_subject_half_widths(complete, 0.95);
  for (std::size_t j = 0; j < models.size(); ++j) {
    chart.labels.emplace_back(to_string(models[j]));
    double sum = 0;
    for (const auto& v : complete)
      sum += v[j];
    chart.means.push_back(sum / static_cast<double>(complete.size()));
  }
  return "<figure>" + svg_bar_chart(chart) + "<figcaption>" + escape(title) +
         " per model: means with 95 % within-subject confidence intervals (Cousineau 2005 with "
         "Morey's 2008 correction), which match the repeated-measures comparison. " +
         escape(chart.caption) + "; scenario base: " + escape(s.base) + ".</figcaption></figure>\n";
}

} // namespace

std::string replication_report_html(const sim::Scenario& s, const StudyReplication& rep,
                                    const nlohmann::json* seeds_report, const std::string& command) {
  std::ostringstream b;
  b << scenario_block(s);
  if (!command.empty())
    b << "<p class=\"meta\" id=\"command\">Made by <code>" << escape(command) << "</code></p>\n";
  const bool posterior = rep.replication.contains("posterior");
  b << "<h2>Paper vs simulation</h2>\n" << claim_table(rep.replication["claims"]);
  if (posterior) {
    const auto& post = rep.replication["posterior"];
    const auto& p = post["provenance"];
    b << "<p id=\"posterior\">Posterior <code>" << escape(p["file"].get<std::string>()) << "</code> (SHA-256 <code>"
      << escape(p["sha256"].get<std::string>()) << "</code>): " << p["particles"].get<std::size_t>()
      << " particles, ESS " << num(p["ess"].get<double>())
      << (p["final_tolerance"].is_number() ? ", final tolerance " + num(p["final_tolerance"].get<double>()) : "")
      << ", " << (p["converged"].get<bool>() ? "converged" : "<strong>NOT converged</strong>");
    if (!p["converged"].get<bool>())
      b << " (" << escape(reasons_text(p["reasons"].get<std::vector<std::string>>())) << ")";
    b << "; " << post["draws"].get<int>() << " studies drawn from it. The probability that one such "
      << "study reproduces every claim: <strong>"
      << escape(percent_interval(post["all_claims_reproduced"], post["all_claims_reproduced_95"]))
      << "</strong>; every claim the audit calls satisfiable: <strong>"
      << escape(percent_interval(post["all_satisfiable_claims_reproduced"], post["all_satisfiable_claims_reproduced_95"]))
      << "</strong>.</p>\n";
  }
  b << claim_legend(rep.replication, seeds_report != nullptr, posterior)
    << "<h3>Consistency audit of the paper's claims</h3>\n" << list("audit", rep.replication["audit"]);
  if (seeds_report) {
    b << "<h2>How often each claim reproduces</h2>\n<table id=\"seeds\"><caption>"
      << (*seeds_report)["seeds"].get<int>()
      << " independent studies (replications of the seed)</caption><thead><tr><th class=\"l\">claim</th>"
         "<th>paper</th><th>simulated (mean; p-values: median)</th><th>reproduced</th><th>95 % interval</th>"
         "</tr></thead><tbody>";
    const auto& claims = (*seeds_report)["claims"];
    for (std::size_t i = 0; i < claims.size(); ++i) {
      const auto& c = claims[i];
      const auto& row = rep.replication["claims"][i]; // the same rows in the same order
      const std::string kind = row.value("kind", "");
      const bool pvalue = kind == "significance" || kind == "block";
      b << "<tr><td class=\"l\">" << escape(c["claim"].get<std::string>()) << "</td><td>"
        << escape(paper_cell(row)) << "</td><td>"
        << cell(pvalue && c.contains("median_simulated") ? c["median_simulated"] : c["mean_simulated"])
        << "</td><td>" << num(100 * c["fraction_reproduced"].get<double>(), 3) << " %</td><td>["
        << num(100 * c["fraction_reproduced_95"][0].get<double>(), 3) << ", "
        << num(100 * c["fraction_reproduced_95"][1].get<double>(), 3) << "] %</td></tr>";
    }
    b << "</tbody></table>\n";
  }
  b << "<h2>Figures</h2>\n"
    << replication_figure(s, rep.outcome.rows, "assembly_time", "Total assembly time")
    << replication_figure(s, rep.outcome.rows, "total_idle", "Total idle time (human + robot)");
  for (const char* measure : {"assembly_time", "total_idle"}) {
    const auto& a = rep.analysis["measures"][measure];
    b << "<h2>" << measure << "</h2>\n<p>Design: " << escape(a["design"].get<std::string>()) << " ("
      << escape(a["design_reason"].get<std::string>()) << ")</p>\n";
    if (a.contains("block_anova"))
      b << anova_table("Randomized block ANOVA", a["block_anova"]);
    if (a.contains("oneway_anova"))
      b << anova_table("One-way ANOVA", a["oneway_anova"]);
    b << tukey_table(a["tukey"]);
  }
  b << "<h2>Fluency (Hoffman 2019), means per model</h2>\n<table id=\"fluency\"><thead><tr>"
       "<th class=\"l\">metric</th>";
  const auto& fluency = rep.replication["fluency"];
  for (sim::Model m : s.study.models)
    b << "<th>" << to_string(m) << "</th>";
  b << "</tr></thead><tbody>";
  for (const char* metric : {"h_idle", "r_idle", "c_act", "f_del"}) {
    b << "<tr><td class=\"l\">" << metric << "</td>";
    for (sim::Model m : s.study.models)
      b << "<td>" << cell(fluency[metric][std::string(to_string(m))]) << "</td>";
    b << "</tr>";
  }
  b << "</tbody></table>\n";
  return page("hrcsim replication report", b.str());
}

std::string plan_report_html(const PlanRun& run, const std::string& command) {
  std::ostringstream b;
  const int reps = run.rows.empty() ? 0 : run.rows.front().reps;
  b << "<p class=\"meta\">Written by " << escape(provenance_line()) << ".</p>\n";
  if (!command.empty())
    b << "<p class=\"meta\" id=\"command\">Made by <code>" << escape(command) << "</code></p>\n";
  b << "<p id=\"mode\">" << reps << " simulated studies per number of subjects (seed " << run.seed
    << "), each analysed "
    << (run.analysis == "rm" ? "as a repeated-measures design (the ANOVA with its sphericity correction, Holm-adjusted "
                               "paired t tests for the pairs)"
                             : "as the paper did (block ANOVA, Tukey HSD)")
    << " and judged by its claims; study r at every number of subjects "
       "shares its first subjects (common random numbers). ";
  if (run.mode == "assurance")
    b << "<strong>Assurance</strong>: each study draws its unknowns from the posterior <code>"
      << escape(run.posterior["file"].get<std::string>()) << "</code> (SHA-256 <code>"
      << escape(run.posterior["sha256"].get<std::string>()) << "</code>, "
      << (run.posterior["converged"].get<bool>() ? "converged" : "<strong>NOT converged</strong>")
      << "), so a probability includes what is not known about the human and the robot.";
  else
    b << "<strong>Power at one parameter point</strong>: every study uses the same values of the unknowns, so "
         "a probability leaves out what is not known about them.";
  b << "</p>\n<h2>Subjects needed</h2>\n<table id=\"n_for\"><thead><tr><th class=\"l\">claim</th>"
       "<th>P &ge; 0.8</th><th>P &ge; 0.9</th></tr></thead><tbody>\n";
  const auto bound = [](double x) { return std::isnan(x) ? std::string("beyond the range") : num(x, 3); };
  const auto needed = [&](const PlanTarget& t) {
    if (std::isnan(t.subjects))
      return std::string("not within the range");
    return (t.at_smallest ? "&le; " : "") + num(t.subjects, 3) + " (" + bound(t.low) + " to " + bound(t.high) + ")";
  };
  for (std::size_t i = 0; i + 1 < run.n_for.size(); i += 2)
    b << "<tr><td class=\"l\">" << escape(run.n_for[i].claim) << "</td><td>" << needed(run.n_for[i]) << "</td><td>"
      << needed(run.n_for[i + 1]) << "</td></tr>\n";
  b << "</tbody></table>\n<p class=\"meta\">Interpolated between the numbers tried; in brackets, where the "
       "Wilson 95 % bounds cross the target.</p>\n<h2>Figures</h2>\n";
  std::vector<std::string> claims;
  for (const auto& r : run.rows)
    if (std::find(claims.begin(), claims.end(), r.claim) == claims.end())
      claims.push_back(r.claim);
  for (const auto& claim : claims) {
    LineChart chart;
    chart.title = claim;
    chart.x_label = "subjects";
    chart.y_label = "P(reproduced)";
    LineChart::Series series{run.mode, "#4878a8", {}, {}, {}};
    for (const auto& r : run.rows)
      if (r.claim == claim) {
        chart.x_labels.push_back(std::to_string(r.subjects));
        series.mean.push_back(r.probability);
        series.low.push_back(r.low);
        series.high.push_back(r.high);
      }
    chart.series.push_back(series);
    chart.caption = std::to_string(reps) + " studies per point; band: Wilson 95 %";
    b << "<figure>" << svg_line_chart(chart) << "<figcaption>" << escape(claim)
      << ": the probability that one study reproduces it, with its Wilson 95 % band</figcaption></figure>\n";
  }
  b << "<h2>Table</h2>\n<table id=\"plan\"><thead><tr><th>subjects</th><th class=\"l\">claim</th>"
       "<th>P(reproduced) [Wilson 95 %]</th><th>expected 95 % CI half-width</th></tr></thead><tbody>\n";
  for (const auto& r : run.rows)
    b << "<tr><td>" << r.subjects << "</td><td class=\"l\">" << escape(r.claim) << "</td><td>"
      << num(100 * r.probability, 3) << " % [" << num(100 * r.low, 3) << ", " << num(100 * r.high, 3) << "]</td><td>"
      << (std::isnan(r.ci_half_width_pp) ? std::string() : "&plusmn;" + num(r.ci_half_width_pp, 3) + " pp")
      << "</td></tr>\n";
  b << "</tbody></table>\n<p class=\"meta\">Expected 95 % CI half-width: for a percent claim, the mean over "
       "the studies of "
    << (run.analysis == "rm" ? "the paired t test's 95 % interval" : "Tukey's simultaneous 95 % interval")
    << " for the difference, in percentage points of the reference model's mean.</p>\n";
  for (const auto& claim : run.not_judged)
    b << "<p class=\"meta\">Not judged under this analysis (no test for it there): " << escape(claim) << "</p>\n";
  return page("hrcsim plan: how many subjects", b.str());
}

namespace {

// A sweep's summary CSV read back: the posterior provenance of its first line (null for a point
// sweep), the header with its axis columns first, the columns by name, and the rows' cells.
struct SweepSummary {
  nlohmann::json posterior;
  std::vector<std::string> header;
  std::size_t axes = 0;
  std::map<std::string, std::size_t> col;
  std::vector<std::vector<std::string>> rows;
  bool predictive = false; ///< posterior sweep: q05, q95 and prob_less columns

  const std::string& cell(const std::vector<std::string>& row, const char* name) const { return row[col.at(name)]; }
  double number(const std::vector<std::string>& row, const char* name) const {
    return cell(row, name) == "NA" ? NAN : std::stod(cell(row, name));
  }
};

SweepSummary read_sweep_summary(const std::string& summary_csv) {
  SweepSummary s;
  std::istringstream in(summary_csv);
  std::string line;
  // A posterior sweep's first line: "# posterior: {provenance}".
  while (std::getline(in, line) && line.rfind('#', 0) == 0) {
    const std::string marker = "# posterior: ";
    if (line.rfind(marker, 0) == 0)
      s.posterior = nlohmann::json::parse(line.substr(marker.size()));
  }
  const auto split = [](const std::string& text) {
    std::vector<std::string> fields;
    std::stringstream cells(text);
    for (std::string f; std::getline(cells, f, ',');)
      fields.push_back(f);
    return fields;
  };
  s.header = split(line);
  s.axes = static_cast<std::size_t>(std::find(s.header.begin(), s.header.end(), "kind") - s.header.begin());
  for (std::size_t i = 0; i < s.header.size(); ++i)
    s.col[s.header[i]] = i;
  while (std::getline(in, line))
    if (!line.empty())
      s.rows.push_back(split(line));
  s.predictive = !s.posterior.is_null() && s.col.count("q05");
  return s;
}

// What the intervals describe: the posterior the replications draw from, or one parameter point.
void write_sweep_answer_basis(std::ostream& b, const SweepSummary& s, int reps) {
  const nlohmann::json& posterior = s.posterior;
  if (!s.predictive) {
    b << "<p id=\"point\"><strong>Monte Carlo precision at one parameter point.</strong> Every replication "
         "uses the scenario's own values of the unknowns, so the intervals say how well the replications pin "
         "down the answer <em>at that point</em>, not what is known: run the sweep without "
         "<code>--point</code> to answer over the posterior.</p>\n";
    return;
  }
  b << "<p id=\"posterior\">Each replication draws the unknowns from the posterior <code>"
    << escape(posterior["file"].get<std::string>()) << "</code> (SHA-256 <code>"
    << escape(posterior["sha256"].get<std::string>()) << "</code>; " << posterior["particles"].get<std::size_t>()
    << " particles, ESS " << num(posterior["ess"].get<double>())
    << (posterior["final_tolerance"].is_number() ? ", final tolerance " + num(posterior["final_tolerance"].get<double>()) : "")
    << ", " << (posterior["converged"].get<bool>() ? "converged" : "<strong>NOT converged</strong>")
    << "): draw r at replication r of every point, so points are compared on common draws.";
  std::string held;
  for (const auto& h : posterior["held_at_grid_value"])
    held += (held.empty() ? "" : ", ") + h.get<std::string>();
  if (!held.empty())
    b << " The swept " << escape(held) << " is held at its grid value; the other unknowns are drawn.";
  b << " Two intervals are shown and they answer different questions: the <em>95 % CI of the mean</em> "
       "is how well " << reps << " replications pin down the average over the posterior (Monte Carlo "
       "precision); the <em>90 % predictive interval</em> (q05 to q95) is where one study's result "
       "falls given what is known of the unknowns. <code>prob_less</code> is the share of replications in "
       "which a's mean is below b's.</p>\n";
  std::string held_set;
  for (const auto& h : posterior.value("held_at_set_value", nlohmann::json::array()))
    held_set += (held_set.empty() ? "" : ", ") + h.get<std::string>();
  if (!held_set.empty())
    b << "<p id=\"held\">Held at the value set, not drawn: <code>" << escape(held_set) << "</code>.</p>\n";
}

// The x values of a one-axis sweep in grid order, and whether they all read as numbers.
std::pair<std::vector<std::string>, bool> sweep_x_values(const SweepSummary& s) {
  std::vector<std::string> xs;
  for (const auto& r : s.rows)
    if (std::find(xs.begin(), xs.end(), r[0]) == xs.end())
      xs.push_back(r[0]);
  bool numeric = true;
  for (const auto& x : xs) {
    std::size_t used = 0;
    try {
      std::stod(x, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    numeric = numeric && used == x.size();
  }
  return {xs, numeric};
}

// Each model's value of `measure` at every x (the mean with its CI, or with `predictive_band`
// the mean with q05..q95); a model missing at some x is left out.
std::vector<LineChart::Series> sweep_series(const sim::Scenario& base, const SweepSummary& s,
                                            const std::vector<std::string>& xs, const char* measure,
                                            bool predictive_band) {
  static const std::map<std::string, std::string> colours = {
      {"timing", "#d95f02"}, {"sensor", "#7570b3"}, {"adaptive", "#1b9e77"}};
  std::vector<LineChart::Series> all;
  for (sim::Model m : base.study.models) {
    LineChart::Series series{std::string(to_string(m)), colours.at(std::string(to_string(m))), {}, {}, {}};
    for (const auto& x : xs)
      for (const auto& r : s.rows)
        if (r[0] == x && s.cell(r, "kind") == "model" && s.cell(r, "level") == series.name &&
            s.cell(r, "measure") == measure) {
          series.mean.push_back(s.number(r, "mean"));
          series.low.push_back(s.number(r, predictive_band ? "q05" : "ci_low"));
          series.high.push_back(s.number(r, predictive_band ? "q95" : "ci_high"));
        }
    if (series.mean.size() == xs.size())
      all.push_back(std::move(series));
  }
  return all;
}

void write_sweep_figures(std::ostream& b, const sim::Scenario& base, const SweepSummary& s, int reps) {
  b << "<h2>Figures</h2>\n";
  if (s.axes != 1) {
    b << "<p>Figures are drawn for one swept parameter; a grid of " << s.axes
      << " is tabulated below (scripts/plot_sweep.sh draws two-parameter maps).</p>\n";
    return;
  }
  const auto [xs, numeric] = sweep_x_values(s);
  const std::string& axis = s.header[0];
  for (const char* measure : {"assembly_time", "total_idle"}) {
    LineChart chart;
    chart.title = std::string(measure) + " vs " + axis;
    chart.x_label = axis;
    chart.y_label = std::string(measure) + " (s)";
    chart.caption = "mean over " + std::to_string(reps) + " replications, band: 95% CI of the mean" +
                    std::string(s.predictive ? " (Monte Carlo precision over the posterior)" : "");
    chart.x_labels = xs;
    chart.numeric_x = numeric;
    chart.series = sweep_series(base, s, xs, measure, false);
    b << "<figure>" << svg_line_chart(chart) << "<figcaption>" << escape(chart.title) << ": "
      << escape(chart.caption) << "; scenario base: " << escape(base.base) << ".</figcaption></figure>\n";
    if (!s.predictive)
      continue;
    // The same means with the posterior predictive band: where one study would fall.
    LineChart band = chart;
    band.title = std::string(measure) + " vs " + axis + ", one study";
    band.caption = "mean, band: 90% posterior predictive interval of one study (q05-q95)";
    band.series = sweep_series(base, s, xs, measure, true);
    b << "<figure class=\"predictive\">" << svg_line_chart(band) << "<figcaption>" << escape(band.title) << ": "
      << escape(band.caption) << "; unknowns drawn from the posterior.</figcaption></figure>\n";
  }
}

void write_sweep_comparisons(std::ostream& b, const SweepSummary& s) {
  b << "<h2>Comparisons at every point</h2>\n<table id=\"comparisons\"><thead><tr>";
  for (std::size_t a = 0; a < s.axes; ++a)
    b << "<th class=\"l\">" << escape(s.header[a]) << "</th>";
  b << "<th class=\"l\">pair</th><th class=\"l\">measure</th><th>mean % difference</th><th>95 % CI of the mean</th>"
       "<th>significant share</th>"
    << (s.predictive ? "<th>90 % predictive interval</th><th>prob_less</th>" : "") << "</tr></thead><tbody>";
  for (const auto& r : s.rows) {
    if (s.cell(r, "kind") != "comparison")
      continue;
    b << "<tr>";
    for (std::size_t a = 0; a < s.axes; ++a)
      b << "<td class=\"l\">" << escape(r[a]) << "</td>";
    b << "<td class=\"l\">" << escape(s.cell(r, "level")) << "</td><td class=\"l\">" << escape(s.cell(r, "measure"))
      << "</td><td>" << text_number(s.cell(r, "mean")) << "</td><td>[" << text_number(s.cell(r, "ci_low"))
      << ", " << text_number(s.cell(r, "ci_high")) << "]</td><td>" << text_number(s.cell(r, "significant_share"))
      << "</td>";
    if (s.predictive)
      b << "<td>[" << text_number(s.cell(r, "q05")) << ", " << text_number(s.cell(r, "q95")) << "]</td><td>"
        << text_number(s.cell(r, "prob_less")) << "</td>";
    b << "</tr>";
  }
  b << "</tbody></table>\n";
}

} // namespace

std::string sweep_report_html(const sim::Scenario& base, const std::string& summary_csv, int reps,
                              const std::string& command) {
  const SweepSummary s = read_sweep_summary(summary_csv);
  std::ostringstream b;
  b << scenario_block(base);
  if (!command.empty())
    b << "<p class=\"meta\" id=\"command\">Made by <code>" << escape(command) << "</code></p>\n";
  std::string grid;
  for (std::size_t a = 0; a < s.axes; ++a)
    grid += (a ? " x " : "") + s.header[a];
  b << "<p id=\"grid\">Swept: " << escape(grid) << "; " << reps
    << " replications per point, on common random numbers (replication r of every point draws the "
       "same humans).</p>\n";
  write_sweep_answer_basis(b, s, reps);
  write_sweep_figures(b, base, s, reps);
  write_sweep_comparisons(b, s);
  return page("hrcsim sweep report", b.str());
}

} // namespace hrcsim::lab
