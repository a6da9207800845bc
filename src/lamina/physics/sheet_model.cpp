#include "lamina/physics/sheet_model.hpp"

#include <algorithm>
#include <limits>
#include <tuple>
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

/// The hinge across edge kf of face f, whose other side is edge kg of face g < f.
Hinge make_hinge(const MaterialMesh& mesh, const LayerTopology& topo, int offset, double kb, int g,
                 int kg, int f, int kf) {
  // Face g saw the edge first: its edge runs (x0, x1) counter-clockwise, x2 opposite.
  const int x0 = topo.corner_node(g, (kg + 1) % 3), x1 = topo.corner_node(g, (kg + 2) % 3);
  const int x2 = topo.corner_node(g, kg), x3 = topo.corner_node(f, kf);
  const auto X = [&](int face, int corner) -> Vec2 { return mesh.X.row(mesh.F(face, corner)); };
  Hinge h;
  h.nodes = {offset + x0, offset + x1, offset + x2, offset + x3};
  h.q = hinge_factors(X(g, (kg + 1) % 3), X(g, (kg + 2) % 3), X(g, kg), X(f, kf));
  h.stiffness = kb;
  return h;
}

/// A face side (edge kf of face f) with the sorted node pair of its edge in one layer.
struct NodeSide {
  int a = 0, b = 0, f = 0, k = 0;
  bool operator<(const NodeSide& o) const {
    return std::tie(a, b, f, k) < std::tie(o.a, o.b, o.f, o.k);
  }
};

NodeSide node_side(const LayerTopology& topo, int f, int k) {
  const auto ab = std::minmax(topo.corner_node(f, (k + 1) % 3), topo.corner_node(f, (k + 2) % 3));
  return {ab.first, ab.second, f, k};
}

/// The hinges among `sides`: two sides whose edges join the same two nodes of the layer (an
/// edge not cut in it) make one, paired in (face, corner) order, and the hinges come ordered
/// by their second side. Sides of a node pair seen more than twice pair up two by two.
std::vector<HingeSides> pair_sides(std::vector<NodeSide> sides, int layer) {
  std::sort(sides.begin(), sides.end());
  std::vector<HingeSides> out;
  for (std::size_t i = 0; i + 1 < sides.size();) {
    if (sides[i].a == sides[i + 1].a && sides[i].b == sides[i + 1].b) {
      out.push_back({layer, sides[i].f, sides[i].k, sides[i + 1].f, sides[i + 1].k});
      i += 2;
    } else {
      ++i;
    }
  }
  std::sort(out.begin(), out.end(), [](const HingeSides& x, const HingeSides& y) {
    return std::tie(x.face1, x.corner1) < std::tie(y.face1, y.corner1);
  });
  return out;
}

/// Interior edges of a layer's world mesh: (face, corner) pairs across edges whose two
/// corners map to the same nodes in this layer, i.e. edges not cut in the layer.
void add_layer_hinges(const MaterialMesh& mesh, const LayerTopology& topo, int layer, int offset,
                      double kb, std::vector<Hinge>& hinges, std::vector<HingeSides>& sides) {
  std::vector<NodeSide> all;
  all.reserve(3 * static_cast<std::size_t>(mesh.num_faces()));
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) all.push_back(node_side(topo, f, k));
  for (const HingeSides& hs : pair_sides(std::move(all), layer)) {
    hinges.push_back(
        make_hinge(mesh, topo, offset, kb, hs.face0, hs.corner0, hs.face1, hs.corner1));
    sides.push_back(hs);
  }
}

/// The node pairs of the springs between layers `up` and `down` at vertex v, sorted.
void vertex_springs(const MaterialMesh& mesh, const VertexFans& fans, const LayerTopology& up,
                    const LayerTopology& down, int ou, int od, int v,
                    std::vector<std::pair<int, int>>& pairs) {
  const std::size_t first = pairs.size();
  for (const int* f = fans.faces_begin(v); f != fans.faces_end(v); ++f) {
    const int k = mesh.corner_of(*f, v);
    pairs.emplace_back(ou + up.corner_node(*f, k), od + down.corner_node(*f, k));
  }
  std::sort(pairs.begin() + static_cast<std::ptrdiff_t>(first), pairs.end());
  pairs.erase(std::unique(pairs.begin() + static_cast<std::ptrdiff_t>(first), pairs.end()),
              pairs.end());
}

