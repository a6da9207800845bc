#pragma once
/// FNV-1a 64-bit hash, used to fingerprint resolved scenes in manifests and checkpoints.
#include <cstdint>
#include <string>
#include <string_view>

namespace lamina {

inline std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

/// The hash as 16 lowercase hex digits.
std::string hex64(std::uint64_t value);

}  // namespace lamina
