#pragma once
// A structured triangle grid over [0, w]×[0, h] with no cuts, and a one-layer scene around
// it, for physics tests that must not depend on CGAL meshing.
#include "lamina/mesh/layer_topology.hpp"
#include "lamina/mesh/material_mesh.hpp"
#include "lamina/scene/scene.hpp"

namespace lamina::test {

/// nu×nv cells, each split along alternating diagonals (so no direction is preferred).
inline MaterialMesh grid_mesh(double w, double h, int nu, int nv) {
  MaterialMesh m;
  m.X.resize((nu + 1) * (nv + 1), 2);
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) m.X.row(j * (nu + 1) + i) = Vec2(w * i / nu, h * j / nv);
  m.F.resize(2 * nu * nv, 3);
  int f = 0;
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const int a = j * (nu + 1) + i, b = a + 1, c = a + nu + 1, d = c + 1;
      if ((i + j) % 2 == 0) {
        m.F.row(f++) << a, b, d;
        m.F.row(f++) << a, d, c;
      } else {
        m.F.row(f++) << a, b, c;
        m.F.row(f++) << b, d, c;
      }
    }
  for (int i = 0; i < m.num_vertices(); ++i) m.vertex_id.push_back(i);
  return m;
}

/// The topology of an uncut layer: one node per vertex.
inline LayerTopology uncut_topology(const MaterialMesh& m) {
  LayerTopology t;
  t.corner_node = m.F;
  for (int i = 0; i < m.num_vertices(); ++i) t.node_vertex.push_back(i);
  return t;
}

/// A one-layer scene of Table-1 paper with the given material overrides.
inline Scene paper_scene(double E = 1.75e6, double nu = 0.18, double d = 0.25e-3) {
  Scene s;
  Material m;
  m.name = "paper";
  m.youngs_modulus = E;
  m.poisson_ratio = nu;
  m.thickness = d;
  s.materials["paper"] = m;
  s.sheet.layers.push_back(Layer{"paper", Vec3(0.9, 0.9, 0.85), {}});
  return s;
}

}  // namespace lamina::test
