#include "lamina/physics/edge_edge_distance.hpp"

#include <algorithm>

namespace lamina {

double edge_edge_distance_squared(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1,
                                  double* s_out, double* u_out) {
  const Vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  // Below this squared length a segment is its first point.
  const double tiny = 1e-30;
  double s = 0.0, u = 0.0;
  if (a <= tiny && e <= tiny) {
    s = u = 0.0;
  } else if (a <= tiny) {
    u = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= tiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      // The lines' closest point on the first segment, clamped; then the second's for it,
      // and the first's again if that one had to be clamped.
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-14 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      u = (b * s + f) / e;
      if (u < 0.0) {
        u = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (u > 1.0) {
        u = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  *s_out = s;
  *u_out = u;
  return (p0 + s * d1 - (q0 + u * d2)).squaredNorm();
}

}  // namespace lamina
