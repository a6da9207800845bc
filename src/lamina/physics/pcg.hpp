#pragma once
/// Preconditioned conjugate gradients with a 3×3 block-Jacobi preconditioner, on the free
/// nodes only: fixed nodes keep their value in x and their rows and columns drop out (the
/// filtered PCG of Baraff & Witkin 1998). Reductions are deterministic (core/parallel.hpp).
#include <Eigen/Core>
#include <vector>

#include "lamina/physics/block_matrix.hpp"

namespace lamina {

struct PcgResult {
  int iterations = 0;
  double relative_residual = 0.0;  ///< |r| / |b| over free rows at exit
  bool converged = false;
  bool breakdown = false;  ///< a non-positive or non-finite curvature pᵀAp was met
};

/// Solves A x = b for the rows of nodes with fixed[i] == 0, starting from x (warm start).
/// Stops when |r| ≤ tolerance·|b| (free rows) or after max_iterations.
PcgResult pcg_solve(const BlockMatrix& A, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                    const std::vector<char>& fixed, double tolerance, int max_iterations);

}  // namespace lamina
