#include "lamina/physics/block_matrix.hpp"

#include <immintrin.h>
#include <algorithm>

#include "lamina/core/parallel.hpp"

namespace lamina {

void BlockMatrix::build_pattern(int n, std::vector<std::pair<int, int>> pairs) {
  // Both directions of every pair and the diagonal, bucketed by row; each (short) row is then
  // sorted and its repeats dropped. Sorting all pairs at once cost most of a rebuild.
  const auto un = static_cast<std::size_t>(n);
  std::vector<int> start(un + 1, 0);
  for (const auto& [i, j] : pairs) {
    ++start[static_cast<std::size_t>(i) + 1];
    ++start[static_cast<std::size_t>(j) + 1];
  }
  for (std::size_t i = 0; i < un; ++i) start[i + 1] += start[i] + 1;  // + 1: the diagonal
  std::vector<int> cols(static_cast<std::size_t>(start[un]));
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int i = 0; i < n; ++i)
    cols[static_cast<std::size_t>(fill[static_cast<std::size_t>(i)]++)] = i;
  for (const auto& [i, j] : pairs) {
    cols[static_cast<std::size_t>(fill[static_cast<std::size_t>(i)]++)] = j;
    cols[static_cast<std::size_t>(fill[static_cast<std::size_t>(j)]++)] = i;
  }
  pairs = {};
  row_start_.assign(un + 1, 0);
  col_.clear();
  col_.reserve(cols.size());
  diag_.assign(un, -1);
  for (std::size_t i = 0; i < un; ++i) {
    const auto b = cols.begin() + start[i], e = cols.begin() + start[i + 1];
    std::sort(b, e);
    for (auto it = b; it != e; ++it) {
      if (it != b && *it == *(it - 1)) continue;
      if (*it == static_cast<int>(i)) diag_[i] = static_cast<int>(col_.size());
      col_.push_back(*it);
    }
    row_start_[i + 1] = static_cast<int>(col_.size());
  }
  val_.assign(9 * col_.size(), 0.0);
}

int BlockMatrix::find(int i, int j) const {
  const auto b = col_.begin() + row_start_[static_cast<std::size_t>(i)];
  const auto e = col_.begin() + row_start_[static_cast<std::size_t>(i) + 1];
  const auto it = std::lower_bound(b, e, j);
  return (it != e && *it == j) ? static_cast<int>(it - col_.begin()) : -1;
}

void BlockMatrix::set_zero() {
  parallel_for(static_cast<std::ptrdiff_t>(val_.size() / 9),
               [&](std::ptrdiff_t k) { std::fill_n(val_.data() + 9 * k, 9, 0.0); });
}

// The row products are the solver's inner loop. They run over raw pointers with the sums in
// locals (through Eigen's maps, the compiler reloaded the arrays' addresses and stored the
// partial sum at every block, since the result might alias them), and add each block's
// row as (a·x₀ + b·x₁) + c·x₂, the order Eigen's 3×3 product uses, so the bits are the same.
namespace {

// Σ_k A_k x_col(k) over the blocks k in [begin, end) that `keep` accepts. Entry (r, c) of a
// block lies at m[kRow·r + kCol·c]: kRow = 3, kCol = 1 for BlockMatrix's blocks (by rows),
// kRow = 1, kCol = 3 for SweepMatrix's (by columns). Each row adds (a·x₀ + b·x₁) + c·x₂.
template <int kRow, int kCol, class Keep>
Vec3 block_row_sum(const int* col, const double* val, const double* x, int begin, int end,
                   Keep keep) {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0;
  for (int k = begin; k < end; ++k) {
    if (!keep(k)) continue;
    const double* m = val + 9 * static_cast<std::ptrdiff_t>(k);
    const double* y = x + 3 * static_cast<std::ptrdiff_t>(col[k]);
    const double y0 = y[0], y1 = y[1], y2 = y[2];
    s0 += (m[0] * y0 + m[kCol] * y1) + m[2 * kCol] * y2;
    s1 += (m[kRow] * y0 + m[kRow + kCol] * y1) + m[kRow + 2 * kCol] * y2;
    s2 += (m[2 * kRow] * y0 + m[2 * kRow + kCol] * y1) + m[2 * kRow + 2 * kCol] * y2;
  }
  return Vec3(s0, s1, s2);
}

// block_row_sum over blocks by columns, four lanes wide: lane r is row r of the block. A
// column is read as four values, the fourth lane holding the next column's first value (or
// the spare one at the end), and its sums are thrown away. The target has no FMA, so the
// compiler cannot fuse a multiply and an add.
template <class Keep>
__attribute__((target("avx"))) Vec3 column_product_avx(const int* col, const double* val,
                                                       const double* x, int begin, int end,
                                                       Keep keep) {
  __m256d s = _mm256_setzero_pd();
  for (int k = begin; k < end; ++k) {
    if (!keep(k)) continue;
    const double* m = val + 9 * static_cast<std::ptrdiff_t>(k);
    const double* y = x + 3 * static_cast<std::ptrdiff_t>(col[k]);
    const __m256d p01 =
        _mm256_add_pd(_mm256_mul_pd(_mm256_loadu_pd(m), _mm256_broadcast_sd(y)),
                      _mm256_mul_pd(_mm256_loadu_pd(m + 3), _mm256_broadcast_sd(y + 1)));
    s = _mm256_add_pd(
        s, _mm256_add_pd(p01, _mm256_mul_pd(_mm256_loadu_pd(m + 6), _mm256_broadcast_sd(y + 2))));
  }
  alignas(32) double out[4];
  _mm256_store_pd(out, s);
  return Vec3(out[0], out[1], out[2]);
}

bool cpu_has_avx() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx");
}

