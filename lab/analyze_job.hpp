// `analyze` as a library call: the paper's analysis of every measure of a researcher's tidy long
// table (a CSV read from disk, or a pandas DataFrame handed over by the Python module).
#pragma once

#include "stats/analysis.hpp"
#include "stats/long_table.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hrcsim::lab {

struct AnalyzeRequest {
  std::string subject = "subject";
  std::string treatment = "model";
  std::vector<std::string> measures; ///< empty: every numeric column but subject and treatment
  std::string design = "auto";       ///< auto (the paper's procedure), block or oneway
  std::string correction = "auto";   ///< sphericity correction: auto, none, gg or hf
  stats::AnalysisOptions analysis;   ///< alpha, conf_level, drop_incomplete (design is set from above)
};

struct AnalyzeReport {
  std::string file;
  AnalyzeRequest request;
  std::size_t rows = 0;
  std::vector<stats::MeasureAnalysis> results; ///< one per measure, in request order
  /// {"file", "subject", "treatment", "alpha", "measures": {name: lab::to_json(analysis)}}.
  nlohmann::json to_json() const;
};

/// Analyses every measure; everything is computed before anything is returned, so an error
/// leaves nothing half-reported. DataError for a missing column, no numeric measure, bad data,
/// or an unknown design.
AnalyzeReport analyze_table(const stats::CsvFile& csv, const AnalyzeRequest& request);

} // namespace hrcsim::lab
