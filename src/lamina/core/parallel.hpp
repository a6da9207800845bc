#pragma once
/// Deterministic parallel loops. Work is split into chunks whose boundaries depend only on
/// the problem size, never on the thread count, and partial results are combined in chunk
/// order, so every reduction gives the same bits with 1 or N threads.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace lamina {

/// Rows per chunk for per-element and per-node loops.
constexpr std::ptrdiff_t kChunk = 1024;

/// Calls body(i) for i in [0, n), in parallel over fixed chunks.
template <class Body>
void parallel_for(std::ptrdiff_t n, const Body& body) {
  if (n <= kChunk) {
    for (std::ptrdiff_t i = 0; i < n; ++i) body(i);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::ptrdiff_t>(0, n, kChunk),
                    [&](const tbb::blocked_range<std::ptrdiff_t>& r) {
                      for (std::ptrdiff_t i = r.begin(); i < r.end(); ++i) body(i);
                    });
}

/// Sums body(i) over i in [0, n): each fixed chunk is summed in order, then the chunk sums
/// are added in order. The result does not depend on the number of threads.
template <class Body>
double parallel_sum(std::ptrdiff_t n, const Body& body) {
  const std::ptrdiff_t chunks = (n + kChunk - 1) / kChunk;
  if (chunks <= 1) {
    double s = 0.0;
    for (std::ptrdiff_t i = 0; i < n; ++i) s += body(i);
    return s;
  }
  std::vector<double> partial(static_cast<std::size_t>(chunks), 0.0);
  tbb::parallel_for(std::ptrdiff_t(0), chunks, [&](std::ptrdiff_t c) {
    const std::ptrdiff_t lo = c * kChunk, hi = std::min(n, lo + kChunk);
    double s = 0.0;
    for (std::ptrdiff_t i = lo; i < hi; ++i) s += body(i);
    partial[static_cast<std::size_t>(c)] = s;
  });
  double s = 0.0;
  for (double p : partial) s += p;
  return s;
}

/// Maximum of body(i) over [0, n) (exact, so order does not matter); `init` for n = 0.
template <class Body>
double parallel_max(std::ptrdiff_t n, double init, const Body& body) {
  const std::ptrdiff_t chunks = (n + kChunk - 1) / kChunk;
  if (chunks <= 1) {  // one chunk: no task to hand out (the strain limiter's small colours)
    double m = init;
    for (std::ptrdiff_t i = 0; i < n; ++i) m = std::max(m, body(i));
    return m;
  }
  std::vector<double> partial(static_cast<std::size_t>(chunks), init);
  tbb::parallel_for(std::ptrdiff_t(0), chunks, [&](std::ptrdiff_t c) {
    const std::ptrdiff_t lo = c * kChunk, hi = std::min(n, lo + kChunk);
    double m = init;
    for (std::ptrdiff_t i = lo; i < hi; ++i) m = std::max(m, body(i));
    partial[static_cast<std::size_t>(c)] = m;
  });
  double m = init;
  for (double p : partial) m = std::max(m, p);
  return m;
}

}  // namespace lamina
