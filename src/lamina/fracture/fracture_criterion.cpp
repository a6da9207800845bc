#include "lamina/fracture/fracture_criterion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "lamina/core/parallel.hpp"
#include "lamina/fracture/separation_tensor.hpp"

namespace lamina {

namespace {

/// The fields of face f: its toughness and, for an anisotropic material, its Eq. 4 factor.
void face_fields(const MaterialMesh& mesh, int f, const Material& material,
                 const LayerTextures& textures, LayerFractureFields& out) {
  const Vec2 c =
      (mesh.X.row(mesh.F(f, 0)) + mesh.X.row(mesh.F(f, 1)) + mesh.X.row(mesh.F(f, 2))) / 3.0;
  const double toughness = material.toughness * textures.toughness(c);
  out.toughness[static_cast<std::size_t>(f)] = toughness;
  out.fracture_energy[static_cast<std::size_t>(f)] =
      fracture_energy_of(material, toughness) * textures.fracture_energy(c);
  if (out.transform.empty()) return;
  // The angle texture varies the fibre angle by (sample − 1) × 180°.
  const Anisotropy& an = material.anisotropy;
  const double angle_deg = an.fibre_angle_deg + (textures.angle(c) - 1.0) * 180.0;
  out.transform[static_cast<std::size_t>(f)] =
      anisotropy_transform(angle_deg * M_PI / 180.0, an.scales);
}

LayerFractureFields sized_fields(const MaterialMesh& mesh, const Material& material) {
  LayerFractureFields out;
  const auto nf = static_cast<std::size_t>(mesh.num_faces());
  out.toughness.resize(nf);
  out.fracture_energy.resize(nf);
  const Vec2& scales = material.anisotropy.scales;
  if (!(scales.x() == 1.0 && scales.y() == 1.0)) out.transform.resize(nf);
  return out;
}

}  // namespace

LayerFractureFields layer_fracture_fields(const MaterialMesh& mesh, const Material& material,
                                          const LayerTextures& textures) {
  LayerFractureFields out = sized_fields(mesh, material);
  for (int f = 0; f < mesh.num_faces(); ++f) face_fields(mesh, f, material, textures, out);
  return out;
}

LayerFractureFields update_fracture_fields(const LayerFractureFields& before,
                                           const MaterialMesh& mesh, const MeshChange& change,
                                           const Material& material,
                                           const LayerTextures& textures) {
  LayerFractureFields out = sized_fields(mesh, material);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const int g = change.old_face[static_cast<std::size_t>(f)];
    if (g < 0) {
      face_fields(mesh, f, material, textures, out);
      continue;
    }
    out.toughness[static_cast<std::size_t>(f)] = before.toughness[static_cast<std::size_t>(g)];
    out.fracture_energy[static_cast<std::size_t>(f)] =
        before.fracture_energy[static_cast<std::size_t>(g)];
    if (!out.transform.empty())
      out.transform[static_cast<std::size_t>(f)] = before.transform[static_cast<std::size_t>(g)];
  }
  return out;
}

double node_toughness(const MaterialMesh& mesh, const LayerTopology& topo, const VertexFans& fans,
                      const std::vector<double>& face_toughness, int node) {
  const int v = topo.node_vertex[static_cast<std::size_t>(node)];
  double area = 0.0, sum = 0.0;
  for (const int* f = fans.faces_begin(v); f != fans.faces_end(v); ++f)
    for (int k = 0; k < 3; ++k)
      if (mesh.F(*f, k) == v && topo.corner_node(*f, k) == node) {
        const double a = mesh.face_area(*f);
        area += a;
        sum += a * face_toughness[static_cast<std::size_t>(*f)];
      }
  return area > 0.0 ? sum / area : 0.0;
}

double crack_length_scale(const MaterialMesh& mesh, const LayerTopology& topo,
                          const VertexFans& fans, int node, const Vec2& direction) {
  const int v = topo.node_vertex[static_cast<std::size_t>(node)];
  const Vec2 t = direction.normalized();
  double projected = 0.0;
  for (const int* f = fans.faces_begin(v); f != fans.faces_end(v); ++f)
    for (int k = 0; k < 3; ++k)
      if (mesh.F(*f, k) == v && topo.corner_node(*f, k) == node) {
        const Vec2 side =
            Vec2(mesh.X.row(mesh.F(*f, (k + 2) % 3))) - Vec2(mesh.X.row(mesh.F(*f, (k + 1) % 3)));
        projected += std::abs(side.dot(t));
      }
  return 0.25 * projected;
}

