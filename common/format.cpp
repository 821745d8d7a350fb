#include "common/format.hpp"

#include <charconv>
#include <cmath>

namespace hrcsim {

std::string format_number(double x) {
  if (std::isnan(x))
    return "NA";
  if (std::isinf(x))
    return x > 0 ? "Inf" : "-Inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

} // namespace hrcsim
