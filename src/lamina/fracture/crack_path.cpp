#include "lamina/fracture/crack_path.hpp"

#include <algorithm>
#include <cmath>

#include "lamina/mesh/mesh_edges.hpp"

namespace lamina {
namespace {

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// Angle between two unit vectors, in [0, π].
double angle_between(const Vec2& a, const Vec2& b) {
  return std::atan2(std::abs(cross(a, b)), a.dot(b));
}

/// The ray from corner k of face f along d: whether d lies inside the corner's angle and, if
/// so, where it meets the opposite side.
bool ray_in_corner(const MaterialMesh& mesh, int f, int k, const Vec2& d, CrackRay& ray) {
  const Vec2 p = mesh.X.row(mesh.F(f, k));
  const Vec2 e1 = Vec2(mesh.X.row(mesh.F(f, (k + 1) % 3))) - p;
  const Vec2 e2 = Vec2(mesh.X.row(mesh.F(f, (k + 2) % 3))) - p;
  // Inside the counter-clockwise corner from e1 to e2 (the sides themselves included, with a
  // tolerance relative to their lengths).
  const double tol = 1e-12;
  if (cross(e1, d) < -tol * e1.norm() || cross(d, e2) < -tol * e2.norm()) return false;
  const Vec2 side = e2 - e1;
  const double denom = cross(d, side);
  if (!(denom > 0.0)) return false;
  const double t = cross(e1, side) / denom;
  if (!(t > 0.0)) return false;
  ray.in_wedge = true;
  ray.reach = t;
  ray.end = p + t * d;
  return true;
}

}  // namespace

double CrackPath::length() const {
  double l = 0.0;
  for (const CrackRay& r : ray) l += r.used ? r.reach : 0.0;
  return l;
}

CrackPath crack_path(const MaterialMesh& mesh, const LayerTopology& topo, const VertexFans& fans,
                     int layer, int node, const Vec2& direction) {
  const int v = topo.node_vertex[static_cast<std::size_t>(node)];
  CrackPath path;
  path.origin = mesh.X.row(v);
  path.direction = direction.normalized();
  const std::vector<Vec2>& constraints = fans.constraints(layer, v);
  for (int side = 0; side < 2; ++side) {
    const Vec2 d = side == 0 ? path.direction : Vec2(-path.direction);
    CrackRay& ray = path.ray[static_cast<std::size_t>(side)];
    // The first face of the wedge (in face order) whose corner at v contains the ray.
    for (const int* f = fans.faces_begin(v); f != fans.faces_end(v) && !ray.in_wedge; ++f)
      for (int k = 0; k < 3; ++k)
        if (mesh.F(*f, k) == v && topo.corner_node(*f, k) == node) {
          ray_in_corner(mesh, *f, k, d, ray);
          break;
        }
    for (const Vec2& c : constraints)
      ray.constraint_angle = std::min(ray.constraint_angle, angle_between(d, c));
  }
  // Both halves from a free interior vertex; from a constrained one, the half that keeps
  // farther from the constraints.
  CrackRay &plus = path.ray[0], &minus = path.ray[1];
  if (constraints.empty()) {
    plus.used = plus.in_wedge;
    minus.used = minus.in_wedge;
  } else if (plus.in_wedge &&
             (!minus.in_wedge || plus.constraint_angle >= minus.constraint_angle)) {
    plus.used = true;
  } else if (minus.in_wedge) {
    minus.used = true;
  }
  return path;
}

}  // namespace lamina
