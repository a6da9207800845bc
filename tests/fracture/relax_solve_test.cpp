// The relaxation's block product and conjugate gradients: the same bits and iteration counts
// as Eigen's ConjugateGradient (Lower | Upper, diagonal preconditioner) over the same entries,
// whose capped result the tears are tuned to.
#include "lamina/fracture/relax_solve.hpp"

#include <gtest/gtest.h>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/Sparse>
#include <cstring>
#include <random>

namespace lamina {
namespace {

struct Entry {
  int row_node, col_node, a, b;
  double value;
};

// A system shaped like relaxation's: n nodes on a strip of triangles, each triangle adding a
// symmetric positive semidefinite 9×9 block whose diagonal 3×3 blocks are a little
// asymmetric (as R·K·Rᵀ comes out after rounding), then a mass on every diagonal entry.
// Corners beyond n are held and drop out. The entries come in assembly order.
std::vector<Entry> strip_system(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Entry> entries;
  for (int t = 0; t + 2 < n + 2; ++t) {
    const int corner[3] = {t, t + 1, t + 2};
    Eigen::Matrix<double, 9, 9> G;
    for (int i = 0; i < 9; ++i)
      for (int j = 0; j < 9; ++j) G(i, j) = u(rng);
    Eigen::Matrix<double, 9, 9> K = 1e3 * G * G.transpose();
    for (int c = 0; c < 3; ++c) K(3 * c, 3 * c + 1) *= 1.0 + 1e-15 * u(rng);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        if (corner[a] >= n || corner[b] >= n) continue;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            entries.push_back({corner[a], corner[b], i, j, K(3 * a + i, 3 * b + j)});
      }
  }
  for (int v = 0; v < n; ++v)
    for (int j = 0; j < 3; ++j) entries.push_back({v, v, j, j, 2.0 + u(rng)});
  return entries;
}

// T = Aᵀ of A's entries, each summed in the order given (what relax_solve.hpp expects).
BlockMatrix transposed_blocks(int n, const std::vector<std::pair<int, int>>& blocks,
                              const std::vector<Entry>& entries) {
  BlockMatrix T;
  T.build_pattern(n, blocks);
  for (const Entry& e : entries) T.block(T.find(e.col_node, e.row_node))(e.b, e.a) += e.value;
  return T;
}

bool same_bits(const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
  return x.size() == y.size() &&
         std::memcmp(x.data(), y.data(), sizeof(double) * static_cast<std::size_t>(x.size())) == 0;
}

TEST(RelaxSolve, ConjugateGradientsGiveEigensBitsAndIterations) {
  int capped = 0, converged = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const int n = 10 + static_cast<int>(seed) * 7;
    const std::vector<Entry> entries = strip_system(n, seed);
    const Eigen::Index dim = 3 * n;

    std::vector<Eigen::Triplet<double>> triplets;
    std::vector<std::pair<int, int>> blocks;
    for (const Entry& e : entries) {
      triplets.emplace_back(3 * e.row_node + e.a, 3 * e.col_node + e.b, e.value);
      if (e.row_node != e.col_node) blocks.emplace_back(e.row_node, e.col_node);
    }
    Eigen::SparseMatrix<double> S(dim, dim);
    S.setFromTriplets(triplets.begin(), triplets.end());
    const BlockMatrix T = transposed_blocks(n, blocks, entries);

    std::mt19937_64 rng(100 + seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Eigen::VectorXd b(dim);
    for (Eigen::Index r = 0; r < dim; ++r) b[r] = u(rng);

    // The product first: each row of it, bit for bit.
    Eigen::VectorXd y;
    relax_product(T, b, y);
    const Eigen::VectorXd y_eigen = S.transpose() * b;
    EXPECT_TRUE(same_bits(y, y_eigen)) << "seed " << seed;
    EXPECT_LT((y - S * b).norm(), 1e-12 * (S * b).norm()) << "seed " << seed;

    // A cap below the iterations convergence needs, and one above.
    for (const int cap : {15, 2000}) {
      Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg;
      cg.setTolerance(1e-8);
      cg.setMaxIterations(cap);
      cg.compute(S);
      const Eigen::VectorXd x_eigen = cg.solve(b);
      Eigen::VectorXd x;
      const int iterations = relax_cg(T, b, 1e-8, cap, x);
      EXPECT_EQ(iterations, cg.iterations()) << "seed " << seed << ", cap " << cap;
      EXPECT_TRUE(same_bits(x, x_eigen)) << "seed " << seed << ", cap " << cap;
      (iterations == cap ? capped : converged) += 1;
      if (iterations < cap) EXPECT_LT((S * x - b).norm(), 1e-7 * b.norm()) << "seed " << seed;
    }
  }
  // Both ways out of the loop were taken.
  EXPECT_EQ(capped, 12);
  EXPECT_EQ(converged, 12);
}

// Each row of the product reads the entries of T's row, that is A's column: A(0, 5) = 3
// reaches y[5] from x[0], not y[0] from x[5].
TEST(RelaxSolve, ProductReadsTheTransposedEntries) {
  const std::vector<Entry> entries = {{1, 1, 2, 2, 4.0}, {1, 1, 2, 2, 0.5}, {0, 1, 0, 2, 3.0}};
  const BlockMatrix T = transposed_blocks(3, {{0, 1}}, entries);
  EXPECT_EQ(T.block(T.diagonal(1))(2, 2), 4.5);
  EXPECT_EQ(T.block(T.diagonal(2))(2, 2), 0.0);  // row 2 has only its empty diagonal
  Eigen::VectorXd x = Eigen::VectorXd::Zero(9), y;
  x[5] = 2.0;
  relax_product(T, x, y);
  EXPECT_EQ(y[0], 0.0);
  EXPECT_EQ(y[5], 9.0);
  x.setZero();
  x[0] = 1.0;
  relax_product(T, x, y);
  EXPECT_EQ(y[5], 3.0);  // (Aᵀ)(5, 0) = A(0, 5)
  EXPECT_EQ(y[0], 0.0);
}

}  // namespace
}  // namespace lamina
