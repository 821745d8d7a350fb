// `hrcsim analyze FILE.csv`: the paper's analysis on a researcher's own tidy long CSV.
#include "app/analysis_report.hpp"
#include "app/context.hpp"
#include "app/validators.hpp"

#include "stats/error.hpp"
#include "stats/long_table.hpp"

#include <CLI/CLI.hpp>

#include <memory>

namespace hrcsim::app {

namespace {

struct AnalyzeOptions {
  std::string file;
  std::string subject = "subject";
  std::string treatment = "model";
  std::vector<std::string> measures;
  stats::AnalysisOptions analysis;
  std::string design = "auto";
  bool json = false;
};

void analyze(AnalyzeOptions& o, Context& ctx) {
  o.analysis.design = o.design == "block"    ? stats::DesignChoice::block
                      : o.design == "oneway" ? stats::DesignChoice::oneway
                                             : stats::DesignChoice::automatic;
  const stats::CsvFile csv = stats::read_csv(o.file);
  stats::column_index(csv, o.subject);
  stats::column_index(csv, o.treatment);
  const std::vector<std::string> measures =
      o.measures.empty() ? stats::numeric_columns(csv, {o.subject, o.treatment}) : o.measures;
  if (measures.empty())
    throw stats::DataError(o.file + ": no numeric column besides '" + o.subject + "' and '" +
                           o.treatment + "' to analyse (name one with --measure)");
  // Everything is computed before anything is printed: an error leaves stdout empty.
  std::vector<stats::MeasureAnalysis> results;
  for (const auto& m : measures)
    results.push_back(
        stats::analyze_measure(stats::long_table(csv, o.subject, o.treatment, m), o.analysis));
  if (o.json) {
    nlohmann::json j;
    j["file"] = o.file;
    j["subject"] = o.subject;
    j["treatment"] = o.treatment;
    j["alpha"] = o.analysis.alpha;
    for (const auto& r : results)
      j["measures"][r.measure] = to_json(r);
    ctx.out << j.dump(2) << '\n';
    return;
  }
  ctx.out << "hrcsim analyze: " << o.file << " (" << csv.rows.size() << " rows; subject = "
          << o.subject << ", treatment = " << o.treatment << ", alpha = " << o.analysis.alpha
          << ")\n";
  for (const auto& r : results) {
    ctx.out << '\n';
    print_report(ctx.out, r, o.treatment);
  }
}

} // namespace

void add_analyze_command(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<AnalyzeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "analyze", "Block ANOVA, one-way ANOVA and Tukey HSD on your own tidy long CSV");
  cmd->add_option("file", o->file, "CSV with one row per subject x treatment")->required();
  cmd->add_option("--subject", o->subject, "Subject (block) column")->capture_default_str();
  cmd->add_option("--treatment", o->treatment, "Treatment column")->capture_default_str();
  cmd->add_option("--measure", o->measures,
                  "Measure column (repeatable; default: every other numeric column)");
  cmd->add_option("--alpha", o->analysis.alpha, "Significance level for the block decision")
      ->check(open_unit_interval())
      ->capture_default_str();
  cmd->add_option("--conf", o->analysis.conf_level, "Confidence level of the Tukey intervals")
      ->check(open_unit_interval())
      ->capture_default_str();
  cmd->add_option("--design", o->design, "auto (the paper's procedure), block or oneway")
      ->check(CLI::IsMember({"auto", "block", "oneway"}))
      ->capture_default_str();
  cmd->add_flag("--drop-incomplete", o->analysis.drop_incomplete,
                "Drop subjects missing a treatment instead of failing");
  cmd->add_flag("--json", o->json, "Print JSON instead of the report");
  cmd->callback([o, &ctx] { analyze(*o, ctx); });
}

} // namespace hrcsim::app
