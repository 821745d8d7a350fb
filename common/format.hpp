// Numbers as text, the same on every platform: what CSV cells and canonical labels use.
#pragma once

#include <string>
#include <vector>

namespace hrcsim {

/// Shortest text that reads back as the same double ("317.5", "0.1", "1e-300"); "NA" for NaN
/// (as R and pandas read it), "Inf" / "-Inf" for infinities. Uses std::to_chars.
std::string format_number(double x);

/// `x` through a printf conversion for one double ("%.2f", "%+g%%"): report text, not data.
std::string format_printf(const char* format, double x);

/// `x` to `digits` significant digits for messages ("10.98", "341.9"); general notation.
std::string format_rounded(double x, int digits = 4);

/// A p-value as reports print it (APA style): "< 0.001" below 0.001, else three decimals
/// ("0.031"); "NA" for NaN.
std::string format_p_value(double p);

/// "a, b, c", or the first `shown` and "... (N in all)" for longer lists: names in messages.
std::string join_names(const std::vector<std::string>& names, std::size_t shown = 10);

} // namespace hrcsim
