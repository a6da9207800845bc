#pragma once
/// Handles (DESIGN §6.2): each grips the nodes in its material region, on its layers, and
/// moves them rigidly along its keyframes. A handle is resolved against the sheet's nodes
/// after every topology change: a node that continues a node of the sheet before keeps that
/// node's grip and rest position; only the others are looked up in the regions.
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/mesh/material_mesh.hpp"
#include "lamina/physics/sheet_model.hpp"
#include "lamina/scene/scene.hpp"

namespace lamina {

/// A handle resolved against the current nodes.
struct HandleState {
  std::vector<int> nodes;  ///< global node indices it holds
  Points3 rest;            ///< |nodes|×3 world positions at t = 0
  Vec3 pivot = Vec3::Zero();
};

/// Every handle of a scene resolved, and which nodes they hold.
struct HeldNodes {
  std::vector<HandleState> handles;  ///< one per handle of the scene
  std::vector<char> pinned;          ///< |N|: 1 where a handle holds the node
  std::vector<int> node_handle;      ///< |N|: the handle holding the node, −1 if none
};

/// Node `node`'s world position at t = 0: its material point placed by the scene, layer L
/// L·Δ below the top one along the sheet normal.
Vec3 rest_position(const Scene& scene, const MaterialMesh& mesh, const SheetModel& model, int node);

/// Resolves the scene's handles on the nodes of `model`, replacing `held`. A node is held by
/// the first handle whose region holds its material point and whose layers include its layer.
/// After a local change, `old_global` gives per node the node of the sheet before it
/// continues (−1 for a new one): such a node keeps the handle and rest position `held` gave
/// that node, and only the others are looked up.
void resolve_handles(const Scene& scene, const MaterialMesh& mesh, const SheetModel& model,
                     const std::vector<int>* old_global, HeldNodes& held);

/// |N|×3: where the handles put the nodes they hold at time t (zero rows elsewhere).
Points3 handle_targets(const Scene& scene, const std::vector<HandleState>& handles, int num_nodes,
                       double t);

/// Adds one substep's share of each handle's force on the sheet to `forces` (one per handle):
/// the solve's reaction at its nodes (|N|×3, N) and what strain limiting pushed into them
/// (`limiter_impulse`, |N|×3, N·s), averaged over the frame's `substeps`. `limiter_taken`
/// gets, per handle, the impulse the limiter gave the sheet through it.
void add_handle_forces(const std::vector<HandleState>& handles, const Points3& reaction,
                       const Points3& limiter_impulse, double dt, int substeps,
                       std::vector<Vec3>& limiter_taken, std::vector<Vec3>& forces);

}  // namespace lamina
