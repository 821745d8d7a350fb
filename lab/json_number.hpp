// Numbers in the JSON the program writes: JSON has no NaN or infinity, so an undefined value
// (a p-value of a constant column, a ratio over zero) is written as null and read back as NaN.
#pragma once

#include "common/numbers.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

namespace hrcsim::lab {

inline nlohmann::json json_number(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

inline double number_or_nan(const nlohmann::json& j) { return j.is_null() ? nan : j.get<double>(); }

} // namespace hrcsim::lab
