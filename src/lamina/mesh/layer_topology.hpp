#pragma once
/// Per-layer topology (DESIGN §4). A node is a wedge: the fan of faces around a material
/// vertex, split wherever an edge through that vertex is cut in this layer. Replacing the
/// corners of F by nodes gives the layer's world mesh, so a cut needs no mesh surgery.
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/mesh/material_mesh.hpp"
#include "lamina/mesh/mesh_change.hpp"
#include "lamina/mesh/vertex_fans.hpp"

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

/// The wedges of `layer` after `change`, from `before` (the wedges of the old mesh): found
/// again only at the touched vertices, copied and renumbered everywhere else, so the result
/// equals build_layer_topology(mesh, layer) at a cost of O(|F|) copies. `fans` is of `mesh`.
/// `kept` gets one entry per node: the node of `before` it continues, or −1 at a touched
/// vertex.
LayerTopology update_layer_topology(const LayerTopology& before, const MaterialMesh& mesh,
                                    const MeshChange& change, const VertexFans& fans, int layer,
                                    std::vector<int>& kept);

/// Number of connected pieces of the layer's world mesh (faces joined through shared nodes).
int count_fragments(const MaterialMesh& mesh, const LayerTopology& topo);

}  // namespace lamina
