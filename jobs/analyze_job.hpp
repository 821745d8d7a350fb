// `analyze` as a library call: the paper's analysis of every measure of a researcher's tidy long
// table (a CSV read from disk, or a pandas DataFrame handed over by the Python module).
#pragma once

#include "stats/analysis.hpp"
#include "stats/factorial_analysis.hpp"
#include "stats/long_table.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <vector>

namespace hrcsim::lab {

struct AnalyzeRequest {
  std::string subject = "subject";
  /// The subject column was named by the user. If not, and the file has no `subject` column,
  /// every row is its own subject (a between-subject design).
  bool subject_given = false;
  std::string treatment = "model";
  std::vector<std::string> measures; ///< empty: every numeric column but subject and treatment
  std::string design = "auto";       ///< auto (within-subject when complete), paper, block or oneway
  std::string correction = "auto";   ///< sphericity correction: auto, none, gg or hf
  std::string aggregate = "none";    ///< repeated trials per subject x level: none, mean, median
  std::vector<std::string> levels;   ///< the level order (--levels); empty: first appearance
  /// A wide file: these columns are the levels, one value each per row (--wide). Read as a long
  /// table with columns subject (the subject column, or the row), treatment and "value".
  std::vector<std::string> wide;
  stats::AnalysisOptions analysis;   ///< alpha, conf_level, drop_incomplete (design is set from above)
  /// Declared factors (--within, --between): the factorial analysis, nothing inferred. Empty:
  /// the one-factor analysis of `treatment`, whose design is inferred and refused when the data
  /// could mean two things.
  std::vector<std::string> within, between;
  bool ids_restart = false; ///< subject ids restart in each between group (--ids-restart)
  /// Level orders per factor (--levels FACTOR=a,b,c); `levels` is the one-factor form.
  std::map<std::string, std::vector<std::string>> factor_levels;
  bool declared() const { return !within.empty() || !between.empty(); }
};

struct AnalyzeReport {
  std::string file;
  AnalyzeRequest request;
  std::size_t rows = 0;
  std::vector<stats::MeasureAnalysis> results; ///< one per measure, in request order (--treatment)
  std::vector<stats::FactorialAnalysis> factorial; ///< one per measure, with declared factors
  std::vector<std::string> notes; ///< about the file: separator, title line, no subject column
  struct Skipped {
    std::string column, reason;
  };
  std::vector<Skipped> skipped; ///< numeric columns not analysed, and why
  /// {"file", "subject", "treatment", "alpha", "measures": {name: lab::to_json(analysis)}}.
  nlohmann::json to_json() const;
};

/// The paper's model order (timing, sensor, adaptive): the default order of a factor whose levels
/// are all model names.
std::vector<std::string> paper_model_order();

/// Analyses every measure; everything is computed before anything is returned, so an error
/// leaves nothing half-reported. By default the measures are the numeric columns other than
/// subject and treatment, skipping (with a reason) a column with an empty name (R's row names),
/// an integer column constant within each subject (an id) and a column without variation
/// relative to its size (a named measure without variation is skipped too: an F on round-off is
/// not a result). DataError for a missing column (a file that looks wide says so), no measure left,
/// bad data, or an unknown design, correction or aggregate. With --treatment only, DataError
/// whenever the design it would infer is ambiguous: subjects under one level mixed with subjects
/// under several, a subject with unequal rows per level (restarting ids), a text column constant
/// within every subject (an undeclared between factor); each message names the option that
/// settles it (--within / --between / --ids-restart).
AnalyzeReport analyze_table(const stats::CsvFile& csv, const AnalyzeRequest& request);

} // namespace hrcsim::lab