const bool kCpuHasAvx = cpu_has_avx();

// SweepMatrix's sum: four lanes wide or portable, the same bits.
template <class Keep>
Vec3 column_sum(bool wide, const int* col, const double* val, const double* x, int begin, int end,
                Keep keep) {
  return wide ? column_product_avx(col, val, x, begin, end, keep)
              : block_row_sum<1, 3>(col, val, x, begin, end, keep);
}

}  // namespace

Vec3 BlockMatrix::multiply_row(int i, const Eigen::VectorXd& x) const {
  const auto row = static_cast<std::size_t>(i);
  return block_row_sum<3, 1>(col_.data(), val_.data(), x.data(), row_start_[row],
                             row_start_[row + 1], [](int) { return true; });
}

Vec3 BlockMatrix::multiply_row_except(int i, const Eigen::VectorXd& x, int skip_a,
                                      int skip_b) const {
  const auto row = static_cast<std::size_t>(i);
  return block_row_sum<3, 1>(col_.data(), val_.data(), x.data(), row_start_[row],
                             row_start_[row + 1],
                             [=](int k) { return k != skip_a && k != skip_b; });
}

void BlockMatrix::multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  y.resize(x.size());
  parallel_for(block_rows(), [&](std::ptrdiff_t i) {
    y.segment<3>(3 * i) = multiply_row(static_cast<int>(i), x);
  });
}

void SweepMatrix::gather_rows(const BlockMatrix& A, const std::vector<int>& rows,
                              bool values_only) {
  const std::size_t n = rows.size();
  if (!values_only) {
    row_start_.assign(n + 1, 0);
    for (std::size_t k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(rows[k]);
      row_start_[k + 1] = row_start_[k] + A.row_start_[i + 1] - A.row_start_[i];
    }
    col_.resize(static_cast<std::size_t>(row_start_[n]));
    diag_.resize(n);
    val_.assign(9 * col_.size() + 1, 0.0);
    for (std::size_t k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(rows[k]);
      std::copy(A.col_.begin() + A.row_start_[i], A.col_.begin() + A.row_start_[i + 1],
                col_.begin() + row_start_[k]);
      diag_[k] = A.diag_[i] < 0 ? -1 : row_start_[k] + (A.diag_[i] - A.row_start_[i]);
    }
    vectorized_ = kCpuHasAvx;
  }
  // Each block transposed: its rows (row-major in A) become its columns here.
  parallel_for(static_cast<std::ptrdiff_t>(n), [&](std::ptrdiff_t k) {
    const auto i = static_cast<std::size_t>(rows[static_cast<std::size_t>(k)]);
    const double* from = A.val_.data() + 9 * static_cast<std::ptrdiff_t>(A.row_start_[i]);
    double* to =
        val_.data() + 9 * static_cast<std::ptrdiff_t>(row_start_[static_cast<std::size_t>(k)]);
    const int blocks = A.row_start_[i + 1] - A.row_start_[i];
    for (int b = 0; b < blocks; ++b, from += 9, to += 9)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) to[3 * c + r] = from[3 * r + c];
  });
}

Mat3 SweepMatrix::block(int b) const {
  return Eigen::Map<const Mat3>(val_.data() + 9 * static_cast<std::ptrdiff_t>(b));
}

void SweepMatrix::set_vectorized(bool on) { vectorized_ = on && kCpuHasAvx; }

Vec3 SweepMatrix::multiply_row(int k, const Eigen::VectorXd& x) const {
  const auto row = static_cast<std::size_t>(k);
  return column_sum(vectorized_, col_.data(), val_.data(), x.data(), row_start_[row],
                    row_start_[row + 1], [](int) { return true; });
}

Vec3 SweepMatrix::multiply_row_except(int k, const Eigen::VectorXd& x, int skip_a,
                                      int skip_b) const {
  const auto row = static_cast<std::size_t>(k);
  return column_sum(vectorized_, col_.data(), val_.data(), x.data(), row_start_[row],
                    row_start_[row + 1], [=](int b) { return b != skip_a && b != skip_b; });
}

Vec3 SweepMatrix::multiply_block(int b, const Vec3& y) const {
  // A row of this one block, its column 0, against y.
  const int zero = 0;
  return column_sum(vectorized_, &zero, val_.data() + 9 * static_cast<std::ptrdiff_t>(b), y.data(),
                    0, 1, [](int) { return true; });
}

}  // namespace lamina
