#include "app/scenario_options.hpp"

#include "lab/job.hpp"
#include "app/validators.hpp"

#include <CLI/CLI.hpp>

namespace hrcsim::app {

void ScenarioOptions::add_to(CLI::App& command) {
  command.add_option("--scenario", path, "Scenario JSON (default: scenarios/paper.json)");
  command.add_option("--seed", seed, "Overrides study.seed")->check(non_negative_integer());
  command.add_option("--subjects", subjects, "Overrides study.subjects")
      ->check(integer_in(lab::limits::subjects));
  command.add_option("--set", sets, "Overrides any scenario value: key.path=value (repeatable)");
}

std::string ScenarioOptions::file() const {
  return lab::scenario_file_or_shipped(path);
}

std::vector<std::string> ScenarioOptions::overrides() const {
  std::vector<std::string> all;
  if (seed)
    all.push_back("study.seed=" + std::to_string(*seed));
  if (subjects)
    all.push_back("study.subjects=" + std::to_string(*subjects));
  all.insert(all.end(), sets.begin(), sets.end());
  return all;
}

sim::Scenario ScenarioOptions::load(std::ostream& warnings) const {
  sim::Scenario scenario = sim::load_scenario(file(), overrides(), lab::default_scenario_base());
  for (const auto& w : scenario.warnings)
    warnings << "hrcsim: warning: " << w.message << "\n";
  return scenario;
}

} // namespace hrcsim::app
