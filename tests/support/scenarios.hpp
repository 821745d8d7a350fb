// Small deterministic scenarios for tests: all CVs 0, durations that are exact in binary.
#pragma once

#include "sim/scenario.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hrcsim::testing {

/// 2 cycles x 4 cubes of 2 s; take 1, attach 1, pick at mid-cube; deliver 3, return 2, chunk 4.
/// A human cycle therefore lasts 1 + 1 + 4 * 2 = 10 s.
inline nlohmann::json deterministic_document() {
  return nlohmann::json::parse(R"({
    "study": {"subjects": 1, "seed": 1, "models": ["timing", "sensor", "adaptive"]},
    "task": {"cycles": 2, "cubes_per_cycle": 4},
    "population": {"cube_median_s": 2, "cube_cv": 0, "subject_cv": 0},
    "human": {"take_s": 1, "attach_s": 1, "pick_fraction": 0.5},
    "robot": {"deliver_s": 3, "return_s": 2, "secondary_chunk_s": 4},
    "timing": {"interval": 12, "anchor": "task_start"},
    "sensor": {"trigger_pick": 2}
  })");
}

inline sim::Scenario deterministic(const std::vector<std::string>& overrides = {}) {
  return sim::scenario_from_json(deterministic_document(), "test.json", overrides);
}

inline std::string source_path(const std::string& relative) {
  return std::string(HRCSIM_SOURCE_DIR) + "/" + relative;
}

/// The shipped paper scenario of the source tree.
inline const std::string paper_file = source_path("scenarios/paper.json");

} // namespace hrcsim::testing

namespace hrcsim::testing {

/// Whether this build runs under AddressSanitizer (the clang sanitizer and fuzz build), where the
/// long statistical checks are skipped: they test numbers, which the plain build checks, and
/// under ASan they cost minutes of CI while the short tests cover the same code for memory errors.
constexpr bool sanitized_build() {
#if defined(__SANITIZE_ADDRESS__)
  return true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  return true;
#else
  return false;
#endif
#else
  return false;
#endif
}

} // namespace hrcsim::testing
