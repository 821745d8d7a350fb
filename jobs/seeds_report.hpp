// The `replicate --seeds` report (seeds.json, `--json`) and the per-replication claim checks
// that shards and MPI ranks pass around, so one process, a merged set of shards and an MPI job
// all write the same bytes.
#pragma once

#include "lab/paper_claims.hpp"
#include "lab/replication.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hrcsim::lab {

/// One replication's checks as text (doubles round-trip exactly; NaN as null) and back.
std::string checks_to_text(const std::vector<lab::ClaimCheck>& checks);
/// PartError naming `where` for text that is not a list of checks.
std::vector<lab::ClaimCheck> checks_from_text(const std::string& text, const std::string& where);

/// The report without its summaries: what identifies a seeds run (for parts) and what
/// seeds_report() completes.
nlohmann::json seeds_report_template(const sim::Scenario& scenario, int seeds,
                                     const std::vector<lab::ClaimRow>& rows,
                                     const lab::Audit& audit);

/// The report: the template with each claim's mean, central 95 % range and fraction reproduced.
nlohmann::json seeds_report(const nlohmann::json& report_template,
                            const std::vector<lab::ClaimSummary>& summary);

/// The summaries of every replication's checks as text (checks_to_text), given in replication
/// order: what one process, an MPI job and merged shards all report from.
std::vector<lab::ClaimSummary> summarize_check_texts(const std::vector<std::string>& texts);

} // namespace hrcsim::lab
