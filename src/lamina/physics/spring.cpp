#include "lamina/physics/spring.hpp"

namespace lamina {

Vec3 spring_force(const Vec3& xa, const Vec3& xb, double L, double k) {
  const Vec3 d = xa - xb;
  const double len = d.norm();
  if (len < 1e-300) return Vec3::Zero();
  return -k * (len - L) * (d / len);
}

Mat3 spring_stiffness(const Vec3& xa, const Vec3& xb, double L, double k) {
  const Vec3 d = xa - xb;
  const double len = d.norm();
  if (len < 1e-300) return k * Mat3::Identity();
  const Vec3 n = d / len;
  const Mat3 nn = n * n.transpose();
  if (len <= L) return k * nn;
  return k * (nn + (1.0 - L / len) * (Mat3::Identity() - nn));
}

double spring_energy(const Vec3& xa, const Vec3& xb, double L, double k) {
  const double s = (xa - xb).norm() - L;
  return 0.5 * k * s * s;
}

}  // namespace lamina
