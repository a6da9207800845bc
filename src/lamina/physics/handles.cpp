#include "lamina/physics/handles.hpp"

#include <algorithm>

#include "lamina/physics/keyframes.hpp"

namespace lamina {

Vec3 rest_position(const Scene& scene, const MaterialMesh& mesh, const SheetModel& model,
                   int node) {
  const Vec2 uv = mesh.X.row(model.node_vertex[static_cast<std::size_t>(node)]);
  const double offset = -scene.sheet.layer_gap * model.node_layer[static_cast<std::size_t>(node)];
  return place(scene.sheet.placement, uv, offset);
}

namespace {

/// Whether handle `spec` would grip node n of `model` by its region and layers.
bool grips(const Handle& spec, const MaterialMesh& mesh, const SheetModel& model, int n) {
  const int layer = model.node_layer[static_cast<std::size_t>(n)];
  if (!spec.layers.empty() &&
      std::find(spec.layers.begin(), spec.layers.end(), layer) == spec.layers.end())
    return false;
  return spec.region.contains(mesh.X.row(model.node_vertex[static_cast<std::size_t>(n)]));
}

/// The default pivot of a handle: its region's centre on the top layer at t = 0.
Vec3 default_pivot(const Scene& scene, const Handle& spec) {
  const Vec2 c = spec.region.kind == Region::Kind::Box
                     ? Vec2(0.5 * (spec.region.box[0] + spec.region.box[1]))
                     : spec.region.center;
  return place(scene.sheet.placement, c);
}

}  // namespace

void resolve_handles(const Scene& scene, const MaterialMesh& mesh, const SheetModel& model,
                     const std::vector<int>* old_global, HeldNodes& held) {
  const int N = model.num_nodes();
  // A node that continues a node of the sheet before a local change (old_global) has that
  // node's material point and layer, so the same handle and rest position: they are copied.
  const std::vector<int> old_handle = std::move(held.node_handle);
  std::vector<int> old_row;  // each old held node's row in its handle (a node has one)
  std::vector<Points3> old_rest;
  if (old_global != nullptr) {
    old_row.assign(old_handle.size(), -1);
    for (HandleState& hs : held.handles) {
      for (std::size_t i = 0; i < hs.nodes.size(); ++i)
        old_row[static_cast<std::size_t>(hs.nodes[i])] = static_cast<int>(i);
      old_rest.push_back(std::move(hs.rest));
    }
  }
  held.pinned.assign(static_cast<std::size_t>(N), 0);
  held.node_handle.assign(static_cast<std::size_t>(N), -1);
  held.handles.clear();
  for (std::size_t h = 0; h < scene.handles.size(); ++h) {
    const Handle& spec = scene.handles[h];
    HandleState hs;
    std::vector<int> copied_from;  // per node held, its row in the old handle or −1
    for (int n = 0; n < N; ++n) {
      // A node held by an earlier handle stays with it.
      if (held.node_handle[static_cast<std::size_t>(n)] >= 0) continue;
      const int o = old_global != nullptr ? (*old_global)[static_cast<std::size_t>(n)] : -1;
      if (o >= 0 ? old_handle[static_cast<std::size_t>(o)] != static_cast<int>(h)
                 : !grips(spec, mesh, model, n))
        continue;
      hs.nodes.push_back(n);
      copied_from.push_back(o >= 0 ? old_row[static_cast<std::size_t>(o)] : -1);
      held.node_handle[static_cast<std::size_t>(n)] = static_cast<int>(h);
      held.pinned[static_cast<std::size_t>(n)] = 1;
    }
    hs.rest.resize(static_cast<Eigen::Index>(hs.nodes.size()), 3);
    for (std::size_t i = 0; i < hs.nodes.size(); ++i)
      hs.rest.row(static_cast<Eigen::Index>(i)) =
          copied_from[i] >= 0 ? Vec3(old_rest[h].row(copied_from[i]))
                              : rest_position(scene, mesh, model, hs.nodes[i]).transpose();
    hs.pivot = default_pivot(scene, spec);
    held.handles.push_back(std::move(hs));
  }
}

Points3 handle_targets(const Scene& scene, const std::vector<HandleState>& handles, int num_nodes,
                       double t) {
  Points3 target = Points3::Zero(num_nodes, 3);
  for (std::size_t h = 0; h < handles.size(); ++h) {
    const HandleState& hs = handles[h];
    const RigidPose pose = pose_at(scene.handles[h].keyframes, t, hs.pivot);
    for (std::size_t i = 0; i < hs.nodes.size(); ++i)
      target.row(hs.nodes[i]) =
          pose.apply(hs.rest.row(static_cast<Eigen::Index>(i)).transpose()).transpose();
  }
  return target;
}

void add_handle_forces(const std::vector<HandleState>& handles, const Points3& reaction,
                       const Points3& limiter_impulse, double dt, int substeps,
                       std::vector<Vec3>& limiter_taken, std::vector<Vec3>& forces) {
  limiter_taken.assign(handles.size(), Vec3::Zero());
  for (std::size_t h = 0; h < handles.size(); ++h) {
    Vec3 f = Vec3::Zero();
    for (int n : handles[h].nodes) {
      f += reaction.row(n).transpose();
      limiter_taken[h] -= limiter_impulse.row(n).transpose();
    }
    forces[h] += (f + limiter_taken[h] / dt) / substeps;
  }
}

}  // namespace lamina
