// `hrcsim analyze FILE.csv`: the paper's analysis on a researcher's own tidy long CSV.
#include "app/analysis_report.hpp"
#include "app/context.hpp"
#include "app/validators.hpp"

#include "lab/analysis_tables.hpp"
#include "lab/analyze_job.hpp"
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
};

void analyze(const AnalyzeOptions& o, Context& ctx) {
  stats::CsvDialect dialect;
  dialect.separator = o.sep == "," ? ',' : o.sep == ";" ? ';' : o.sep == "tab" ? '\t' : 0;
  dialect.decimal = o.decimal == "." ? '.' : o.decimal == "," ? ',' : 0;
  const lab::AnalyzeReport report = lab::analyze_table(stats::read_csv(o.file, dialect), o.request);
  if (!o.tables.empty())
    lab::write_analysis_tables(report, o.tables);
  if (o.json) {
    ctx.out << report.to_json().dump(2) << '\n';
    return;
  }
  const auto& r = report.request;
  ctx.out << "hrcsim analyze: " << o.file << " (" << report.rows << " rows; subject = "
          << r.subject << ", treatment = " << r.treatment << ", alpha = " << r.analysis.alpha
          << ")\n";
  for (const auto& note : report.notes)
    ctx.out << "note: " << note << '\n';
  for (const auto& k : report.skipped)
    ctx.out << "note: column '" << k.column << "' not analysed: " << k.reason << '\n';
  for (const auto& a : report.results) {
    ctx.out << '\n';
    print_report(ctx.out, a, r.treatment, r.analysis.alpha);
  }
}

} // namespace

void add_analyze_command(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<AnalyzeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "analyze", "Block and repeated-measures ANOVA, one-way and Welch ANOVA, Tukey, paired and rank tests, assumption checks on your own tidy long CSV");
  cmd->footer("Example:\n  hrcsim analyze study.csv --subject participant --treatment condition --measure time --tables out/\nInput: a long CSV, one row per subject x level (--wide for one column per level).\nColumns of --tables: descriptives.csv (measure, level, n, mean, sd, se, ci_low, ci_high), anova.csv (one row per term and correction), pairwise.csv (one row per test and pair, with a significant column)");
  cmd->add_option("file", o->file, "CSV with one row per subject x treatment")->required();
  cmd->add_option("--subject", o->request.subject,
                  "Subject (block) column; without it, a file with no 'subject' column is read as "
                  "between-subject (each row its own subject)")
      ->capture_default_str()
      ->each([o](const std::string&) { o->request.subject_given = true; });
  cmd->add_option("--treatment", o->request.treatment, "Treatment column")->capture_default_str();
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
      ->check(CLI::IsMember({"auto", "paper", "block", "oneway"}))
      ->capture_default_str();
  cmd->add_option("--correction", o->request.correction,
                  "Sphericity correction of the repeated-measures F: auto (none if Mauchly's p >= "
                  "alpha, else Greenhouse-Geisser if its epsilon < 0.75, else Huynh-Feldt), none, "
                  "gg or hf")
      ->check(CLI::IsMember({"auto", "none", "gg", "hf"}))
      ->capture_default_str();
  cmd->add_option("--aggregate", o->request.aggregate,
                  "Repeated trials (several rows per subject x level): none (an error), mean or "
                  "median per cell")
      ->check(CLI::IsMember({"none", "mean", "median"}))
      ->capture_default_str();
  cmd->add_option("--levels", o->request.levels,
                  "Level order, comma-separated (sets the pair order and the percent baselines; "
                  "default: first appearance)")
      ->delimiter(',');
  cmd->add_option("--wide", o->request.wide,
                  "Read a wide file: these comma-separated columns are the levels, one value each")
      ->delimiter(',');
  cmd->add_option("--sep", o->sep, "Field separator: auto (detected from the header), ',', ';' or tab")
      ->check(CLI::IsMember({"auto", ",", ";", "tab"}))
      ->capture_default_str();
  cmd->add_option("--decimal", o->decimal,
                  "Decimal mark: auto (',' in a ';'-separated file written with decimal commas), "
                  "'.' or ','")
      ->check(CLI::IsMember({"auto", ".", ","}))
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
