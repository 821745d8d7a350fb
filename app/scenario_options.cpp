#include "app/scenario_options.hpp"

#include "app/cli.hpp"
#include "app/validators.hpp"

#include <CLI/CLI.hpp>

#include <filesystem>

namespace hrcsim::app {

std::string default_scenario_path() {
  const std::string local = "scenarios/paper.json";
  if (std::filesystem::exists(local))
    return local;
  return std::string(HRCSIM_SOURCE_DIR) + "/" + local;
}

void ScenarioOptions::add_to(CLI::App& command) {
  command.add_option("--scenario", path, "Scenario JSON (default: scenarios/paper.json)");
  command.add_option("--seed", seed, "Overrides study.seed")->check(non_negative_integer());
  command.add_option("--subjects", subjects, "Overrides study.subjects");
  command.add_option("--set", sets, "Overrides any scenario value: key.path=value (repeatable)");
}

sim::Scenario ScenarioOptions::load() const {
  std::vector<std::string> overrides;
  if (seed)
    overrides.push_back("study.seed=" + std::to_string(*seed));
  if (subjects)
    overrides.push_back("study.subjects=" + std::to_string(*subjects));
  overrides.insert(overrides.end(), sets.begin(), sets.end());
  return sim::load_scenario(path.empty() ? default_scenario_path() : path, overrides);
}

} // namespace hrcsim::app
