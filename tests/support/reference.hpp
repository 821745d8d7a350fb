// Comparing against committed reference values (data/reference, made by the R and Python scripts
// in scripts/): relative closeness with the value and what it is in the failure message.
#pragma once

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <string>

namespace hrcsim::testing {

/// actual / want within `tol` of 1 (|actual| within tol when want is 0).
inline void expect_rel(double actual, double want, double tol, const std::string& what) {
  if (want == 0)
    EXPECT_NEAR(actual, 0.0, tol) << what;
  else
    EXPECT_NEAR(actual / want, 1.0, tol) << what << ": " << actual << " vs reference " << want;
}

/// data/reference/<relative path> of the source tree.
inline std::string reference_path(const std::string& relative) {
  return std::string(HRCSIM_SOURCE_DIR) + "/data/reference/" + relative;
}

/// A reference JSON file (a failed expectation if it cannot be opened).
inline nlohmann::json reference_json(const std::string& relative) {
  std::ifstream in(reference_path(relative));
  EXPECT_TRUE(in) << relative;
  return nlohmann::json::parse(in);
}

} // namespace hrcsim::testing
