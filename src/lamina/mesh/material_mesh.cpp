#include "lamina/mesh/material_mesh.hpp"

#include <algorithm>
#include <cmath>

namespace lamina {

double MaterialMesh::face_area(int f) const {
  const Vec2 a = X.row(F(f, 0)), b = X.row(F(f, 1)), c = X.row(F(f, 2));
  const Vec2 e1 = b - a, e2 = c - a;
  return 0.5 * (e1.x() * e2.y() - e1.y() * e2.x());
}

double MaterialMesh::total_area() const {
  double s = 0.0;
  for (int f = 0; f < num_faces(); ++f) s += face_area(f);
  return s;
}

double MaterialMesh::min_angle_deg() const {
  double worst = 180.0;
  for (int f = 0; f < num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const Vec2 p = X.row(F(f, k)), q = X.row(F(f, (k + 1) % 3)), r = X.row(F(f, (k + 2) % 3));
      const Vec2 u = q - p, w = r - p;
      const double c = u.dot(w) / std::max(1e-300, u.norm() * w.norm());
      worst = std::min(worst, std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI);
    }
  }
  return worst;
}

double MaterialMesh::max_edge_length() const {
  double longest = 0.0;
  for (int f = 0; f < num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      longest = std::max(longest, (X.row(F(f, k)) - X.row(F(f, (k + 1) % 3))).norm());
  return longest;
}

bool same_arrays(const MaterialMesh& a, const MaterialMesh& b) {
  // Eigen compares only matrices of equal size, so the sizes are compared first.
  return a.X.rows() == b.X.rows() && a.F.rows() == b.F.rows() && a.X == b.X && a.F == b.F &&
         a.vertex_id == b.vertex_id && a.edges.size() == b.edges.size();
}

int first_different_edge(const MaterialMesh& a, const MaterialMesh& b) {
  for (std::size_t k = 0; k < a.edges.size(); ++k) {
    const ConstrainedEdge &p = a.edges[k], &q = b.edges[k];
    if (p.va != q.va || p.vb != q.vb || p.layer_mask != q.layer_mask || p.kind != q.kind)
      return static_cast<int>(k);
  }
  return -1;
}

}  // namespace lamina
