// The Shapiro-Wilk test of normality by Royston's algorithm AS R94 (1995), as R's shapiro.test
// computes it: the W statistic from approximate normal-order coefficients and its p-value from
// Royston's normalising transformations (exact for n = 3).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace hrcsim::stats {

struct ShapiroWilk {
  double W = 0, p = 0;
};

/// The test on `values` (any order). Absent, with `why` set, when it does not apply: fewer than
/// 3 or more than 5000 values (the algorithm's range), or all values (nearly) equal.
std::optional<ShapiroWilk> shapiro_wilk(std::vector<double> values, std::string* why = nullptr);

} // namespace hrcsim::stats
