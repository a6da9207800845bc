// Block matrix, PCG and springs.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "lamina/core/rng.hpp"
#include "lamina/physics/block_matrix.hpp"
#include "lamina/physics/pcg.hpp"
#include "lamina/physics/spring.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

// A random SPD block matrix on a ring of nodes, with its dense copy.
BlockMatrix ring_matrix(int n, Eigen::MatrixXd& dense) {
  BlockMatrix A;
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < n; ++i) pairs.emplace_back(i, (i + 1) % n);
  A.build_pattern(n, pairs);
  dense = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  Rng rng(7);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    Mat3 B;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) B(a, b) = rng.uniform(-1, 1);
    const Mat3 S = B * B.transpose();  // a positive semidefinite coupling between i and j
    A.block(A.find(i, i)) += S;
    A.block(A.find(j, j)) += S;
    A.block(A.find(i, j)) -= S;
    A.block(A.find(j, i)) -= S;
    A.block(A.find(i, i)) += 0.1 * Mat3::Identity();
  }
  for (int i = 0; i < n; ++i)
    for (int k = A.row_start()[i]; k < A.row_start()[i + 1]; ++k)
      dense.block<3, 3>(3 * i, 3 * A.cols()[k]) = A.block(k);
  return A;
}

TEST(Solver, BlockMatrixProductMatchesDense) {
  Eigen::MatrixXd dense;
  const BlockMatrix A = ring_matrix(50, dense);
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(150, -1, 2), y;
  A.multiply(x, y);
  EXPECT_LT((y - dense * x).norm(), 1e-12 * (dense * x).norm());
  EXPECT_EQ(A.find(0, 25), -1);
}

// The row products add each block's rows as Eigen's 3×3 product does, and a copy with the
// rows in another order (the AMG smoother's sweep order) gives every row's product bit for
// bit, before and after its values are refreshed.
TEST(Solver, BlockMatrixRowProductsKeepTheirBitsInAnyRowOrder) {
  Eigen::MatrixXd dense;
  const int n = 40;
  BlockMatrix A = ring_matrix(n, dense);
  Rng rng(3);
  // Blocks that are not symmetric, so that a block read transposed shows.
  for (int k = 0; k < A.num_blocks(); ++k)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) A.block(k)(a, b) += rng.uniform(-1, 1);
  Eigen::VectorXd x(3 * n);
  for (int i = 0; i < 3 * n; ++i) x[i] = rng.uniform(-1, 1) * std::pow(10.0, rng.uniform(-3, 3));
  for (int i = 0; i < n; ++i) {
    Vec3 eigen_sum = Vec3::Zero();
    for (int k = A.row_start()[i]; k < A.row_start()[i + 1]; ++k)
      eigen_sum += A.block(k) * x.segment<3>(3 * A.cols()[k]);
    const Vec3 got = A.multiply_row(i, x);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(got[c], eigen_sum[c]) << "row " << i;
  }
  std::vector<int> order;  // odd rows then even ones, both downwards
  for (int i = n - 1; i >= 0; i -= 2) order.push_back(i);
  for (int i = n - 2; i >= 0; i -= 2) order.push_back(i);
  SweepMatrix S;
  S.gather_rows(A, order, false);
  auto check = [&]() {
    ASSERT_EQ(S.block_rows(), n);
    ASSERT_EQ(S.num_blocks(), A.num_blocks());
    for (int k = 0; k < n; ++k) {
      const int i = order[static_cast<std::size_t>(k)];
      EXPECT_EQ(S.cols()[static_cast<std::size_t>(S.diagonal(k))], i);
      EXPECT_EQ(S.block(S.diagonal(k)), Mat3(A.block(A.diagonal(i))));
      const Vec3 a = S.multiply_row(k, x), b = A.multiply_row(i, x);
      for (int c = 0; c < 3; ++c) EXPECT_EQ(a[c], b[c]) << "row " << k << " of the copy";
      const int skip = S.row_start()[static_cast<std::size_t>(k)] + 1;
      const Vec3 ae = S.multiply_row_except(k, x, S.diagonal(k), skip);
      const Vec3 be = A.multiply_row_except(i, x, A.diagonal(i),
                                            A.row_start()[static_cast<std::size_t>(i)] + 1);
      for (int c = 0; c < 3; ++c) EXPECT_EQ(ae[c], be[c]) << "row " << k << " without two blocks";
      // One block against a vector, as Eigen multiplies it.
      for (int blk = S.row_start()[static_cast<std::size_t>(k)];
           blk < S.row_start()[static_cast<std::size_t>(k) + 1]; ++blk) {
        const Vec3 y = x.segment<3>(3 * S.cols()[static_cast<std::size_t>(blk)]);
        const int in_a = A.row_start()[static_cast<std::size_t>(i)] +
                         (blk - S.row_start()[static_cast<std::size_t>(k)]);
        const Vec3 eigen_product = A.block(in_a) * y;
        const Vec3 got = S.multiply_block(blk, y);
        for (int c = 0; c < 3; ++c) EXPECT_EQ(got[c], eigen_product[c]) << "block " << blk;
      }
    }
  };
  // Both kernels: four lanes wide where the processor has AVX, and the portable one.
  const bool wide = S.vectorized();
  for (bool vectorized : {true, false}) {
    S.set_vectorized(vectorized);
    EXPECT_EQ(S.vectorized(), vectorized && wide);
    check();
  }
  // New values on the same pattern: only they are copied.
  for (int k = 0; k < A.num_blocks(); ++k) A.block(k) *= 1.0 + 0.01 * k;
  EXPECT_NE(S.multiply_row(0, x)[0], A.multiply_row(order[0], x)[0]);
  S.gather_rows(A, order, true);
  for (bool vectorized : {true, false}) {
    S.set_vectorized(vectorized);
    check();
  }
}