/// Node offsets, node vertices and layers, materials: what both builds start from. The
/// model's other arrays are emptied (keeping their storage).
void model_nodes(const Scene& scene, const std::vector<LayerTopology>& layers, SheetModel& model) {
  model.materials.clear();
  model.elements.clear();
  model.hinges.clear();
  model.hinge_sides.clear();
  model.springs.clear();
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
    for (int n = 0; n < topo.num_nodes(); ++n) {
      model.node_vertex[static_cast<std::size_t>(off + n)] =
          topo.node_vertex[static_cast<std::size_t>(n)];
      model.node_layer[static_cast<std::size_t>(off + n)] = l;
    }
  }
}

/// Whether the mesh change touched vertex v.
bool touched_vertex(const MeshChange& change, int v) {
  return change.touched[static_cast<std::size_t>(v)] != 0;
}

/// Per layer, the new number of every old node that continues (−1 for the others), from
/// `kept` (per layer, the old node of each new one or −1).
std::vector<std::vector<int>> continuing_nodes(const SheetModel& before,
                                               const std::vector<std::vector<int>>& kept, int L) {
  std::vector<std::vector<int>> renumber(static_cast<std::size_t>(L));
  for (int l = 0; l < L; ++l) {
    const auto layer = static_cast<std::size_t>(l);
    renumber[layer].assign(
        static_cast<std::size_t>(before.node_offset[layer + 1] - before.node_offset[layer]), -1);
    for (std::size_t n = 0; n < kept[layer].size(); ++n)
      if (kept[layer][n] >= 0)
        renumber[layer][static_cast<std::size_t>(kept[layer][n])] = static_cast<int>(n);
  }
  return renumber;
}

/// Appends layer l's elements (one per face of the mesh) to model.elements: the rest state of
/// a face that stayed is the old one (from the old layer's nf_old elements), bit for bit.
void update_layer_elements(const SheetModel& before, const MaterialMesh& mesh,
                           const LayerTopology& topo, const MeshChange& change, int l, int off,
                           int nf_old, SheetModel& model) {
  const auto layer = static_cast<std::size_t>(l);
  const int nf = mesh.num_faces();
  // Elements: the rest state of a face that stayed is the old one, bit for bit. Faces that
  // stayed come in long runs of consecutive old faces, copied a run at a time.
  const auto old_first = before.elements.begin() + static_cast<std::ptrdiff_t>(layer) * nf_old;
  for (int f = 0; f < nf;) {
    const int g = change.old_face[static_cast<std::size_t>(f)];
    if (g < 0) {
      model.elements.emplace_back();
      model.elements.back().rest = membrane_rest(mesh.X.row(mesh.F(f, 0)), mesh.X.row(mesh.F(f, 1)),
                                                 mesh.X.row(mesh.F(f, 2)));
      ++f;
      continue;
    }
    int run = 1;
    while (f + run < nf && change.old_face[static_cast<std::size_t>(f + run)] == g + run) ++run;
    model.elements.insert(model.elements.end(), old_first + g, old_first + g + run);
    f += run;
  }
  for (int f = 0; f < nf; ++f) {
    MembraneElement& e =
        model.elements[layer * static_cast<std::size_t>(nf) + static_cast<std::size_t>(f)];
    e.layer = l;
    e.face = f;
    for (int k = 0; k < 3; ++k) e.nodes[static_cast<std::size_t>(k)] = off + topo.corner_node(f, k);
  }
}

/// Layer l's node masses in model.mass (its nodes from off, the old ones from old_off).
void update_layer_masses(const SheetModel& before, const MaterialMesh& mesh,
                         const MeshChange& change, const std::vector<int>& kept_layer, int l,
                         int off, int old_off, SheetModel& model) {
  const auto layer = static_cast<std::size_t>(l);
  const int nf = mesh.num_faces();
  const LayerMaterial& lm = model.materials[layer];
  // Masses: a node that continues has the same faces, so the same sum; the others add
  // their faces' shares in face order, as build_sheet_model does.
  for (std::size_t n = 0; n < kept_layer.size(); ++n)
    if (kept_layer[n] >= 0)
      model.mass[static_cast<std::size_t>(off) + n] =
          before.mass[static_cast<std::size_t>(old_off + kept_layer[n])];
  for (int f = 0; f < nf; ++f) {
    const MembraneElement& e =
        model.elements[layer * static_cast<std::size_t>(nf) + static_cast<std::size_t>(f)];
    const double m3 = lm.density * lm.elastic.thickness * e.rest.area / 3.0;
    for (int k = 0; k < 3; ++k)
      if (touched_vertex(change, mesh.F(f, k)))
        model.mass[static_cast<std::size_t>(e.nodes[static_cast<std::size_t>(k)])] += m3;
  }
}

