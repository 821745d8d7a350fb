// SHA-256 of bytes (OpenSSL's libcrypto), for stating exactly which file an answer was made from:
// unlike the fnv1a of hash.hpp, a digest anyone can recompute with `sha256sum`.
#pragma once

#include <string>
#include <string_view>

namespace hrcsim {

/// The SHA-256 digest of `bytes` as 64 lower-case hex digits (what `sha256sum` prints).
std::string sha256_hex(std::string_view bytes);

} // namespace hrcsim
