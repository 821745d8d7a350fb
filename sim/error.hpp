// Error types of the simulation library. Every message is one line that names the file, the
// field and what was expected, so the CLI can print it as is.
#pragma once

#include <stdexcept>
#include <string>

namespace hrcsim::sim {

/// A scenario (file, --set override or parameter value) that cannot be simulated.
class ScenarioError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// A run that exceeded its event or time horizon: a model that would otherwise spin.
class HorizonError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

} // namespace hrcsim::sim