/// Layer l's new hinges: the face sides at touched vertices, paired anew (ordered by their
/// second side).
std::vector<HingeSides> reopened_hinges(const MaterialMesh& mesh, const LayerTopology& topo,
                                        const MeshChange& change, const VertexFans& fans, int l) {
  std::vector<NodeSide> open;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    if (!touched_vertex(change, v)) continue;
    for (const int* f = fans.faces_begin(v); f != fans.faces_end(v); ++f)
      for (int k = 0; k < 3; ++k) {
        const int a = mesh.F(*f, (k + 1) % 3), b = mesh.F(*f, (k + 2) % 3);
        // Each side once: from its first touched end.
        const int first_touched = touched_vertex(change, a) ? a : b;
        if ((touched_vertex(change, a) || touched_vertex(change, b)) && first_touched == v)
          open.push_back(node_side(topo, *f, k));
      }
  }
  return pair_sides(std::move(open), l);
}

/// Appends layer l's hinges (and their sides) to the model, its nodes from off.
void update_layer_hinges(const SheetModel& before, const MaterialMesh& mesh,
                         const LayerTopology& topo, const MeshChange& change,
                         const VertexFans& fans, int l, int off, SheetModel& model) {
  const LayerMaterial& lm = model.materials[static_cast<std::size_t>(l)];
  // Hinges whose edge has no touched end and whose faces stayed are the old ones; the
  // sides at touched vertices pair up again.
  const std::vector<HingeSides> made = reopened_hinges(mesh, topo, change, fans, l);
  // Both are ordered by their second side: merged in that order.
  auto key = [](const HingeSides& x) { return std::make_pair(x.face1, x.corner1); };
  std::size_t j = 0;
  auto add_made_before = [&](const std::pair<int, int>& limit) {
    for (; j < made.size() && key(made[j]) < limit; ++j) {
      const HingeSides& hs = made[j];
      model.hinges.push_back(
          make_hinge(mesh, topo, off, lm.bending, hs.face0, hs.corner0, hs.face1, hs.corner1));
      model.hinge_sides.push_back(hs);
    }
  };
  for (std::size_t h = 0; h < before.hinges.size(); ++h) {
    const HingeSides& hs = before.hinge_sides[h];
    if (hs.layer != l) continue;
    const int g = change.new_face[static_cast<std::size_t>(hs.face0)];
    const int f = change.new_face[static_cast<std::size_t>(hs.face1)];
    if (g < 0 || f < 0 || touched_vertex(change, mesh.F(g, (hs.corner0 + 1) % 3)) ||
        touched_vertex(change, mesh.F(g, (hs.corner0 + 2) % 3)))
      continue;
    add_made_before({f, hs.corner1});
    model.hinges.push_back(before.hinges[h]);
    model.hinges.back().nodes = {off + topo.corner_node(g, (hs.corner0 + 1) % 3),
                                 off + topo.corner_node(g, (hs.corner0 + 2) % 3),
                                 off + topo.corner_node(g, hs.corner0),
                                 off + topo.corner_node(f, hs.corner1)};
    model.hinge_sides.push_back({l, g, hs.corner0, f, hs.corner1});
  }
  add_made_before({std::numeric_limits<int>::max(), 0});
}

