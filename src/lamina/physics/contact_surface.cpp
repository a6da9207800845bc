#include "lamina/physics/contact_surface.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace lamina {
namespace {

/// Squared distance from material point p to segment ab.
double point_segment2(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (p - a - t * d).squaredNorm();
}

/// Squared distance from material point p to triangle abc (zero inside).
double point_triangle2(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  auto side = [](const Vec2& o, const Vec2& u, const Vec2& w) {
    return (u.x() - o.x()) * (w.y() - o.y()) - (u.y() - o.y()) * (w.x() - o.x());
  };
  const double s0 = side(a, b, p), s1 = side(b, c, p), s2 = side(c, a, p);
  if ((s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0)) return 0.0;
  return std::min({point_segment2(p, a, b), point_segment2(p, b, c), point_segment2(p, c, a)});
}

/// Squared distance between material segments ab and cd (zero if they cross).
double segment_segment2(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  auto orient = [](const Vec2& o, const Vec2& u, const Vec2& w) {
    return (u.x() - o.x()) * (w.y() - o.y()) - (u.y() - o.y()) * (w.x() - o.x());
  };
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a),
               o4 = orient(c, d, b);
  if (((o1 > 0) != (o2 > 0)) && ((o3 > 0) != (o4 > 0))) return 0.0;
  return std::min({point_segment2(a, c, d), point_segment2(b, c, d), point_segment2(c, a, b),
                   point_segment2(d, a, b)});
}

/// Within a layer, primitives closer in material space than this many gaps are neighbours,
/// not contacts: a plate thicker than its triangles would otherwise push itself apart. Where
/// one lies on a cut, so are primitives closer than the longest edge among them: the
/// triangles at a crack's tip, small and crumpled, with the lips they just left at zero
/// distance, are the membrane's to hold; stopping their paths there only stretched the tip.
constexpr double kRestExclusion = 2.0;

bool shares_node(const std::array<int, 3>& f, int n) { return f[0] == n || f[1] == n || f[2] == n; }

}  // namespace

double ContactSurface::gap(int a, int b) const {
  const double sum =
      node_radius[static_cast<std::size_t>(a)] + node_radius[static_cast<std::size_t>(b)];
  const int la = node_layer[static_cast<std::size_t>(a)];
  const int lb = node_layer[static_cast<std::size_t>(b)];
  if (la == lb) return sum;
  return std::min(sum, layer_gap * std::abs(la - lb));
}

