#include "lab/analyze_job.hpp"

#include "lab/analysis_json.hpp"
#include "lab/job.hpp"
#include "stats/error.hpp"

#include "common/format.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace hrcsim::lab {

nlohmann::json AnalyzeReport::to_json() const {
  nlohmann::json j;
  j["hrcsim"] = provenance();
  j["file"] = file;
  j["subject"] = request.subject;
  j["treatment"] = request.treatment;
  j["alpha"] = request.analysis.alpha;
  j["notes"] = notes;
  j["skipped"] = nlohmann::json::array();
  for (const auto& k : skipped)
    j["skipped"].push_back({{"column", k.column}, {"reason", k.reason}});
  for (const auto& r : results)
    j["measures"][r.measure] = lab::to_json(r);
  return j;
}

namespace {

// A wide file (one column per level) as the long table it stands for.
stats::CsvFile wide_to_long(const stats::CsvFile& wide, const AnalyzeRequest& request) {
  std::vector<std::size_t> level_columns;
  for (const auto& level : request.wide)
    level_columns.push_back(stats::column_index(wide, level));
  const bool has_subject = std::find(wide.header.begin(), wide.header.end(), request.subject) !=
                           wide.header.end();
  const std::size_t s_col = has_subject ? stats::column_index(wide, request.subject) : 0;
  stats::CsvFile csv;
  csv.source = wide.source;
  csv.decimal = wide.decimal;
  csv.separator = wide.separator;
  csv.notes = wide.notes;
  csv.header = {request.subject, request.treatment, "value"};
  for (std::size_t r = 0; r < wide.rows.size(); ++r)
    for (std::size_t l = 0; l < level_columns.size(); ++l) {
      csv.rows.push_back({has_subject ? wide.rows[r][s_col] : "row" + std::to_string(wide.lines[r]),
                          request.wide[l], wide.rows[r][level_columns[l]]});
      csv.lines.push_back(wide.lines[r]);
    }
  csv.notes.push_back("wide file read as long (--wide): columns " + join_names(request.wide) +
                      " are the levels of '" + request.treatment + "', their cells the measure 'value'");
  return csv;
}

// Why a numeric column should not be analysed (by default, or at all), or "" if it should.
std::string skip_reason(const stats::CsvFile& csv, std::size_t column, const std::string& subject,
                        bool named, const stats::LongTable& table) {
  const std::vector<double>& values = table.values;
  double largest = 0, lo = values.front(), hi = values.front();
  for (double v : values) {
    largest = std::max(largest, std::abs(v));
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (named)
    return ""; // a measure asked for is analysed; analyze_measure reports it has no variation
  if (hi - lo <= 1e-9 * largest)
    return hi == lo ? "no variation (every value is " + format_number(lo) + ")"
                    : "no variation (its range, " + format_rounded(hi - lo, 2) +
                          ", is round-off relative to its size, " + format_rounded(largest, 4) + ")";
  if (csv.header[column].empty())
    return "empty column name (R's write.csv row names): not a measure";
  if (subject.empty() || !stats::block_structure(table).repeated)
    return "";
  // A column that never changes within a subject (who has several rows) describes subjects (an
  // id, or a covariate such as a speed factor), it is not a measure of the levels.
  std::vector<double> first(table.subjects.size(), std::numeric_limits<double>::quiet_NaN());
  bool integer = true;
  for (std::size_t i = 0; i < table.size(); ++i) {
    double& seen = first[table.subject_of[i]];
    if (std::isnan(seen))
      seen = table.values[i];
    else if (seen != table.values[i])
      return "";
    integer = integer && table.values[i] == std::round(table.values[i]);
  }
  return integer ? "integer and constant within each subject: an id, not a measure"
                 : "constant within each subject: a subject attribute (a covariate), not a "
                   "measure of the levels";
}

} // namespace

AnalyzeReport analyze_table(const stats::CsvFile& input, const AnalyzeRequest& given) {
  AnalyzeRequest request = given;
  const stats::CsvFile csv = request.wide.empty() ? input : wide_to_long(input, request);
  if (!request.wide.empty() && request.measures.empty())
    request.measures = {"value"};
  AnalyzeReport report{csv.source, request, input.rows.size(), {}, csv.notes, {}};
  stats::AnalysisOptions options = request.analysis;
  if (request.design == "block")
    options.design = stats::DesignChoice::block;
  else if (request.design == "oneway")
    options.design = stats::DesignChoice::oneway;
  else if (request.design == "auto")
    options.design = stats::DesignChoice::automatic;
  else if (request.design == "paper")
    options.design = stats::DesignChoice::paper;
  else
    throw stats::DataError("design: expected auto, paper, block or oneway, got '" + request.design + "'");
  try {
    options.correction = stats::parse_sphericity_correction(request.correction);
  } catch (const std::invalid_argument& e) {
    throw stats::DataError(std::string("correction: ") + e.what());
  }
  stats::LongTableOptions table_options;
  table_options.level_order = request.levels;
  if (request.aggregate == "mean")
    table_options.aggregate = stats::Aggregate::mean;
  else if (request.aggregate == "median")
    table_options.aggregate = stats::Aggregate::median;
  else if (request.aggregate != "none")
    throw stats::DataError("aggregate: expected none, mean or median, got '" + request.aggregate + "'");
  const auto has = [&](const std::string& name) {
    return std::find(csv.header.begin(), csv.header.end(), name) != csv.header.end();
  };
  if (!has(request.treatment)) {
    const auto numeric = stats::numeric_columns(csv, {request.subject});
    if (numeric.size() >= 2 && request.wide.empty())
      throw stats::DataError(
          csv.source + ": no column '" + request.treatment + "'; the file looks wide (one column "
          "per level: " + join_names(numeric) + "): make it long (one row per subject x level, "
          "columns subject, " + request.treatment + ", value) or read it with --wide " +
          numeric.front() + "," + numeric[1] + (numeric.size() > 2 ? ",..." : ""));
    stats::column_index(csv, request.treatment); // the usual message, with a suggestion
  }
  std::string subject = request.subject;
  if (!has(subject)) {
    if (request.subject_given)
      stats::column_index(csv, subject); // named but absent: an error with a suggestion
    report.notes.push_back("no '" + subject + "' column: each row is its own subject "
                           "(a between-subject design)");
    subject.clear();
  }
  std::vector<std::string> exclude{request.treatment};
  if (!subject.empty())
    exclude.push_back(subject);
  const bool named = !request.measures.empty();
  const std::vector<std::string> candidates =
      named ? request.measures : stats::numeric_columns(csv, exclude);
  std::vector<stats::LongTable> tables; // read first: bad data is an error before any skipping
  const std::size_t t_col = stats::column_index(csv, request.treatment);
  for (const auto& m : candidates) {
    if (!named) {
      // A column filled for one level only (what only the adaptive model predicts, in
      // cycles.csv) compares nothing.
      const std::size_t m_col = stats::column_index(csv, m);
      std::vector<std::string> levels;
      for (const auto& row : csv.rows)
        if (!stats::is_missing(row[m_col]) &&
            std::find(levels.begin(), levels.end(), row[t_col]) == levels.end())
          levels.push_back(row[t_col]);
      if (levels.size() < 2) {
        report.skipped.push_back({m, "values for one level only (" + join_names(levels) +
                                         "): nothing to compare"});
        continue;
      }
    }
    stats::LongTable table = stats::long_table(csv, subject, request.treatment, m, table_options);
    const std::string reason = skip_reason(csv, stats::column_index(csv, m), subject, named, table);
    if (reason.empty())
      tables.push_back(std::move(table));
    else
      report.skipped.push_back({m, reason});
  }
  if (tables.empty()) {
    std::string msg = csv.source + ": no numeric column besides '" + request.subject + "' and '" +
                      request.treatment + "' to analyse (name one with --measure)";
    for (const auto& k : report.skipped)
      msg += "; '" + k.column + "' skipped: " + k.reason;
    throw stats::DataError(msg);
  }
  for (const auto& table : tables)
    report.results.push_back(stats::analyze_measure(table, options));
  return report;
}

} // namespace hrcsim::lab
