#include "lamina/mesh/layer_topology.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <tuple>

#include "lamina/mesh/mesh_edges.hpp"

namespace lamina {
namespace {

/// Union–find with path halving; the smaller index becomes the root so results do not
/// depend on the order of unions.
class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(static_cast<std::size_t>(n)) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int find(int x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (b < a) std::swap(a, b);
    parent_[b] = a;
  }

 private:
  std::vector<int> parent_;
};

}  // namespace

LayerTopology build_layer_topology(const MaterialMesh& mesh, int layer) {
  const int nf = mesh.num_faces();
  const int nv = mesh.num_vertices();
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k)
      if (mesh.F(f, k) < 0 || mesh.F(f, k) >= nv)
        throw std::invalid_argument("build_layer_topology: face " + std::to_string(f) +
                                    " has vertex index out of range");

  // Join corners across every edge that is not cut in this layer: the two faces on it meet
  // at both of its endpoints. Corner c = 3f + k.
  DisjointSets corners(3 * nf);
  const std::vector<EdgeSide> sides = sorted_edge_sides(mesh.F, nv);
  const ConstrainedEdgeLookup constrained(mesh.edges);
  for (std::size_t i = 0; i < sides.size();) {
    std::size_t j = i;
    while (j < sides.size() && sides[j].lo == sides[i].lo && sides[j].hi == sides[i].hi) ++j;
    const int ce = constrained.find(sides[i].lo, sides[i].hi);
    const bool cut = ce >= 0 && is_cut_in_layer(mesh.edges[ce], layer);
    if (!cut) {
      // Corner of face s at vertex v: the side's own corner or the next one.
      auto corner_at = [&](const EdgeSide& s, int v) {
        const int k = mesh.F(s.face, s.corner) == v ? s.corner : (s.corner + 1) % 3;
        return 3 * s.face + k;
      };
      for (std::size_t a = i + 1; a < j; ++a) {
        corners.unite(corner_at(sides[i], sides[i].lo), corner_at(sides[a], sides[i].lo));
        corners.unite(corner_at(sides[i], sides[i].hi), corner_at(sides[a], sides[i].hi));
      }
    }
    i = j;
  }

  // Number the wedges by (vertex, smallest face). Since the root is the smallest corner of
  // its set, the root's face is the wedge's smallest face.
  std::vector<std::tuple<int, int, int>> wedges;  // (vertex, root face, root corner)
  for (int c = 0; c < 3 * nf; ++c)
    if (corners.find(c) == c) wedges.emplace_back(mesh.F(c / 3, c % 3), c / 3, c);
  std::sort(wedges.begin(), wedges.end());
  std::vector<int> node_of_root(static_cast<std::size_t>(3 * nf), -1);
  LayerTopology topo;
  topo.node_vertex.resize(wedges.size());
  for (std::size_t n = 0; n < wedges.size(); ++n) {
    node_of_root[std::get<2>(wedges[n])] = static_cast<int>(n);
    topo.node_vertex[n] = std::get<0>(wedges[n]);
  }
  topo.corner_node.resize(nf, 3);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) topo.corner_node(f, k) = node_of_root[corners.find(3 * f + k)];
  return topo;
}

namespace {

/// Whether the material edge u–v is cut in `layer` (edges are sorted by (va, vb)).
bool edge_cut_in_layer(const MaterialMesh& mesh, int u, int v, int layer) {
  const auto key = std::minmax(u, v);
  const auto it = std::lower_bound(mesh.edges.begin(), mesh.edges.end(), key,
                                   [](const ConstrainedEdge& e, const std::pair<int, int>& k) {
                                     return std::make_pair(e.va, e.vb) < k;
                                   });
  return it != mesh.edges.end() && it->va == key.first && it->vb == key.second &&
         is_cut_in_layer(*it, layer);
}

}  // namespace

