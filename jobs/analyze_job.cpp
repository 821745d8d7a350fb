#include "jobs/analyze_job.hpp"

#include "jobs/analysis_json.hpp"
#include "lab/job.hpp"
#include "lab/limits.hpp"
#include "lab/model_names.hpp"
#include "stats/error.hpp"

#include "common/format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <set>
#include <string_view>
#include <unordered_map>
#include <numeric>
#include <stdexcept>

namespace hrcsim::lab {

nlohmann::json AnalyzeReport::to_json() const {
  nlohmann::json j;
  j["hrcsim"] = provenance();
  j["file"] = file;
  j["subject"] = request.subject;
  if (request.declared()) {
    j["within"] = request.within;
    j["between"] = request.between;
  } else {
    j["treatment"] = request.treatment;
  }
  j["alpha"] = request.analysis.alpha;
  j["notes"] = notes;
  j["skipped"] = nlohmann::json::array();
  for (const auto& k : skipped)
    j["skipped"].push_back({{"column", k.column}, {"reason", k.reason}});
  for (const auto& r : results)
    j["measures"][r.measure] = lab::to_json(r);
  for (const auto& r : factorial)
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
      csv.rows.add_row(std::vector<std::string>{
          has_subject ? std::string(wide.rows[r][s_col]) : "row" + std::to_string(wide.lines[r]),
          request.wide[l], std::string(wide.rows[r][level_columns[l]])});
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


// Why a numeric column should not be analysed as a measure of a declared design, or "".
std::string factorial_skip_reason(const stats::CsvFile& csv, std::size_t column, const std::string& subject) {
  if (csv.header[column].empty())
    return "empty column name (R's write.csv row names): not a measure";
  std::map<std::string, double> first;
  bool varies_within = false, repeated = false, integer = true;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, largest = 0;
  const std::size_t s_col = subject.empty() ? 0 : stats::column_index(csv, subject);
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const auto v = stats::number_cell(csv, r, column);
    if (!v)
      continue;
    lo = std::min(lo, *v);
    hi = std::max(hi, *v);
    largest = std::max(largest, std::abs(*v));
    integer = integer && *v == std::round(*v);
    if (subject.empty())
      continue;
    const auto [it, fresh] = first.try_emplace(std::string(csv.rows[r][s_col]), *v);
    if (!fresh) {
      repeated = true;
      varies_within = varies_within || it->second != *v;
    }
  }
  if (!(hi >= lo))
    return "every value is missing";
  if (hi - lo <= 1e-9 * largest)
    return "no variation (every value is " + format_number(lo) + ")";
  if (repeated && !varies_within)
    return integer ? "integer and constant within each subject: an id, not a measure"
                   : "constant within each subject: a subject attribute (a covariate), not a "
                     "measure of the levels";
  return "";
}

// Rows per subject and treatment level, in order of first appearance; keyed by views into the
// table (a million rows in well under a second; string keys took longer than the analysis).
struct LevelCoverage {
  std::vector<std::string_view> subjects, levels;
  std::vector<std::vector<std::size_t>> rows_of; ///< [subject][level] (short: 0 beyond)
};

LevelCoverage level_coverage(const stats::CsvFile& csv, std::size_t s_col, std::size_t t_col) {
  LevelCoverage cover;
  auto& subjects = cover.subjects;
  auto& levels = cover.levels;
  auto& rows_of = cover.rows_of;
  std::unordered_map<std::string_view, std::size_t> subject_index, level_index;
  for (const auto& row : csv.rows) {
    const std::string_view s = row[s_col], t = row[t_col];
    if (stats::is_missing(s) || stats::is_missing(t))
      continue;
    const auto [si, new_subject] = subject_index.try_emplace(s, subjects.size());
    if (new_subject) {
      subjects.push_back(s);
      rows_of.emplace_back();
    }
    const auto [li, new_level] = level_index.try_emplace(t, levels.size());
    if (new_level)
      levels.push_back(t);
    auto& counts = rows_of[si->second];
    if (counts.size() < levels.size())
      counts.resize(levels.size(), 0);
    ++counts[li->second];
  }
  return cover;
}

// Subjects under one level beside subjects under several: refused, since it can mean two things.
// Returns how many subjects have several levels (0: between subjects).
std::size_t refuse_mixed_coverage(const stats::CsvFile& csv, const LevelCoverage& cover, const std::string& treatment,
                                  const std::string& settle) {
  const auto levels_seen = [](const std::vector<std::size_t>& counts) {
    return static_cast<std::size_t>(std::count_if(counts.begin(), counts.end(), [](std::size_t c) { return c > 0; }));
  };
  std::vector<std::string> single;
  std::size_t several = 0;
  for (std::size_t s = 0; s < cover.subjects.size(); ++s) {
    if (levels_seen(cover.rows_of[s]) == 1)
      single.emplace_back(cover.subjects[s]);
    else
      ++several;
  }
  if (!single.empty() && several > 0) {
    std::vector<std::string> shown(single.begin(), single.begin() + std::min<std::ptrdiff_t>(3, static_cast<std::ptrdiff_t>(single.size())));
    throw stats::DataError(csv.source + ": " + std::to_string(single.size()) + " subject(s) (" +
                           join_names(shown) + (single.size() > 3 ? ", ..." : "") +
                           ") have rows under one level of '" + treatment + "' and " +
                           std::to_string(several) +
                           " under several: a mixed design, ids that restart in each group, or "
                           "missing rows? " + settle);
  }
  return several;
}

// With --aggregate: a subject with more rows under one level than under another.
void refuse_unequal_cells(const stats::CsvFile& csv, const LevelCoverage& cover, const std::string& treatment,
                          const std::string& settle) {
  const auto& levels = cover.levels;
  std::vector<std::size_t> by_name(levels.size());
  std::iota(by_name.begin(), by_name.end(), std::size_t{0});
  std::sort(by_name.begin(), by_name.end(), [&](std::size_t x, std::size_t y) { return levels[x] < levels[y]; });
  for (std::size_t s = 0; s < cover.subjects.size(); ++s) {
    const auto& counts = cover.rows_of[s];
    std::size_t lo = levels.size(), hi = levels.size();
    for (std::size_t l : by_name) {
      const std::size_t c = l < counts.size() ? counts[l] : 0;
      if (c == 0)
        continue;
      if (lo == levels.size() || c < counts[lo])
        lo = l;
      if (hi == levels.size() || c >= counts[hi])
        hi = l;
    }
    if (counts[lo] != counts[hi])
      throw stats::DataError(csv.source + ": subject '" + std::string(cover.subjects[s]) + "' has " +
                             std::to_string(counts[hi]) + " rows under " + treatment + " '" +
                             std::string(levels[hi]) + "' but " + std::to_string(counts[lo]) +
                             " under '" + std::string(levels[lo]) +
                             "': ids that restart in each group, or unequal trials? " + settle);
  }
}

// A text column constant within every subject is a between factor the one-factor analysis
// would silently ignore.
void refuse_ignored_between_factor(const stats::CsvFile& csv, std::size_t s_col, std::size_t t_col,
                                   const std::string& treatment, const std::vector<std::string>& measures) {
  for (std::size_t c = 0; c < csv.header.size(); ++c) {
    const std::string& name = csv.header[c];
    if (c == s_col || c == t_col || name.empty() ||
        std::find(measures.begin(), measures.end(), name) != measures.end())
      continue;
    std::unordered_map<std::string_view, std::string_view> value_of;
    std::set<std::string_view> values;
    bool constant = true;
    for (const auto& row : csv.rows) {
      if (!constant)
        break;
      if (stats::is_missing(row[s_col]) || stats::is_missing(row[c]))
        continue;
      const auto [it, fresh] = value_of.try_emplace(row[s_col], row[c]);
      constant = fresh || it->second == row[c];
      values.insert(row[c]);
    }
    // A numeric column constant within subjects is a covariate (speed_factor), not a factor.
    const bool numeric = std::all_of(values.begin(), values.end(), [&](std::string_view v) {
      std::string text(v);
      if (csv.decimal == ',')
        std::replace(text.begin(), text.end(), ',', '.');
      char* end = nullptr;
      std::strtod(text.c_str(), &end);
      return !text.empty() && end == text.c_str() + text.size();
    });
    if (constant && values.size() >= 2 && !numeric) {
      std::vector<std::string> shown(values.begin(), values.end());
      if (shown.size() > 3)
        shown.resize(3);
      throw stats::DataError(csv.source + ": column '" + name + "' is constant within every subject (" +
                             join_names(shown) + (values.size() > 3 ? ", ..." : "") +
                             "): a between factor the one-factor analysis of '" + treatment +
                             "' would ignore; --within " + treatment + " --between " + name +
                             " analyses both, --within " + treatment + " alone ignores it");
    }
  }
}

// --treatment alone: the design is inferred from how subjects cover the levels. Refuses data
// that could mean two things, naming what was seen and the option that settles it.
void refuse_ambiguous_design(const stats::CsvFile& csv, const std::string& subject,
                             const std::string& treatment, const std::vector<std::string>& measures,
                             bool aggregating) {
  const std::size_t s_col = stats::column_index(csv, subject);
  const std::size_t t_col = stats::column_index(csv, treatment);
  const LevelCoverage cover = level_coverage(csv, s_col, t_col);
  const std::string settle = "declare the design: --within " + treatment +
                             " (each subject sees every level) or --between " + treatment +
                             " (each subject one level; --ids-restart when ids restart in each group)";
  if (refuse_mixed_coverage(csv, cover, treatment, settle) == 0)
    return; // one level per subject: between subjects, nothing to misread
  // Without --aggregate a repeated cell is an error of its own, with its own hint.
  if (aggregating)
    refuse_unequal_cells(csv, cover, treatment, settle);
  refuse_ignored_between_factor(csv, s_col, t_col, treatment, measures);
}

// --aggregate as the table readers take it, one of its row's choices.
stats::Aggregate aggregate_of(const AnalyzeRequest& request) {
  lab::check_choice(lab::limits::aggregate, request.aggregate);
  return request.aggregate == "mean"     ? stats::Aggregate::mean
         : request.aggregate == "median" ? stats::Aggregate::median
                                         : stats::Aggregate::none;
}

// Declared factors: the factorial analysis of every measure.
void analyze_declared(const stats::CsvFile& csv, const AnalyzeRequest& request, AnalyzeReport& report) {
  std::string subject = request.subject;
  const auto has = [&](const std::string& name) {
    return std::find(csv.header.begin(), csv.header.end(), name) != csv.header.end();
  };
  if (!has(subject)) {
    if (request.subject_given || !request.within.empty())
      stats::column_index(csv, subject); // named (or needed) but absent: the usual message
    report.notes.push_back("no '" + subject + "' column: each row is its own subject");
    subject.clear();
  }
  stats::FactorialDesign design{subject, request.within, request.between};
  stats::FactorialOptions options;
  options.aggregate = aggregate_of(request);
  options.drop_incomplete = request.analysis.drop_incomplete;
  options.ids_restart = request.ids_restart;
  options.level_order = request.factor_levels;
  options.preferred = paper_model_order();
  std::vector<std::string> factors = request.within;
  factors.insert(factors.end(), request.between.begin(), request.between.end());
  if (!request.levels.empty()) {
    if (factors.size() != 1)
      throw stats::DataError("--levels: with several factors name the factor: --levels " +
                             factors.front() + "=a,b,...");
    options.level_order[factors.front()] = request.levels;
  }
  for (const auto& [factor, order] : options.level_order)
    if (std::find(factors.begin(), factors.end(), factor) == factors.end())
      throw stats::DataError("--levels: '" + factor + "' is not a declared factor (" +
                             join_names(factors) + ")");
  for (const auto& f : factors)
    stats::column_index(csv, f);
  std::vector<std::string> exclude = factors;
  if (!subject.empty())
    exclude.push_back(subject);
  const bool named = !request.measures.empty();
  std::vector<std::string> measures;
  if (named) {
    measures = request.measures;
  } else {
    for (const auto& m : stats::numeric_columns(csv, exclude)) {
      const std::string reason = factorial_skip_reason(csv, stats::column_index(csv, m), subject);
      if (reason.empty())
        measures.push_back(m);
      else
        report.skipped.push_back({m, reason});
    }
  }
  if (measures.empty()) {
    std::string msg = csv.source + ": no numeric column besides the subject and the factors to "
                                   "analyse (name one with --measure)";
    for (const auto& k : report.skipped)
      msg += "; '" + k.column + "' skipped: " + k.reason;
    throw stats::DataError(msg);
  }
  stats::FactorialAnalysisOptions analysis;
  analysis.alpha = request.analysis.alpha;
  analysis.conf_level = request.analysis.conf_level;
  analysis.correction = stats::parse_sphericity_correction(request.correction);
  std::vector<stats::FactorialData> data; // every measure read before any is analysed
  for (const auto& m : measures)
    data.push_back(stats::factorial_data(csv, design, m, options));
  for (const auto& d : data)
    report.factorial.push_back(stats::analyze_factorial(d, analysis));
}

} // namespace

