// The words of the scenario documentation, one entry per key of the schema in sim/scenario.cpp:
// kept apart from the validation code so that the prose reads as a table. scenario_key_docs()
// joins them with each key's default and valid range; scenarios/README.md is generated from it.
#pragma once

#include <string>

namespace hrcsim::sim::detail {

struct KeyProse {
  const char* unit;    ///< "s" or "-"
  const char* meaning; ///< what the key controls
  const char* source;  ///< the paper's words behind it, or why it is not in the paper
};

/// The prose of a schema key; nullptr for a key without any (a test forbids that).
const KeyProse* key_prose(const std::string& path);

} // namespace hrcsim::sim::detail
