#pragma once
/// Coarsening, the half of RE_MESH the paper leaves out (docs/remeshing.md): where the sizing
/// field allows larger triangles again, behind a crack tip that has moved on or around a node
/// that relaxed, Steiner vertices are removed and the hole re-refined to quality. Free
/// functions over the mesh, its layers and the node positions; the triangulation does the
/// removal (Triangulation::remove_vertices).
#include <cstdint>
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/fracture/crack_path.hpp"
#include "lamina/geometry/sizing_field.hpp"
#include "lamina/mesh/layer_topology.hpp"
#include "lamina/mesh/material_mesh.hpp"

namespace lamina {

struct CoarsenOptions {
  /// A vertex may go when its longest edge is shorter than this fraction of h at the vertex.
  /// The hole it leaves is spanned by edges of its ring, at most twice as long, so with a
  /// fraction below 1/2 the refinement that follows has nothing to split for size there.
  double below = 0.6;
  /// A vertex may go when, in every layer, its node lies closer than this fraction of its
  /// longest material edge to the affine map its ring of nodes spans: the sheet is flat and
  /// evenly stretched there, so the coarser faces lose no shape.
  double flatness = 0.01;
};

/// For every material vertex, the largest distance over the layers between its node and the
/// least-squares affine map (material → world) of the nodes around it; +∞ where the vertex
/// has more than one node in a layer or too few neighbours to span a plane. `x` holds every
/// layer's nodes, layer after layer, as SheetModel numbers them.
std::vector<double> affine_deviation(const MaterialMesh& mesh, const VertexFans& fans,
                                     const std::vector<LayerTopology>& layers, const Points3& x);

/// The vertices coarsening may remove, as stable ids in the order to try them
/// (Triangulation::coarsen): each is a Steiner vertex that lies on no constraint and has no
/// neighbour on one, is not marked in `keep` (a vertex held by a handle), is finer than
/// `options.below`·h and flat to `options.flatness`. The finest relative to h come first,
/// ties by id. The triangulation skips the neighbours of a vertex it removes, so the rest of a
/// fine region goes in later frames.
std::vector<std::int64_t> coarsening_vertices(const MaterialMesh& mesh, const VertexFans& fans,
                                              const SizingSpec& h, const std::vector<char>& keep,
                                              const std::vector<double>& deviation,
                                              const CoarsenOptions& options);

}  // namespace lamina
