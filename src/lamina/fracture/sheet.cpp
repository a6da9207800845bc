#include "lamina/fracture/sheet.hpp"

#include <optional>

#include "lamina/fracture/state_transfer.hpp"
#include "lamina/mesh/mesh_change.hpp"

namespace lamina {
namespace {

/// Element corners of the model, for contact.
void gather_element_corners(SheetData& sheet) {
  sheet.element_corners.clear();
  for (const MembraneElement& el : sheet.model.elements) sheet.element_corners.push_back(el.nodes);
}

/// Fans, layers, model and per-face fracture fields of sheet.mesh, all built from scratch.
void rebuild_sheet(SheetData& sheet, const Scene& scene) {
  const int num_layers = static_cast<int>(scene.sheet.layers.size());
  sheet.fans = std::make_unique<VertexFans>(sheet.mesh, num_layers);
  sheet.layers.clear();
  sheet.fracture_fields.clear();
  for (int l = 0; l < num_layers; ++l) {
    sheet.layers.push_back(build_layer_topology(sheet.mesh, l));
    sheet.fracture_fields.push_back(layer_fracture_fields(
        sheet.mesh, scene.layer_material(l), sheet.textures[static_cast<std::size_t>(l)]));
  }
  sheet.model = build_sheet_model(scene, sheet.mesh, sheet.layers);
  gather_element_corners(sheet);
}

/// The layers, fracture fields and model after a change that kept every old vertex, updated
/// from the sheet before (`old_*`); sheet.kept gets the nodes that continue. Returns the
/// springs' sources (update_sheet_model).
std::vector<int> update_sheet_locally(SheetData& sheet, const Scene& scene,
                                      const MeshChange& change,
                                      const std::vector<LayerTopology>& old_layers,
                                      const std::vector<LayerFractureFields>& old_fields,
                                      const SheetModel& old_model) {
  const int num_layers = static_cast<int>(old_layers.size());
  sheet.fans = std::make_unique<VertexFans>(sheet.mesh, num_layers);
  std::vector<std::vector<int>> kept(static_cast<std::size_t>(num_layers));
  for (int l = 0; l < num_layers; ++l) {
    const auto layer = static_cast<std::size_t>(l);
    sheet.layers.push_back(
        update_layer_topology(old_layers[layer], sheet.mesh, change, *sheet.fans, l, kept[layer]));
    sheet.fracture_fields.push_back(update_fracture_fields(
        old_fields[layer], sheet.mesh, change, scene.layer_material(l), sheet.textures[layer]));
  }
  std::vector<int> spring_source;
  update_sheet_model(old_model, scene, sheet.mesh, sheet.layers, change, kept, *sheet.fans,
                     spring_source, sheet.spare_model);
  sheet.model = std::move(sheet.spare_model);
  gather_element_corners(sheet);
  sheet.kept = std::move(kept);
  return spring_source;
}

/// Per global node, the node of the sheet before the last change it continues (−1 for a new
/// node); `old_offsets` is the old model's node_offset.
std::vector<int> continued_nodes(const SheetData& sheet, const std::vector<int>& old_offsets) {
  std::vector<int> old_global(static_cast<std::size_t>(sheet.model.num_nodes()), -1);
  for (std::size_t l = 0; l < sheet.kept.size(); ++l)
    for (std::size_t n = 0; n < sheet.kept[l].size(); ++n)
      if (sheet.kept[l][n] >= 0)
        old_global[static_cast<std::size_t>(sheet.model.node_offset[l]) + n] =
            old_offsets[l] + sheet.kept[l][n];
  return old_global;
}

}  // namespace

Domain sheet_domain(const Scene& scene) {
  Domain d;
  d.outline = scene.sheet.outline;
  d.holes = scene.sheet.holes;
  d.notches = scene.sheet.notches;
  return d;
}

SheetData::SheetData(const Scene& scene, std::vector<LayerTextures> layer_textures,
                     const std::vector<TopologyOp>& ops)
    : triangulation(sheet_domain(scene), static_cast<int>(scene.sheet.layers.size())),
      textures(std::move(layer_textures)) {
  for (const TopologyOp& op : ops) apply_topology_op(*this, op);
  mesh = triangulation.extract();
  rebuild_sheet(*this, scene);
  // Every layer at rest: layer L sits L·Δ below the top one along the sheet normal.
  const int N = model.num_nodes();
  state.x.resize(N, 3);
  state.v = Points3::Zero(N, 3);
  for (int n = 0; n < N; ++n) state.x.row(n) = rest_position(scene, mesh, model, n).transpose();
  resolve_handles(scene, mesh, model, nullptr, held);
}

CoarsenResult try_coarsen(SheetData& sheet, const TopologyOp& op) {
  return sheet.triangulation.coarsen(op.candidates, refine_options(op),
                                     [h = SizingLookup(op.sizing)](const Vec2& p) { return h(p); });
}

std::vector<std::int64_t> apply_topology_op(SheetData& sheet, const TopologyOp& op) {
  std::vector<std::int64_t> ids;
  if (op.kind == TopologyOp::Kind::Refine || op.kind == TopologyOp::Kind::Remesh) {
    sheet.triangulation.refine(refine_options(op),
                               [h = SizingLookup(op.sizing)](const Vec2& p) { return h(p); });
  } else if (op.kind == TopologyOp::Kind::Coarsen) {
    ids = try_coarsen(sheet, op).removed;
  } else {
    ids = sheet.triangulation.insert_cut(op.a, op.b, op.mask, op.snap);
  }
  sheet.log.push_back(op);
  return ids;
}

void carry_state_over(SheetData& sheet, const Scene& scene) {
  // The sheet before the change, then the new one, then the state carried across.
  const MaterialMesh old_mesh = std::move(sheet.mesh);
  const std::vector<LayerTopology> old_layers = std::move(sheet.layers);
  const std::vector<LayerFractureFields> old_fields = std::move(sheet.fracture_fields);
  SheetModel old_model = std::move(sheet.model);
  const std::unique_ptr<const VertexFans> old_fans = std::move(sheet.fans);
  const Points3 old_x = std::move(sheet.state.x), old_v = std::move(sheet.state.v);
  const SheetView before{old_mesh, old_layers, old_model, old_x, old_v};
  sheet.mesh = sheet.triangulation.extract_after(old_mesh);
  // A change that keeps every old vertex (a cut, a refinement) is carried over locally: what
  // lies only at untouched vertices is copied, the rest built again, with the same result
  // as building it all. Removing vertices (coarsening) renumbers them: all is built again.
  const std::optional<MeshChange> change = mesh_change(old_mesh, sheet.mesh);
  TransferredState moved;
  sheet.kept.clear();
  if (!change) {
    rebuild_sheet(sheet, scene);
    moved = transfer_state(before, sheet.mesh, sheet.layers, sheet.model);
  } else {
    const std::vector<int> spring_source =
        update_sheet_locally(sheet, scene, *change, old_layers, old_fields, old_model);
    moved = transfer_state(before, sheet.mesh, sheet.layers, sheet.model,
                           ChangeMap{*change, sheet.kept, spring_source, *old_fans, *sheet.fans});
  }
  sheet.state.x = std::move(moved.x);
  sheet.state.v = std::move(moved.v);
  for (std::size_t k = 0; k < sheet.model.springs.size(); ++k)
    sheet.model.springs[k].alive = moved.spring_alive[k] != 0;
  if (sheet.kept.empty()) {
    resolve_handles(scene, sheet.mesh, sheet.model, nullptr, sheet.held);
  } else {
    const std::vector<int> old_global = continued_nodes(sheet, old_model.node_offset);
    resolve_handles(scene, sheet.mesh, sheet.model, &old_global, sheet.held);
  }
  sheet.spare_model = std::move(old_model);  // its storage, for the next change
}

std::vector<std::int64_t> change_topology(SheetData& sheet, const Scene& scene,
                                          const std::vector<TopologyOp>& ops) {
  std::vector<std::int64_t> ids;
  for (const TopologyOp& op : ops) {
    const std::vector<std::int64_t> got = apply_topology_op(sheet, op);
    ids.insert(ids.end(), got.begin(), got.end());
  }
  carry_state_over(sheet, scene);
  return ids;
}

}  // namespace lamina