ContactSurface contact_surface(const SheetModel& model, const MaterialMesh& mesh,
                               const std::vector<std::array<int, 3>>& faces,
                               const std::vector<double>& layer_radius, double layer_gap) {
  ContactSurface s;
  const int n = model.num_nodes();
  s.faces = faces;
  s.node_layer = model.node_layer;
  s.layer_gap = layer_gap;
  // Material points: vertices at the same material coordinates, bit for bit, are one point
  // (a cut duplicates its vertices where they stand).
  const int nv = mesh.num_vertices();
  std::vector<int> by_position(static_cast<std::size_t>(nv));
  std::iota(by_position.begin(), by_position.end(), 0);
  std::sort(by_position.begin(), by_position.end(), [&](int a, int b) {
    const double ax = mesh.X(a, 0), bx = mesh.X(b, 0);
    if (ax != bx) return ax < bx;
    const double ay = mesh.X(a, 1), by = mesh.X(b, 1);
    return ay != by ? ay < by : a < b;
  });
  std::vector<int> vertex_point(static_cast<std::size_t>(nv), 0);
  int points = 0;
  for (int k = 0; k < nv; ++k) {
    const int v = by_position[static_cast<std::size_t>(k)];
    const bool same =
        k > 0 && mesh.X.row(v) == mesh.X.row(by_position[static_cast<std::size_t>(k - 1)]);
    if (k > 0 && !same) ++points;
    vertex_point[static_cast<std::size_t>(v)] = points;
  }
  s.node_point.resize(static_cast<std::size_t>(n));
  s.on_cut.assign(static_cast<std::size_t>(n), 0);
  s.node_uv.resize(n, 2);
  s.node_radius.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const int v = model.node_vertex[static_cast<std::size_t>(i)];
    s.node_point[static_cast<std::size_t>(i)] = vertex_point[static_cast<std::size_t>(v)];
    s.node_uv.row(i) = mesh.X.row(v);
    s.node_radius[static_cast<std::size_t>(i)] =
        layer_radius[static_cast<std::size_t>(model.node_layer[static_cast<std::size_t>(i)])];
  }
  // A node is on a cut when another node of its layer stands at its material point.
  const std::size_t num_points = static_cast<std::size_t>(points) + 1;
  const int layers =
      n == 0 ? 0 : *std::max_element(model.node_layer.begin(), model.node_layer.end()) + 1;
  std::vector<int> at_point(num_points * static_cast<std::size_t>(layers), 0);
  auto slot = [&](int i) {
    return static_cast<std::size_t>(model.node_layer[static_cast<std::size_t>(i)]) * num_points +
           static_cast<std::size_t>(s.node_point[static_cast<std::size_t>(i)]);
  };
  for (int i = 0; i < n; ++i) ++at_point[slot(i)];
  for (int i = 0; i < n; ++i) s.on_cut[static_cast<std::size_t>(i)] = at_point[slot(i)] > 1;
  // Edges, each once, and each face's reach.
  s.face_reach.resize(faces.size());
  s.face_centre.resize(static_cast<Eigen::Index>(faces.size()), 2);
  s.edges.reserve(3 * faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f) {
    double reach = 0.0;
    for (int k = 0; k < 3; ++k) {
      const int a = faces[f][static_cast<std::size_t>(k)];
      const int b = faces[f][static_cast<std::size_t>((k + 1) % 3)];
      s.edges.push_back({std::min(a, b), std::max(a, b)});
      reach = std::max(reach, (s.node_uv.row(a) - s.node_uv.row(b)).norm());
    }
    s.face_reach[f] = reach;
    s.face_centre.row(static_cast<Eigen::Index>(f)) =
        (s.node_uv.row(faces[f][0]) + s.node_uv.row(faces[f][1]) + s.node_uv.row(faces[f][2])) /
        3.0;
  }
  std::sort(s.edges.begin(), s.edges.end());
  s.edges.erase(std::unique(s.edges.begin(), s.edges.end()), s.edges.end());
  s.face_edges.resize(faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = faces[f][static_cast<std::size_t>(k)];
      const int b = faces[f][static_cast<std::size_t>((k + 1) % 3)];
      const std::array<int, 2> e{std::min(a, b), std::max(a, b)};
      s.face_edges[f][static_cast<std::size_t>(k)] =
          static_cast<int>(std::lower_bound(s.edges.begin(), s.edges.end(), e) - s.edges.begin());
    }
  s.held.assign(static_cast<std::size_t>(n), 0);
  mark_held_nodes(model, s);
  return s;
}

void mark_held_nodes(const SheetModel& model, ContactSurface& surface) {
  std::fill(surface.held.begin(), surface.held.end(), 0);
  for (const Spring& sp : model.springs) {
    if (!sp.alive) continue;
    surface.held[static_cast<std::size_t>(sp.a)] = 1;
    surface.held[static_cast<std::size_t>(sp.b)] = 1;
  }
}

bool vertex_face_pair(const ContactSurface& s, int n, int f) {
  const std::array<int, 3>& face = s.faces[static_cast<std::size_t>(f)];
  if (shares_node(face, n)) return false;
  const int ln = s.node_layer[static_cast<std::size_t>(n)];
  const int lf = s.node_layer[static_cast<std::size_t>(face[0])];
  if (ln == lf) {
    const int p = s.node_point[static_cast<std::size_t>(n)];
    for (int c : face)
      if (s.node_point[static_cast<std::size_t>(c)] == p) return false;
    bool cut = s.on_cut[static_cast<std::size_t>(n)] != 0;
    for (int c : face) cut = cut || s.on_cut[static_cast<std::size_t>(c)] != 0;
    const double near = std::max(kRestExclusion * s.gap(n, face[0]),
                                 cut ? s.face_reach[static_cast<std::size_t>(f)] : 0.0);
    return point_triangle2(s.node_uv.row(n), s.node_uv.row(face[0]), s.node_uv.row(face[1]),
                           s.node_uv.row(face[2])) >= near * near;
  }
  bool held = s.held[static_cast<std::size_t>(n)] != 0;
  for (int c : face) held = held || s.held[static_cast<std::size_t>(c)] != 0;
  if (!held) return true;
  const double reach = s.face_reach[static_cast<std::size_t>(f)];
  const double d2 = point_triangle2(s.node_uv.row(n), s.node_uv.row(face[0]),
                                    s.node_uv.row(face[1]), s.node_uv.row(face[2]));
  return d2 > reach * reach;
}

