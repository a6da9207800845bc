#pragma once
/// A symmetric sparse matrix of 3×3 blocks (one block row per node), stored in full CSR
/// form so a product parallelises over rows with no shared writes. The pattern is built once
/// per topology change; values are refilled in place every substep.
#include <Eigen/Core>
#include <utility>
#include <vector>

#include "lamina/core/types.hpp"

namespace lamina {

class BlockMatrix {
 public:
  /// Builds the pattern for `n` block rows: every diagonal block plus blocks (i, j) and
  /// (j, i) for each pair. Values are zeroed.
  void build_pattern(int n, std::vector<std::pair<int, int>> pairs);

  int block_rows() const { return static_cast<int>(row_start_.size()) - 1; }
  int num_blocks() const { return static_cast<int>(col_.size()); }
  /// Index of block (i, j) in the value array, or −1 if it is not in the pattern.
  int find(int i, int j) const;
  int diagonal(int i) const { return diag_[static_cast<std::size_t>(i)]; }

  void set_zero();
  /// The 3×3 block with index `k` (row-major).
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> block(int k) {
    return Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(val_.data() + 9 * k);
  }
  Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> block(int k) const {
    return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(val_.data() + 9 * k);
  }

  /// y = A x (vectors of length 3·block_rows()).
  void multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;
  /// (A x) restricted to block row i.
  Vec3 multiply_row(int i, const Eigen::VectorXd& x) const;
  /// Row i times x without the blocks of index `skip_a` and `skip_b` (−1 skips none).
  Vec3 multiply_row_except(int i, const Eigen::VectorXd& x, int skip_a, int skip_b) const;

  const std::vector<int>& row_start() const { return row_start_; }
  const std::vector<int>& cols() const { return col_; }

 private:
  std::vector<int> row_start_{0};
  std::vector<int> col_;
  std::vector<int> diag_;
  std::vector<double> val_;
};

}  // namespace lamina
