#pragma once
/// Domains and measurements shared by the triangulation tests.
#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <vector>

#include "lamina/geometry/triangulation.hpp"
#include "lamina/mesh/layer_topology.hpp"

namespace lamina::test {

/// Two extractions' arrays, compared whole: rows, faces, ids and constrained edges.
inline void expect_same_mesh(const MaterialMesh& got, const MaterialMesh& want) {
  ASSERT_EQ(got.X.rows(), want.X.rows());
  ASSERT_EQ(got.F.rows(), want.F.rows());
  EXPECT_TRUE(got.X == want.X);
  EXPECT_TRUE(got.F == want.F);
  EXPECT_EQ(got.vertex_id, want.vertex_id);
  ASSERT_EQ(got.edges.size(), want.edges.size());
  for (std::size_t e = 0; e < got.edges.size(); ++e) {
    EXPECT_EQ(got.edges[e].va, want.edges[e].va) << "edge " << e;
    EXPECT_EQ(got.edges[e].vb, want.edges[e].vb) << "edge " << e;
    EXPECT_EQ(got.edges[e].layer_mask, want.edges[e].layer_mask) << "edge " << e;
    EXPECT_EQ(got.edges[e].kind, want.edges[e].kind) << "edge " << e;
  }
}

/// The unit square [0,1]², counter-clockwise.
inline Domain unit_square() {
  Domain d;
  d.outline = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  return d;
}

/// An L of area 3 ([0,2]² minus [1,2]²) with a square hole of area 0.25: area 2.75.
inline Domain l_shape_with_hole() {
  Domain d;
  d.outline = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  d.holes = {{{0.25, 0.25}, {0.25, 0.75}, {0.75, 0.75}, {0.75, 0.25}}};
  return d;
}

/// Number of nodes of each material vertex in a layer.
inline std::vector<int> nodes_per_vertex(const MaterialMesh& mesh, const LayerTopology& topo) {
  std::vector<int> count(static_cast<std::size_t>(mesh.num_vertices()), 0);
  for (int v : topo.node_vertex) ++count[v];
  return count;
}

/// Vertices on constrained edges of the given kind (each listed once, ascending).
inline std::vector<int> vertices_on(const MaterialMesh& mesh, EdgeKind kind) {
  std::vector<char> on(static_cast<std::size_t>(mesh.num_vertices()), 0);
  for (const ConstrainedEdge& e : mesh.edges)
    if (e.kind == kind) on[e.va] = on[e.vb] = 1;
  std::vector<int> v;
  for (int i = 0; i < mesh.num_vertices(); ++i)
    if (on[i]) v.push_back(i);
  return v;
}

/// The row of the vertex at p (within tol), or -1.
inline int vertex_at(const MaterialMesh& mesh, const Vec2& p, double tol = 1e-12) {
  for (int i = 0; i < mesh.num_vertices(); ++i)
    if ((mesh.X.row(i).transpose() - p).norm() <= tol) return i;
  return -1;
}

/// Whether q lies inside the closed polygon p (even–odd crossings of a ray towards +x).
inline bool inside(const std::vector<Vec2>& p, const Vec2& q) {
  bool in = false;
  for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++)
    if ((p[j].y() > q.y()) != (p[i].y() > q.y()) &&
        q.x() < p[j].x() + (q.y() - p[j].y()) * (p[i].x() - p[j].x()) / (p[i].y() - p[j].y()))
      in = !in;
  return in;
}

/// Total length of the constrained edges of a kind.
inline double length_of(const MaterialMesh& mesh, EdgeKind kind) {
  double s = 0.0;
  for (const ConstrainedEdge& e : mesh.edges)
    if (e.kind == kind) s += (mesh.X.row(e.va) - mesh.X.row(e.vb)).norm();
  return s;
}

}  // namespace lamina::test
