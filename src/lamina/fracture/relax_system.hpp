#pragma once
/// The linear systems of stress relaxation: a few hundred unknowns, 3×3 blocks, solved by
/// Jacobi-preconditioned conjugate gradients capped at a number of iterations. The cap is part
/// of what relaxation does (docs/fracture.md, *Relaxation*), and the scenes' tears were tuned
/// with Eigen::ConjugateGradient<SparseMatrix, Lower | Upper> and its DiagonalPreconditioner,
/// so the solve here gives the same bits as that one: the same sums in the same order. It is
/// cheaper because the matrix is kept in blocks, with one column index per nine values and
/// three rows summed side by side, and because a step's matrix is filled in place rather than
/// sorted from triplets.
#include <Eigen/Core>
#include <utility>
#include <vector>

namespace lamina {

class RelaxSystem {
 public:
  /// n block rows; `blocks` lists the (row, column) pairs of the nonzero blocks, any order,
  /// duplicates allowed. The matrix starts at zero.
  RelaxSystem(int n, std::vector<std::pair<int, int>> blocks);

  /// The index of block (i, j), or −1 if it is not in the pattern.
  int find(int i, int j) const;
  void set_zero();
  /// Adds v to entry (a, b) of block k (entry (3i + a, 3j + b) of the matrix). Each entry
  /// sums what it is given in the order it is given, from zero.
  void add(int k, int a, int b, double v);
  /// Entry (r, r) of the matrix.
  double diagonal(Eigen::Index r) const;
  /// y = Aᵀ x, each row of the product summed over increasing columns: what Eigen's
  /// conjugate gradients compute with a symmetric column-major matrix (they read its columns
  /// as rows). A is symmetric but for rounding, so this is A x to the last bits.
  void multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const;

 private:
  int n_ = 0;
  // Aᵀ by block rows: row i's blocks at [row_start_[i], row_start_[i + 1]), by increasing
  // column col_[k], each 9 values row-major in val_.
  std::vector<int> row_start_, col_;
  std::vector<double> val_;
};

/// Solves A x = b from x = 0 by conjugate gradients preconditioned with A's diagonal (1 where
/// it is zero), stopping when |r|² < max(tol²·|b|², DBL_MIN) or after max_iterations: step
/// for step Eigen::ConjugateGradient's iteration, with the same vector operations. Returns
/// the iterations done, counted as Eigen counts them.
int relax_cg(const RelaxSystem& A, const Eigen::VectorXd& b, double tol, int max_iterations,
             Eigen::VectorXd& x);

}  // namespace lamina