std::vector<std::string> paper_model_order() {
  std::vector<std::string> order;
  for (Model m : {Model::timing, Model::sensor, Model::adaptive})
    order.emplace_back(to_string(m));
  return order;
}

namespace {

// The one-factor analysis's choices from the request: its design and sphericity correction.
stats::AnalysisOptions analysis_options(const AnalyzeRequest& request) {
  lab::check_choice(lab::limits::design, request.design);
  lab::check_choice(lab::limits::correction, request.correction);
  stats::AnalysisOptions options = request.analysis;
  options.design = request.design == "block"    ? stats::DesignChoice::block
                   : request.design == "oneway" ? stats::DesignChoice::oneway
                   : request.design == "paper"  ? stats::DesignChoice::paper
                                                : stats::DesignChoice::automatic;
  options.correction = stats::parse_sphericity_correction(request.correction);
  return options;
}

// How each measure's long table is read: level order, the paper's model order first, aggregation.
stats::LongTableOptions long_table_options(const AnalyzeRequest& request) {
  stats::LongTableOptions table_options;
  table_options.level_order = request.levels;
  table_options.sort_levels = true;
  table_options.preferred = paper_model_order();
  table_options.aggregate = aggregate_of(request);
  return table_options;
}

// The long table of every measure to analyse: the named ones, or every numeric column but the
// subject and the treatment, less those with nothing to compare (each skip said in the report).
// All are read before any is skipped, so bad data is an error first.
std::vector<stats::LongTable> measure_tables(const stats::CsvFile& csv, const AnalyzeRequest& request,
                                             const std::string& subject,
                                             const stats::LongTableOptions& table_options, AnalyzeReport& report) {
  std::vector<std::string> exclude{request.treatment};
  if (!subject.empty())
    exclude.push_back(subject);
  const bool named = !request.measures.empty();
  const std::vector<std::string> candidates =
      named ? request.measures : stats::numeric_columns(csv, exclude);
  std::vector<stats::LongTable> tables;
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
          levels.emplace_back(row[t_col]);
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
  return tables;
}

} // namespace

AnalyzeReport analyze_table(const stats::CsvFile& input, const AnalyzeRequest& given) {
  AnalyzeRequest request = given;
  const stats::CsvFile csv = request.wide.empty() ? input : wide_to_long(input, request);
  if (!request.wide.empty() && request.measures.empty())
    request.measures = {"value"};
  AnalyzeReport report;
  report.file = csv.source;
  report.request = request;
  report.rows = input.rows.size();
  report.notes = csv.notes;
  const stats::AnalysisOptions options = analysis_options(request);
  const stats::LongTableOptions table_options = long_table_options(request);
  if (request.declared()) {
    if (!request.wide.empty())
      throw stats::DataError("--wide reads one factor: use --treatment, not --within/--between");
    if (request.design != "auto")
      throw stats::DataError("--design " + request.design +
                             " chooses the one-factor model of --treatment; with --within/--between "
                             "the declared design is analysed");
    analyze_declared(csv, request, report);
    return report;
  }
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
  if (!subject.empty())
    refuse_ambiguous_design(csv, subject, request.treatment, request.measures,
                            request.aggregate != "none");
  const std::vector<stats::LongTable> tables = measure_tables(csv, request, subject, table_options, report);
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
