// Quadratic bending: derivatives, invariances, and the plate-theory cylinder energy.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "grid_fixture.hpp"
#include "lamina/physics/bending.hpp"
#include "lamina/physics/integrator.hpp"
#include "lamina/physics/sheet_model.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

Hinge sample_hinge() {
  Hinge h;
  h.nodes = {0, 1, 2, 3};
  h.q = hinge_factors(Vec2(0, 0), Vec2(0.01, 0), Vec2(0.004, 0.008), Vec2(0.006, -0.007));
  h.stiffness = 2.5e-6;
  return h;
}

TEST(Bending, ForceIsMinusEnergyGradientAndHessianIsConstant) {
  const Hinge h = sample_hinge();
  Points3 x(4, 3);
  x << 0, 0, 0, 0.01, 0, 0.0005, 0.004, 0.008, 0.003, 0.006, -0.007, -0.002;
  const int before = test::fd_checks_run();
  auto energy = [&](const Eigen::VectorXd& q) {
    Points3 y = Eigen::Map<const Points3>(q.data(), 4, 3);
    return hinge_energy(h, y);
  };
  auto force = [&](const Eigen::VectorXd& q) -> Eigen::VectorXd {
    Points3 y = Eigen::Map<const Points3>(q.data(), 4, 3);
    Points3 f = Points3::Zero(4, 3);
    add_hinge_force(h, y, f);
    return flat(f);
  };
  const Eigen::VectorXd q = flat(x);
  const Eigen::VectorXd f = force(q);
  EXPECT_LT(test::fd_gradient_error(energy, q, -f, 1e-6) / f.cwiseAbs().maxCoeff(), 1e-6);
  // Hessian = k_b·(Q⊗I₃) everywhere (energy is quadratic).
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(12, 12);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      H.block<3, 3>(3 * i, 3 * j) = h.stiffness * h.Q(i, j) * Mat3::Identity();
  EXPECT_LT(test::fd_jacobian_error(
                [&](const Eigen::VectorXd& y) { return Eigen::VectorXd(-force(y)); }, q, H),
            1e-6);
  EXPECT_EQ(test::fd_checks_run() - before, 2);
}

TEST(Bending, FlatAndAffineStatesCostNothing) {
  const Hinge h = sample_hinge();
  // Any affine image of the flat rest stencil has zero bending energy (K annihilates linear
  // functions).
  Points3 x(4, 3);
  const Vec2 X[4] = {Vec2(0, 0), Vec2(0.01, 0), Vec2(0.004, 0.008), Vec2(0.006, -0.007)};
  Eigen::Matrix<double, 3, 2> A;
  A << 0.8, 0.3, -0.2, 1.1, 0.5, 0.4;
  for (int i = 0; i < 4; ++i) x.row(i) = (A * X[i] + Vec3(1, 2, 3)).transpose();
  // Terms are of order k_b·|Q|·|x|² ≈ 1 J here and cancel to round-off.
  EXPECT_LT(hinge_energy(h, x), 1e-12);
  EXPECT_NEAR(hinge_fold_angle(h, x), 0.0, 1e-9);
  // A sliver stencil stays finite thanks to the clamped cotangents.
  const Eigen::Matrix4d Q =
      hinge_matrix(Vec2(0, 0), Vec2(0.01, 0), Vec2(0.005, 1e-9), Vec2(0.005, -0.004));
  EXPECT_TRUE(Q.allFinite());
}

TEST(Bending, FoldAngleOfKnownHinge) {
  Hinge h;
  h.nodes = {0, 1, 2, 3};
  Points3 x(4, 3);
  // Edge along x; wing 2 in the +y half-plane, wing 3 rotated up by 60° from the −y direction.
  x << 0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -std::cos(M_PI / 3), std::sin(M_PI / 3);
  EXPECT_NEAR(hinge_fold_angle(h, x), M_PI / 3, 1e-12);
}

TEST(Bending, PlateRigidityOfTable1PaperByHand) {
  // D = E d³ / (12 (1 − ν²)) for E = 1.75 MPa, ν = 0.18, d = 0.25 mm, worked by hand:
  // d³ = 1.5625e-11 m³, E d³ = 2.734375e-5 N·m, 12 (1 − 0.0324) = 11.6112,
  // D = 2.734375e-5 / 11.6112 = 2.3549461e-6 N·m.
  EXPECT_NEAR(plate_rigidity(1.75e6, 0.18, 0.25e-3), 2.3549461e-6, 1e-13);
  // And a round case: E = 12 GPa, ν = 0, d = 1 mm gives D = 12e9 · 1e-9 / 12 = 1 N·m.
  EXPECT_NEAR(plate_rigidity(12e9, 0.0, 1e-3), 1.0, 1e-12);
}

TEST(Bending, CylinderStoresPlateEnergy) {
  // A strip bent into a cylinder of radius R stores D/(2R²) per unit area (plate theory).
  const double E = 1.75e6, nu = 0.18, d = 0.25e-3;
  const double D = plate_rigidity(E, nu, d);
  const Scene scene = test::paper_scene(E, nu, d);
  const double L = 0.3, W = 0.1;
  for (double R : {0.1, 0.25}) {
    const MaterialMesh mesh = test::grid_mesh(L, W, 60, 20);
    const SheetModel model = build_sheet_model(scene, mesh, {test::uncut_topology(mesh)});
    Points3 x(mesh.num_vertices(), 3);
    for (int i = 0; i < mesh.num_vertices(); ++i) {
      const double u = mesh.X(i, 0), v = mesh.X(i, 1);
      x.row(i) << R * std::sin(u / R), v, R * (1 - std::cos(u / R));
    }
    double bending = 0.0;
    for (const Hinge& h : model.hinges) bending += hinge_energy(h, x);
    EXPECT_NEAR(model.hinges.at(0).stiffness, bending_stiffness_auto(E, nu, d), 0.0);
    const double expected = D / (2 * R * R) * L * W;
    EXPECT_NEAR(bending / expected, 1.0, 0.10) << "R = " << R;
  }
}

// Q kept as its factors reads the same bits as Q formed whole, 3/(A0 + A1)·K·Kᵀ.
TEST(Bending, FactoredMatrixHasTheBitsOfTheWholeOne) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  int differ_from_transpose = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec2 X0(0, 0), X1(0.01 + u(rng), u(rng)), X2(0.004 + u(rng), 0.012 + u(rng)),
        X3(0.006 + u(rng), -0.012 + u(rng));
    const HingeFactors q = hinge_factors(X0, X1, X2, X3);
    const auto area = [](const Vec2& a, const Vec2& b, const Vec2& c) {
      const Vec2 e = b - a, f = c - a;
      return 0.5 * std::abs(e.x() * f.y() - e.y() * f.x());
    };
    const double A = area(X0, X1, X2) + area(X0, X1, X3);
    const Eigen::Matrix4d whole = (3.0 / std::max(A, 1e-300)) * q.k * q.k.transpose();
    Hinge h;
    h.q = q;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        const double a = h.Q(i, j), b = whole(i, j);
        ASSERT_EQ(std::memcmp(&a, &b, sizeof a), 0)
            << "trial " << trial << " (" << i << ", " << j << ")";
        if (h.Q(i, j) != h.Q(j, i)) ++differ_from_transpose;
      }
  }
  // Rounding makes Q(i, j) and Q(j, i) differ now and then: the factors keep which is which.
  EXPECT_GT(differ_from_transpose, 0);
}

}  // namespace
}  // namespace lamina
