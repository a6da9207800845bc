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

Vec3 adhesive_force(const Vec3& xa, const Vec3& xb, const Vec3& n, double L, double k) {
  if (n.isZero(0.0)) return spring_force(xa, xb, L, k);
  return -k * (xa - xb - L * n);
}

double adhesive_energy(const Vec3& xa, const Vec3& xb, const Vec3& n, double L, double k) {
  if (n.isZero(0.0)) return spring_energy(xa, xb, L, k);
  return 0.5 * k * (xa - xb - L * n).squaredNorm();
}

Mat3 adhesive_stiffness(const Vec3& xa, const Vec3& xb, const Vec3& n, double L, double k) {
  if (n.isZero(0.0)) return spring_stiffness(xa, xb, L, k);
  return k * Mat3::Identity();
}

void break_stretched_springs(std::vector<Spring>& springs, const Points3& x, double break_ratio) {
  for (Spring& s : springs) {
    if (s.alive && (x.row(s.a) - x.row(s.b)).norm() > break_ratio * s.rest_length) s.alive = false;
  }
}

}  // namespace lamina
