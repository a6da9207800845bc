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

void BlockMatrix::set_zero() {
  parallel_for(static_cast<std::ptrdiff_t>(val_.size() / 9),
               [&](std::ptrdiff_t k) { std::fill_n(val_.data() + 9 * k, 9, 0.0); });
}

Vec3 BlockMatrix::multiply_row(int i, const Eigen::VectorXd& x) const {
  Vec3 s = Vec3::Zero();
  for (int k = row_start_[static_cast<std::size_t>(i)];
       k < row_start_[static_cast<std::size_t>(i) + 1]; ++k)
    s += block(k) * x.segment<3>(3 * col_[static_cast<std::size_t>(k)]);
  return s;
}

Vec3 BlockMatrix::multiply_row_except(int i, const Eigen::VectorXd& x, int skip_a,
                                      int skip_b) const {
  Vec3 s = Vec3::Zero();
  for (int k = row_start_[static_cast<std::size_t>(i)];
       k < row_start_[static_cast<std::size_t>(i) + 1]; ++k)
    if (k != skip_a && k != skip_b)
      s += block(k) * x.segment<3>(3 * col_[static_cast<std::size_t>(k)]);
  return s;
}

void BlockMatrix::multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  y.resize(x.size());
  parallel_for(block_rows(), [&](std::ptrdiff_t i) {
    y.segment<3>(3 * i) = multiply_row(static_cast<int>(i), x);
  });
}

}  // namespace lamina
