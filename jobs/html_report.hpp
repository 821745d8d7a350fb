// Self-contained HTML reports a researcher can send to a colleague: one file, no network, no
// scripts, no external fonts or images; figures are inline SVG drawn here. `replicate --report`
// and `sweep --report` write them (atomically, like every output).
#pragma once

#include "jobs/replicate_job.hpp"
#include "sim/scenario.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hrcsim::lab {

/// A bar chart of means with error bars (the replication figures).
struct BarChart {
  std::string title, y_label, caption;
  std::vector<std::string> labels;
  std::vector<double> means, half_widths;
};

/// Lines of means with shaded interval bands against one swept parameter.
struct LineChart {
  struct Series {
    std::string name, colour;
    std::vector<double> mean, low, high; ///< one per x position
  };
  std::string title, x_label, y_label, caption;
  std::vector<std::string> x_labels; ///< the swept values as written
  bool numeric_x = true;             ///< false: categorical positions 0, 1, ...
  std::vector<Series> series;
};

/// The charts as <svg> elements (fixed viewBox, sized by CSS), with a <title> for screen readers.
std::string svg_bar_chart(const BarChart& chart);
std::string svg_line_chart(const LineChart& chart);

/// The replication report: scenario and base, the paper-vs-simulation claim table with the
/// audit, each measure's design decision, ANOVA and Tukey tables, the fluency table, the two
/// figures with within-subject 95 % intervals, and with `seeds_report` (replicate --seeds) how
/// often each claim reproduced.
/// With a posterior (replicate --posterior) also its provenance, the draws, each claim's
/// posterior probability with its interval and the joint probability that all claims reproduce.
/// A legend defines reproduced, satisfiable, alpha and the intervals; `command` (when given) is
/// the command line that made the report.
std::string replication_report_html(const sim::Scenario& scenario, const StudyReplication& rep,
                                    const nlohmann::json* seeds_report = nullptr,
                                    const std::string& command = "");

/// The sweep report from the summary CSV a sweep wrote: scenario and base, the grid, a figure per
/// measure (one swept parameter) and the comparison rows with their significant shares. A
/// posterior sweep (first line "# posterior: {...}") also states the posterior's provenance,
/// draws a second figure per measure with the 90 % predictive band beside the mean's 95 % CI,
/// and tabulates q05-q95 and prob_less. `command`, when given, is the command line.
std::string sweep_report_html(const sim::Scenario& base, const std::string& summary_csv,
                              int reps, const std::string& command = "");

struct PlanRun;

/// The plan report: how it was made (mode, studies per number of subjects, seed, the posterior's
/// provenance or "power at one point"), the subjects each claim needs for 0.8 and 0.9, one figure
/// per claim (probability against subjects with its Wilson 95 % band) and the whole table with the
/// percent claims' expected CI half-widths. `command`, when given, is the command line.
std::string plan_report_html(const PlanRun& run, const std::string& command = "");

} // namespace hrcsim::lab