// PCG over the rows stored for fast products walks the same path as over the matrix: the
// same iterations and the same answer, bit for bit.
TEST(Solver, PcgOverSweepRowsGivesTheSameBits) {
  Eigen::MatrixXd dense;
  const int n = 200;
  const BlockMatrix A = ring_matrix(n, dense);
  std::vector<int> all(n);
  for (int i = 0; i < n; ++i) all[static_cast<std::size_t>(i)] = i;
  SweepMatrix rows;
  rows.gather_rows(A, all, false);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(3 * n, 1, -1);
  std::vector<char> fixed(n, 0);
  fixed[7] = 1;
  BlockJacobi P;
  P.setup(A, fixed);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(3 * n), x1 = x0;
  x0.segment<3>(21) = x1.segment<3>(21) = Vec3(0.5, -1, 2);
  const PcgResult r0 = pcg_solve(A, b, x0, fixed, 1e-10, 5000, P);
  const PcgResult r1 = pcg_solve(rows, b, x1, fixed, 1e-10, 5000, P);
  EXPECT_TRUE(r0.converged);
  EXPECT_GT(r0.iterations, 20);
  EXPECT_EQ(r1.iterations, r0.iterations);
  EXPECT_EQ(r1.relative_residual, r0.relative_residual);
  for (int i = 0; i < 3 * n; ++i) ASSERT_EQ(x1[i], x0[i]) << "unknown " << i;
}