/// The springs between adjacent layers, vertex by vertex, copied at untouched vertices (old
/// nodes renumbered) and made anew at touched ones; spring_source gets each one's old index
/// or −1.
void update_springs(const SheetModel& before, const Scene& scene, const MaterialMesh& mesh,
                    const std::vector<LayerTopology>& layers, const MeshChange& change,
                    const VertexFans& fans, const std::vector<std::vector<int>>& renumber,
                    std::vector<int>& spring_source, SheetModel& model) {
  const int L = static_cast<int>(layers.size());
  // Springs, vertex by vertex (the order they are sorted in): copied at untouched vertices.
  spring_source.clear();
  std::size_t s_old = 0;
  for (int l = 0; l + 1 < L; ++l) {
    const auto layer = static_cast<std::size_t>(l);
    const LayerTopology& up = layers[layer];
    const LayerTopology& down = layers[layer + 1];
    const int up_offset = model.node_offset[layer], down_offset = model.node_offset[layer + 1];
    const int old_up_offset = before.node_offset[layer],
              old_down_offset = before.node_offset[layer + 1];
    std::vector<std::pair<int, int>> pairs;
    for (int v = 0; v < mesh.num_vertices(); ++v) {
      if (touched_vertex(change, v)) {
        // The old springs at v are skipped; the new ones found from the corners at v.
        while (s_old < before.springs.size() &&
               before.springs[s_old].a < before.node_offset[layer + 1] &&
               before.node_vertex[static_cast<std::size_t>(before.springs[s_old].a)] == v)
          ++s_old;
        pairs.clear();
        vertex_springs(mesh, fans, up, down, up_offset, down_offset, v, pairs);
        for (const auto& [a, b] : pairs) {
          model.springs.push_back(
              Spring{a, b, scene.sheet.layer_gap, scene.sheet.spring_stiffness, true});
          spring_source.push_back(-1);
        }
        continue;
      }
      while (s_old < before.springs.size() &&
             before.springs[s_old].a < before.node_offset[layer + 1] &&
             before.node_vertex[static_cast<std::size_t>(before.springs[s_old].a)] == v) {
        const Spring& sp = before.springs[s_old];
        model.springs.push_back(Spring{
            up_offset + renumber[layer][static_cast<std::size_t>(sp.a - old_up_offset)],
            down_offset + renumber[layer + 1][static_cast<std::size_t>(sp.b - old_down_offset)],
            scene.sheet.layer_gap, scene.sheet.spring_stiffness, true});
        spring_source.push_back(static_cast<int>(s_old));
        ++s_old;
      }
    }
  }
}

}  // namespace

SheetModel build_sheet_model(const Scene& scene, const MaterialMesh& mesh,
                             const std::vector<LayerTopology>& layers) {
  SheetModel model;
  model_nodes(scene, layers, model);
  const int L = static_cast<int>(layers.size());
  model.elements.reserve(static_cast<std::size_t>(L) * static_cast<std::size_t>(mesh.num_faces()));
  for (int l = 0; l < L; ++l) {
    const int off = model.node_offset[static_cast<std::size_t>(l)];
    const LayerTopology& topo = layers[static_cast<std::size_t>(l)];
    const LayerMaterial& lm = model.materials[static_cast<std::size_t>(l)];
    for (int f = 0; f < mesh.num_faces(); ++f) {
      MembraneElement e;
      e.layer = l;
      e.face = f;
      for (int k = 0; k < 3; ++k)
        e.nodes[static_cast<std::size_t>(k)] = off + topo.corner_node(f, k);
      e.rest = membrane_rest(mesh.X.row(mesh.F(f, 0)), mesh.X.row(mesh.F(f, 1)),
                             mesh.X.row(mesh.F(f, 2)));
      const double m3 = lm.density * lm.elastic.thickness * e.rest.area / 3.0;
      for (int n : e.nodes) model.mass[static_cast<std::size_t>(n)] += m3;
      model.elements.push_back(e);
    }
    add_layer_hinges(mesh, topo, l, off, lm.bending, model.hinges, model.hinge_sides);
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

void update_sheet_model(const SheetModel& before, const Scene& scene, const MaterialMesh& mesh,
                        const std::vector<LayerTopology>& layers, const MeshChange& change,
                        const std::vector<std::vector<int>>& kept, const VertexFans& fans,
                        std::vector<int>& spring_source, SheetModel& model) {
  model_nodes(scene, layers, model);
  const int L = static_cast<int>(layers.size());
  const int nf = mesh.num_faces();
  // Room to grow by an eighth, so that the cuts of many frames fit in the storage reused.
  auto reserve = [](auto& v, std::size_t n) {
    if (v.capacity() < n) v.reserve(n + n / 8);
  };
  reserve(model.elements, static_cast<std::size_t>(L) * static_cast<std::size_t>(nf));
  reserve(model.hinges, before.hinges.size() + 64);
  reserve(model.hinge_sides, before.hinges.size() + 64);
  reserve(model.springs, before.springs.size() + 64);
  const int nf_old = static_cast<int>(before.elements.size()) / std::max(before.num_layers(), 1);
  const std::vector<std::vector<int>> renumber = continuing_nodes(before, kept, L);

  for (int l = 0; l < L; ++l) {
    const auto layer = static_cast<std::size_t>(l);
    const int off = model.node_offset[layer], old_off = before.node_offset[layer];
    const LayerTopology& topo = layers[layer];
    update_layer_elements(before, mesh, topo, change, l, off, nf_old, model);
    update_layer_masses(before, mesh, change, kept[layer], l, off, old_off, model);
    update_layer_hinges(before, mesh, topo, change, fans, l, off, model);
  }
  update_springs(before, scene, mesh, layers, change, fans, renumber, spring_source, model);
}

}  // namespace lamina
