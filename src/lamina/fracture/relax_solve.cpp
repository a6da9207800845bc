#include "lamina/fracture/relax_solve.hpp"

#include <algorithm>
#include <limits>

namespace lamina {

void relax_product(const BlockMatrix& T, const Eigen::VectorXd& x, Eigen::VectorXd& y) {
  const int n = T.block_rows();
  y.resize(3 * static_cast<Eigen::Index>(n));
  const double* xp = x.data();
  for (int i = 0; i < n; ++i) {
    // Three rows side by side.
    double s0 = 0.0, s1 = 0.0, s2 = 0.0;
    for (int k = T.row_start()[static_cast<std::size_t>(i)];
         k < T.row_start()[static_cast<std::size_t>(i) + 1]; ++k) {
      const double* v = T.block(k).data();  // row-major
      const double* xc = xp + 3 * static_cast<std::size_t>(T.cols()[static_cast<std::size_t>(k)]);
      s0 += v[0] * xc[0];
      s1 += v[3] * xc[0];
      s2 += v[6] * xc[0];
      s0 += v[1] * xc[1];
      s1 += v[4] * xc[1];
      s2 += v[7] * xc[1];
      s0 += v[2] * xc[2];
      s1 += v[5] * xc[2];
      s2 += v[8] * xc[2];
    }
    // Eigen adds each row's sum to a zeroed result; 0 + s differs from s only for s = −0.
    y[3 * i] = 0.0 + s0;
    y[3 * i + 1] = 0.0 + s1;
    y[3 * i + 2] = 0.0 + s2;
  }
}

int relax_cg(const BlockMatrix& T, const Eigen::VectorXd& b, double tol, int max_iterations,
             Eigen::VectorXd& x) {
  const Eigen::Index n = b.size();
  Eigen::VectorXd inv_diag(n);
  for (Eigen::Index r = 0; r < n; ++r) {
    const double d = T.block(T.diagonal(static_cast<int>(r / 3)))(r % 3, r % 3);
    inv_diag[r] = d != 0.0 ? 1.0 / d : 1.0;
  }
  x = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd tmp(n);
  relax_product(T, x, tmp);
  Eigen::VectorXd residual = b - tmp;
  const double b_norm2 = b.squaredNorm();
  if (b_norm2 == 0) return 0;
  const double threshold = std::max(tol * tol * b_norm2, std::numeric_limits<double>::min());
  double residual_norm2 = residual.squaredNorm();
  if (residual_norm2 < threshold) return 0;
  Eigen::VectorXd p(n), z(n);
  p = inv_diag.array() * residual.array();
  double abs_new = residual.dot(p);
  int i = 0;
  while (i < max_iterations) {
    relax_product(T, p, tmp);
    const double alpha = abs_new / p.dot(tmp);
    x += alpha * p;
    residual -= alpha * tmp;
    residual_norm2 = residual.squaredNorm();
    if (residual_norm2 < threshold) break;
    z = inv_diag.array() * residual.array();
    const double abs_old = abs_new;
    abs_new = residual.dot(z);
    const double beta = abs_new / abs_old;
    p = z + beta * p;
    ++i;
  }
  return i;
}

}  // namespace lamina
