#pragma once
/// Edge adjacency of a triangle array: the building block for wedges, invariant checks and
/// any per-edge loop (bending stencils), without assuming the mesh is manifold.
#include <cstdint>
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/mesh/material_mesh.hpp"

namespace lamina {

/// One face side of an undirected edge: face `face` runs from corner `corner` to corner
/// (corner+1)%3 along it; lo < hi are the edge's vertices.
struct EdgeSide {
  int lo = -1;
  int hi = -1;
  int face = -1;
  int corner = -1;
};

/// The 3|F| face sides of F sorted by (lo, hi, face, corner), so the sides of one edge are
/// consecutive. Faces with an index out of range or a repeated vertex are skipped.
std::vector<EdgeSide> sorted_edge_sides(const Triangles& F, int num_vertices);

/// Fast lookup of constrained edges by their endpoints (in either order).
class ConstrainedEdgeLookup {
 public:
  explicit ConstrainedEdgeLookup(const std::vector<ConstrainedEdge>& edges);
  /// Index into `edges` of the constrained edge u–v, or -1.
  int find(int u, int v) const;

 private:
  struct Key {
    std::uint64_t key;
    int index;
  };
  std::vector<Key> keys_;  ///< sorted by key
};

/// True when the edge is cut in `layer`: a cut or notch with bit `layer` of its mask set.
inline bool is_cut_in_layer(const ConstrainedEdge& e, int layer) {
  return (e.kind == EdgeKind::Cut || e.kind == EdgeKind::PreCut) && layer >= 0 && layer < 32 &&
         ((e.layer_mask >> layer) & 1u) != 0;
}

}  // namespace lamina
