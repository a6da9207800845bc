#include "lamina/physics/segment_triangle.hpp"

#include <cmath>

namespace lamina {

bool segment_triangle_intersect(const Vec3& a, const Vec3& b, const Vec3& p0, const Vec3& p1,
                                const Vec3& p2, double* t) {
  constexpr double kBaryTolerance = 1e-12;
  const Vec3 d = b - a;
  const Vec3 e1 = p1 - p0, e2 = p2 - p0;
  const Vec3 h = d.cross(e2);
  const double det = e1.dot(h);
  // det = d · (e2 × e1): near zero when the segment runs parallel to the plane.
  if (!(std::abs(det) > 1e-14 * d.norm() * e1.cross(e2).norm())) return false;
  const double inv = 1.0 / det;
  const Vec3 s = a - p0;
  const double u = inv * s.dot(h);
  if (u < -kBaryTolerance || u > 1.0 + kBaryTolerance) return false;
  const Vec3 q = s.cross(e1);
  const double v = inv * d.dot(q);
  if (v < -kBaryTolerance || u + v > 1.0 + kBaryTolerance) return false;
  const double param = inv * e2.dot(q);
  if (param < 0.0 || param > 1.0) return false;
  *t = param;
  return true;
}

}  // namespace lamina
