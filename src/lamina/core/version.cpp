#include "lamina/core/version.hpp"

#include <cstdio>

#include "lamina/core/hash.hpp"

namespace lamina {

std::string version() { return LAMINA_VERSION; }
std::string git_hash() { return LAMINA_GIT_HASH; }

std::string hex64(std::uint64_t value) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(value));
  return buf;
}

}  // namespace lamina
