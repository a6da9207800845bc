#pragma once
/// Per-layer topology (DESIGN §4). A node is a wedge: the fan of faces around a material
/// vertex, split wherever an edge through that vertex is cut in this layer. Replacing the
/// corners of F by nodes gives the layer's world mesh, so a cut needs no mesh surgery.
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/mesh/material_mesh.hpp"

namespace lamina {

struct LayerTopology {
  Triangles corner_node;         ///< |F|×3 node of each face corner in this layer
  std::vector<int> node_vertex;  ///< |N| material vertex of each node
  int num_nodes() const { return static_cast<int>(node_vertex.size()); }
};

/// Builds the wedges of `layer`: two corners at one vertex share a node when their faces are
/// joined, around that vertex, by edges that are not cut in this layer. Nodes are numbered
/// in order of (vertex, smallest face index in the wedge), so the numbering is canonical.
LayerTopology build_layer_topology(const MaterialMesh& mesh, int layer);

/// Number of connected pieces of the layer's world mesh (faces joined through shared nodes).
int count_fragments(const MaterialMesh& mesh, const LayerTopology& topo);

}  // namespace lamina
