#pragma once
/// printf-style appending for the text writers (OBJ, VTU), with fixed formats so equal
/// values always give equal bytes.
#include <algorithm>
#include <cstdio>
#include <string>

namespace lamina {

/// Appends snprintf(fmt, args...) to out; one call writes at most a short line (159 bytes).
template <class... Args>
void append_format(std::string& out, const char* fmt, Args... args) {
  char buf[160];
  const int n = std::snprintf(buf, sizeof buf, fmt, args...);
  if (n > 0) out.append(buf, static_cast<std::size_t>(std::min<int>(n, sizeof buf - 1)));
}

}  // namespace lamina
