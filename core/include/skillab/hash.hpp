// The one FNV-1a hash of skillab: stream seeds (rng.hpp) and file hashes (io.hpp, hash_hex) use it.
#pragma once

#include <cstdint>
#include <string_view>

namespace skillab {

/// FNV-1a 64-bit hash of bytes.
constexpr std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (char c : bytes) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ull;
  return h;
}

}  // namespace skillab
