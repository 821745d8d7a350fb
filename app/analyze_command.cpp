// `hrcsim analyze FILE.csv`: the paper's analysis on a researcher's own tidy long CSV.
#include "app/analysis_report.hpp"
#include "app/context.hpp"
#include "app/validators.hpp"

#include "lab/analyze_job.hpp"
#include "stats/long_table.hpp"

#include <CLI/CLI.hpp>

#include <memory>

namespace hrcsim::app {

namespace {

struct AnalyzeOptions {
  std::string file;
  lab::AnalyzeRequest request;
  bool json = false;
};

void analyze(const AnalyzeOptions& o, Context& ctx) {
  const lab::AnalyzeReport report = lab::analyze_table(stats::read_csv(o.file), o.request);
  if (o.json) {
    ctx.out << report.to_json().dump(2) << '\n';
    return;
  }
  const auto& r = report.request;
  ctx.out << "hrcsim analyze: " << o.file << " (" << report.rows << " rows; subject = "
          << r.subject << ", treatment = " << r.treatment << ", alpha = " << r.analysis.alpha
          << ")\n";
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
  cmd->add_option("file", o->file, "CSV with one row per subject x treatment")->required();
  cmd->add_option("--subject", o->request.subject, "Subject (block) column")->capture_default_str();
  cmd->add_option("--treatment", o->request.treatment, "Treatment column")->capture_default_str();
  cmd->add_option("--measure", o->request.measures,
                  "Measure column (repeatable; default: every other numeric column)");
  cmd->add_option("--alpha", o->request.analysis.alpha, "Significance level for the block decision")
      ->check(open_unit_interval())
      ->capture_default_str();
  cmd->add_option("--conf", o->request.analysis.conf_level, "Confidence level of the Tukey intervals")
      ->check(open_unit_interval())
      ->capture_default_str();
  cmd->add_option("--design", o->request.design, "auto (the paper's procedure), block or oneway")
      ->check(CLI::IsMember({"auto", "block", "oneway"}))
      ->capture_default_str();
  cmd->add_option("--correction", o->request.correction,
                  "Sphericity correction of the repeated-measures F: auto (none if Mauchly's p >= "
                  "alpha, else Greenhouse-Geisser if its epsilon < 0.75, else Huynh-Feldt), none, "
                  "gg or hf")
      ->check(CLI::IsMember({"auto", "none", "gg", "hf"}))
      ->capture_default_str();
  cmd->add_flag("--drop-incomplete", o->request.analysis.drop_incomplete,
                "Drop subjects missing a treatment instead of failing");
  cmd->add_flag("--json", o->json, "Print JSON instead of the report");
  cmd->callback([o, &ctx] { analyze(*o, ctx); });
}

} // namespace hrcsim::app
