#pragma once
/// Preconditioned conjugate gradients on the free nodes only: fixed nodes keep their value in
/// x and their rows and columns drop out (the filtered PCG of Baraff & Witkin 1998). The
/// preconditioner is pluggable; 3×3 block-Jacobi is the simple default. Reductions are
/// deterministic (core/parallel.hpp).
#include <Eigen/Core>
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/physics/block_matrix.hpp"

namespace lamina {

struct PcgResult {
  int iterations = 0;
  double relative_residual = 0.0;  ///< |r| / |b| over free rows at exit
  bool converged = false;
  bool breakdown = false;  ///< a non-positive or non-finite curvature pᵀAp was met
};

/// A symmetric positive definite approximation P ≈ A_ff (free rows and columns of A), applied
/// as z = P⁻¹ r. Implementations set up from one matrix and fixed mask, then answer apply()
/// until the next setup. apply() may use internal scratch, so one object serves one solve at
/// a time.
class Preconditioner {
 public:
  virtual ~Preconditioner() = default;
  /// z = P⁻¹ r, both of length 3·|N|. r is zero on fixed rows; z must be zero there too.
  virtual void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const = 0;
};

/// 3×3 block-Jacobi: P = blockdiag(A_ii) on free nodes.
class BlockJacobi final : public Preconditioner {
 public:
  /// Inverts the diagonal blocks of A (|N| blocks); a singular block falls back to the
  /// inverse of its diagonal. `fixed` has |N| entries.
  void setup(const BlockMatrix& A, const std::vector<char>& fixed);
  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const override;

 private:
  std::vector<Mat3> inv_;  ///< |N| inverted diagonal blocks, zero on fixed nodes
};

/// Solves A x = b for the rows of nodes with fixed[i] == 0, starting from x (warm start), with
/// the preconditioner P set up from the same A and fixed mask. Stops when |r| ≤ tolerance·|b|
/// (free rows) or after max_iterations.
///
/// With `slide` (|N| entries), a node whose entry is a unit vector n keeps x's component along
/// n from the start and is solved for in the plane across n only: residual, preconditioned
/// residual and search direction are filtered by I − nnᵀ there (Baraff & Witkin's filter for
/// a node held against a surface). A zero entry leaves the node free.
PcgResult pcg_solve(const BlockMatrix& A, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                    const std::vector<char>& fixed, double tolerance, int max_iterations,
                    const Preconditioner& P, const std::vector<Vec3>* slide = nullptr);

/// As above, with A given as its rows in their own order (`rows` gathered from A with rows
/// 0, 1, …, |N| − 1): the same products, so the same bits, in a layout that multiplies
/// faster. Worth the copy when the solve takes more than a few iterations.
PcgResult pcg_solve(const SweepMatrix& rows, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                    const std::vector<char>& fixed, double tolerance, int max_iterations,
                    const Preconditioner& P, const std::vector<Vec3>* slide = nullptr);

/// As above with a 3×3 block-Jacobi preconditioner built here.
PcgResult pcg_solve(const BlockMatrix& A, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                    const std::vector<char>& fixed, double tolerance, int max_iterations);

}  // namespace lamina
