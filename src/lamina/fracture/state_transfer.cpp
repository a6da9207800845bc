#include "lamina/fracture/state_transfer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "lamina/fracture/crack_path.hpp"

namespace lamina {
namespace {

/// Barycentric coordinates of p in face f of mesh.
Vec3 barycentric(const MaterialMesh& mesh, int f, const Vec2& p) {
  const Vec2 a = mesh.X.row(mesh.F(f, 0)), b = mesh.X.row(mesh.F(f, 1)),
             c = mesh.X.row(mesh.F(f, 2));
  Mat2 m;
  m << b - a, c - a;
  const Vec2 s = m.inverse() * (p - a);
  return Vec3(1.0 - s.x() - s.y(), s.x(), s.y());
}

/// Finds the face of a mesh that contains a point: a uniform grid of face bounding boxes.
class FaceLocator {
 public:
  explicit FaceLocator(const MaterialMesh& mesh) : mesh_(mesh) {
    const int nf = mesh.num_faces();
    lo_ = mesh.X.colwise().minCoeff().transpose();
    const Vec2 hi = mesh.X.colwise().maxCoeff().transpose();
    const double area = std::max(mesh.total_area(), 1e-30);
    cell_ = std::max(std::sqrt(area / std::max(nf, 1)) * 2.0, 1e-9);
    nx_ = std::max(1, static_cast<int>(std::ceil((hi.x() - lo_.x()) / cell_)) + 1);
    ny_ = std::max(1, static_cast<int>(std::ceil((hi.y() - lo_.y()) / cell_)) + 1);
    std::vector<std::pair<int, int>> entries;  // (cell, face)
    for (int f = 0; f < nf; ++f) {
      Vec2 fmin = mesh.X.row(mesh.F(f, 0)), fmax = fmin;
      for (int k = 1; k < 3; ++k) {
        fmin = fmin.cwiseMin(Vec2(mesh.X.row(mesh.F(f, k))));
        fmax = fmax.cwiseMax(Vec2(mesh.X.row(mesh.F(f, k))));
      }
      const int x0 = cx(fmin.x()), x1 = cx(fmax.x()), y0 = cy(fmin.y()), y1 = cy(fmax.y());
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) entries.emplace_back(y * nx_ + x, f);
    }
    std::sort(entries.begin(), entries.end());
    start_.assign(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
    for (const auto& e : entries) ++start_[static_cast<std::size_t>(e.first) + 1];
    for (std::size_t i = 1; i < start_.size(); ++i) start_[i] += start_[i - 1];
    face_.reserve(entries.size());
    for (const auto& e : entries) face_.push_back(e.second);
  }

  /// The face whose smallest barycentric coordinate of p is largest (inside if ≥ 0).
  int locate(const Vec2& p) const {
    const int c = cy(p.y()) * nx_ + cx(p.x());
    int best = -1;
    double best_min = -std::numeric_limits<double>::infinity();
    for (int i = start_[static_cast<std::size_t>(c)]; i < start_[static_cast<std::size_t>(c) + 1];
         ++i) {
      const int f = face_[static_cast<std::size_t>(i)];
      const double m = barycentric(mesh_, f, p).minCoeff();
      if (m > best_min) {
        best_min = m;
        best = f;
      }
    }
    if (best_min < -1e-9) {
      // Outside every face of its cell (a point on the domain's edge, rounded out): the best
      // face of the whole mesh.
      for (int f = 0; f < mesh_.num_faces(); ++f) {
        const double m = barycentric(mesh_, f, p).minCoeff();
        if (m > best_min) {
          best_min = m;
          best = f;
        }
      }
    }
    return best;
  }

 private:
  int cx(double x) const { return std::clamp(static_cast<int>((x - lo_.x()) / cell_), 0, nx_ - 1); }
  int cy(double y) const { return std::clamp(static_cast<int>((y - lo_.y()) / cell_), 0, ny_ - 1); }

  const MaterialMesh& mesh_;
  Vec2 lo_;
  double cell_ = 1.0;
  int nx_ = 1, ny_ = 1;
  std::vector<int> start_, face_;
};

/// Where corner k of new face f was before the change: the old face on the same side of every
/// cut, the corner of it at the same vertex (−1 for a vertex that is new), and the
/// barycentric coordinates of the vertex in that old face.
struct OldCorner {
  int face = -1;
  int corner = -1;
  Vec3 bary = Vec3::Zero();
};

/// The old corner of a new face corner. A new vertex is looked up on a grid of all old faces,
/// or, after a local change, among the old faces at the vertices of the faces that went (the
/// only faces that can hold it, or touch it within rounding); the grid is the fallback for a
/// point outside all of those.
class CornerMap {
 public:
  CornerMap(const MaterialMesh& before, const MaterialMesh& after, const VertexFans& old_fans,
            std::vector<int> candidates = {}, bool local = false)
      : before_(before),
        after_(after),
        fans_(old_fans),
        candidates_(std::move(candidates)),
        local_(local) {}

