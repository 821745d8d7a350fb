#include "common/format.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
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

std::string format_p_value(double p) {
  if (std::isnan(p))
    return "NA";
  return p < 0.001 ? "< 0.001" : format_printf("%.3f", p);
}

std::string format_printf(const char* format, double x) {
  const int length = std::snprintf(nullptr, 0, format, x);
  std::string text(static_cast<std::size_t>(std::max(length, 0)), '\0');
  std::snprintf(text.data(), text.size() + 1, format, x); // writes the terminator into size()
  return text;
}

std::string format_rounded(double x, int digits) {
  if (!std::isfinite(x))
    return format_number(x);
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, digits);
  return std::string(buf, r.ptr);
}

std::string join_names(const std::vector<std::string>& names, std::size_t shown) {
  std::string s;
  for (std::size_t i = 0; i < names.size() && i < shown; ++i)
    s += (i ? ", " : "") + names[i];
  if (names.size() > shown)
    s += ", ... (" + std::to_string(names.size()) + " in all)";
  return s;
}

} // namespace hrcsim
