#include "lamina/fracture/energy_release.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "lamina/mesh/mesh_edges.hpp"
#include "lamina/physics/membrane.hpp"

namespace lamina {
namespace {

/// The membrane element of `face` in `layer`.
const MembraneElement& element_of(const SheetModel& model, int layer, int face) {
  const std::size_t nf = model.elements.size() / static_cast<std::size_t>(model.num_layers());
  return model.elements[static_cast<std::size_t>(layer) * nf + static_cast<std::size_t>(face)];
}

/// The mean length of the material edges at vertex v, m.
double edge_length_at(const MaterialMesh& mesh, const VertexFans& fans, int v) {
  double sum = 0.0;
  int count = 0;
  for (const int* f = fans.faces_begin(v); f != fans.faces_end(v); ++f)
    for (int k = 0; k < 3; ++k)
      if (const int w = mesh.F(*f, k); w != v) {
        sum += (mesh.X.row(w) - mesh.X.row(v)).norm();
        ++count;
      }
  return count > 0 ? sum / count : 0.0;
}

/// The distance from vertex v to the nearest vertex of the sheet's outline or to the nearest
/// other crack tip of the layer, m: what the domain must keep clear of.
double clearance(const MaterialMesh& mesh, int layer, int v) {
  const Vec2 X = mesh.X.row(v);
  double d = std::numeric_limits<double>::infinity();
  for (const ConstrainedEdge& e : mesh.edges)
    if (e.kind == EdgeKind::Boundary)
      d = std::min({d, (Vec2(mesh.X.row(e.va)) - X).norm(), (Vec2(mesh.X.row(e.vb)) - X).norm()});
  for (const CrackTip& tip : layer_crack_tips(mesh, layer))
    if (tip.vertex != v) d = std::min(d, (Vec2(mesh.X.row(tip.vertex)) - X).norm());
  return d;
}

/// The domain's weight at a distance r from the tip: 1 within r_inner, 0 beyond r_outer,
/// linear between.
double weight(double r, double r_inner, double r_outer) {
  if (r <= r_inner) return 1.0;
  if (r >= r_outer) return 0.0;
  return (r_outer - r) / (r_outer - r_inner);
}

/// Every vertex within `radius` of vertex v (material distance), reached through faces.
std::vector<int> vertices_within(const MaterialMesh& mesh, const VertexFans& fans, int v,
                                 double radius) {
  std::vector<int> found{v}, stack{v};
  std::vector<char> seen(static_cast<std::size_t>(mesh.num_vertices()), 0);
  seen[static_cast<std::size_t>(v)] = 1;
  const Vec2 X = mesh.X.row(v);
  while (!stack.empty()) {
    const int a = stack.back();
    stack.pop_back();
    for (const int* f = fans.faces_begin(a); f != fans.faces_end(a); ++f)
      for (int k = 0; k < 3; ++k) {
        const int w = mesh.F(*f, k);
        if (seen[static_cast<std::size_t>(w)]) continue;
        seen[static_cast<std::size_t>(w)] = 1;
        if ((Vec2(mesh.X.row(w)) - X).norm() >= radius) continue;
        found.push_back(w);
        stack.push_back(w);
      }
  }
  return found;
}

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

TipRelease tip_energy_release(const MaterialMesh& mesh, const VertexFans& fans,
                              const SheetModel& model, const Points3& x, int layer,
                              const CrackTip& tip, const CrackPath& path, double domain_elements) {
  TipRelease out;
  const int v = tip.vertex;
  const Vec2 X_v = mesh.X.row(v);
  const Vec2 back = X_v - Vec2(mesh.X.row(tip.behind));  // along the crack, towards the tip
  for (const CrackRay& ray : path.ray)
    if (ray.used && (ray.end - X_v).dot(back) > 0.0) out.ahead = std::max(out.ahead, ray.reach);
  if (!(out.ahead > 0.0) || !(back.norm() > 0.0)) return out;
  const Vec2 t = back.normalized();
  const PlaneStress& material = model.materials[static_cast<std::size_t>(layer)].elastic;

  out.outer_radius =
      std::min(domain_elements * edge_length_at(mesh, fans, v), 0.5 * clearance(mesh, layer, v));
  out.inner_radius = 0.5 * out.outer_radius;
  const std::vector<int> inside = vertices_within(mesh, fans, v, out.outer_radius);
  std::vector<double> q(static_cast<std::size_t>(mesh.num_vertices()), 0.0);
  for (const int w : inside)
    q[static_cast<std::size_t>(w)] =
        weight((Vec2(mesh.X.row(w)) - X_v).norm(), out.inner_radius, out.outer_radius);

  // Each face touching the domain once, in face order, so that the sum runs in a fixed order.
  std::vector<int> faces;
  for (const int w : inside)
    for (const int* f = fans.faces_begin(w); f != fans.faces_end(w); ++f) faces.push_back(*f);
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());

  double release = 0.0;
  for (const int f : faces) {
    const double q0 = q[static_cast<std::size_t>(mesh.F(f, 0))];
    const double q1 = q[static_cast<std::size_t>(mesh.F(f, 1))];
    const double q2 = q[static_cast<std::size_t>(mesh.F(f, 2))];
    if (q0 == q1 && q1 == q2) continue;  // ∇q = 0: the face does not contribute
    const MembraneElement& el = element_of(model, layer, f);
    const Vec2 grad_q = el.rest.Dm_inv.transpose() * Vec2(q1 - q0, q2 - q0);
    const MembraneKinematics kin =
        membrane_kinematics(x.row(el.nodes[0]), x.row(el.nodes[1]), x.row(el.nodes[2]), el.rest);
    const Vec3 e(kin.S(0, 0) - 1.0, kin.S(1, 1) - 1.0, 2.0 * kin.S(0, 1));
    const Vec3 s = membrane_stress(kin, material);
    Mat2 sigma;
    sigma << s.x(), s.z(), s.z(), s.y();
    const double energy_density = 0.5 * e.dot(s);
    // The Eshelby tensor of the co-rotated energy: W·I − Fᵀ·P, with Fᵀ·P = S·σ.
    release += el.rest.area * (t.dot(kin.S * sigma * grad_q) - energy_density * t.dot(grad_q));
    ++out.faces;
  }
  out.energy_release = std::max(release, 0.0);
  return out;
}

}  // namespace lamina
