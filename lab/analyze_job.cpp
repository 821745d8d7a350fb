#include "lab/analyze_job.hpp"

#include "lab/analysis_json.hpp"
#include "stats/error.hpp"

#include <stdexcept>

namespace hrcsim::lab {

nlohmann::json AnalyzeReport::to_json() const {
  nlohmann::json j;
  j["file"] = file;
  j["subject"] = request.subject;
  j["treatment"] = request.treatment;
  j["alpha"] = request.analysis.alpha;
  for (const auto& r : results)
    j["measures"][r.measure] = lab::to_json(r);
  return j;
}

AnalyzeReport analyze_table(const stats::CsvFile& csv, const AnalyzeRequest& request) {
  AnalyzeReport report{csv.source, request, csv.rows.size(), {}};
  stats::AnalysisOptions options = request.analysis;
  if (request.design == "block")
    options.design = stats::DesignChoice::block;
  else if (request.design == "oneway")
    options.design = stats::DesignChoice::oneway;
  else if (request.design == "auto")
    options.design = stats::DesignChoice::automatic;
  else
    throw stats::DataError("design: expected auto, block or oneway, got '" + request.design + "'");
  try {
    options.correction = stats::parse_sphericity_correction(request.correction);
  } catch (const std::invalid_argument& e) {
    throw stats::DataError(std::string("correction: ") + e.what());
  }
  stats::column_index(csv, request.subject);
  stats::column_index(csv, request.treatment);
  const std::vector<std::string> measures =
      request.measures.empty() ? stats::numeric_columns(csv, {request.subject, request.treatment})
                               : request.measures;
  if (measures.empty())
    throw stats::DataError(csv.source + ": no numeric column besides '" + request.subject +
                           "' and '" + request.treatment + "' to analyse (name one with --measure)");
  for (const auto& m : measures)
    report.results.push_back(stats::analyze_measure(
        stats::long_table(csv, request.subject, request.treatment, m), options));
  return report;
}

} // namespace hrcsim::lab
