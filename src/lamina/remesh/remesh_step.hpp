#pragma once
/// RE_MESH (Algorithm 1, paper §7, docs/remeshing.md), and the first mesh it starts from.
/// At the start of a frame the sizing field of the crack tips and of the nodes nearing their
/// threshold (sizing.hpp) asks for smaller triangles where cracks may start or grow; with
/// mesh.coarsen, refinement the field no longer asks for is removed (coarsen.hpp). The step
/// turns the sheet and the mesh options into a Coarsen and a Remesh op, applies them and
/// carries the sheet's state over. Frames with nothing to change cost one evaluation of the
/// fracture tests and one pass over the vertices.
#include <optional>

#include "lamina/fracture/sheet.hpp"
#include "lamina/geometry/sizing_field.hpp"
#include "lamina/geometry/topology_op.hpp"
#include "lamina/scene/scene.hpp"

namespace lamina {

/// Sizing field of the first mesh: min_edge at notch ends and in the refine regions, growing
/// by `gradation` per metre of distance up to max_edge (adaptive), or min_edge everywhere
/// (not adaptive).
SizingSpec initial_sizing(const Scene& scene);

/// The Refine op that meshes the scene's sheet (the first entry of every change log).
TopologyOp first_mesh_op(const Scene& scene);

/// What one RE_MESH step would change: a Coarsen op (when mesh.coarsen is on and a vertex is
/// a candidate) and a Remesh op (when a face is larger than the field asks).
struct RemeshPlan {
  std::optional<TopologyOp> coarsen;
  std::optional<TopologyOp> refine;
};

/// The plan for `sheet` in its current state. Vertices held by a handle are never coarsened,
/// and the scene's refine regions stay at min_edge.
RemeshPlan plan_remesh(const SheetData& sheet, const Scene& scene);

struct RemeshReport {
  bool changed = false;  ///< the triangulation changed and the sheet was carried over
  int refined = 0;       ///< vertices added
  int coarsened = 0;     ///< vertices removed
};

/// One RE_MESH step: plan_remesh's ops applied to the sheet (a Coarsen op is logged even when
/// it removed nothing), then the state carried over if anything changed.
RemeshReport remesh(SheetData& sheet, const Scene& scene);

}  // namespace lamina
