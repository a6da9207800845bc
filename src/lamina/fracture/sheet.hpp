#pragma once
/// The sheet as data (docs/architecture.md): everything that changes when the sheet's
/// topology does, held together so that one function carries it all across a change. The
/// material triangulation and its change log, the material mesh extracted from it, each
/// layer's topology, the vertex fans, the sheet model and its state, the handles' hold on the
/// nodes and each layer's fracture fields. The cut loop (cut_loop.hpp), RE_MESH
/// (remesh/remesh_step.hpp) and a checkpoint's replay change its topology only through
/// apply_topology_op (or try_coarsen, whose op the caller logs) followed by carry_state_over,
/// which change_topology combines; the dynamics change only its state.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "lamina/fracture/fracture_criterion.hpp"
#include "lamina/fracture/texture_field.hpp"
#include "lamina/geometry/topology_op.hpp"
#include "lamina/geometry/triangulation.hpp"
#include "lamina/mesh/crack_arrivals.hpp"
#include "lamina/mesh/layer_topology.hpp"
#include "lamina/mesh/material_mesh.hpp"
#include "lamina/mesh/vertex_fans.hpp"
#include "lamina/physics/handles.hpp"
#include "lamina/physics/integrator.hpp"
#include "lamina/physics/sheet_model.hpp"
#include "lamina/scene/scene.hpp"

namespace lamina {

struct SheetData {
  /// Meshes the scene's sheet by replaying `ops` on its domain (the first mesh's Refine op,
  /// or a checkpoint's whole log), builds every layer and places it at rest, and resolves
  /// the handles. `textures` has one entry per layer.
  SheetData(const Scene& scene, std::vector<LayerTextures> textures,
            const std::vector<TopologyOp>& ops);

  Triangulation triangulation;  ///< material space, shared by every layer
  std::vector<TopologyOp> log;  ///< every change, in order, for checkpoints
  MaterialMesh mesh;            ///< triangulation's arrays
  std::vector<LayerTopology> layers;
  std::unique_ptr<VertexFans> fans;  ///< of mesh
  SheetModel model;
  SheetState state;
  HeldNodes held;
  std::vector<LayerTextures> textures;               ///< per layer
  std::vector<LayerFractureFields> fracture_fields;  ///< per layer, for mesh
  std::vector<std::array<int, 3>> element_corners;   ///< model's element nodes, for contact
  /// Per layer and node, the node it continues from before the last change (−1 at a touched
  /// vertex); empty when that change built the sheet again.
  std::vector<std::vector<int>> kept;
  SheetModel spare_model;  ///< the model before the last change: storage for the next one
  /// When the cracks' fronts reached their vertices (the cut loop's crack speed limit).
  CrackArrivals crack_arrivals;
};

/// The Domain of the scene's sheet.
Domain sheet_domain(const Scene& scene);

/// Applies one topology change to the triangulation and logs it, leaving the rest of the
/// sheet as it was (carry_state_over follows). Returns a cut's vertex ids (stable) or a
/// coarsening's removed ones.
std::vector<std::int64_t> apply_topology_op(SheetData& sheet, const TopologyOp& op);

/// A Coarsen op on the triangulation, not logged: the caller logs it (even when it removed
/// nothing, since the attempt reorders the triangulation's faces).
CoarsenResult try_coarsen(SheetData& sheet, const TopologyOp& op);

/// Rebuilds the sheet from its triangulation after a change and carries the state over
/// (fracture/state_transfer): positions, velocities, springs and handles. A change that kept
/// every vertex is carried over locally, with the same result as building it all again.
void carry_state_over(SheetData& sheet, const Scene& scene);

/// apply_topology_op for each of `ops`, then carry_state_over. Returns the vertex ids of the
/// cuts among them.
std::vector<std::int64_t> change_topology(SheetData& sheet, const Scene& scene,
                                          const std::vector<TopologyOp>& ops);

}  // namespace lamina
