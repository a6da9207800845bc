#include "lamina/physics/block_matrix.hpp"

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

void BlockMatrix::gather_rows(const BlockMatrix& A, const std::vector<int>& rows,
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
    val_.resize(9 * col_.size());
    for (std::size_t k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(rows[k]);
      std::copy(A.col_.begin() + A.row_start_[i], A.col_.begin() + A.row_start_[i + 1],
                col_.begin() + row_start_[k]);
      diag_[k] = A.diag_[i] < 0 ? -1 : row_start_[k] + (A.diag_[i] - A.row_start_[i]);
    }
  }
  parallel_for(static_cast<std::ptrdiff_t>(n), [&](std::ptrdiff_t k) {
    const auto i = static_cast<std::size_t>(rows[static_cast<std::size_t>(k)]);
    std::copy(
        A.val_.begin() + 9 * static_cast<std::ptrdiff_t>(A.row_start_[i]),
        A.val_.begin() + 9 * static_cast<std::ptrdiff_t>(A.row_start_[i + 1]),
        val_.begin() + 9 * static_cast<std::ptrdiff_t>(row_start_[static_cast<std::size_t>(k)]));
  });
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

// Σ_k A_k x_col(k) over the blocks k in [begin, end) that `keep` accepts.
template <class Keep>
Vec3 row_product(const int* col, const double* val, const double* x, int begin, int end,
                 Keep keep) {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0;
  for (int k = begin; k < end; ++k) {
    if (!keep(k)) continue;
    const double* m = val + 9 * static_cast<std::ptrdiff_t>(k);
    const double* y = x + 3 * static_cast<std::ptrdiff_t>(col[k]);
    const double y0 = y[0], y1 = y[1], y2 = y[2];
    s0 += (m[0] * y0 + m[1] * y1) + m[2] * y2;
    s1 += (m[3] * y0 + m[4] * y1) + m[5] * y2;
    s2 += (m[6] * y0 + m[7] * y1) + m[8] * y2;
  }
  return Vec3(s0, s1, s2);
}

}  // namespace

Vec3 BlockMatrix::multiply_row(int i, const Eigen::VectorXd& x) const {
  const auto row = static_cast<std::size_t>(i);
  return row_product(col_.data(), val_.data(), x.data(), row_start_[row], row_start_[row + 1],
                     [](int) { return true; });
}

Vec3 BlockMatrix::multiply_row_except(int i, const Eigen::VectorXd& x, int skip_a,
                                      int skip_b) const {
  const auto row = static_cast<std::size_t>(i);
  return row_product(col_.data(), val_.data(), x.data(), row_start_[row], row_start_[row + 1],
                     [=](int k) { return k != skip_a && k != skip_b; });
}

void BlockMatrix::multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  y.resize(x.size());
  parallel_for(block_rows(), [&](std::ptrdiff_t i) {
    y.segment<3>(3 * i) = multiply_row(static_cast<int>(i), x);
  });
}

}  // namespace lamina
