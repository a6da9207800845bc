#include "lamina/physics/block_matrix.hpp"

#include <algorithm>

#include "lamina/core/parallel.hpp"

namespace lamina {

void BlockMatrix::build_pattern(int n, std::vector<std::pair<int, int>> pairs) {
  const std::size_t count = pairs.size();
  pairs.reserve(2 * count + static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < count; ++k) pairs.emplace_back(pairs[k].second, pairs[k].first);
  for (int i = 0; i < n; ++i) pairs.emplace_back(i, i);
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  row_start_.assign(static_cast<std::size_t>(n) + 1, 0);
  col_.resize(pairs.size());
  diag_.assign(static_cast<std::size_t>(n), -1);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    ++row_start_[static_cast<std::size_t>(pairs[k].first) + 1];
    col_[k] = pairs[k].second;
    if (pairs[k].first == pairs[k].second)
      diag_[static_cast<std::size_t>(pairs[k].first)] = static_cast<int>(k);
  }
  for (int i = 0; i < n; ++i)
    row_start_[static_cast<std::size_t>(i) + 1] += row_start_[static_cast<std::size_t>(i)];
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
