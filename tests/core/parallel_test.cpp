// Deterministic parallel loops: the same bits with one thread or two, because the chunks and
// the order partial results are combined in depend on the problem size only.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "lamina/core/parallel.hpp"

namespace lamina {
namespace {

std::uint64_t bits(double d) {
  std::uint64_t u;
  std::memcpy(&u, &d, sizeof u);
  return u;
}

// Terms of size ~100 with a 10¹² spike every 2500: how much of the small terms' low bits
// survive depends on where the running sums restart, and chunks with and without a spike
// have sums of very different sizes, so both the chunks and the order their sums are added
// in show in the result.
double term(std::ptrdiff_t i) {
  const double wave = std::sin(0.37 * static_cast<double>(i)) * static_cast<double>(1 + i % 97);
  return wave + (i % 2500 == 0 ? 1e12 : 0.0);
}

// The documented order: each kChunk-long chunk summed left to right, then the chunk sums.
// With `reversed`, the chunk sums are added last to first: the same chunks, another order.
double chunked_sum(std::ptrdiff_t n, bool reversed = false) {
  std::vector<double> sums;
  for (std::ptrdiff_t lo = 0; lo < n; lo += kChunk) {
    double s = 0.0;
    for (std::ptrdiff_t i = lo; i < std::min(n, lo + kChunk); ++i) s += term(i);
    sums.push_back(s);
  }
  if (reversed) std::reverse(sums.begin(), sums.end());
  double total = 0.0;
  for (double s : sums) total += s;
  return total;
}

template <class F>
auto with_threads(int threads, const F& f) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                            static_cast<std::size_t>(threads));
  return f();
}

constexpr std::ptrdiff_t kN = 23 * kChunk + 77;  // many chunks, the last one partial

TEST(Parallel, SumHasTheSameBitsWithOneAndTwoThreads) {
  double plain = 0.0;
  for (std::ptrdiff_t i = 0; i < kN; ++i) plain += term(i);
  const double reference = chunked_sum(kN);
  // The test means something only if the order shows in the bits: where the chunks start,
  // and in which order their sums are combined.
  ASSERT_NE(bits(plain), bits(reference));
  ASSERT_NE(bits(chunked_sum(kN, true)), bits(reference));
  const auto sum = [] { return parallel_sum(kN, term); };
  for (int rep = 0; rep < 5; ++rep) {
    EXPECT_EQ(bits(with_threads(1, sum)), bits(reference)) << "1 thread, repeat " << rep;
    EXPECT_EQ(bits(with_threads(2, sum)), bits(reference)) << "2 threads, repeat " << rep;
  }
  // One chunk or less is a plain left-to-right sum.
  double small = 0.0;
  for (std::ptrdiff_t i = 0; i < kChunk; ++i) small += term(i);
  EXPECT_EQ(bits(with_threads(2, [] { return parallel_sum(kChunk, term); })), bits(small));
  EXPECT_EQ(bits(parallel_sum(0, term)), bits(0.0));
}

TEST(Parallel, MaxIsExactWithOneAndTwoThreads) {
  std::vector<double> v(static_cast<std::size_t>(kN));
  for (std::ptrdiff_t i = 0; i < kN; ++i) v[static_cast<std::size_t>(i)] = term(i);
  // Put the largest value in the last, partial chunk.
  v[static_cast<std::size_t>(kN - 3)] = 1e300;
  const auto at = [&](std::ptrdiff_t i) { return v[static_cast<std::size_t>(i)]; };
  for (int threads : {1, 2}) {
    EXPECT_EQ(with_threads(threads, [&] { return parallel_max(kN, -1e308, at); }), 1e300);
    // Without the planted value, the largest term.
    const double want = *std::max_element(v.begin(), v.end() - 3);
    EXPECT_EQ(with_threads(threads, [&] { return parallel_max(kN - 3, -1e308, at); }), want);
  }
  EXPECT_EQ(parallel_max(0, -7.5, at), -7.5);    // nothing: init
  EXPECT_EQ(parallel_max(5, 1e301, at), 1e301);  // init takes part
  EXPECT_EQ(parallel_max(3, -1e308, at), std::max({at(0), at(1), at(2)}));
}

TEST(Parallel, ForVisitsEveryIndexOnceWithOneAndTwoThreads) {
  for (std::ptrdiff_t n : {std::ptrdiff_t(0), std::ptrdiff_t(5), kChunk, kChunk + 1, kN}) {
    for (int threads : {1, 2}) {
      std::vector<int> visits(static_cast<std::size_t>(n), 0);
      std::vector<double> out(static_cast<std::size_t>(n), 0.0);
      with_threads(threads, [&] {
        parallel_for(n, [&](std::ptrdiff_t i) {
          ++visits[static_cast<std::size_t>(i)];
          out[static_cast<std::size_t>(i)] = term(i);
        });
        return 0;
      });
      for (std::ptrdiff_t i = 0; i < n; ++i) {
        ASSERT_EQ(visits[static_cast<std::size_t>(i)], 1) << "n " << n << ", index " << i;
        ASSERT_EQ(bits(out[static_cast<std::size_t>(i)]), bits(term(i)));
      }
    }
  }
}

}  // namespace
}  // namespace lamina
