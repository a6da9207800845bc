// Membrane triangle: force = −∇energy, warped stiffness, patch test, known stress states.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "lamina/physics/membrane.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

const PlaneStress kPaper{1.75e6, 0.18, 0.25e-3};

struct Tri {
  Vec2 X[3];
};

Eigen::Matrix<double, 9, 1> pack(const Vec3& a, const Vec3& b, const Vec3& c) {
  Eigen::Matrix<double, 9, 1> q;
  q << a, b, c;
  return q;
}

double energy_of(const Eigen::VectorXd& q, const MembraneRest& r) {
  return membrane_energy(q.segment<3>(0), q.segment<3>(3), q.segment<3>(6), r, kPaper);
}

Eigen::VectorXd force_of(const Eigen::VectorXd& q, const MembraneRest& r) {
  return membrane_force(q.segment<3>(0), q.segment<3>(3), q.segment<3>(6), r, kPaper);
}

// A deformed state: the rest triangle stretched, sheared, lifted and rotated.
Eigen::Matrix<double, 9, 1> deformed(const Tri& t, double stretch, double lift) {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Vec3(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  Eigen::Matrix<double, 9, 1> q;
  for (int i = 0; i < 3; ++i) {
    const Vec3 p(t.X[i].x() * (1 + stretch) + 0.3 * stretch * t.X[i].y(),
                 t.X[i].y() * (1 - 0.5 * stretch), lift * (i == 1 ? 1.0 : 0.0));
    q.segment<3>(3 * i) = R * p + Vec3(0.1, -0.2, 0.3);
  }
  return q;
}

const Tri kNormal{{Vec2(0, 0), Vec2(0.01, 0.001), Vec2(0.002, 0.009)}};
const Tri kSliver{{Vec2(0, 0), Vec2(0.01, 0), Vec2(0.005, 0.0002)}};

TEST(Membrane, ForceIsMinusEnergyGradient) {
  const int before = test::fd_checks_run();
  for (const Tri& t : {kNormal, kSliver}) {
    const MembraneRest r = membrane_rest(t.X[0], t.X[1], t.X[2]);
    for (double stretch : {0.01, 0.2}) {
      const Eigen::VectorXd q = deformed(t, stretch, 0.001);
      const Eigen::VectorXd f = force_of(q, r);
      const double err = test::fd_gradient_error(
          [&](const Eigen::VectorXd& y) { return energy_of(y, r); }, q, -f, 1e-8);
      // Forces are O(E d ε) ~ 1e2 N/m·m; relative error of central differences ~1e-6.
      EXPECT_LT(err / std::max(1e-12, f.cwiseAbs().maxCoeff()), 1e-5) << "stretch " << stretch;
    }
  }
  EXPECT_EQ(test::fd_checks_run() - before, 4);
}

TEST(Membrane, WarpedStiffnessIsExactAtRotatedRest) {
  // With zero strain, ∂R/∂x terms multiply zero stress, so K̂ is the exact Jacobian of −f.
  const int before = test::fd_checks_run();
  for (const Tri& t : {kNormal, kSliver}) {
    const MembraneRest r = membrane_rest(t.X[0], t.X[1], t.X[2]);
    const Eigen::VectorXd q = deformed(t, 0.0, 0.0);
    MembraneKinematics k;
    membrane_force(q.segment<3>(0), q.segment<3>(3), q.segment<3>(6), r, kPaper, &k);
    const Eigen::MatrixXd K = membrane_stiffness(k.R, membrane_rest_stiffness(r, kPaper));
    const double err = test::fd_jacobian_error(
        [&](const Eigen::VectorXd& y) { return Eigen::VectorXd(-force_of(y, r)); }, q, K, 1e-9);
    EXPECT_LT(err, 1e-4);
  }
  EXPECT_EQ(test::fd_checks_run() - before, 2);
}

TEST(Membrane, WarpedStiffnessApproximatesJacobianUnderSmallStrain) {
  // Away from rest the dropped ∂R/∂x term is of the order of the strain: at 1 % strain the
  // warped stiffness must agree with the true Jacobian to a few percent.
  const MembraneRest r = membrane_rest(kNormal.X[0], kNormal.X[1], kNormal.X[2]);
  const Eigen::VectorXd q = deformed(kNormal, 0.01, 0.0);
  MembraneKinematics k;
  membrane_force(q.segment<3>(0), q.segment<3>(3), q.segment<3>(6), r, kPaper, &k);
  const Eigen::MatrixXd K = membrane_stiffness(k.R, membrane_rest_stiffness(r, kPaper));
  const double err = test::fd_jacobian_error(
      [&](const Eigen::VectorXd& y) { return Eigen::VectorXd(-force_of(y, r)); }, q, K, 1e-9);
  EXPECT_LT(err, 0.05);
  EXPECT_GT(err, 1e-6);  // and it is an approximation: the term is really dropped
}

TEST(Membrane, StressStiffnessIsWhatTheWarpedOneMissesAcrossTheSheet) {
  // A triangle stretched 1 % along u, its corner 1 then pushed out of the plane: K̂ has no
  // stiffness across the sheet, the stress stiffness has the string's. Against the true
  // Jacobian (finite differences) along the normal, K̂ alone is wholly wrong and K̂ + K_σ right.
  const Tri t{{Vec2(0, 0), Vec2(0.01, 0), Vec2(0, 0.01)}};
  const MembraneRest r = membrane_rest(t.X[0], t.X[1], t.X[2]);
  Eigen::Matrix<double, 9, 1> q;
  q << 0, 0, 0, 0.0101, 0, 0, 0, 0.01, 0;
  MembraneKinematics k;
  membrane_force(q.segment<3>(0), q.segment<3>(3), q.segment<3>(6), r, kPaper, &k);
  const Eigen::Matrix<double, 9, 9> Kh =
      membrane_stiffness(k.R, membrane_rest_stiffness(r, kPaper));
  const Eigen::Matrix<double, 9, 9> Kg = membrane_stress_stiffness(k, r, kPaper);
  Eigen::Matrix<double, 9, 1> dz = Eigen::Matrix<double, 9, 1>::Zero();
  dz(5) = 1e-7;  // corner 1 along z
  const Eigen::VectorXd df = -(force_of(q + dz, r) - force_of(q - dz, r)) / 2.0;
  const Eigen::VectorXd with = (Kh + Kg) * dz, without = Kh * dz;
  EXPECT_LT((with - df).norm(), 0.01 * df.norm());
  EXPECT_GT((without - df).norm(), 0.99 * df.norm());
  // By hand: σ_uu = E/(1 − ν²)·0.01 (plane stress, ε_vv = 0), g₁ = (100, 0)/m, A = 5e-5 m²;
  // block (1, 1) is A·d·σ_uu·100² on the diagonal, and nothing acts along v (σ_vv ≥ 0 is
  // the Poisson part ν σ_uu).
  const double suu = 1.75e6 / (1 - 0.18 * 0.18) * 0.01;
  EXPECT_NEAR(Kg(3, 3), 5e-5 * 0.25e-3 * suu * 1e4, 1e-9 * Kg(3, 3));
  EXPECT_EQ(Kg(3, 4), 0.0);
  // Symmetric, semidefinite, and zero for a triangle that is only compressed.
  EXPECT_LT((Kg - Kg.transpose()).norm(), 1e-15 * Kg.norm());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(Kg);
  EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-12 * Kg.norm());
  Eigen::Matrix<double, 9, 1> squeezed;
  squeezed << 0, 0, 0, 0.0099, 0, 0, 0, 0.0099, 0;
  membrane_force(squeezed.segment<3>(0), squeezed.segment<3>(3), squeezed.segment<3>(6), r, kPaper,
                 &k);
  EXPECT_EQ(membrane_stress_stiffness(k, r, kPaper).norm(), 0.0);
}

