// `hrcsim analyze FILE.csv`: the paper's analysis on a researcher's own tidy long CSV.
#include "app/analysis_report.hpp"
#include "app/context.hpp"
#include "app/validators.hpp"

#include "jobs/analysis_tables.hpp"
#include "jobs/analyze_job.hpp"
#include "stats/error.hpp"
#include "stats/long_table.hpp"

#include <CLI/CLI.hpp>

#include <memory>

namespace hrcsim::app {

namespace {

struct AnalyzeOptions {
  std::string file;
  lab::AnalyzeRequest request;
  std::string sep = "auto", decimal = "auto";
  std::string tables; ///< --tables DIR
  bool json = false;
  bool treatment_given = false;
  std::vector<std::string> levels; ///< --levels as given: a,b,c or FACTOR=a,b,c
};

void analyze(const AnalyzeOptions& o, Context& ctx) {
  stats::CsvDialect dialect;
  dialect.separator = o.sep == "," ? ',' : o.sep == ";" ? ';' : o.sep == "tab" ? '\t' : 0;
  dialect.decimal = o.decimal == "." ? '.' : o.decimal == "," ? ',' : 0;
  lab::AnalyzeRequest request = o.request;
  if (request.declared() && o.treatment_given)
    throw stats::DataError("--treatment names the one factor of an inferred design; with --within/"
                           "--between declare every factor there (--within " +
                           request.treatment + " or --between " + request.treatment + ")");
  // --levels a,b,c orders the one factor; --levels phase=pre,post,fup --levels hour=1,2 (or in
  // one list) orders named factors: an item with '=' starts a factor's list.
  std::vector<std::string> plain;
  std::string current;
  for (const auto& item : o.levels) {
    const auto eq = item.find('=');
    if (eq != std::string::npos) {
      current = item.substr(0, eq);
      if (request.factor_levels.count(current))
        throw stats::DataError("--levels: factor '" + current + "' is given twice");
      request.factor_levels[current].push_back(item.substr(eq + 1));
    } else if (!current.empty()) {
      request.factor_levels[current].push_back(item);
    } else {
      plain.push_back(item);
    }
  }
  if (!plain.empty() && !request.factor_levels.empty())
    throw stats::DataError("--levels: give every list as FACTOR=a,b,... or none ('" + plain.front() +
                           "' has no factor)");
  if (!request.factor_levels.empty() && !request.declared()) {
    if (request.factor_levels.size() != 1 || !request.factor_levels.count(request.treatment))
      throw stats::DataError("--levels: without --within/--between only the treatment '" +
                             request.treatment + "' has levels to order");
    plain = request.factor_levels.begin()->second;
    request.factor_levels.clear();
  }
  request.levels = plain;
  const lab::AnalyzeReport report = lab::analyze_table(stats::read_csv(o.file, dialect), request);
  if (!o.tables.empty())
    lab::write_analysis_tables(report, o.tables);
  if (o.json) {
    ctx.out << report.to_json().dump(2) << '\n';
    return;
  }
  const auto& r = report.request;
  if (r.declared()) {
    auto names = [](const std::vector<std::string>& v) {
      std::string s;
      for (const auto& x : v)
        s += (s.empty() ? "" : ", ") + x;
      return s.empty() ? std::string("none") : s;
    };
    ctx.out << "hrcsim analyze: " << o.file << " (" << report.rows << " rows; subject = "
            << r.subject << "; within: " << names(r.within) << "; between: " << names(r.between)
            << "; alpha = " << r.analysis.alpha << ")\n";
  } else {
    ctx.out << "hrcsim analyze: " << o.file << " (" << report.rows << " rows; subject = "
            << r.subject << ", treatment = " << r.treatment << ", alpha = " << r.analysis.alpha
            << ")\n";
  }
  for (const auto& note : report.notes)
    ctx.out << "note: " << note << '\n';
  for (const auto& k : report.skipped)
    ctx.out << "note: column '" << k.column << "' not analysed: " << k.reason << '\n';
  for (const auto& a : report.results) {
    ctx.out << '\n';
    print_report(ctx.out, a, r.treatment, r.analysis.alpha);
  }
  for (const auto& a : report.factorial) {
    ctx.out << '\n';
    print_factorial_report(ctx.out, a, r.analysis.alpha);
  }
}

} // namespace

void add_analyze_command(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<AnalyzeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "analyze", "Block and repeated-measures ANOVA, one-way and Welch ANOVA, Tukey, paired and rank tests, assumption checks on your own tidy long CSV");
  cmd->footer("Example:\n  hrcsim analyze study.csv --subject participant --within condition --between group --measure time --tables out/\nInput: a long CSV, one row per subject x level (--wide for one column per level).\nColumns of --tables: descriptives.csv (measure, level, n, mean, sd, se, ci_low, ci_high), anova.csv (one row per term and correction), pairwise.csv (one row per test and pair, with a significant column)");
  cmd->add_option("file", o->file, "CSV with one row per subject x treatment")->required();
  cmd->add_option("--subject", o->request.subject,
                  "Subject (block) column; without it, a file with no 'subject' column is read as "
                  "between-subject (each row its own subject)")
      ->capture_default_str()
      ->each([o](const std::string&) { o->request.subject_given = true; });
  cmd->add_option("--treatment", o->request.treatment,
                  "The one factor of an inferred design (within subjects when every subject has "
                  "every level, between when each has one; ambiguous data are refused)")
      ->capture_default_str()
      ->each([o](const std::string&) { o->treatment_given = true; });
  cmd->add_option("--within", o->request.within,
                  "Within-subject factor columns, comma-separated (declares the design: the "
                  "factorial ANOVA as afex's aov_ez)")
      ->delimiter(',');
  cmd->add_option("--between", o->request.between,
                  "Between-subject factor columns, comma-separated (declares the design)")
      ->delimiter(',');
  cmd->add_flag("--ids-restart", o->request.ids_restart,
                "Subject ids restart in each between group (P1..Pn per group): a subject is its id "
                "within its group");
  cmd->add_option("--measure", o->request.measures,
                  "Measure column (repeatable; default: every other numeric column)");
  cmd->add_option("--alpha", o->request.analysis.alpha, "Significance level for the block decision")
      ->check(open_unit_interval())
      ->capture_default_str();
  cmd->add_option("--conf", o->request.analysis.conf_level, "Confidence level of the Tukey intervals")
      ->check(open_unit_interval())
      ->capture_default_str();
  cmd->add_option("--design", o->request.design,
                  "auto (within-subject model when every subject has every level, one-way when "
                  "each has one observation), paper (the paper's keep-the-block-if-significant "
                  "procedure), block or oneway")
      ->check(one_of(lab::limits::design))
      ->capture_default_str();
  cmd->add_option("--correction", o->request.correction,
                  "Sphericity correction of the repeated-measures F: auto (none if Mauchly's p >= "
                  "alpha, else Greenhouse-Geisser if its epsilon < 0.75, else Huynh-Feldt), none, "
                  "gg or hf")
      ->check(one_of(lab::limits::correction))
      ->capture_default_str();
  cmd->add_option("--aggregate", o->request.aggregate,
                  "Repeated trials (several rows per subject x level): none (an error), mean or "
                  "median per cell")
      ->check(one_of(lab::limits::aggregate))
      ->capture_default_str();
  cmd->add_option("--levels", o->levels,
                  "Level order: a,b,c for the one factor, FACTOR=a,b,c (repeatable) for declared "
                  "factors; sets the pair order and the percent baselines (default: R's sorted "
                  "order, numbers numerically; hrcsim's model names in the paper's order)")
      ->delimiter(',');
  cmd->add_option("--wide", o->request.wide,
                  "Read a wide file: these comma-separated columns are the levels, one value each")
      ->delimiter(',');
  cmd->add_option("--sep", o->sep, "Field separator: auto (detected from the header), ',', ';' or tab")
      ->check(one_of(lab::limits::separator))
      ->capture_default_str();
  cmd->add_option("--decimal", o->decimal,
                  "Decimal mark: auto (',' in a ';'-separated file written with decimal commas), "
                  "'.' or ','")
      ->check(one_of(lab::limits::decimal_mark))
      ->capture_default_str();
  cmd->add_flag("--drop-incomplete", o->request.analysis.drop_incomplete,
                "Drop subjects missing a treatment instead of failing");
  cmd->add_option("--tables", o->tables,
                  "Also write descriptives.csv (with SE and CI), anova.csv and pairwise.csv (with a "
                  "significant column) into this directory: tidy tables for a paper");
  cmd->add_flag("--json", o->json, "Print JSON instead of the report");
  cmd->callback([o, &ctx] { analyze(*o, ctx); });
}

} // namespace hrcsim::app
