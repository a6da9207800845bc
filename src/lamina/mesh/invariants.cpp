#include "lamina/mesh/invariants.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <sstream>
#include <tuple>

#include "lamina/mesh/mesh_edges.hpp"

namespace lamina {
namespace {

/// Collects problems, keeping the report readable when one defect repeats many times.
class Problems {
 public:
  explicit Problems(InvariantReport& report) : report_(report) {}
  ~Problems() {
    if (dropped_ > 0)
      report_.problems.push_back("... and " + std::to_string(dropped_) + " more problems");
  }
  template <class... Parts>
  void add(const Parts&... parts) {
    if (report_.problems.size() >= kMax) {
      ++dropped_;
      return;
    }
    std::ostringstream s;
    (s << ... << parts);
    report_.problems.push_back(s.str());
  }

 private:
  static constexpr std::size_t kMax = 50;
  InvariantReport& report_;
  std::size_t dropped_ = 0;
};

const char* kind_name(EdgeKind k) {
  switch (k) {
    case EdgeKind::Boundary:
      return "boundary";
    case EdgeKind::Cut:
      return "cut";
    case EdgeKind::PreCut:
      return "pre-cut";
  }
  return "unknown";
}

/// Union–find over corners for the fan check.
int find_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

}  // namespace

std::string InvariantReport::summary() const {
  if (problems.empty()) return "all invariants hold";
  std::string s = std::to_string(problems.size()) + " problem(s):";
  for (const std::string& p : problems) s += "\n  " + p;
  return s;
}

namespace {

/// Vertices: one stable id each, all distinct, finite coordinates.
void check_vertices(const MaterialMesh& mesh, Problems& bad) {
  const int nv = mesh.num_vertices();
  if (mesh.vertex_id.size() != static_cast<std::size_t>(nv))
    bad.add("vertex_id has ", mesh.vertex_id.size(), " entries for ", nv, " vertices");
  std::vector<std::int64_t> ids = mesh.vertex_id;
  std::sort(ids.begin(), ids.end());
  for (std::size_t i = 1; i < ids.size(); ++i)
    if (ids[i] == ids[i - 1]) bad.add("stable id ", ids[i], " is used twice");
  for (int v = 0; v < nv; ++v)
    if (!mesh.X.row(v).allFinite()) bad.add("vertex ", v, " has a non-finite coordinate");
}

/// Faces: indices in range, three distinct vertices, counter-clockwise; and every vertex on
/// some face.
void check_faces(const MaterialMesh& mesh, Problems& bad) {
  const int nv = mesh.num_vertices();
  const int nf = mesh.num_faces();
  std::vector<int> uses(static_cast<std::size_t>(std::max(nv, 0)), 0);
  for (int f = 0; f < nf; ++f) {
    bool in_range = true;
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.F(f, k);
      if (v < 0 || v >= nv) {
        bad.add("face ", f, " corner ", k, " has vertex ", v, ", outside [0, ", nv, ")");
        in_range = false;
      } else {
        ++uses[v];
      }
    }
    if (!in_range) continue;
    if (mesh.F(f, 0) == mesh.F(f, 1) || mesh.F(f, 1) == mesh.F(f, 2) ||
        mesh.F(f, 0) == mesh.F(f, 2)) {
      bad.add("face ", f, " repeats a vertex");
      continue;
    }
    const double a = mesh.face_area(f);
    if (!(a > 0.0)) bad.add("face ", f, " has signed area ", a, " (expected > 0, CCW)");
  }
  for (int v = 0; v < nv; ++v)
    if (uses[v] == 0) bad.add("vertex ", v, " belongs to no face");
}

/// Edges: at most two faces, and two faces run along a shared edge in opposite directions.
/// Returns the number of faces on each edge (lo, hi).
std::map<std::pair<int, int>, int> check_edges(const MaterialMesh& mesh, Problems& bad) {
  const std::vector<EdgeSide> sides = sorted_edge_sides(mesh.F, mesh.num_vertices());
  std::map<std::pair<int, int>, int> face_count;
  for (std::size_t i = 0; i < sides.size();) {
    std::size_t j = i;
    while (j < sides.size() && sides[j].lo == sides[i].lo && sides[j].hi == sides[i].hi) ++j;
    const int count = static_cast<int>(j - i);
    face_count[{sides[i].lo, sides[i].hi}] = count;
    if (count > 2) bad.add("edge ", sides[i].lo, "-", sides[i].hi, " has ", count, " faces");
    if (count == 2) {
      const EdgeSide &s = sides[i], &t = sides[i + 1];
      if (mesh.F(s.face, s.corner) == mesh.F(t.face, t.corner))
        bad.add("faces ", s.face, " and ", t.face, " disagree on orientation along edge ", s.lo,
                "-", s.hi);
    }
    i = j;
  }
  return face_count;
}

/// Constrained edges: real mesh edges (by `face_count`), marks that fit the layers, face
/// counts by kind. Returns the index of each listed edge (lo, hi).
std::map<std::pair<int, int>, int> check_constrained_edges(
    const MaterialMesh& mesh, int num_layers, const std::map<std::pair<int, int>, int>& face_count,
    Problems& bad) {
  const int nv = mesh.num_vertices();
  const std::uint32_t layer_bits =
      num_layers >= 32 ? ~std::uint32_t{0} : ((std::uint32_t{1} << std::max(num_layers, 0)) - 1u);
  std::map<std::pair<int, int>, int> seen;
  for (std::size_t e = 0; e < mesh.edges.size(); ++e) {
    const ConstrainedEdge& ce = mesh.edges[e];
    if (ce.va < 0 || ce.va >= nv || ce.vb < 0 || ce.vb >= nv) {
      bad.add("constrained edge ", e, " (", ce.va, ", ", ce.vb, ") is out of range");
      continue;
    }
    if (ce.va >= ce.vb) bad.add("constrained edge ", e, " has va ", ce.va, " >= vb ", ce.vb);
    const std::pair<int, int> key{std::min(ce.va, ce.vb), std::max(ce.va, ce.vb)};
    if (!seen.emplace(key, static_cast<int>(e)).second)
      bad.add("constrained edge ", key.first, "-", key.second, " is listed twice");
    const auto found = face_count.find(key);
    const int count = found == face_count.end() ? 0 : found->second;
    if (count == 0) {
      bad.add("constrained edge ", key.first, "-", key.second, " is not an edge of the mesh");
      continue;
    }
    if ((ce.layer_mask & ~layer_bits) != 0)
      bad.add("constrained edge ", key.first, "-", key.second, " has mask ", ce.layer_mask,
              " beyond ", num_layers, " layers");
    if (ce.kind == EdgeKind::Boundary) {
      if (ce.layer_mask != 0)
        bad.add("boundary edge ", key.first, "-", key.second, " carries mask ", ce.layer_mask);
      if (count != 1)
        bad.add("boundary edge ", key.first, "-", key.second, " has ", count, " faces");
    } else if (ce.kind == EdgeKind::Cut || ce.kind == EdgeKind::PreCut) {
      if (ce.layer_mask == 0)
        bad.add(kind_name(ce.kind), " edge ", key.first, "-", key.second, " is cut in no layer");
      if (count != 2)
        bad.add(kind_name(ce.kind), " edge ", key.first, "-", key.second, " has ", count,
                " faces (expected 2)");
    } else {
      bad.add("constrained edge ", key.first, "-", key.second, " has an unknown kind");
    }
  }
  return seen;
}

/// Every check of check_material_mesh, each problem found added to `bad`.
void check_material_mesh_into(const MaterialMesh& mesh, int num_layers, double expected_area,
                              Problems& bad) {
  check_vertices(mesh, bad);
  check_faces(mesh, bad);
  const std::map<std::pair<int, int>, int> face_count = check_edges(mesh, bad);
  const std::map<std::pair<int, int>, int> seen =
      check_constrained_edges(mesh, num_layers, face_count, bad);
  // The mesh's border is exactly the outline and holes.
  for (const auto& [key, count] : face_count) {
    if (count != 1) continue;
    const auto it = seen.find(key);
    if (it == seen.end() || mesh.edges[it->second].kind != EdgeKind::Boundary)
      bad.add("border edge ", key.first, "-", key.second, " is not a boundary constraint");
  }

  if (expected_area > 0.0) {
    const double area = mesh.total_area();
    if (!(std::abs(area - expected_area) <= 1e-9 * expected_area))
      bad.add("total area ", area, " differs from expected ", expected_area);
  }
}

/// Ranges: nodes at valid vertices, corners at valid nodes of their own vertex, every node
/// used. Returns whether every corner's node is in range.
bool check_layer_ranges(const MaterialMesh& mesh, const LayerTopology& topo, Problems& bad) {
  const int nv = mesh.num_vertices();
  const int nf = mesh.num_faces();
  const int nn = topo.num_nodes();
  for (int n = 0; n < nn; ++n)
    if (topo.node_vertex[n] < 0 || topo.node_vertex[n] >= nv)
      bad.add("node ", n, " has vertex ", topo.node_vertex[n], ", outside [0, ", nv, ")");
  std::vector<char> used(static_cast<std::size_t>(nn), 0);
  bool ranges_ok = true;
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int n = topo.corner_node(f, k);
      if (n < 0 || n >= nn) {
        bad.add("face ", f, " corner ", k, " has node ", n, ", outside [0, ", nn, ")");
        ranges_ok = false;
        continue;
      }
      used[n] = 1;
      if (topo.node_vertex[n] != mesh.F(f, k))
        bad.add("face ", f, " corner ", k, " is at vertex ", mesh.F(f, k), " but its node ", n,
                " belongs to vertex ", topo.node_vertex[n]);
    }
  for (int n = 0; n < nn; ++n)
    if (!used[n]) bad.add("node ", n, " is used by no face corner");
  return ranges_ok;
}

