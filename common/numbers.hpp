// Constants every layer uses, defined once so that no file needs its own copy.
#pragma once

#include <limits>

namespace hrcsim {

/// The marker for "not defined here" (a p-value of a constant column, a ratio over zero).
inline constexpr double nan = std::numeric_limits<double>::quiet_NaN();

} // namespace hrcsim
