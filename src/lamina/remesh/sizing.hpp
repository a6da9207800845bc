#pragma once
/// Where the mesh must be fine for the cracks to come (paper §7, DESIGN §5.4): the sizing field
/// of RE_MESH. It is min_edge at crack tips, at nodes whose separation ratio is at least
/// `refine_fraction`, and along a short segment ahead of each in the direction its crack
/// would run; it grows at `gradation` with distance from those seeds and is capped at
/// max_edge. Free functions over the mesh and the fracture tests of its nodes.
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/fracture/fracture_criterion.hpp"
#include "lamina/geometry/sizing_field.hpp"
#include "lamina/mesh/layer_topology.hpp"
#include "lamina/mesh/material_mesh.hpp"
#include "lamina/scene/scene.hpp"

namespace lamina {

/// Whether each material vertex is a crack tip in `layer`: a cut (or notch) of that layer
/// ends there inside the material, i.e. exactly one such edge meets the vertex and no
/// boundary does.
std::vector<char> crack_tips(const MaterialMesh& mesh, int layer);

/// The seeds of one layer's nodes: each node at a crack tip or with ratio ≥ refine_fraction
/// adds its vertex and points every min_edge along each used ray of its crack path, up to
/// `ahead` from the vertex. `nodes` is evaluate_nodes' result for `topo`, `tips` crack_tips'.
void add_refinement_seeds(const MaterialMesh& mesh, const LayerTopology& topo,
                          const std::vector<NodeFracture>& nodes, const std::vector<char>& tips,
                          const MeshOptions& options, double ahead, std::vector<Vec2>& seeds);

/// Seeds that cover `region` as far as the sheet inside [lo, hi] can tell: the points of a
/// square grid of `spacing` in the region and within a spacing of the box, and, for a circle,
/// points every `spacing` along its rim within `reach` of the box. From every point of the
/// box, the distance to them is within spacing/√2 of the distance to the region itself
/// wherever that is below `reach`. A region far larger than the sheet so costs seeds for the
/// sheet's part only.
void add_region_seeds(const Region& region, double spacing, const Vec2& lo, const Vec2& hi,
                      double reach, std::vector<Vec2>& seeds);

/// add_region_seeds for every region of options.refine, for a sheet inside [lo, hi], with
/// seeds half a min_edge apart (every point of a region within 0.35 min_edge of one) and the
/// reach past which the field is max_edge anyway (or the box's diagonal, if that is less).
void add_refine_region_seeds(const MeshOptions& options, const Vec2& lo, const Vec2& hi,
                             std::vector<Vec2>& seeds);

/// The sizing field of the seeds under `options` (h_min = min_edge, h_max = max_edge).
SizingSpec remesh_sizing(const MeshOptions& options, std::vector<Vec2> seeds);

/// Faces whose longest edge exceeds h(centroid)·(1 + slack): what refinement must split.
int oversized_faces(const MaterialMesh& mesh, const SizingSpec& h, double slack);

}  // namespace lamina
