#include "lamina/physics/sheet_model.hpp"

#include <algorithm>
#include <map>
#include <utility>

namespace lamina {

LayerMaterial layer_material(const Scene& scene, int layer) {
  const Material& m = scene.layer_material(layer);
  LayerMaterial lm;
  lm.elastic = PlaneStress{m.youngs_modulus, m.poisson_ratio, m.thickness};
  lm.density = m.density;
  lm.alpha = m.rayleigh_alpha;
  lm.beta = m.rayleigh_beta;
  lm.gamma = m.air_drag;
  lm.bending = m.bending_stiffness
                   ? *m.bending_stiffness
                   : bending_stiffness_auto(m.youngs_modulus, m.poisson_ratio, m.thickness);
  return lm;
}

namespace {

/// Interior edges of a layer's world mesh: (face, corner) pairs across edges whose two
/// corners map to the same nodes in this layer, i.e. edges not cut in the layer.
void add_layer_hinges(const MaterialMesh& mesh, const LayerTopology& topo, int offset, double kb,
                      std::vector<Hinge>& hinges) {
  // Key: the edge's node pair (sorted); value: (face, local index of the opposite corner).
  std::map<std::pair<int, int>, std::pair<int, int>> open;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = topo.corner_node(f, (k + 1) % 3), b = topo.corner_node(f, (k + 2) % 3);
      const auto key = std::minmax(a, b);
      auto it = open.find(key);
      if (it == open.end()) {
        open.emplace(key, std::make_pair(f, k));
        continue;
      }
      const int g = it->second.first, kg = it->second.second;
      open.erase(it);
      // Face g saw the edge first: its edge runs (x0, x1) counter-clockwise, x2 opposite.
      const int x0 = topo.corner_node(g, (kg + 1) % 3), x1 = topo.corner_node(g, (kg + 2) % 3);
      const int x2 = topo.corner_node(g, kg), x3 = topo.corner_node(f, k);
      const auto X = [&](int face, int corner) -> Vec2 { return mesh.X.row(mesh.F(face, corner)); };
      Hinge h;
      h.nodes = {offset + x0, offset + x1, offset + x2, offset + x3};
      h.Q = hinge_matrix(X(g, (kg + 1) % 3), X(g, (kg + 2) % 3), X(g, kg), X(f, k));
      h.stiffness = kb;
      hinges.push_back(h);
    }
  }
}

}  // namespace

SheetModel build_sheet_model(const Scene& scene, const MaterialMesh& mesh,
                             const std::vector<LayerTopology>& layers) {
  SheetModel model;
  const int L = static_cast<int>(layers.size());
  model.node_offset.assign(static_cast<std::size_t>(L) + 1, 0);
  for (int l = 0; l < L; ++l) {
    model.materials.push_back(layer_material(scene, l));
    model.node_offset[static_cast<std::size_t>(l) + 1] =
        model.node_offset[static_cast<std::size_t>(l)] +
        layers[static_cast<std::size_t>(l)].num_nodes();
  }
  const int N = model.node_offset.back();
  model.node_vertex.resize(static_cast<std::size_t>(N));
  model.node_layer.resize(static_cast<std::size_t>(N));
  model.mass.assign(static_cast<std::size_t>(N), 0.0);
  for (int l = 0; l < L; ++l) {
    const int off = model.node_offset[static_cast<std::size_t>(l)];
    const LayerTopology& topo = layers[static_cast<std::size_t>(l)];
    const LayerMaterial& lm = model.materials[static_cast<std::size_t>(l)];
    for (int n = 0; n < topo.num_nodes(); ++n) {
      model.node_vertex[static_cast<std::size_t>(off + n)] =
          topo.node_vertex[static_cast<std::size_t>(n)];
      model.node_layer[static_cast<std::size_t>(off + n)] = l;
    }
    for (int f = 0; f < mesh.num_faces(); ++f) {
      MembraneElement e;
      e.layer = l;
      e.face = f;
      for (int k = 0; k < 3; ++k)
        e.nodes[static_cast<std::size_t>(k)] = off + topo.corner_node(f, k);
      e.rest = membrane_rest(mesh.X.row(mesh.F(f, 0)), mesh.X.row(mesh.F(f, 1)),
                             mesh.X.row(mesh.F(f, 2)), lm.elastic);
      const double m3 = lm.density * lm.elastic.thickness * e.rest.area / 3.0;
      for (int n : e.nodes) model.mass[static_cast<std::size_t>(n)] += m3;
      model.elements.push_back(e);
    }
    add_layer_hinges(mesh, topo, off, lm.bending, model.hinges);
  }
  // Springs between adjacent layers: the corners of one face at one vertex pair their nodes.
  for (int l = 0; l + 1 < L; ++l) {
    const LayerTopology& up = layers[static_cast<std::size_t>(l)];
    const LayerTopology& down = layers[static_cast<std::size_t>(l) + 1];
    const int ou = model.node_offset[static_cast<std::size_t>(l)];
    const int od = model.node_offset[static_cast<std::size_t>(l) + 1];
    std::vector<std::pair<int, int>> pairs;
    for (int f = 0; f < mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k)
        pairs.emplace_back(ou + up.corner_node(f, k), od + down.corner_node(f, k));
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    for (const auto& [a, b] : pairs)
      model.springs.push_back(
          Spring{a, b, scene.sheet.layer_gap, scene.sheet.spring_stiffness, true});
  }
  return model;
}

}  // namespace lamina