NodeFracture evaluate_node(const MaterialMesh& mesh, const LayerTopology& topo,
                           const VertexFans& fans, int layer, const Mat2& separation,
                           const std::vector<double>& face_toughness,
                           FractureOptions::Criterion criterion, int node) {
  NodeFracture nf;
  const Principal p = largest_eigen(separation);
  nf.eigenvalue = p.value;
  nf.opening = p.direction;
  if (!(p.value > 0.0)) return nf;
  nf.path = crack_path(mesh, topo, fans, layer, node, Vec2(-p.direction.y(), p.direction.x()));
  const double toughness = node_toughness(mesh, topo, fans, face_toughness, node);
  // A node that cracks one way only although the line runs through its wedge both ways (a
  // crack tip) takes the share of ℓ on the side it cracks.
  double in_wedge = 0.0;
  for (const CrackRay& r : nf.path.ray) in_wedge += r.in_wedge ? r.reach : 0.0;
  const double share = in_wedge > 0.0 ? nf.path.length() / in_wedge : 0.0;
  // "energy" tests a node that is no crack tip as "traction" does (node_tests.hpp).
  nf.threshold =
      criterion != FractureOptions::Criterion::Force
          ? toughness * share * crack_length_scale(mesh, topo, fans, node, nf.path.direction)
          : toughness;
  nf.ratio = nf.threshold > 0.0 ? p.value / nf.threshold : 0.0;
  return nf;
}

std::vector<NodeFracture> evaluate_nodes(const MaterialMesh& mesh, const LayerTopology& topo,
                                         const VertexFans& fans, int layer,
                                         const std::vector<Mat2>& separation,
                                         const std::vector<double>& face_toughness,
                                         FractureOptions::Criterion criterion) {
  std::vector<NodeFracture> out(static_cast<std::size_t>(topo.num_nodes()));
  // Each node's test reads only its own wedge: in parallel.
  parallel_for(topo.num_nodes(), [&](std::ptrdiff_t n) {
    out[static_cast<std::size_t>(n)] =
        evaluate_node(mesh, topo, fans, layer, separation[static_cast<std::size_t>(n)],
                      face_toughness, criterion, static_cast<int>(n));
  });
  return out;
}

double screened_ratio(const MaterialMesh& mesh, const LayerTopology& topo, const VertexFans& fans,
                      int layer, const Mat2& separation, const std::vector<double>& face_toughness,
                      FractureOptions::Criterion criterion, int node, double floor) {
  const Principal p = largest_eigen(separation);
  if (!(p.value > 0.0)) return 0.0;
  const double toughness = node_toughness(mesh, topo, fans, face_toughness, node);
  // "force" compares λ with the toughness alone, as evaluate_node does.
  if (criterion == FractureOptions::Criterion::Force)
    return toughness > 0.0 ? p.value / toughness : 0.0;
  // A vertex with no constraint in the layer has one node and the whole ring of faces, and
  // its crack runs both ways (share 1). The ring holds the disc of radius r around the vertex,
  // r the least distance from the vertex to an outer side's line, so its extent along any
  // direction is at least 2r and ℓ ≥ r: λ/(toughness·r) bounds the ratio from above.
  const int v = topo.node_vertex[static_cast<std::size_t>(node)];
  if (fans.constraints(layer, v).empty() && toughness > 0.0) {
    double r = std::numeric_limits<double>::infinity();
    for (const int* f = fans.faces_begin(v); f != fans.faces_end(v); ++f) {
      const int k = mesh.corner_of(*f, v);
      const Vec2 a = Vec2(mesh.X.row(mesh.F(*f, (k + 1) % 3))) - Vec2(mesh.X.row(v));
      const Vec2 b = Vec2(mesh.X.row(mesh.F(*f, (k + 2) % 3))) - Vec2(mesh.X.row(v));
      r = std::min(r, std::abs(a.x() * b.y() - a.y() * b.x()) / (b - a).norm());
    }
    const double bound = p.value / (toughness * r);
    // The margin covers the rounding of ℓ and r, some 1e-15 of them.
    if (r > 0.0 && bound < floor * (1.0 - 1e-9)) return bound;
  }
  return evaluate_node(mesh, topo, fans, layer, separation, face_toughness, criterion, node).ratio;
}

std::vector<double> screened_ratios(const MaterialMesh& mesh, const LayerTopology& topo,
                                    const VertexFans& fans, int layer,
                                    const std::vector<Mat2>& separation,
                                    const std::vector<double>& face_toughness,
                                    FractureOptions::Criterion criterion, double floor) {
  std::vector<double> out(static_cast<std::size_t>(topo.num_nodes()));
  parallel_for(topo.num_nodes(), [&](std::ptrdiff_t n) {
    out[static_cast<std::size_t>(n)] =
        screened_ratio(mesh, topo, fans, layer, separation[static_cast<std::size_t>(n)],
                       face_toughness, criterion, static_cast<int>(n), floor);
  });
  return out;
}

}  // namespace lamina
