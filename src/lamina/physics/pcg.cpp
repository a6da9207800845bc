#include "lamina/physics/pcg.hpp"

#include <Eigen/LU>
#include <cmath>

#include "lamina/core/parallel.hpp"

namespace lamina {

void BlockJacobi::setup(const BlockMatrix& A, const std::vector<char>& fixed) {
  const int n = A.block_rows();
  inv_.resize(static_cast<std::size_t>(n));
  parallel_for(n, [&](std::ptrdiff_t i) {
    Mat3& inv = inv_[static_cast<std::size_t>(i)];
    if (fixed[static_cast<std::size_t>(i)]) {
      inv.setZero();
      return;
    }
    const Mat3 D = A.block(A.diagonal(static_cast<int>(i)));
    bool ok = false;
    D.computeInverseWithCheck(inv, ok, 1e-300);
    if (!ok || !inv.allFinite()) {
      inv.setZero();
      for (int k = 0; k < 3; ++k) inv(k, k) = D(k, k) != 0.0 ? 1.0 / D(k, k) : 1.0;
    }
  });
}

void BlockJacobi::apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const {
  parallel_for(static_cast<std::ptrdiff_t>(inv_.size()), [&](std::ptrdiff_t i) {
    z.segment<3>(3 * i) = inv_[static_cast<std::size_t>(i)] * r.segment<3>(3 * i);
  });
}

namespace {

// y = A x for either storage of A.
void product(const BlockMatrix& A, const Eigen::VectorXd& x, Eigen::VectorXd& y) {
  A.multiply(x, y);
}

void product(const SweepMatrix& rows, const Eigen::VectorXd& x, Eigen::VectorXd& y) {
  parallel_for(rows.block_rows(), [&](std::ptrdiff_t i) {
    y.segment<3>(3 * i) = rows.multiply_row(static_cast<int>(i), x);
  });
}

template <class Matrix>
PcgResult solve(const Matrix& A, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                const std::vector<char>& fixed, double tolerance, int max_iterations,
                const Preconditioner& P, const std::vector<Vec3>* slide) {
  const int n = A.block_rows();
  PcgResult res;
  auto is_free = [&](std::ptrdiff_t i) { return fixed[static_cast<std::size_t>(i)] == 0; };
  // A sliding node's vectors lose their part along its normal (the few sliding nodes listed
  // once, then visited in order).
  std::vector<int> sliding;
  if (slide)
    for (int i = 0; i < n; ++i)
      if ((*slide)[static_cast<std::size_t>(i)].squaredNorm() > 0.0) sliding.push_back(i);
  auto filter = [&](Eigen::VectorXd& u) {
    for (int i : sliding) {
      const Vec3& m = (*slide)[static_cast<std::size_t>(i)];
      u.segment<3>(3 * i) -= m.dot(u.segment<3>(3 * i)) * m;
    }
  };
  auto dot = [&](const Eigen::VectorXd& u, const Eigen::VectorXd& v) {
    return parallel_sum(n, [&](std::ptrdiff_t i) {
      return is_free(i) ? u.segment<3>(3 * i).dot(v.segment<3>(3 * i)) : 0.0;
    });
  };

  Eigen::VectorXd r(3 * n), z(3 * n), p(3 * n), q(3 * n);
  product(A, x, q);
  parallel_for(n, [&](std::ptrdiff_t i) {
    if (is_free(i)) {
      r.segment<3>(3 * i) = b.segment<3>(3 * i) - q.segment<3>(3 * i);
    } else {
      r.segment<3>(3 * i).setZero();
    }
  });
  filter(r);
  P.apply(r, z);
  filter(z);
  const double bnorm = std::sqrt(dot(b, b));
  // With b = 0 on the free rows the answer is still not x = 0 when fixed rows move, so the
  // tolerance becomes absolute there.
  const double target = tolerance * (bnorm > 0.0 ? bnorm : 1.0);
  double rnorm = std::sqrt(dot(r, r));
  p = z;
  double rz = dot(r, z);
  while (rnorm > target && res.iterations < max_iterations) {
    product(A, p, q);
    const double pq = dot(p, q);
    if (!(pq > 0.0) || !std::isfinite(pq)) {
      res.breakdown = true;
      break;
    }
    const double alpha = rz / pq;
    parallel_for(n, [&](std::ptrdiff_t i) {
      if (!is_free(i)) return;
      x.segment<3>(3 * i) += alpha * p.segment<3>(3 * i);
      r.segment<3>(3 * i) -= alpha * q.segment<3>(3 * i);
    });
    filter(r);
    P.apply(r, z);
    filter(z);
    const double rz_new = dot(r, z);
    const double beta = rz_new / rz;
    rz = rz_new;
    parallel_for(n, [&](std::ptrdiff_t i) {
      if (is_free(i)) p.segment<3>(3 * i) = z.segment<3>(3 * i) + beta * p.segment<3>(3 * i);
    });
    rnorm = std::sqrt(dot(r, r));
    ++res.iterations;
  }
  res.relative_residual = rnorm / (bnorm > 0.0 ? bnorm : 1.0);
  res.converged = !res.breakdown && rnorm <= target && std::isfinite(rnorm);
  return res;
}

}  // namespace

PcgResult pcg_solve(const BlockMatrix& A, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                    const std::vector<char>& fixed, double tolerance, int max_iterations,
                    const Preconditioner& P, const std::vector<Vec3>* slide) {
  return solve(A, b, x, fixed, tolerance, max_iterations, P, slide);
}

PcgResult pcg_solve(const SweepMatrix& rows, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                    const std::vector<char>& fixed, double tolerance, int max_iterations,
                    const Preconditioner& P, const std::vector<Vec3>* slide) {
  return solve(rows, b, x, fixed, tolerance, max_iterations, P, slide);
}

PcgResult pcg_solve(const BlockMatrix& A, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                    const std::vector<char>& fixed, double tolerance, int max_iterations) {
  BlockJacobi P;
  P.setup(A, fixed);
  return pcg_solve(A, b, x, fixed, tolerance, max_iterations, P);
}

}  // namespace lamina
