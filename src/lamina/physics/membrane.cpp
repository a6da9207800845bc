#include "lamina/physics/membrane.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <array>
#include <cmath>

namespace lamina {
namespace {

/// B maps nodal 2D displacements (u0, u1, u2) to Voigt strain (ε_uu, ε_vv, 2ε_uv).
Eigen::Matrix<double, 3, 6> strain_matrix(const Mat2& Dm_inv) {
  // Shape gradients: ∇N1, ∇N2 are the rows of Dm⁻¹; ∇N0 = −∇N1 − ∇N2.
  Vec2 g[3];
  g[1] = Dm_inv.row(0).transpose();
  g[2] = Dm_inv.row(1).transpose();
  g[0] = -g[1] - g[2];
  Eigen::Matrix<double, 3, 6> B = Eigen::Matrix<double, 3, 6>::Zero();
  for (int i = 0; i < 3; ++i) {
    B(0, 2 * i) = g[i].x();
    B(1, 2 * i + 1) = g[i].y();
    B(2, 2 * i) = g[i].y();
    B(2, 2 * i + 1) = g[i].x();
  }
  return B;
}

}  // namespace

Mat3 PlaneStress::C() const {
  const double s = youngs_modulus / (1.0 - poisson_ratio * poisson_ratio);
  Mat3 c;
  c << 1.0, poisson_ratio, 0.0, poisson_ratio, 1.0, 0.0, 0.0, 0.0, 0.5 * (1.0 - poisson_ratio);
  return s * c;
}

MembraneRest membrane_rest(const Vec2& X0, const Vec2& X1, const Vec2& X2) {
  MembraneRest r;
  Mat2 Dm;
  Dm.col(0) = X1 - X0;
  Dm.col(1) = X2 - X0;
  r.area = 0.5 * Dm.determinant();
  r.Dm_inv = Dm.inverse();
  return r;
}

RestStiffness membrane_rest_stiffness(const MembraneRest& rest, const PlaneStress& m) {
  const Eigen::Matrix<double, 3, 6> B = strain_matrix(rest.Dm_inv);
  return (m.thickness * rest.area) * B.transpose() * m.C() * B;
}

MembraneKinematics membrane_kinematics(const Vec3& x0, const Vec3& x1, const Vec3& x2,
                                       const MembraneRest& rest) {
  MembraneKinematics k;
  Mat32 Ds;
  Ds.col(0) = x1 - x0;
  Ds.col(1) = x2 - x0;
  k.F = Ds * rest.Dm_inv;
  // Polar decomposition through the 2×2 eigenproblem of FᵀF (closed form, no iteration).
  const Mat2 FtF = k.F.transpose() * k.F;
  const double a = FtF(0, 0), b = FtF(0, 1), c = FtF(1, 1);
  const double mean = 0.5 * (a + c), diff = 0.5 * (a - c);
  const double rad = std::sqrt(diff * diff + b * b);
  const double l1 = mean + rad, l2 = std::max(0.0, mean - rad);
  Vec2 v1;
  if (rad < 1e-300) {
    v1 = Vec2(1.0, 0.0);
  } else if (diff >= 0.0) {
    v1 = Vec2(diff + rad, b).normalized();
  } else {
    v1 = Vec2(b, rad - diff).normalized();
  }
  const Vec2 v2(-v1.y(), v1.x());
  const double s1 = std::sqrt(l1), s2 = std::sqrt(l2);
  k.singular_values = Vec2(s1, s2);
  Vec3 u1 = k.F * v1, u2 = k.F * v2;
  // Degenerate triangles (collapsed to a segment or a point) still get an orthonormal frame.
  if (s1 > 1e-12) {
    u1 /= s1;
  } else {
    u1 = Vec3::UnitX();
  }
  u2 -= u2.dot(u1) * u1;
  if (u2.norm() > 1e-12 * std::max(1.0, s1)) {
    u2.normalize();
  } else {
    Vec3 t = std::abs(u1.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    u2 = (t - t.dot(u1) * u1).normalized();
  }
  Mat32 U;
  U.col(0) = u1;
  U.col(1) = u2;
  Mat2 V;
  V.col(0) = v1;
  V.col(1) = v2;
  k.V = V;
  k.R = U * V.transpose();
  k.S = k.R.transpose() * k.F;
  k.S = 0.5 * (k.S + k.S.transpose()).eval();
  return k;
}

Vec3 membrane_stress(const MembraneKinematics& k, const PlaneStress& m) {
  const Vec3 e(k.S(0, 0) - 1.0, k.S(1, 1) - 1.0, 2.0 * k.S(0, 1));
  return m.C() * e;
}

double membrane_energy(const Vec3& x0, const Vec3& x1, const Vec3& x2, const MembraneRest& rest,
                       const PlaneStress& m) {
  const MembraneKinematics k = membrane_kinematics(x0, x1, x2, rest);
  const Vec3 e(k.S(0, 0) - 1.0, k.S(1, 1) - 1.0, 2.0 * k.S(0, 1));
  return 0.5 * m.thickness * rest.area * e.dot(m.C() * e);
}

Eigen::Matrix<double, 9, 1> membrane_force(const Vec3& x0, const Vec3& x1, const Vec3& x2,
                                           const MembraneRest& rest, const PlaneStress& m,
                                           MembraneKinematics* kin) {
  const MembraneKinematics k = membrane_kinematics(x0, x1, x2, rest);
  if (kin) *kin = k;
  const Vec3 s = membrane_stress(k, m);
  Mat2 sigma;
  sigma << s(0), s(2), s(2), s(1);
  // P = ∂W/∂F = R σ; nodal forces of nodes 1, 2 are the columns of −A d P Dm⁻ᵀ.
  const Mat32 H = -(m.thickness * rest.area) * k.R * sigma * rest.Dm_inv.transpose();
  Eigen::Matrix<double, 9, 1> f;
  f.segment<3>(3) = H.col(0);
  f.segment<3>(6) = H.col(1);
  f.segment<3>(0) = -H.col(0) - H.col(1);
  return f;
}

Mat3 membrane_stress_coefficients(const MembraneKinematics& k, const MembraneRest& rest,
                                  const PlaneStress& m) {
  const Vec3 s = membrane_stress(k, m);
  Mat2 sigma;
  sigma << s(0), s(2), s(2), s(1);
  const Eigen::SelfAdjointEigenSolver<Mat2> eig(sigma);
  const Vec2 tensile = eig.eigenvalues().cwiseMax(0.0);
  Mat3 c = Mat3::Zero();
  if (!(tensile.maxCoeff() > 0.0)) return c;
  const Mat2 plus = eig.eigenvectors() * tensile.asDiagonal() * eig.eigenvectors().transpose();
  // Shape-function gradients: rows 0 and 1 of Dm⁻¹ for corners 1 and 2, minus their sum for 0.
  std::array<Vec2, 3> g;
  g[1] = rest.Dm_inv.row(0).transpose();
  g[2] = rest.Dm_inv.row(1).transpose();
  g[0] = -g[1] - g[2];
  const double scale = m.thickness * rest.area;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      c(a, b) = scale * g[static_cast<std::size_t>(a)].dot(plus * g[static_cast<std::size_t>(b)]);
  return c;
}

Eigen::Matrix<double, 9, 9> membrane_stress_stiffness(const MembraneKinematics& k,
                                                      const MembraneRest& rest,
                                                      const PlaneStress& m) {
  const Mat3 c = membrane_stress_coefficients(k, rest, m);
  Eigen::Matrix<double, 9, 9> Kg = Eigen::Matrix<double, 9, 9>::Zero();
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) Kg.block<3, 3>(3 * a, 3 * b) = c(a, b) * Mat3::Identity();
  return Kg;
}

Eigen::Matrix<double, 9, 9> membrane_stiffness(const Mat32& R, const RestStiffness& K) {
  Eigen::Matrix<double, 9, 9> Kh;
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      const Mat3 b = R * K.block<2, 2>(2 * i, 2 * j) * R.transpose();
      Kh.block<3, 3>(3 * i, 3 * j) = b;
      if (j != i) Kh.block<3, 3>(3 * j, 3 * i) = b.transpose();
    }
  return Kh;
}

}  // namespace lamina
