#include "lab/job.hpp"

#include "common/atomic_file.hpp"
#include "common/version.hpp"
#include "lab/cluster.hpp"
#include "lab/limits.hpp"
#include "sim/error.hpp"
#include "stats/error.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <thread>

namespace hrcsim::lab {

int exit_code_of(const std::exception& e) {
  if (dynamic_cast<const Interrupted*>(&e))
    return interrupted;
  if (const auto* remote = dynamic_cast<const RemoteError*>(&e))
    return remote->code();
  if (dynamic_cast<const sim::ScenarioError*>(&e) || dynamic_cast<const sim::HorizonError*>(&e) ||
      dynamic_cast<const stats::DataError*>(&e) || dynamic_cast<const PartError*>(&e) ||
      dynamic_cast<const OutputError*>(&e) || dynamic_cast<const OptionError*>(&e))
    return bad_input;
  return internal_error;
}

void check_option_range(const std::string& name, long long value, long long lo, long long hi) {
  if (value < lo || value > hi)
    throw OptionError("--" + name + ": expected an integer in [" + std::to_string(lo) + ", " +
                      std::to_string(hi) + "], got " + std::to_string(value));
}

int thread_count(int requested) {
  // 0 is the library's "all cores" (the faces' default), so its range starts there.
  check_option_range("threads", requested, 0, limits::threads.hi);
  if (requested > 0)
    return requested;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

namespace {

// The folder `cmake --install` put the shipped files in, found from the running program
// (<prefix>/bin/hrcsim -> <prefix>/share/hrcsim), so an installed hrcsim needs no source tree.
std::filesystem::path installed_data_dir() {
  std::error_code error;
  const auto program = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error)
    return {};
  return (program.parent_path() / HRCSIM_INSTALL_DATA_RELATIVE).lexically_normal();
}

} // namespace

std::string shipped_file(const std::string& relative) {
  if (std::filesystem::exists(relative))
    return relative;
  if (const char* dir = std::getenv("HRCSIM_DATA_DIR"); dir && *dir)
    return (std::filesystem::path(dir) / relative).string();
  if (const auto installed = installed_data_dir() / relative; std::filesystem::exists(installed))
    return installed.string();
  return std::string(HRCSIM_SOURCE_DIR) + "/" + relative;
}

std::string default_scenario_base() { return shipped_file("scenarios/paper.json"); }

std::string scenario_file_or_shipped(const std::string& scenario_file) {
  return scenario_file.empty() ? shipped_file("scenarios/paper.json") : scenario_file;
}

bool is_shipped_paper_scenario(const std::string& scenario_file) {
  if (scenario_file.empty())
    return true;
  std::error_code error;
  return std::filesystem::equivalent(scenario_file, shipped_file("scenarios/paper.json"), error);
}

nlohmann::json provenance() {
  return {{"version", hrcsim_version()}, {"commit", source_commit()}};
}

} // namespace hrcsim::lab