/// Marks: two faces across an edge not cut in this layer share both endpoint nodes.
void check_layer_marks(const MaterialMesh& mesh, const LayerTopology& topo, int layer,
                       Problems& bad) {
  const std::vector<EdgeSide> sides = sorted_edge_sides(mesh.F, mesh.num_vertices());
  const ConstrainedEdgeLookup constrained(mesh.edges);
  auto node_at = [&](int f, int v) {
    for (int k = 0; k < 3; ++k)
      if (mesh.F(f, k) == v) return topo.corner_node(f, k);
    return -1;
  };
  for (std::size_t i = 0; i + 1 < sides.size(); ++i) {
    const EdgeSide &s = sides[i], &t = sides[i + 1];
    if (s.lo != t.lo || s.hi != t.hi) continue;
    const int ce = constrained.find(s.lo, s.hi);
    if (ce >= 0 && is_cut_in_layer(mesh.edges[ce], layer)) continue;
    for (int v : {s.lo, s.hi})
      if (node_at(s.face, v) != node_at(t.face, v))
        bad.add("faces ", s.face, " and ", t.face, " are joined across uncut edge ", s.lo, "-",
                s.hi, " but have different nodes at vertex ", v);
  }
}

/// World mesh: no edge between two nodes with more than two faces, and each node's
/// corners form one fan (connected through world edges at that node).
void check_layer_fans(const LayerTopology& topo, int layer, int nf, Problems& bad) {
  const int nn = topo.num_nodes();
  std::vector<std::tuple<int, int, int, int>> world;  // (lo node, hi node, face, corner)
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = topo.corner_node(f, k), b = topo.corner_node(f, (k + 1) % 3);
      world.emplace_back(std::min(a, b), std::max(a, b), f, k);
    }
  std::sort(world.begin(), world.end());
  std::vector<int> parent(static_cast<std::size_t>(3 * nf));
  std::iota(parent.begin(), parent.end(), 0);
  auto unite = [&](int a, int b) {
    a = find_root(parent, a);
    b = find_root(parent, b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  };
  auto corner_of = [&](int f, int node) {
    for (int k = 0; k < 3; ++k)
      if (topo.corner_node(f, k) == node) return 3 * f + k;
    return -1;
  };
  for (std::size_t i = 0; i < world.size();) {
    std::size_t j = i;
    while (j < world.size() && std::get<0>(world[j]) == std::get<0>(world[i]) &&
           std::get<1>(world[j]) == std::get<1>(world[i]))
      ++j;
    const int a = std::get<0>(world[i]), b = std::get<1>(world[i]);
    if (j - i > 2)
      bad.add("layer ", layer, " edge between nodes ", a, " and ", b, " has ", j - i, " faces");
    for (std::size_t m = i + 1; m < j; ++m) {
      const int f = std::get<2>(world[i]), g = std::get<2>(world[m]);
      unite(corner_of(f, a), corner_of(g, a));
      unite(corner_of(f, b), corner_of(g, b));
    }
    i = j;
  }
  std::vector<int> fan_root(static_cast<std::size_t>(nn), -1);
  std::vector<char> reported(static_cast<std::size_t>(nn), 0);
  for (int c = 0; c < 3 * nf; ++c) {
    const int n = topo.corner_node(c / 3, c % 3);
    const int r = find_root(parent, c);
    if (fan_root[n] < 0) {
      fan_root[n] = r;
    } else if (fan_root[n] != r && !reported[n]) {
      reported[n] = 1;
      bad.add("layer ", layer, " node ", n, " (vertex ", topo.node_vertex[n],
              ") has faces in more than one fan");
    }
  }
}

/// Every check of check_layer_topology, each problem found added to `bad`; the later checks
/// only run when the arrays are in range.
void check_layer_topology_into(const MaterialMesh& mesh, const LayerTopology& topo, int layer,
                               Problems& bad) {
  const int nf = mesh.num_faces();
  if (topo.corner_node.rows() != nf) {
    bad.add("corner_node has ", topo.corner_node.rows(), " rows for ", nf, " faces");
    return;
  }
  if (!check_layer_ranges(mesh, topo, bad)) return;
  check_layer_marks(mesh, topo, layer, bad);
  check_layer_fans(topo, layer, nf, bad);
}

}  // namespace

InvariantReport check_material_mesh(const MaterialMesh& mesh, int num_layers,
                                    double expected_area) {
  InvariantReport report;
  {
    Problems bad(report);
    check_material_mesh_into(mesh, num_layers, expected_area, bad);
  }
  return report;
}

InvariantReport check_layer_topology(const MaterialMesh& mesh, const LayerTopology& topo,
                                     int layer) {
  InvariantReport report;
  {
    Problems bad(report);
    check_layer_topology_into(mesh, topo, layer, bad);
  }
  return report;
}

}  // namespace lamina
