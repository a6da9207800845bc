#pragma once
// The median the benchmarks and the Figure 4 tool report: the middle value, or the mean of
// the two middle values of an even count; NaN for no values.
#include <algorithm>
#include <limits>
#include <vector>

namespace lamina::bench {

inline double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace lamina::bench
