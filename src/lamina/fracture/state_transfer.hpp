#pragma once
/// State transfer across a topology change (DESIGN §4): a cut or a refinement changes the
/// material mesh, the wedges and so the nodes; this carries every node's position and velocity
/// and every spring's state from the sheet before the change to the sheet after it.
/// - A node whose material vertex existed keeps the state of the old node on its side of the
///   cuts, bit for bit; the two halves of a split node both get the old node's state.
/// - A node at a new vertex gets x and v interpolated barycentrically on the old face that
///   held the vertex, on the node's side of every cut, from that face's nodes in its layer.
/// - A spring keeps the state of the old spring on its side; a spring at a new vertex starts
///   alive only if the springs at all three corners of its old face are alive.
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/mesh/layer_topology.hpp"
#include "lamina/mesh/material_mesh.hpp"
#include "lamina/mesh/mesh_change.hpp"
#include "lamina/mesh/vertex_fans.hpp"
#include "lamina/physics/sheet_model.hpp"

namespace lamina {

/// The sheet on one side of a topology change.
struct SheetView {
  const MaterialMesh& mesh;
  const std::vector<LayerTopology>& layers;
  const SheetModel& model;
  const Points3& x;  ///< |N|×3
  const Points3& v;  ///< |N|×3
};

struct TransferredState {
  Points3 x, v;                    ///< |N_new|×3
  std::vector<char> spring_alive;  ///< one per spring of the new model
  std::vector<int> source_node;    ///< |N_new| old node copied, −1 where interpolated
};

/// The state of `model` (built on `mesh` and `layers`) carried over from `before`. The two
/// meshes must cover the same material domain and share stable ids for shared vertices.
TransferredState transfer_state(const SheetView& before, const MaterialMesh& mesh,
                                const std::vector<LayerTopology>& layers, const SheetModel& model);

/// What a local update knows of a change: the faces that stayed and the vertices touched
/// (mesh_change), the nodes that continue (update_layer_topology, per layer), the springs that
/// continue (update_sheet_model), and the fans of the mesh before and after.
struct ChangeMap {
  const MeshChange& change;
  const std::vector<std::vector<int>>& kept;
  const std::vector<int>& spring_source;
  const VertexFans& old_fans;
  const VertexFans& fans;
};

/// transfer_state after a local change: nodes and springs that continue are copied, and only
/// the nodes at touched vertices are looked up, near the change. Gives the same state as the
/// transfer above.
TransferredState transfer_state(const SheetView& before, const MaterialMesh& mesh,
                                const std::vector<LayerTopology>& layers, const SheetModel& model,
                                const ChangeMap& map);

}  // namespace lamina
