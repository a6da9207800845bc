#include "lamina/remesh/remesh_step.hpp"

#include <cmath>

#include "lamina/fracture/node_tests.hpp"
#include "lamina/remesh/coarsen.hpp"
#include "lamina/remesh/sizing.hpp"

namespace lamina {
namespace {

/// RE_MESH refines ahead of a tip or a candidate node along its crack by this many max_edge.
constexpr double kAheadEdges = 1.0;
/// Coarsening keeps the detail of nodes down to this fraction of refine_fraction: a node whose
/// ratio wavers around refine_fraction from frame to frame does not have its refinement
/// removed and made again each time.
constexpr double kCoarsenHysteresis = 0.5;

/// The seeds of the scene's refine regions, for the sheet inside its outline's bounding box.
std::vector<Vec2> refine_region_seeds(const Scene& scene) {
  std::vector<Vec2> seeds;
  if (scene.mesh.refine.empty()) return seeds;
  const std::vector<Vec2>& outline = scene.sheet.outline;
  Vec2 lo = outline.front(), hi = outline.front();
  for (const Vec2& p : outline) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  add_refine_region_seeds(scene.mesh, lo, hi, seeds);
  return seeds;
}

/// sin² of the mesh's minimum angle: the shape bound of its refinements.
double shape_bound(const MeshOptions& options) {
  const double sin_min = std::sin(options.min_angle_deg * M_PI / 180.0);
  return sin_min * sin_min;
}

/// The seeds of refinement and, with mesh.coarsen, of what coarsening must leave fine: every
/// layer's crack tips and the nodes nearing their threshold, with the segments ahead of them
/// along their cracks, and the refine regions (neither refined further nor coarsened).
void remesh_seeds(const SheetData& sheet, const Scene& scene, std::vector<Vec2>& seeds,
                  std::vector<Vec2>& keep_seeds) {
  const MeshOptions& options = scene.mesh;
  MeshOptions keep_options = options;
  keep_options.refine_fraction = kCoarsenHysteresis * options.refine_fraction;
  const double ahead = kAheadEdges * options.max_edge;
  for (int l = 0; l < static_cast<int>(sheet.layers.size()); ++l) {
    const LayerTopology& layer = sheet.layers[static_cast<std::size_t>(l)];
    const std::vector<NodeFracture> tests = fracture_tests(sheet, l, scene.fracture.criterion);
    const std::vector<char> tips = crack_tips(sheet.mesh, l);
    add_refinement_seeds(sheet.mesh, layer, tests, tips, options, ahead, seeds);
    if (options.coarsen)
      add_refinement_seeds(sheet.mesh, layer, tests, tips, keep_options, ahead, keep_seeds);
  }
  const std::vector<Vec2> regions = refine_region_seeds(scene);
  seeds.insert(seeds.end(), regions.begin(), regions.end());
  if (options.coarsen) keep_seeds.insert(keep_seeds.end(), regions.begin(), regions.end());
}

/// The Coarsen op of a field seeded at `keep_seeds`, or none without candidates. Vertices
/// held by a handle stay, so that a grip keeps its nodes.
std::optional<TopologyOp> coarsen_op(const SheetData& sheet, const MeshOptions& options,
                                     std::vector<Vec2> keep_seeds) {
  std::vector<char> held(static_cast<std::size_t>(sheet.mesh.num_vertices()), 0);
  for (int n = 0; n < sheet.model.num_nodes(); ++n)
    if (sheet.held.node_handle[static_cast<std::size_t>(n)] >= 0)
      held[static_cast<std::size_t>(sheet.model.node_vertex[static_cast<std::size_t>(n)])] = 1;
  TopologyOp op;
  op.kind = TopologyOp::Kind::Coarsen;
  op.max_edge = options.max_edge;
  op.shape_bound_b = shape_bound(options);
  op.sizing = remesh_sizing(options, std::move(keep_seeds));
  op.candidates = coarsening_vertices(
      sheet.mesh, *sheet.fans, op.sizing, held,
      affine_deviation(sheet.mesh, *sheet.fans, sheet.layers, sheet.state.x), CoarsenOptions{});
  if (op.candidates.empty()) return std::nullopt;
  return op;
}

}  // namespace

SizingSpec initial_sizing(const Scene& scene) {
  const MeshOptions m = scene.mesh;
  SizingSpec h;
  h.h_max = m.adaptive ? m.max_edge : m.min_edge;
  h.h_min = m.min_edge;
  h.gradation = m.gradation;
  if (m.adaptive) {
    for (const auto& n : scene.sheet.notches) h.seeds.insert(h.seeds.end(), {n[0], n[1]});
    const std::vector<Vec2> regions = refine_region_seeds(scene);
    h.seeds.insert(h.seeds.end(), regions.begin(), regions.end());
  }
  return h;
}

TopologyOp first_mesh_op(const Scene& scene) {
  TopologyOp op;
  op.kind = TopologyOp::Kind::Refine;
  op.max_edge = scene.mesh.adaptive ? scene.mesh.max_edge : scene.mesh.min_edge;
  op.shape_bound_b = shape_bound(scene.mesh);
  op.sizing = initial_sizing(scene);
  return op;
}

RemeshPlan plan_remesh(const SheetData& sheet, const Scene& scene) {
  const MeshOptions& options = scene.mesh;
  std::vector<Vec2> seeds, keep_seeds;
  remesh_seeds(sheet, scene, seeds, keep_seeds);
  RemeshPlan plan;
  if (options.coarsen) plan.coarsen = coarsen_op(sheet, options, std::move(keep_seeds));
  // Refinement where the field asks for smaller triangles than the mesh has. The mesh before
  // any coarsening is enough to tell: coarsening's seeds include refinement's, so its field is
  // nowhere larger than h, and every hole it leaves already meets h. Without seeds the field
  // is max_edge everywhere: nothing to refine, perhaps some to coarsen.
  SizingSpec h = remesh_sizing(options, std::move(seeds));
  if (oversized_faces(sheet.mesh, h, 0.0) > 0) {
    TopologyOp op;
    op.kind = TopologyOp::Kind::Remesh;
    op.max_edge = options.max_edge;
    op.shape_bound_b = shape_bound(options);
    op.sizing = std::move(h);
    plan.refine = std::move(op);
  }
  return plan;
}

RemeshReport remesh(SheetData& sheet, const Scene& scene) {
  RemeshPlan plan = plan_remesh(sheet, scene);
  RemeshReport report;
  const int before = sheet.mesh.num_vertices();
  if (plan.coarsen) {
    // Logged even when it removed nothing and every vertex came back with its neighbours:
    // the removals and reinsertions still reorder CGAL's faces, and a later refinement
    // splits faces of equal quality in that order, so a replay without the try would mesh
    // differently.
    const CoarsenResult r = try_coarsen(sheet, *plan.coarsen);
    report.coarsened = static_cast<int>(r.removed.size());
    sheet.log.push_back(std::move(*plan.coarsen));
    report.changed = r.changed;
  }
  if (plan.refine) {
    apply_topology_op(sheet, *plan.refine);
    report.changed = true;
  }
  if (!report.changed) return report;
  carry_state_over(sheet, scene);
  report.refined = sheet.mesh.num_vertices() - (before - report.coarsened);
  return report;
}

}  // namespace lamina