LayerTopology update_layer_topology(const LayerTopology& before, const MaterialMesh& mesh,
                                    const MeshChange& change, const VertexFans& fans, int layer,
                                    std::vector<int>& kept) {
  const int nf = mesh.num_faces(), nv = mesh.num_vertices();
  // The old nodes of each old vertex are consecutive (numbered by vertex first).
  std::vector<int> old_start(static_cast<std::size_t>(change.old_vertices) + 1, 0);
  for (int v : before.node_vertex) ++old_start[static_cast<std::size_t>(v) + 1];
  for (std::size_t v = 0; v + 1 < old_start.size(); ++v) old_start[v + 1] += old_start[v];

  LayerTopology topo;
  topo.corner_node.resize(nf, 3);
  topo.node_vertex.reserve(before.node_vertex.size() + 16);
  kept.clear();
  kept.reserve(before.node_vertex.size() + 16);
  std::vector<int> renumber(before.node_vertex.size(), -1);
  // At a touched vertex: the corners of its fan joined across its edges not cut in the layer
  // (as build_layer_topology joins them), in wedges numbered by their smallest face.
  std::vector<int> parent;
  std::vector<std::pair<int, int>> ends;  // (other end of an edge at v, fan position)
  for (int v = 0; v < nv; ++v) {
    if (!change.touched[static_cast<std::size_t>(v)]) {
      for (int o = old_start[static_cast<std::size_t>(v)];
           o < old_start[static_cast<std::size_t>(v) + 1]; ++o) {
        renumber[static_cast<std::size_t>(o)] = topo.num_nodes();
        kept.push_back(o);
        topo.node_vertex.push_back(v);
      }
      continue;
    }
    const int* fan = fans.faces_begin(v);
    const int d = static_cast<int>(fans.faces_end(v) - fan);
    parent.resize(static_cast<std::size_t>(d));
    ends.clear();
    for (int i = 0; i < d; ++i) {
      parent[static_cast<std::size_t>(i)] = i;
      const int f = fan[i];
      const int k = mesh.corner_of(f, v);
      ends.emplace_back(mesh.F(f, (k + 1) % 3), i);
      ends.emplace_back(mesh.F(f, (k + 2) % 3), i);
    }
    std::sort(ends.begin(), ends.end());
    auto find = [&parent](int x) {
      while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)];
      return x;
    };
    for (std::size_t a = 0; a < ends.size();) {
      std::size_t b = a + 1;
      while (b < ends.size() && ends[b].first == ends[a].first) ++b;
      if (b - a > 1 && !edge_cut_in_layer(mesh, v, ends[a].first, layer))
        for (std::size_t c = a + 1; c < b; ++c) {
          const int ra = find(ends[a].second), rc = find(ends[c].second);
          parent[static_cast<std::size_t>(std::max(ra, rc))] = std::min(ra, rc);
        }
      a = b;
    }
    // The fan is in face order, so a root (the smallest position of its set) is the wedge's
    // smallest face, and roots come in the order the wedges are numbered.
    std::vector<int> node_of(static_cast<std::size_t>(d), -1);
    for (int i = 0; i < d; ++i)
      if (find(i) == i) {
        node_of[static_cast<std::size_t>(i)] = topo.num_nodes();
        kept.push_back(-1);
        topo.node_vertex.push_back(v);
      }
    for (int i = 0; i < d; ++i) {
      const int f = fan[i];
      const int k = mesh.corner_of(f, v);
      topo.corner_node(f, k) = node_of[static_cast<std::size_t>(find(i))];
    }
  }
  // Corners at untouched vertices: their faces are old ones, with the same corner order.
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      if (change.touched[static_cast<std::size_t>(mesh.F(f, k))]) continue;
      const int g = change.old_face[static_cast<std::size_t>(f)];
      if (g < 0) throw std::logic_error("update_layer_topology: a new face at an untouched vertex");
      topo.corner_node(f, k) = renumber[static_cast<std::size_t>(before.corner_node(g, k))];
    }
  return topo;
}

int count_fragments(const MaterialMesh& mesh, const LayerTopology& topo) {
  const int nf = mesh.num_faces();
  if (topo.corner_node.rows() != nf)
    throw std::invalid_argument("count_fragments: topology has " +
                                std::to_string(topo.corner_node.rows()) + " faces, mesh has " +
                                std::to_string(nf));
  // Faces that share a node belong to one piece.
  DisjointSets faces(nf);
  std::vector<int> first_face(static_cast<std::size_t>(topo.num_nodes()), -1);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int n = topo.corner_node(f, k);
      if (n < 0 || n >= topo.num_nodes())
        throw std::invalid_argument("count_fragments: node index out of range");
      if (first_face[n] < 0)
        first_face[n] = f;
      else
        faces.unite(first_face[n], f);
    }
  int pieces = 0;
  for (int f = 0; f < nf; ++f) pieces += faces.find(f) == f;
  return pieces;
}

}  // namespace lamina
