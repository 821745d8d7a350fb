// The scenario options every simulating command shares: --scenario, --seed, --subjects, --set.
#pragma once

#include "sim/scenario.hpp"

#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace hrcsim::app {

struct ScenarioOptions {
  std::string path;
  std::optional<std::uint64_t> seed;
  std::optional<int> subjects;
  std::vector<std::string> sets;

  void add_to(CLI::App& command);
  /// Loads the scenario with --seed, --subjects and every --set applied, in that order.
  sim::Scenario load() const;
};

} // namespace hrcsim::app
