// A fixed, portable 64-bit hash of text (FNV-1a): the same on every platform and compiler, unlike
// std::hash, so it can key random streams and identify sweeps across machines.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace hrcsim {

constexpr std::uint64_t fnv1a(std::string_view text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

/// fnv1a of the text as 16 hex digits: what identifies a run's inputs in its journal and parts.
inline std::string fnv1a_hex(std::string_view text) {
  char hash[17];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(fnv1a(text)));
  return hash;
}

} // namespace hrcsim
