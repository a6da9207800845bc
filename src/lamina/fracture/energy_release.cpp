#include "lamina/fracture/energy_release.hpp"

#include <cmath>

#include "lamina/mesh/mesh_edges.hpp"
#include "lamina/physics/membrane.hpp"

namespace lamina {
namespace {

/// The membrane element of `face` in `layer`.
const MembraneElement& element_of(const SheetModel& model, int layer, int face) {
  const std::size_t nf = model.elements.size() / static_cast<std::size_t>(model.num_layers());
  return model.elements[static_cast<std::size_t>(layer) * nf + static_cast<std::size_t>(face)];
}

/// The force element `el` applies to its corner k in the material frame, −A·d·σ·∇N_k (N),
/// with `kin` its kinematics at x.
Vec2 corner_force(const MembraneElement& el, const MembraneKinematics& kin,
                  const PlaneStress& material, int k) {
  const Vec3 s = membrane_stress(kin, material);
  Mat2 sigma;
  sigma << s.x(), s.z(), s.z(), s.y();
  const Vec2 g1 = el.rest.Dm_inv.row(0).transpose(), g2 = el.rest.Dm_inv.row(1).transpose();
  const Vec2 grad = k == 0 ? Vec2(-g1 - g2) : (k == 1 ? g1 : g2);
  return -el.rest.area * material.thickness * (sigma * grad);
}

/// The unit vector a quarter turn counter-clockwise from t.
Vec2 left_of(const Vec2& t) { return Vec2(-t.y(), t.x()); }

}  // namespace

std::vector<CrackTip> layer_crack_tips(const MaterialMesh& mesh, int layer) {
  const auto V = static_cast<std::size_t>(mesh.num_vertices());
  std::vector<int> cuts(V, 0), other(V, -1);
  std::vector<char> boundary(V, 0);
  for (const ConstrainedEdge& e : mesh.edges) {
    if (e.kind == EdgeKind::Boundary) {
      boundary[static_cast<std::size_t>(e.va)] = boundary[static_cast<std::size_t>(e.vb)] = 1;
    } else if (is_cut_in_layer(e, layer)) {
      ++cuts[static_cast<std::size_t>(e.va)];
      ++cuts[static_cast<std::size_t>(e.vb)];
      other[static_cast<std::size_t>(e.va)] = e.vb;
      other[static_cast<std::size_t>(e.vb)] = e.va;
    }
  }
  std::vector<CrackTip> tips;
  for (std::size_t v = 0; v < V; ++v)
    if (cuts[v] == 1 && !boundary[v]) tips.push_back({static_cast<int>(v), other[v]});
  return tips;
}

TipRelease tip_energy_release(const MaterialMesh& mesh, const LayerTopology& topo,
                              const VertexFans& fans, const SheetModel& model, const Points3& x,
                              int layer, int node, const CrackTip& tip, const CrackPath& path,
                              double thickness) {
  TipRelease out;
  const int v = tip.vertex, u = tip.behind;
  const Vec2 X_v = mesh.X.row(v), X_u = mesh.X.row(u);
  const Vec2 back = X_v - X_u;  // along the crack behind, towards the tip
  out.behind = back.norm();
  // The ray ahead: the used half of the path that leaves the crack behind.
  for (const CrackRay& ray : path.ray)
    if (ray.used && (ray.end - X_v).dot(back) > 0.0) out.ahead = std::max(out.ahead, ray.reach);
  if (!(out.ahead > 0.0) || !(out.behind > 0.0)) return out;
  const PlaneStress& material = model.materials[static_cast<std::size_t>(layer)].elastic;
  const int offset = model.node_offset[static_cast<std::size_t>(layer)];

  // F: what the faces of the tip's wedge on the left of the line ahead pull on the tip node.
  Vec2 t = path.direction.normalized();
  if (t.dot(back) < 0.0) t = -t;
  const Vec2 n_ahead = left_of(t);
  Vec2 force = Vec2::Zero();
  for (const int* f = fans.faces_begin(v); f != fans.faces_end(v); ++f) {
    const int k = mesh.corner_of(*f, v);
    if (topo.corner_node(*f, k) != node) continue;
    const Vec2 centroid =
        (mesh.X.row(mesh.F(*f, 0)) + mesh.X.row(mesh.F(*f, 1)) + mesh.X.row(mesh.F(*f, 2))) / 3.0;
    if ((centroid - X_v).dot(n_ahead) <= 0.0) continue;
    const MembraneElement& el = element_of(model, layer, *f);
    const MembraneKinematics kin =
        membrane_kinematics(x.row(el.nodes[0]), x.row(el.nodes[1]), x.row(el.nodes[2]), el.rest);
    force += corner_force(el, kin, material, k);
  }

  // δ: the left lip's node at u less the right lip's, in the left face's material frame.
  const Vec2 n_behind = left_of(back / out.behind);
  int left_node = -1, right_node = -1, left_face = -1;
  for (const int* f = fans.faces_begin(v); f != fans.faces_end(v); ++f) {
    int ku = -1;
    for (int k = 0; k < 3; ++k)
      if (mesh.F(*f, k) == u) ku = k;
    if (ku < 0) continue;
    const int w = mesh.F(*f, 3 - ku - mesh.corner_of(*f, v));
    const bool left = (Vec2(mesh.X.row(w)) - X_u).dot(n_behind) > 0.0;
    (left ? left_node : right_node) = offset + topo.corner_node(*f, ku);
    if (left) left_face = *f;
  }
  if (left_node < 0 || right_node < 0 || left_node == right_node) return out;
  const MembraneElement& el = element_of(model, layer, left_face);
  const MembraneKinematics kin =
      membrane_kinematics(x.row(el.nodes[0]), x.row(el.nodes[1]), x.row(el.nodes[2]), el.rest);
  const Vec3 gap = (x.row(left_node) - x.row(right_node)).transpose();
  const Vec2 opening = kin.R.transpose() * gap;

  out.force = force.norm();
  out.opening = opening.norm();
  const double work = force.dot(opening);
  out.energy_release =
      work > 0.0 ? work / (2.0 * thickness * std::sqrt(out.ahead * out.behind)) : 0.0;
  return out;
}

}  // namespace lamina
