#pragma once
/// The linear solves of stress relaxation: a few hundred unknowns in 3×3 blocks, solved by
/// Jacobi-preconditioned conjugate gradients capped at a number of iterations. The cap is part
/// of what relaxation does (docs/fracture.md, *Relaxation*), and the scenes' tears were tuned
/// with Eigen::ConjugateGradient<SparseMatrix, Lower | Upper> and its DiagonalPreconditioner,
/// so the solve here gives the same bits as that one: the same sums in the same order. It is
/// cheaper because the matrix is a BlockMatrix, with one column index per nine values and
/// three rows summed side by side, filled in place rather than sorted from triplets.
///
/// Eigen's solver reads the columns of a column-major matrix as its rows. So the matrix given
/// here is T = Aᵀ: the caller adds A's entry (3i + a, 3j + b) to entry (b, a) of T's block
/// (j, i). A is symmetric but for rounding, so T x is A x to the last bits.
#include <Eigen/Core>

#include "lamina/physics/block_matrix.hpp"

namespace lamina {

/// y = T x, each row a sum from zero over its columns in increasing order, one term at a
/// time, as Eigen's sparse row product adds them (BlockMatrix::multiply groups each block's
/// three terms first, which rounds differently).
void relax_product(const BlockMatrix& T, const Eigen::VectorXd& x, Eigen::VectorXd& y);

/// Solves Tᵀ x = b (see above) from x = 0 by conjugate gradients preconditioned with the
/// diagonal (1 where it is zero), stopping when |r|² < max(tol²·|b|², DBL_MIN) or after
/// max_iterations: step for step Eigen::ConjugateGradient's iteration, with the same vector
/// operations. Returns the iterations done, counted as Eigen counts them.
int relax_cg(const BlockMatrix& T, const Eigen::VectorXd& b, double tol, int max_iterations,
             Eigen::VectorXd& x);

}  // namespace lamina
