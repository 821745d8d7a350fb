// How the CSV readers word a DataError: "FILE:LINE: what", and names quoted (cut at 40
// characters, so a stray paragraph in a header cell does not flood the message).
#pragma once

#include "stats/error.hpp"

#include <cstddef>
#include <string>

namespace hrcsim::stats::detail {

[[noreturn]] inline void fail_at(const std::string& source, std::size_t line, const std::string& what) {
  throw DataError(source + ":" + std::to_string(line) + ": " + what);
}

inline std::string quote_name(const std::string& s) {
  return "'" + (s.size() > 40 ? s.substr(0, 37) + "..." : s) + "'";
}

} // namespace hrcsim::stats::detail