// A sliding node keeps its velocity along its normal and is solved for across it only: the
// answer is the minimiser of ½xᵀAx − bᵀx with n·x_i fixed, which a dense KKT system gives
// (its multiplier is the force that holds the node, n·(A x − b)_i).
TEST(Solver, PcgHoldsSlidingNodesAlongTheirNormalsAndSolvesAcross) {
  Eigen::MatrixXd dense;
  const int n = 120;
  const BlockMatrix A = ring_matrix(n, dense);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(3 * n, -1, 1);
  std::vector<char> fixed(n, 0);
  fixed[60] = 1;
  std::vector<Vec3> slide(n, Vec3::Zero());
  slide[5] = Vec3(1, 2, 2) / 3.0;
  slide[6] = Vec3(0, 0, 1);
  slide[90] = Vec3(0, -0.6, 0.8);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(3 * n);
  x.segment<3>(15) = 0.25 * slide[5];        // n·x = 0.25 there
  x.segment<3>(18) = Vec3(0.3, -0.1, -0.5);  // n·x = −0.5, with a tangential start
  x.segment<3>(180) = Vec3(1, -1, 0.5);      // the fixed node
  const Eigen::VectorXd start = x;
  BlockJacobi P;
  P.setup(A, fixed);
  const PcgResult r = pcg_solve(A, b, x, fixed, 1e-11, 5000, P, &slide);
  ASSERT_TRUE(r.converged);
  // Dense reference: free unknowns plus one multiplier per sliding node.
  std::vector<int> free_dofs;
  for (int i = 0; i < n; ++i)
    if (!fixed[static_cast<std::size_t>(i)])
      for (int a = 0; a < 3; ++a) free_dofs.push_back(3 * i + a);
  const int F = static_cast<int>(free_dofs.size());
  const std::vector<int> sliders = {5, 6, 90};
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(F + 3, F + 3);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(F + 3);
  for (int a = 0; a < F; ++a) {
    rhs[a] = b[free_dofs[a]];
    for (int c = 0; c < 3; ++c) rhs[a] -= dense(free_dofs[a], 180 + c) * start[180 + c];
    for (int c = 0; c < F; ++c) K(a, c) = dense(free_dofs[a], free_dofs[c]);
  }
  for (int s = 0; s < 3; ++s) {
    const int node = sliders[static_cast<std::size_t>(s)];
    const Vec3& m = slide[static_cast<std::size_t>(node)];
    const int at = static_cast<int>(std::find(free_dofs.begin(), free_dofs.end(), 3 * node) -
                                    free_dofs.begin());
    for (int c = 0; c < 3; ++c) K(F + s, at + c) = K(at + c, F + s) = m[c];
    rhs[F + s] = m.dot(start.segment<3>(3 * node));
  }
  const Eigen::VectorXd ref = K.fullPivLu().solve(rhs);
  double err = 0.0;
  for (int a = 0; a < F; ++a) err = std::max(err, std::abs(ref[a] - x[free_dofs[a]]));
  EXPECT_LT(err, 1e-7 * ref.head(F).cwiseAbs().maxCoeff());
  for (int s = 0; s < 3; ++s) {
    const int node = sliders[static_cast<std::size_t>(s)];
    const Vec3& m = slide[static_cast<std::size_t>(node)];
    // The normal part stays as it started (to rounding), and the multiplier is the force
    // along n that the row needs: the KKT row reads A x + λ n = b.
    EXPECT_NEAR(m.dot(x.segment<3>(3 * node)), m.dot(start.segment<3>(3 * node)), 1e-14);
    const double force = m.dot((dense * x - b).segment<3>(3 * node));
    EXPECT_NEAR(force, -ref[F + s], 1e-7 * std::abs(ref[F + s]) + 1e-9) << "node " << node;
  }
  // Without the filter the same start goes elsewhere: the holds matter.
  Eigen::VectorXd x_free = start;
  pcg_solve(A, b, x_free, fixed, 1e-11, 5000, P);
  EXPECT_GT(std::abs(slide[6].dot(x_free.segment<3>(18)) + 0.5), 1e-3);
}