  OldCorner find(int f, int k) const {
    const int v = after_.F(f, k);
    const Vec2 p = after_.X.row(v);
    const Vec2 c = (after_.X.row(after_.F(f, 0)) + after_.X.row(after_.F(f, 1)) +
                    after_.X.row(after_.F(f, 2))) /
                   3.0;
    // A point just inside the new face next to its corner lies in the old face on the same
    // side of every cut through the vertex.
    const Vec2 q = p + 1e-4 * (c - p);
    OldCorner oc;
    const std::int64_t id = after_.vertex_id[static_cast<std::size_t>(v)];
    const auto it = std::lower_bound(before_.vertex_id.begin(), before_.vertex_id.end(), id);
    if (it != before_.vertex_id.end() && *it == id) {
      const int ov = static_cast<int>(it - before_.vertex_id.begin());
      double best_min = -std::numeric_limits<double>::infinity();
      for (const int* g = fans_.faces_begin(ov); g != fans_.faces_end(ov); ++g) {
        const double m = barycentric(before_, *g, q).minCoeff();
        if (m > best_min) {
          best_min = m;
          oc.face = *g;
        }
      }
      for (int j = 0; j < 3; ++j)
        if (before_.F(oc.face, j) == ov) oc.corner = j;
      oc.bary = Vec3::Zero();
      oc.bary[oc.corner] = 1.0;
      return oc;
    }
    oc.face = -1;
    if (local_) {
      double best_min = -std::numeric_limits<double>::infinity();
      for (const int g : candidates_) {
        const double m = barycentric(before_, g, q).minCoeff();
        if (m > best_min) {
          best_min = m;
          oc.face = g;
        }
      }
      if (best_min < -1e-9) oc.face = -1;
    }
    if (oc.face < 0) {
      if (!locator_) locator_ = std::make_unique<FaceLocator>(before_);
      oc.face = locator_->locate(q);
    }
    oc.bary = barycentric(before_, oc.face, p);
    return oc;
  }

