#pragma once
/// A hand-built structured mesh for the mesh tests (no triangulation needed).
#include <cstdint>

#include "lamina/mesh/material_mesh.hpp"

namespace lamina::test {

/// The unit square as an n×n grid, each cell split along its rising diagonal into two CCW
/// triangles; vertex (i, j) at (i/n, j/n) is row j(n+1)+i, with stable id = row. The outline
/// edges are Boundary constraints.
inline MaterialMesh grid_mesh(int n) {
  MaterialMesh m;
  const int side = n + 1;
  auto at = [side](int i, int j) { return j * side + i; };
  m.X.resize(side * side, 2);
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i) {
      m.X(at(i, j), 0) = static_cast<double>(i) / n;
      m.X(at(i, j), 1) = static_cast<double>(j) / n;
      m.vertex_id.push_back(at(i, j));
    }
  m.F.resize(2 * n * n, 3);
  int f = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.F.row(f++) << at(i, j), at(i + 1, j), at(i + 1, j + 1);
      m.F.row(f++) << at(i, j), at(i + 1, j + 1), at(i, j + 1);
    }
  for (int k = 0; k < n; ++k) {
    m.edges.push_back({at(k, 0), at(k + 1, 0), 0, EdgeKind::Boundary});
    m.edges.push_back({at(k, n), at(k + 1, n), 0, EdgeKind::Boundary});
    m.edges.push_back({at(0, k), at(0, k + 1), 0, EdgeKind::Boundary});
    m.edges.push_back({at(n, k), at(n, k + 1), 0, EdgeKind::Boundary});
  }
  return m;
}

/// Marks the horizontal grid edges of row j from column 0 to column `length` as cut.
inline void add_slit(MaterialMesh& m, int n, int j, int length, std::uint32_t mask, EdgeKind kind) {
  const int side = n + 1;
  for (int i = 0; i < length; ++i) m.edges.push_back({j * side + i, j * side + i + 1, mask, kind});
}

}  // namespace lamina::test