TEST(Solver, PcgSolvesWithFixedNodes) {
  Eigen::MatrixXd dense;
  const int n = 200;
  const BlockMatrix A = ring_matrix(n, dense);
  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(3 * n, 1, -1);
  std::vector<char> fixed(n, 0);
  fixed[3] = fixed[100] = 1;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(3 * n);
  x.segment<3>(9) = Vec3(1, 2, 3);
  x.segment<3>(300) = Vec3(-1, 0, 1);
  const PcgResult r = pcg_solve(A, b, x, fixed, 1e-10, 5000);
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.iterations, 5);
  // Reference: eliminate the fixed rows densely.
  std::vector<int> free_dofs, fixed_dofs;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) (fixed[i] ? fixed_dofs : free_dofs).push_back(3 * i + k);
  Eigen::MatrixXd Aff(free_dofs.size(), free_dofs.size()), Afc(free_dofs.size(), fixed_dofs.size());
  Eigen::VectorXd bf(free_dofs.size()), xc(fixed_dofs.size());
  for (size_t a = 0; a < free_dofs.size(); ++a) {
    bf[a] = b[free_dofs[a]];
    for (size_t c = 0; c < free_dofs.size(); ++c) Aff(a, c) = dense(free_dofs[a], free_dofs[c]);
    for (size_t c = 0; c < fixed_dofs.size(); ++c) Afc(a, c) = dense(free_dofs[a], fixed_dofs[c]);
  }
  for (size_t c = 0; c < fixed_dofs.size(); ++c) xc[c] = x[fixed_dofs[c]];
  const Eigen::VectorXd ref = Aff.ldlt().solve(bf - Afc * xc);
  double err = 0.0;
  for (size_t a = 0; a < free_dofs.size(); ++a)
    err = std::max(err, std::abs(ref[a] - x[free_dofs[a]]));
  EXPECT_LT(err, 1e-6 * ref.cwiseAbs().maxCoeff());
  // Both fixed nodes keep their values bit for bit, and the free rows of A x = b hold to the
  // tolerance asked for, as the reported residual says (measured 9.27e-11 after 105
  // iterations, against 1e-10).
  EXPECT_EQ(x.segment<3>(9), Vec3(1, 2, 3));
  EXPECT_EQ(x.segment<3>(300), Vec3(-1, 0, 1));
  const Eigen::VectorXd residual = b - dense * x;
  double free_residual = 0.0, free_b = 0.0;
  for (const int dof : free_dofs) {
    free_residual += residual[dof] * residual[dof];
    free_b += b[dof] * b[dof];
  }
  const double relative = std::sqrt(free_residual / free_b);
  EXPECT_LE(relative, 1e-10);
  EXPECT_NEAR(r.relative_residual, relative, 1e-3 * relative + 1e-14);
}

TEST(Solver, PcgReportsBreakdownOnIndefiniteMatrix) {
  // [[I, 2I], [2I, I]] has eigenvalues 3 and −1; with b = (e_x, −e_x) the first search
  // direction already has negative curvature.
  BlockMatrix A;
  A.build_pattern(2, {{0, 1}});
  A.block(A.find(0, 0)) = Mat3::Identity();
  A.block(A.find(1, 1)) = Mat3::Identity();
  A.block(A.find(0, 1)) = 2 * Mat3::Identity();
  A.block(A.find(1, 0)) = 2 * Mat3::Identity();
  Eigen::VectorXd b = Eigen::VectorXd::Zero(6), x = Eigen::VectorXd::Zero(6);
  b[0] = 1;
  b[3] = -1;
  const PcgResult r = pcg_solve(A, b, x, {0, 0}, 1e-8, 100);
  EXPECT_TRUE(r.breakdown);
  EXPECT_FALSE(r.converged);
}

