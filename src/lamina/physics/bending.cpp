#include "lamina/physics/bending.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace lamina {
namespace {

/// Cotangent of the angle at `a` in the triangle (a, b, c), clamped to ±1/tan(1°).
double cot_at(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Vec2 u = b - a, v = c - a;
  const double cross = std::abs(u.x() * v.y() - u.y() * v.x());
  constexpr double kMaxCot = 57.28996163075943;  // cot(1°)
  return std::clamp(u.dot(v) / std::max(cross, 1e-300), -kMaxCot, kMaxCot);
}

double tri_area(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Vec2 u = b - a, v = c - a;
  return 0.5 * std::abs(u.x() * v.y() - u.y() * v.x());
}

}  // namespace

HingeFactors hinge_factors(const Vec2& X0, const Vec2& X1, const Vec2& X2, const Vec2& X3) {
  // Angles: c01 at x0 in (x0,x1,x2), c02 at x0 in (x0,x1,x3), c03 at x1 in (x0,x1,x2),
  // c04 at x1 in (x0,x1,x3).
  const double c01 = cot_at(X0, X1, X2), c02 = cot_at(X0, X1, X3);
  const double c03 = cot_at(X1, X0, X2), c04 = cot_at(X1, X0, X3);
  HingeFactors q;
  q.k = Eigen::Vector4d(c03 + c04, c01 + c02, -c01 - c03, -c02 - c04);
  const double area = tri_area(X0, X1, X2) + tri_area(X0, X1, X3);
  q.w = (3.0 / std::max(area, 1e-300)) * q.k;
  return q;
}

Eigen::Matrix4d hinge_matrix(const Vec2& X0, const Vec2& X1, const Vec2& X2, const Vec2& X3) {
  const HingeFactors q = hinge_factors(X0, X1, X2, X3);
  return q.w * q.k.transpose();
}

double plate_rigidity(double E, double nu, double d) {
  return E * d * d * d / (12.0 * (1.0 - nu * nu));
}

double bending_stiffness_auto(double E, double nu, double d) {
  return plate_rigidity(E, nu, d) / 3.2;
}

double hinge_energy(const Hinge& h, const Points3& x) {
  double e = 0.0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) e += h.Q(i, j) * x.row(h.nodes[i]).dot(x.row(h.nodes[j]));
  return 0.5 * h.stiffness * e;
}

void add_hinge_force(const Hinge& h, const Points3& x, Points3& f) {
  for (int i = 0; i < 4; ++i) {
    Eigen::RowVector3d s = Eigen::RowVector3d::Zero();
    for (int j = 0; j < 4; ++j) s += h.Q(i, j) * x.row(h.nodes[j]);
    f.row(h.nodes[i]) -= h.stiffness * s;
  }
}

double hinge_fold_angle(const Hinge& h, const Points3& x) {
  const Vec3 x0 = x.row(h.nodes[0]), x1 = x.row(h.nodes[1]);
  const Vec3 x2 = x.row(h.nodes[2]), x3 = x.row(h.nodes[3]);
  const Vec3 e = x1 - x0;
  const Vec3 n0 = e.cross(x2 - x0), n1 = (x3 - x0).cross(e);
  const double s = n0.cross(n1).dot(e.normalized());
  return std::atan2(std::abs(s), n0.dot(n1));
}

}  // namespace lamina