bool edge_edge_pair(const ContactSurface& s, int e, int g) {
  const std::array<int, 2>& a = s.edges[static_cast<std::size_t>(e)];
  const std::array<int, 2>& b = s.edges[static_cast<std::size_t>(g)];
  if (a[0] == b[0] || a[0] == b[1] || a[1] == b[0] || a[1] == b[1]) return false;
  const int la = s.node_layer[static_cast<std::size_t>(a[0])];
  const int lb = s.node_layer[static_cast<std::size_t>(b[0])];
  if (la == lb) {
    for (int i : a)
      for (int j : b)
        if (s.node_point[static_cast<std::size_t>(i)] == s.node_point[static_cast<std::size_t>(j)])
          return false;
    bool cut = false;
    for (int i : {a[0], a[1], b[0], b[1]}) cut = cut || s.on_cut[static_cast<std::size_t>(i)] != 0;
    const double near = std::max(kRestExclusion * s.gap(a[0], b[0]),
                                 cut ? std::max((s.node_uv.row(a[0]) - s.node_uv.row(a[1])).norm(),
                                                (s.node_uv.row(b[0]) - s.node_uv.row(b[1])).norm())
                                     : 0.0);
    return segment_segment2(s.node_uv.row(a[0]), s.node_uv.row(a[1]), s.node_uv.row(b[0]),
                            s.node_uv.row(b[1])) >= near * near;
  }
  const bool held =
      s.held[static_cast<std::size_t>(a[0])] || s.held[static_cast<std::size_t>(a[1])] ||
      s.held[static_cast<std::size_t>(b[0])] || s.held[static_cast<std::size_t>(b[1])];
  if (!held) return true;
  const Vec2 a0 = s.node_uv.row(a[0]), a1 = s.node_uv.row(a[1]);
  const Vec2 b0 = s.node_uv.row(b[0]), b1 = s.node_uv.row(b[1]);
  const double reach = std::max((a1 - a0).norm(), (b1 - b0).norm());
  return segment_segment2(a0, a1, b0, b1) > reach * reach;
}

bool faces_may_touch(const ContactSurface& s, int f, int g) {
  const std::array<int, 3>& a = s.faces[static_cast<std::size_t>(f)];
  const std::array<int, 3>& b = s.faces[static_cast<std::size_t>(g)];
  const double reach =
      s.face_reach[static_cast<std::size_t>(f)] + s.face_reach[static_cast<std::size_t>(g)];
  const double apart = (s.face_centre.row(f) - s.face_centre.row(g)).norm();
  if (s.node_layer[static_cast<std::size_t>(a[0])] == s.node_layer[static_cast<std::size_t>(b[0])])
    return apart + reach >= kRestExclusion * s.gap(a[0], b[0]);
  bool held = false;
  for (int n : a) held = held || s.held[static_cast<std::size_t>(n)];
  for (int n : b) held = held || s.held[static_cast<std::size_t>(n)];
  if (!held) return true;
  return apart > reach;
}

bool face_face_pair(const ContactSurface& s, int f, int g) {
  const std::array<int, 3>& a = s.faces[static_cast<std::size_t>(f)];
  const std::array<int, 3>& b = s.faces[static_cast<std::size_t>(g)];
  for (int i : a)
    if (shares_node(b, i)) return false;
  if (s.node_layer[static_cast<std::size_t>(a[0])] != s.node_layer[static_cast<std::size_t>(b[0])])
    return true;
  for (int i : a)
    for (int j : b)
      if (s.node_point[static_cast<std::size_t>(i)] == s.node_point[static_cast<std::size_t>(j)])
        return false;
  return true;
}

}  // namespace lamina
