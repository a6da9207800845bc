#include "lamina/fracture/relax_system.hpp"

#include <algorithm>
#include <limits>

namespace lamina {

RelaxSystem::RelaxSystem(int n, std::vector<std::pair<int, int>> blocks) : n_(n) {
  // Aᵀ's pattern: block (j, i) for every (i, j), both ways round so that find() always has
  // the place of A's block.
  const std::size_t given = blocks.size();
  for (std::size_t k = 0; k < given; ++k) blocks.emplace_back(blocks[k].second, blocks[k].first);
  std::sort(blocks.begin(), blocks.end());
  blocks.erase(std::unique(blocks.begin(), blocks.end()), blocks.end());
  row_start_.assign(static_cast<std::size_t>(n) + 1, 0);
  col_.reserve(blocks.size());
  for (const auto& [i, j] : blocks) {
    ++row_start_[static_cast<std::size_t>(i) + 1];
    col_.push_back(j);
  }
  for (int i = 0; i < n; ++i)
    row_start_[static_cast<std::size_t>(i) + 1] += row_start_[static_cast<std::size_t>(i)];
  val_.assign(9 * col_.size(), 0.0);
}

int RelaxSystem::find(int i, int j) const {
  // A's block (i, j) is stored as Aᵀ's block (j, i).
  const auto first = col_.begin() + row_start_[static_cast<std::size_t>(j)];
  const auto last = col_.begin() + row_start_[static_cast<std::size_t>(j) + 1];
  const auto it = std::lower_bound(first, last, i);
  return it != last && *it == i ? static_cast<int>(it - col_.begin()) : -1;
}

void RelaxSystem::set_zero() { std::fill(val_.begin(), val_.end(), 0.0); }

void RelaxSystem::add(int k, int a, int b, double v) {
  val_[9 * static_cast<std::size_t>(k) + 3 * static_cast<std::size_t>(b) +
       static_cast<std::size_t>(a)] += v;
}

double RelaxSystem::diagonal(Eigen::Index r) const {
  const int i = static_cast<int>(r / 3), a = static_cast<int>(r % 3);
  const int k = find(i, i);
  return k < 0 ? 0.0 : val_[9 * static_cast<std::size_t>(k) + 4 * static_cast<std::size_t>(a)];
}

void RelaxSystem::multiply(const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
  y.resize(3 * static_cast<Eigen::Index>(n_));
  const double* xp = x.data();
  for (int i = 0; i < n_; ++i) {
    // Three rows side by side, each a sum from zero over its columns in increasing order.
    double s0 = 0.0, s1 = 0.0, s2 = 0.0;
    for (int k = row_start_[static_cast<std::size_t>(i)];
         k < row_start_[static_cast<std::size_t>(i) + 1]; ++k) {
      const double* v = val_.data() + 9 * static_cast<std::size_t>(k);
      const double* xc = xp + 3 * static_cast<std::size_t>(col_[static_cast<std::size_t>(k)]);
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

int relax_cg(const RelaxSystem& A, const Eigen::VectorXd& b, double tol, int max_iterations,
             Eigen::VectorXd& x) {
  const Eigen::Index n = b.size();
  Eigen::VectorXd inv_diag(n);
  for (Eigen::Index r = 0; r < n; ++r) {
    const double d = A.diagonal(r);
    inv_diag[r] = d != 0.0 ? 1.0 / d : 1.0;
  }
  x = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd tmp(n);
  A.multiply(x, tmp);
  Eigen::VectorXd residual = b - tmp;
  const double b_norm2 = b.squaredNorm();
  if (b_norm2 == 0) {
    x.setZero();
    return 0;
  }
  const double threshold = std::max(tol * tol * b_norm2, std::numeric_limits<double>::min());
  double residual_norm2 = residual.squaredNorm();
  if (residual_norm2 < threshold) return 0;
  Eigen::VectorXd p(n), z(n);
  p = inv_diag.array() * residual.array();
  double abs_new = residual.dot(p);
  int i = 0;
  while (i < max_iterations) {
    A.multiply(p, tmp);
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