 private:
  const MaterialMesh& before_;
  const MaterialMesh& after_;
  const VertexFans& fans_;
  std::vector<int> candidates_;  ///< sorted old faces
  bool local_ = false;
  mutable std::unique_ptr<FaceLocator> locator_;
};

/// x and v of new node n from its old corner: the old node's state, or interpolated.
void carry_node(const SheetView& before, const LayerTopology& old_topo, int old_off,
                const OldCorner& oc, int n, TransferredState& out) {
  if (oc.corner >= 0) {
    const int o = old_off + old_topo.corner_node(oc.face, oc.corner);
    out.x.row(n) = before.x.row(o);
    out.v.row(n) = before.v.row(o);
    out.source_node[static_cast<std::size_t>(n)] = o;
    return;
  }
  Vec3 x = Vec3::Zero(), v = Vec3::Zero();
  for (int j = 0; j < 3; ++j) {
    const int o = old_off + old_topo.corner_node(oc.face, j);
    x += oc.bary[j] * before.x.row(o).transpose();
    v += oc.bary[j] * before.v.row(o).transpose();
  }
  out.x.row(n) = x.transpose();
  out.v.row(n) = v.transpose();
}

/// Whether the old spring a–b is alive (a pair with no spring counts as alive). The springs
/// are sorted by (a, b).
bool alive_between(const std::vector<Spring>& springs, int a, int b) {
  const auto it = std::lower_bound(
      springs.begin(), springs.end(), std::make_pair(a, b),
      [](const Spring& s, const std::pair<int, int>& k) { return std::make_pair(s.a, s.b) < k; });
  return it == springs.end() || it->a != a || it->b != b || it->alive;
}

/// The state of spring s of the new model whose upper node has the old corner `oc`.
bool spring_alive(const SheetView& before, const SheetModel& model, const TransferredState& out,
                  std::size_t s, const OldCorner& oc) {
  const Spring& sp = model.springs[s];
  const std::size_t upper =
      static_cast<std::size_t>(model.node_layer[static_cast<std::size_t>(sp.a)]);
  const int ou = before.model.node_offset[upper], od = before.model.node_offset[upper + 1];
  const std::vector<Spring>& old = before.model.springs;
  if (oc.corner >= 0) {
    const int sb = out.source_node[static_cast<std::size_t>(sp.b)];
    return alive_between(
        old, out.source_node[static_cast<std::size_t>(sp.a)],
        sb >= 0 ? sb : od + before.layers[upper + 1].corner_node(oc.face, oc.corner));
  }
  bool alive = true;
  for (int j = 0; j < 3; ++j)
    alive = alive && alive_between(old, ou + before.layers[upper].corner_node(oc.face, j),
                                   od + before.layers[upper + 1].corner_node(oc.face, j));
  return alive;
}

}  // namespace

TransferredState transfer_state(const SheetView& before, const MaterialMesh& mesh,
                                const std::vector<LayerTopology>& layers, const SheetModel& model) {
  const VertexFans old_fans(before.mesh, 1);
  const CornerMap corners(before.mesh, mesh, old_fans);
  const int N = model.num_nodes();
  TransferredState out;
  out.x.resize(N, 3);
  out.v.resize(N, 3);
  out.source_node.assign(static_cast<std::size_t>(N), -1);
  std::vector<char> done(static_cast<std::size_t>(N), 0);

  // Old corner of the first face corner of every new node (the wedge's faces all lie on one
  // side of the cuts, so any of them gives the same old side).
  std::vector<OldCorner> node_corner(static_cast<std::size_t>(N));
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const int off = model.node_offset[l];
    const LayerTopology& topo = layers[l];
    for (int f = 0; f < mesh.num_faces(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int n = off + topo.corner_node(f, k);
        if (done[static_cast<std::size_t>(n)]) continue;
        done[static_cast<std::size_t>(n)] = 1;
        node_corner[static_cast<std::size_t>(n)] = corners.find(f, k);
        carry_node(before, before.layers[l], before.model.node_offset[l],
                   node_corner[static_cast<std::size_t>(n)], n, out);
      }
  }

  // Springs: the old spring between the two old nodes on the same side, or, at a new vertex,
  // alive only where all three springs of the old face were.
  out.spring_alive.resize(model.springs.size());
  for (std::size_t s = 0; s < model.springs.size(); ++s)
    out.spring_alive[s] = spring_alive(before, model, out, s,
                                       node_corner[static_cast<std::size_t>(model.springs[s].a)])
                              ? 1
                              : 0;
  return out;
}

TransferredState transfer_state(const SheetView& before, const MaterialMesh& mesh,
                                const std::vector<LayerTopology>& layers, const SheetModel& model,
                                const ChangeMap& map) {
  // The old faces a new vertex can lie in or touch: those at the vertices of the faces that
  // went.
  std::vector<int> candidates;
  for (int g = 0; g < before.mesh.num_faces(); ++g) {
    if (map.change.new_face[static_cast<std::size_t>(g)] >= 0) continue;
    for (int k = 0; k < 3; ++k) {
      const int v = before.mesh.F(g, k);
      candidates.insert(candidates.end(), map.old_fans.faces_begin(v), map.old_fans.faces_end(v));
    }
  }
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  const CornerMap corners(before.mesh, mesh, map.old_fans, std::move(candidates), true);

  const int N = model.num_nodes();
  TransferredState out;
  out.x.resize(N, 3);
  out.v.resize(N, 3);
  out.source_node.assign(static_cast<std::size_t>(N), -1);
  std::vector<OldCorner> node_corner(static_cast<std::size_t>(N));
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const int off = model.node_offset[l], old_off = before.model.node_offset[l];
    const LayerTopology& topo = layers[l];
    for (int n = 0; n < topo.num_nodes(); ++n) {
      const int g = off + n;
      const int o = map.kept[l][static_cast<std::size_t>(n)];
      if (o >= 0) {
        out.x.row(g) = before.x.row(old_off + o);
        out.v.row(g) = before.v.row(old_off + o);
        out.source_node[static_cast<std::size_t>(g)] = old_off + o;
        continue;
      }
      // The node's first corner in face order: at its vertex, its smallest face.
      const int v = topo.node_vertex[static_cast<std::size_t>(n)];
      for (const int* f = map.fans.faces_begin(v); f != map.fans.faces_end(v); ++f) {
        const int k = mesh.corner_of(*f, v);
        if (topo.corner_node(*f, k) != n) continue;
        node_corner[static_cast<std::size_t>(g)] = corners.find(*f, k);
        break;
      }
      carry_node(before, before.layers[l], old_off, node_corner[static_cast<std::size_t>(g)], g,
                 out);
    }
  }
  out.spring_alive.resize(model.springs.size());
  for (std::size_t s = 0; s < model.springs.size(); ++s) {
    const int src = map.spring_source[s];
    out.spring_alive[s] =
        (src >= 0 ? before.model.springs[static_cast<std::size_t>(src)].alive
                  : spring_alive(before, model, out, s,
                                 node_corner[static_cast<std::size_t>(model.springs[s].a)]))
            ? 1
            : 0;
  }
  return out;
}

}  // namespace lamina
