#include "lamina/physics/ccd.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "lamina/physics/closest_point_triangle.hpp"
#include "lamina/physics/edge_edge_distance.hpp"

namespace lamina {
namespace {

using Corners = std::array<Vec3, 4>;

Corners at(const Corners& x0, const Corners& x1, double t) {
  Corners x;
  for (int k = 0; k < 4; ++k) x[static_cast<std::size_t>(k)] = x0[k] + t * (x1[k] - x0[k]);
  return x;
}

/// Coefficients c[0] + c[1]t + c[2]t² + c[3]t³ of det[x1 − x0, x2 − x0, x3 − x0] along the
/// motion: zero when the four points are coplanar.
std::array<double, 4> coplanarity_cubic(const Corners& x0, const Corners& x1) {
  const Vec3 a0 = x0[1] - x0[0], b0 = x0[2] - x0[0], c0 = x0[3] - x0[0];
  const Vec3 a1 = (x1[1] - x1[0]) - a0, b1 = (x1[2] - x1[0]) - b0, c1 = (x1[3] - x1[0]) - c0;
  const Vec3 p0 = a0.cross(b0), p1 = a0.cross(b1) + a1.cross(b0), p2 = a1.cross(b1);
  return {p0.dot(c0), p1.dot(c0) + p0.dot(c1), p2.dot(c0) + p1.dot(c1), p2.dot(c1)};
}

double eval(const std::array<double, 4>& c, double t) {
  return ((c[3] * t + c[2]) * t + c[1]) * t + c[0];
}

/// The times in [0, 1] worth testing, ascending: both ends, the cubic's turning points and
/// every root between them (bisection on each monotone piece). A turning point is kept even
/// without a sign change, so a corner that only grazes the plane is tested too.
std::vector<double> candidate_times(const std::array<double, 4>& c) {
  std::vector<double> knots{0.0, 1.0};
  // Turning points: roots of 3c3 t² + 2c2 t + c1.
  const double qa = 3.0 * c[3], qb = 2.0 * c[2], qc = c[1];
  const double scale = std::abs(qa) + std::abs(qb) + std::abs(qc);
  if (scale > 0.0) {
    if (std::abs(qa) > 1e-12 * scale) {
      const double disc = qb * qb - 4.0 * qa * qc;
      if (disc >= 0.0) {
        const double r = std::sqrt(disc);
        // The form that does not cancel, and its partner from the product of the roots.
        const double q = -0.5 * (qb + std::copysign(r, qb));
        if (q != 0.0)
          knots.push_back(q / qa), knots.push_back(qc / q);
        else
          knots.push_back(0.0);
      }
    } else if (std::abs(qb) > 0.0) {
      knots.push_back(-qc / qb);
    }
  }
  knots.erase(
      std::remove_if(knots.begin(), knots.end(), [](double t) { return !(t >= 0.0 && t <= 1.0); }),
      knots.end());
  std::sort(knots.begin(), knots.end());
  std::vector<double> times = knots;
  for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
    double lo = knots[k], hi = knots[k + 1];
    double flo = eval(c, lo);
    const double fhi = eval(c, hi);
    if (!(flo * fhi < 0.0)) continue;
    for (int it = 0; it < 60 && hi - lo > 1e-13; ++it) {
      const double mid = 0.5 * (lo + hi), fm = eval(c, mid);
      if ((fm < 0.0) == (flo < 0.0)) {
        lo = mid;
        flo = fm;
      } else {
        hi = mid;
      }
    }
    times.push_back(0.5 * (lo + hi));
  }
  std::sort(times.begin(), times.end());
  return times;
}

/// The unit normal n with r0·n ≥ 0 for the start's relative position r0, from the
/// preferred direction `dir` at the impact (the plane's normal) or, where that is
/// degenerate, the direction between the primitives at the impact or at the start.
Vec3 oriented_normal(const Vec3& dir, const Vec3& r_hit, const Vec3& r0) {
  Vec3 n = dir;
  if (!(n.squaredNorm() > 0.0)) n = r_hit;
  if (!(n.squaredNorm() > 0.0)) n = r0;
  if (!(n.squaredNorm() > 0.0)) n = Vec3::UnitZ();
  n.normalize();
  return r0.dot(n) < 0.0 ? Vec3(-n) : n;
}

}  // namespace

bool vertex_face_impact(const Corners& x0, const Corners& x1, double tolerance, Impact* impact) {
  const double tol2 = tolerance * tolerance;
  for (double t : candidate_times(coplanarity_cubic(x0, x1))) {
    const Corners x = at(x0, x1, t);
    const Vec3 q = closest_point_triangle(x[0], x[1], x[2], x[3], nullptr);
    if ((x[0] - q).squaredNorm() > tol2) continue;
    // Barycentric coordinates of q, by areas in the triangle's plane.
    const Vec3 e1 = x[2] - x[1], e2 = x[3] - x[1], nrm = e1.cross(e2);
    const double area2 = nrm.squaredNorm();
    Vec3 bary(1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0);
    if (area2 > 0.0) {
      const double bb = (q - x[1]).cross(e2).dot(nrm) / area2;
      const double bc = e1.cross(q - x[1]).dot(nrm) / area2;
      bary = Vec3(1.0 - bb - bc, bb, bc);
    }
    impact->t = t;
    impact->weights = {1.0, -bary[0], -bary[1], -bary[2]};
    const Vec3 r0 = x0[0] - (bary[0] * x0[1] + bary[1] * x0[2] + bary[2] * x0[3]);
    impact->normal = oriented_normal(nrm, x[0] - q, r0);
    return true;
  }
  return false;
}

bool edge_edge_impact(const Corners& x0, const Corners& x1, double tolerance, Impact* impact) {
  const double tol2 = tolerance * tolerance;
  for (double t : candidate_times(coplanarity_cubic(x0, x1))) {
    const Corners x = at(x0, x1, t);
    double s = 0.0, u = 0.0;
    if (edge_edge_distance_squared(x[0], x[1], x[2], x[3], &s, &u) > tol2) continue;
    impact->t = t;
    impact->weights = {1.0 - s, s, -(1.0 - u), -u};
    const Vec3 da = x[1] - x[0], db = x[3] - x[2];
    Vec3 dir = da.cross(db);
    // Nearly parallel edges have no plane of their own.
    if (dir.squaredNorm() <= 1e-12 * da.squaredNorm() * db.squaredNorm()) dir = Vec3::Zero();
    const Vec3 r_hit = x[0] + s * da - (x[2] + u * db);
    const Vec3 r0 = (1.0 - s) * x0[0] + s * x0[1] - ((1.0 - u) * x0[2] + u * x0[3]);
    impact->normal = oriented_normal(dir, r_hit, r0);
    return true;
  }
  return false;
}

}  // namespace lamina
