#pragma once
/// A symmetric sparse matrix of 3×3 blocks (one block row per node), stored in full CSR
/// form so a product parallelises over rows with no shared writes. The pattern is built once
/// per topology change; values are refilled in place every substep.
#include <Eigen/Core>
#include <array>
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

  /// For each stencil of K nodes, the indices of its K×K blocks (block (a, b) at a·K + b),
  /// −1 where one is not in the pattern: find(s[a], s[b]) for every pair, in one pass over
  /// the rows instead of a search per block.
  template <std::size_t K>
  std::vector<std::array<int, K * K>> find_blocks(
      const std::vector<std::array<int, K>>& stencils) const;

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
  friend class SweepMatrix;
  std::vector<int> row_start_{0};
  std::vector<int> col_;
  std::vector<int> diag_;
  std::vector<double> val_;
};

/// Some rows of a BlockMatrix, in a chosen order and stored for fast row products: what a
/// Gauss–Seidel sweep reads. Row k is row rows[k] of A, the same blocks in the same order
/// (columns keep A's numbering), so a sweep that visits A's rows in that order (colour after
/// colour) reads the values front to back instead of jumping through A.
///
/// Each block is stored by columns, so that its product is three column updates; on a
/// processor with AVX those run four lanes wide, one lane per row of the block. Every row's
/// sum keeps BlockMatrix::multiply_row's association, (a·x₀ + b·x₁) + c·x₂ block after
/// block, with no fused multiply–add, so every product here has the bits of the same product
/// there, with or without AVX.
class SweepMatrix {
 public:
  /// This matrix becomes A's rows in the order `rows`. With `values_only` the pattern is
  /// that of the last call (same A pattern, same rows) and only the values are copied.
  /// Reuses this matrix's storage.
  void gather_rows(const BlockMatrix& A, const std::vector<int>& rows, bool values_only);

  int block_rows() const { return static_cast<int>(row_start_.size()) - 1; }
  int num_blocks() const { return static_cast<int>(col_.size()); }
  int diagonal(int k) const { return diag_[static_cast<std::size_t>(k)]; }
  const std::vector<int>& row_start() const { return row_start_; }
  const std::vector<int>& cols() const { return col_; }
  /// The 3×3 block with index `b`.
  Mat3 block(int b) const;

  /// (A x) restricted to row k, bit for bit A.multiply_row(rows[k], x).
  Vec3 multiply_row(int k, const Eigen::VectorXd& x) const;
  /// Row k times x without the blocks of index `skip_a` and `skip_b` (−1 skips none).
  Vec3 multiply_row_except(int k, const Eigen::VectorXd& x, int skip_a, int skip_b) const;
  /// Block b times y, bit for bit Eigen's product of the block with y.
  Vec3 multiply_block(int b, const Vec3& y) const;

  /// Whether the products run four lanes wide (AVX). On by default where the processor has
  /// AVX; tests turn it off to check the portable path (on is refused without AVX).
  bool vectorized() const { return vectorized_; }
  void set_vectorized(bool on);

 private:
  std::vector<int> row_start_{0};
  std::vector<int> col_;
  std::vector<int> diag_;
  // Block b's columns at 9b, 9b + 3, 9b + 6; one spare value at the end, because a column is
  // read four wide.
  std::vector<double> val_;
  bool vectorized_ = false;
};

template <std::size_t K>
std::vector<std::array<int, K * K>> BlockMatrix::find_blocks(
    const std::vector<std::array<int, K>>& stencils) const {
  const auto n = static_cast<std::size_t>(block_rows());
  std::vector<std::array<int, K * K>> out(stencils.size());
  // The stencil corners at each row, by counting sort.
  std::vector<int> start(n + 1, 0);
  for (const auto& s : stencils)
    for (int v : s) ++start[static_cast<std::size_t>(v) + 1];
  for (std::size_t i = 0; i < n; ++i) start[i + 1] += start[i];
  std::vector<int> corner(static_cast<std::size_t>(start[n]));
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (std::size_t s = 0; s < stencils.size(); ++s)
      for (std::size_t a = 0; a < K; ++a)
        corner[static_cast<std::size_t>(fill[static_cast<std::size_t>(stencils[s][a])]++)] =
            static_cast<int>(K * s + a);
  }
  // Row by row: where each column sits in the row (stamped with the row), then every corner
  // there reads its K blocks.
  std::vector<int> pos(n, -1), stamp(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = row_start_[i]; k < row_start_[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(col_[static_cast<std::size_t>(k)]);
      pos[j] = k;
      stamp[j] = static_cast<int>(i);
    }
    for (int c = start[i]; c < start[i + 1]; ++c) {
      const auto s = static_cast<std::size_t>(corner[static_cast<std::size_t>(c)]) / K;
      const auto a = static_cast<std::size_t>(corner[static_cast<std::size_t>(c)]) % K;
      for (std::size_t b = 0; b < K; ++b) {
        const auto j = static_cast<std::size_t>(stencils[s][b]);
        out[s][a * K + b] = stamp[j] == static_cast<int>(i) ? pos[j] : -1;
      }
    }
  }
  return out;
}

}  // namespace lamina
