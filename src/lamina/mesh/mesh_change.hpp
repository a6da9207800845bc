#pragma once
/// How one material mesh became the next (a cut, a refinement), face by face: which faces
/// stayed, and which vertices the change reached. The sheet's structures (wedges, model,
/// fracture fields, state transfer) use it to redo only what changed and copy the rest, with
/// the same result as building them again from scratch.
#include <optional>
#include <vector>

#include "lamina/mesh/material_mesh.hpp"

namespace lamina {

struct MeshChange {
  int old_vertices = 0;       ///< rows below this are the old mesh's rows; the rest are new
  std::vector<int> old_face;  ///< |F| the same face (same rows) in the old mesh, or −1
  std::vector<int> new_face;  ///< |F_old| where an old face is now, or −1 where it is gone
  /// |V| the vertex is new, or has a face that is new or gone, or a constrained edge whose
  /// mark or kind changed (or that appeared or went). Everything at an untouched vertex is
  /// as it was: its fan of faces, their corners, the constraints through it.
  std::vector<char> touched;
  int num_touched = 0;
};

/// The change from `before` to `after`. Both meshes must be as Triangulation::extract gives
/// them (faces and constrained edges sorted). Empty when the old vertices are not the first
/// rows of the new mesh with the same ids and coordinates (a vertex was removed): a change
/// like that is not local, and the caller builds everything again.
std::optional<MeshChange> mesh_change(const MaterialMesh& before, const MaterialMesh& after);

}  // namespace lamina