TEST(Spring, TheAdhesiveHoldsTheUpperNodeAlongTheNormalAgainstShearToo) {
  const double L = 1.5e-4, k = 2e4;
  const Vec3 xb(0.1, 0.2, 0.3), n = Vec3(0.2, -0.1, 1.0).normalized();
  // At rest a gap above along n: no force, no energy.
  EXPECT_LT(adhesive_force(xb + L * n, xb, n, L, k).norm(), 1e-15 * k);
  EXPECT_LT(adhesive_energy(xb + L * n, xb, n, L, k), 1e-20 * k * L * L);
  // Sheared by s across n at the rest length of a length-only spring (so that spring feels
  // nothing): the adhesive pulls back with k s, straight across.
  const Vec3 across = n.cross(Vec3::UnitX()).normalized();
  const double shear = 0.5 * L;
  const Vec3 tilted = xb + std::sqrt(L * L - shear * shear) * n + shear * across;
  EXPECT_NEAR(spring_force(tilted, xb, L, k).norm(), 0.0, 1e-12 * k * L);
  const Vec3 f = adhesive_force(tilted, xb, n, L, k);
  EXPECT_NEAR(f.dot(across), -k * shear, 1e-9 * k * L);
  // Gradient and stiffness by finite differences, the stiffness exact (k I, n held fixed).
  const int before = test::fd_checks_run();
  for (const Vec3& xa :
       {tilted, Vec3(xb + 1.3 * L * n), Vec3(xb - 0.7 * L * n + 0.2 * L * across)}) {
    auto energy = [&](const Eigen::VectorXd& q) { return adhesive_energy(q, xb, n, L, k); };
    const Vec3 fa = adhesive_force(xa, xb, n, L, k);
    EXPECT_LT(test::fd_gradient_error(energy, xa, -fa, 1e-9) / std::max(1e-9, fa.norm()), 1e-5);
    EXPECT_LT(test::fd_jacobian_error(
                  [&](const Eigen::VectorXd& q) {
                    return Eigen::VectorXd(-adhesive_force(q, xb, n, L, k));
                  },
                  xa, adhesive_stiffness(xa, xb, n, L, k), 1e-10),
              1e-4);
    EXPECT_EQ(adhesive_stiffness(xa, xb, n, L, k), k * Mat3::Identity());
  }
  EXPECT_GE(test::fd_checks_run() - before, 6);
  // A zero normal (a node of no element) falls back to the length spring.
  const Vec3 far = xb + 1.2 * L * Vec3::UnitZ();
  EXPECT_EQ(adhesive_force(far, xb, Vec3::Zero(), L, k), spring_force(far, xb, L, k));
  EXPECT_EQ(adhesive_stiffness(far, xb, Vec3::Zero(), L, k), spring_stiffness(far, xb, L, k));
  EXPECT_EQ(adhesive_energy(far, xb, Vec3::Zero(), L, k), spring_energy(far, xb, L, k));
}

TEST(Spring, ForceAndStiffness) {
  const double L = 1.5e-4, k = 2e4;
  const Vec3 xb(0.1, 0.2, 0.3);
  const int before = test::fd_checks_run();
  for (const Vec3& xa : {Vec3(0.1001, 0.2, 0.3002), Vec3(0.10005, 0.20002, 0.30001)}) {
    auto energy = [&](const Eigen::VectorXd& q) { return spring_energy(q, xb, L, k); };
    const Vec3 f = spring_force(xa, xb, L, k);
    EXPECT_LT(test::fd_gradient_error(energy, xa, -f, 1e-9) / std::max(1e-9, f.norm()), 1e-5);
    const bool stretched = (xa - xb).norm() > L;
    if (stretched) {
      // Stretched: the stiffness is the exact Jacobian of −f.
      EXPECT_LT(
          test::fd_jacobian_error(
              [&](const Eigen::VectorXd& q) { return Eigen::VectorXd(-spring_force(q, xb, L, k)); },
              xa, spring_stiffness(xa, xb, L, k), 1e-10),
          1e-4);
    } else {
      // Compressed: the transverse term (negative when shorter than L) is dropped, leaving
      // exactly the PSD rank-one k n nᵀ along the spring: stiffness k along it, none across.
      const Mat3 K = spring_stiffness(xa, xb, L, k);
      const Vec3 n = (xa - xb).normalized();
      EXPECT_LT((K - k * n * n.transpose()).cwiseAbs().maxCoeff(), 1e-12 * k);
      const Vec3 across = n.cross(Vec3(0, 0, 1)).normalized();
      EXPECT_NEAR(n.dot(K * n), k, 1e-9 * k);
      EXPECT_NEAR((K * across).norm(), 0.0, 1e-9 * k);
      // The force pushes the ends apart with k (L − |d|).
      EXPECT_NEAR(spring_force(xa, xb, L, k).dot(n), k * (L - (xa - xb).norm()), 1e-9 * k * L);
    }
  }
  EXPECT_GE(test::fd_checks_run() - before, 3);
}

}  // namespace
}  // namespace lamina
