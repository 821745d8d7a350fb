#include "jobs/seeds_report.hpp"

#include "lab/job.hpp"
#include "lab/json_number.hpp"
#include "jobs/parts.hpp"

#include <cmath>
#include <limits>

namespace hrcsim::lab {

using nlohmann::json;


std::string checks_to_text(const std::vector<lab::ClaimCheck>& checks) {
  json list = json::array();
  for (const auto& c : checks)
    list.push_back({json_number(c.simulated), json_number(c.simulated_p), c.reproduced});
  return list.dump();
}

std::vector<lab::ClaimCheck> checks_from_text(const std::string& text, const std::string& where) {
  const PartError malformed(where + ": expected a replication's claim checks [[simulated, p, reproduced], ...]");
  const json list = json::parse(text, nullptr, false);
  if (!list.is_array())
    throw malformed;
  std::vector<lab::ClaimCheck> checks;
  try {
    for (const auto& c : list)
      checks.push_back({number_or_nan(c.at(0)), number_or_nan(c.at(1)), c.at(2).get<bool>()});
  } catch (const json::exception&) {
    throw malformed;
  }
  return checks;
}

std::vector<lab::ClaimSummary> summarize_check_texts(const std::vector<std::string>& texts) {
  std::vector<std::vector<lab::ClaimCheck>> checks;
  for (std::size_t r = 0; r < texts.size(); ++r)
    checks.push_back(checks_from_text(texts[r], "replication " + std::to_string(r)));
  return lab::summarize_seeds(checks);
}

json seeds_report_template(const sim::Scenario& scenario, int seeds,
                           const std::vector<lab::ClaimRow>& rows, const lab::Audit& audit) {
  json claims = json::array();
  for (std::size_t r = 0; r < rows.size(); ++r)
    claims.push_back({{"claim", rows[r].claim},
                      {"paper", json_number(rows[r].paper)},
                      {"satisfiable", static_cast<bool>(audit.satisfiable[r])}});
  return {{"scenario_file", scenario.source}, {"scenario_base", scenario.base},
          {"seed", scenario.study.seed},
          {"seeds", seeds},                   {"claims", claims},
          {"audit", audit.findings},          {"scenario", scenario.resolved}};
}

json seeds_report(const json& report_template, const std::vector<lab::ClaimSummary>& summary) {
  json report = report_template;
  report["hrcsim"] = provenance(); // not in the template: the template is the parts' identity
  for (std::size_t r = 0; r < summary.size(); ++r) {
    const auto& s = summary[r];
    json& c = report["claims"][r];
    c["mean_simulated"] = s.mean_simulated;
    c["median_simulated"] = s.median_simulated;
    c["simulated_95"] = {s.simulated_lo, s.simulated_hi};
    c["fraction_reproduced"] = s.fraction_reproduced;
    c["fraction_reproduced_95"] = {s.fraction_lo, s.fraction_hi};
  }
  return report;
}

} // namespace hrcsim::lab
