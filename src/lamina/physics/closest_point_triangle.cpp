#include "lamina/physics/closest_point_triangle.hpp"

#include <algorithm>
#include <limits>

namespace lamina {
namespace {

/// Closest point of segment [a, b] to p; a zero-length segment gives a.
Vec3 closest_point_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 <= 0.0) return a;
  const double s = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return a + s * ab;
}

}  // namespace

Vec3 closest_point_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                            TriangleFeature* feature) {
  TriangleFeature local;
  TriangleFeature& f = feature ? *feature : local;
  const Vec3 ab = b - a, ac = c - a;

  // Collinear corners: the face region is empty, so take the nearest of the three edges.
  const double n2 = ab.cross(ac).squaredNorm();
  if (!(n2 > 1e-28 * ab.squaredNorm() * ac.squaredNorm())) {
    const Vec3* corner[3] = {&a, &b, &c};
    Vec3 best = a;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) {
      const Vec3 q = closest_point_segment(p, *corner[k], *corner[(k + 1) % 3]);
      const double d2 = (p - q).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best = q;
        f = {TriangleFeature::Kind::Edge, k};
      }
    }
    return best;
  }

  // Vertex region of a.
  const Vec3 ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) {
    f = {TriangleFeature::Kind::Vertex, 0};
    return a;
  }
  // Vertex region of b.
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) {
    f = {TriangleFeature::Kind::Vertex, 1};
    return b;
  }
  // Edge region of ab.
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    f = {TriangleFeature::Kind::Edge, 0};
    return a + (d1 / (d1 - d3)) * ab;
  }
  // Vertex region of c.
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) {
    f = {TriangleFeature::Kind::Vertex, 2};
    return c;
  }
  // Edge region of ca.
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    f = {TriangleFeature::Kind::Edge, 2};
    return a + (d2 / (d2 - d6)) * ac;
  }
  // Edge region of bc.
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
    f = {TriangleFeature::Kind::Edge, 1};
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }
  // Inside the face: barycentric coordinates from the signed sub-areas.
  const double denom = 1.0 / (va + vb + vc);
  f = {TriangleFeature::Kind::Face, 0};
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace lamina