TEST(Membrane, WarpedStiffnessIsSymmetricPositiveSemidefinite) {
  for (const Tri& t : {kNormal, kSliver}) {
    const MembraneRest r = membrane_rest(t.X[0], t.X[1], t.X[2]);
    const Eigen::VectorXd q = deformed(t, 0.3, 0.002);
    const MembraneKinematics k =
        membrane_kinematics(q.segment<3>(0), q.segment<3>(3), q.segment<3>(6), r);
    const Eigen::Matrix<double, 9, 9> K =
        membrane_stiffness(k.R, membrane_rest_stiffness(r, kPaper));
    EXPECT_LT((K - K.transpose()).cwiseAbs().maxCoeff(), 1e-9 * K.cwiseAbs().maxCoeff());
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(K);
    EXPECT_GT(es.eigenvalues().minCoeff(), -1e-9 * es.eigenvalues().maxCoeff());
    // Rigid motions (3 translations + in-plane rotation) and out-of-plane motions are free:
    // exactly three non-zero eigenvalues, the in-plane strain modes.
    int nonzero = 0;
    for (int i = 0; i < 9; ++i) nonzero += es.eigenvalues()[i] > 1e-8 * es.eigenvalues().maxCoeff();
    EXPECT_EQ(nonzero, 3);
  }
}

TEST(Membrane, RigidMotionHasNoForceAndUniaxialStressIsKnown) {
  const MembraneRest r = membrane_rest(kNormal.X[0], kNormal.X[1], kNormal.X[2]);
  const Eigen::VectorXd q = deformed(kNormal, 0.0, 0.0);
  EXPECT_LT(force_of(q, r).norm(), 1e-9);
  // Stretch 2 % along u with the v direction free of stress: ε_vv = −ν ε_uu ⇒ σ_uu = E ε.
  const double eps = 0.02;
  const Mat2 Fm = Vec2(1 + eps, 1 - kPaper.poisson_ratio * eps).asDiagonal();
  Vec3 x[3];
  for (int i = 0; i < 3; ++i) x[i] << Fm * kNormal.X[i], 0.0;
  const MembraneKinematics k = membrane_kinematics(x[0], x[1], x[2], r);
  const Vec3 s = membrane_stress(k, kPaper);
  EXPECT_NEAR(s(0), kPaper.youngs_modulus * eps, 1e-9 * kPaper.youngs_modulus);
  EXPECT_NEAR(s(1), 0.0, 1e-9 * kPaper.youngs_modulus);
  EXPECT_NEAR(s(2), 0.0, 1e-9 * kPaper.youngs_modulus);
}

TEST(Membrane, SliverAndCollapsedTrianglesStayFinite) {
  const MembraneRest r = membrane_rest(kSliver.X[0], kSliver.X[1], kSliver.X[2]);
  // All three corners collapsed onto one point, and onto a line.
  for (const auto& q : {pack(Vec3(1, 1, 1), Vec3(1, 1, 1), Vec3(1, 1, 1)),
                        pack(Vec3(0, 0, 0), Vec3(0.01, 0, 0), Vec3(0.02, 0, 0))}) {
    MembraneKinematics k;
    const auto f = membrane_force(q.segment<3>(0), q.segment<3>(3), q.segment<3>(6), r, kPaper, &k);
    EXPECT_TRUE(f.allFinite());
    EXPECT_TRUE(k.R.allFinite());
    EXPECT_NEAR((k.R.transpose() * k.R - Mat2::Identity()).norm(), 0.0, 1e-12);
  }
}

}  // namespace
}  // namespace lamina
