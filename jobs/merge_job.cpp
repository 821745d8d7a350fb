#include "jobs/merge_job.hpp"

#include "jobs/certificate.hpp"
#include "jobs/parts.hpp"
#include "jobs/plan_job.hpp"
#include "jobs/seeds_report.hpp"
#include "jobs/sensitivity_job.hpp"

namespace hrcsim::lab {

Merged merge_part_files(const std::vector<std::string>& paths) {
  std::vector<Part> parts;
  for (const auto& path : paths)
    parts.push_back(read_part(path));
  if (parts.empty())
    throw PartError("merge: no part files given");
  const std::string command = parts.front().header.identity.value("command", "");
  if (command == "replicate --seeds")
    return {seeds_report(parts.front().header.identity.at("report"), summarize_check_texts(join_parts(parts)))
                    .dump(2) +
                "\n",
            {},
            {}};
  if (command == "posterior --certify") {
    Merged merged;
    merged.files = certificate_files(merge_certificate_parts(parts));
    return merged;
  }
  if (command == "plan")
    return {merge_plan_parts(parts).csv, {}, {}};
  if (command == "sensitivity") {
    bool json = false;
    const SensitivityRun run = merge_sensitivity_parts(parts, json);
    return {sensitivity_output(run, json), run.warnings, {}};
  }
  return {merge_sweep_parts(parts), {}, {}};
}

} // namespace hrcsim::lab
