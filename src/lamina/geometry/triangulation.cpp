// The only translation unit of lamina that includes CGAL (DESIGN §2): everything CGAL stays
// behind Triangulation::Impl.
#include "lamina/geometry/triangulation.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_plus_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mesh_2/Refine_edges_visitor.h>
#include <CGAL/Mesh_2/Refine_edges_with_clusters.h>
#include <CGAL/Mesh_2/Refine_faces.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "lamina/core/error.hpp"

namespace lamina {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

/// A vertex's stable id. CGAL creates vertices on its own (Steiner points, intersections), so
/// the default is "none yet" rather than an uninitialised integer.
struct StableId {
  std::int64_t value = -1;
  int row = -1;  ///< the vertex's row in the last extraction (−1: not in it)
};

using VertexBase =
    CGAL::Triangulation_vertex_base_with_info_2<StableId, Kernel,
                                                CGAL::Delaunay_mesh_vertex_base_2<Kernel>>;
/// Whether a face's in-domain mark is set. CGAL default-constructs every face it makes, so a
/// face made by an edit is known to be unmarked, and only those need marking after a cut.
struct DomainMarked {
  bool known = false;
  int row = -1;  ///< the face's row in the last extraction (−1: not in it)
};

using FaceBase = CGAL::Triangulation_face_base_with_info_2<DomainMarked, Kernel,
                                                           CGAL::Delaunay_mesh_face_base_2<Kernel>>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::Exact_predicates_tag>;
using Cdtp = CGAL::Constrained_triangulation_plus_2<Cdt>;
using Point = Kernel::Point_2;
using VertexHandle = Cdtp::Vertex_handle;
using FaceHandle = Cdtp::Face_handle;
using ConstraintId = Cdtp::Constraint_id;

/// What an input constraint is: its kind and the layers it is cut in.
struct Mark {
  std::uint32_t mask = 0;
  EdgeKind kind = EdgeKind::Boundary;
};

/// The mark of a sub-edge covered by several constraints. A boundary wins (nothing lies on
/// its far side, so it carries no mask); otherwise the layers add up and a notch outranks a
/// run-time cut.
Mark merge(const Mark& a, const Mark& b) {
  if (a.kind == EdgeKind::Boundary || b.kind == EdgeKind::Boundary) return {0, EdgeKind::Boundary};
  const EdgeKind kind =
      (a.kind == EdgeKind::PreCut || b.kind == EdgeKind::PreCut) ? EdgeKind::PreCut : EdgeKind::Cut;
  return {a.mask | b.mask, kind};
}

Point to_point(const Vec2& p) { return Point(p.x(), p.y()); }
Vec2 to_vec(const Point& p) { return Vec2(p.x(), p.y()); }

struct ConstraintIdHash {
  std::size_t operator()(const ConstraintId& c) const {
    return std::hash<const void*>()(static_cast<const void*>(c.vl_ptr()));
  }
};

struct HandleHash {
  template <class Handle>
  std::size_t operator()(const Handle& h) const {
    return std::hash<const void*>()(static_cast<const void*>(&*h));
  }
};

/// The shortest constrained edge Delaunay refinement may still split when a point encroaches
/// it (RefineOptions::keep_below). CGAL builds its conformity test by default construction,
/// so the bound is passed beside it; refinement runs on one thread at a time per
/// triangulation, and the bound is set for the length of one refine() call.
thread_local double g_keep_below2 = 0.0;

/// Gabriel conformity, except that a constrained edge shorter than keep_below counts as
/// conforming whatever encroaches it.
struct ConformingUnlessShort : CGAL::Mesh_2::Is_locally_conforming_Gabriel<Cdtp> {
  using Base = CGAL::Mesh_2::Is_locally_conforming_Gabriel<Cdtp>;
  static bool is_short(const VertexHandle& va, const VertexHandle& vb) {
    return CGAL::squared_distance(va->point(), vb->point()) < g_keep_below2;
  }
  bool operator()(const Cdtp& tr, const FaceHandle& fh, int i) const {
    const VertexHandle va = fh->vertex(Cdtp::cw(i)), vb = fh->vertex(Cdtp::ccw(i));
    return is_short(va, vb) || Base::operator()(tr, fh, i);
  }
  bool operator()(const Cdtp& tr, const VertexHandle& va, const VertexHandle& vb) const {
    return is_short(va, vb) || Base::operator()(tr, va, vb);
  }
  bool operator()(const Cdtp& tr, const FaceHandle& fh, int i, const Point& p) const {
    const VertexHandle va = fh->vertex(Cdtp::cw(i)), vb = fh->vertex(Cdtp::ccw(i));
    return is_short(va, vb) || Base::operator()(tr, fh, i, p);
  }
  bool operator()(const Cdtp& tr, const VertexHandle& va, const VertexHandle& vb,
                  const Point& p) const {
    return is_short(va, vb) || Base::operator()(tr, va, vb, p);
  }
};

/// Refinement's rule for one face, shared by SizingCriteria and by coarsening's check of the
/// holes it leaves: IMPERATIVELY_BAD when the longest edge exceeds min(max_edge, h(centroid)),
/// BAD when the sine² of the smallest angle is below b (unless the shortest edge is below
/// keep_below), else NOT_BAD. `sine` and `size` get CGAL's quality pair: the sine² (1 for a
/// face too large) and longest² / target².
CGAL::Mesh_2::Face_badness face_badness(const Point& pa, const Point& pb, const Point& pc, double b,
                                        double max_edge, const SizingField* h, double keep_below2,
                                        double& sine, double& size) {
  double l[3] = {CGAL::squared_distance(pb, pc), CGAL::squared_distance(pc, pa),
                 CGAL::squared_distance(pa, pb)};
  std::sort(l, l + 3);

  // Size: longest edge against the local target length.
  double target = max_edge;
  if (h != nullptr && *h) {
    const Vec2 centroid((pa.x() + pb.x() + pc.x()) / 3.0, (pa.y() + pb.y() + pc.y()) / 3.0);
    const double local = (*h)(centroid);
    if (!(local > 0.0) || !std::isfinite(local))
      throw std::invalid_argument("Triangulation: sizing field returned " + std::to_string(local) +
                                  ", expected a positive length");
    target = std::min(target, local);
  }
  size = l[2] / (target * target);
  if (size > 1.0) {
    sine = 1.0;  // the sine is irrelevant for a face that must be split anyway
    return CGAL::Mesh_2::IMPERATIVELY_BAD;
  }

  // Shape: sin² of the smallest angle, which lies between the two longest edges. A triangle
  // already finer than keep_below is left as it is.
  const double twice_area = 2.0 * CGAL::area(pa, pb, pc);
  sine = twice_area * twice_area / (l[2] * l[1]);
  if (l[0] < keep_below2) return CGAL::Mesh_2::NOT_BAD;
  return sine < b ? CGAL::Mesh_2::BAD : CGAL::Mesh_2::NOT_BAD;
}

/// Size and shape criteria: a face is imperatively bad when its longest edge exceeds
/// min(max_edge, h(centroid)) and bad when its smallest angle has sin² below b.
class SizingCriteria : public CGAL::Delaunay_mesh_size_criteria_2<Cdtp> {
  using ShapeBase = CGAL::Delaunay_mesh_criteria_2<Cdtp>;
  using SizeBase = CGAL::Delaunay_mesh_size_criteria_2<Cdtp>;

 public:
  // The shape criteria are a virtual base, so this class must construct them itself.
  SizingCriteria(double b, double max_edge, const SizingField* h, double keep_below,
                 const Geom_traits& traits)
      : ShapeBase(b, traits), SizeBase(b, max_edge, traits), h_(h), keep_below_(keep_below) {}

  class Is_bad : public SizeBase::Is_bad {
   public:
    Is_bad(double b, double max_edge, const SizingField* h, double keep_below,
           const Geom_traits& traits)
        : SizeBase::Is_bad(b, max_edge, traits),
          max_edge_(max_edge),
          h_(h),
          keep_below2_(keep_below * keep_below) {}

    /// The mesher also ranks stored qualities; keep the base rule for that.
    CGAL::Mesh_2::Face_badness operator()(const Quality q) const {
      return SizeBase::Is_bad::operator()(q);
    }

    CGAL::Mesh_2::Face_badness operator()(const Cdtp::Face_handle& fh, Quality& q) const {
      return face_badness(fh->vertex(0)->point(), fh->vertex(1)->point(), fh->vertex(2)->point(),
                          this->B, max_edge_, h_, keep_below2_, q.first, q.second);
    }

   private:
    double max_edge_;
    const SizingField* h_;
    double keep_below2_;
  };

  Is_bad is_bad_object() const {
    return Is_bad(this->bound(), size_bound(), h_, keep_below_, this->traits);
  }

 private:
  const SizingField* h_;
  double keep_below_;
};

/// Throws std::invalid_argument naming Triangulation::`who` for options refinement cannot use.
void check_options(const RefineOptions& options, const std::string& who) {
  const std::string where = "Triangulation::" + who + ": ";
  if (!(options.max_edge > 0.0) || !std::isfinite(options.max_edge))
    throw std::invalid_argument(where + "max_edge must be positive, got " +
                                std::to_string(options.max_edge));
  // Delaunay refinement terminates for b ≤ 0.125 (≈ 20.7°); above that it may run forever.
  if (!(options.shape_bound_b >= 0.0 && options.shape_bound_b <= 0.125))
    throw std::invalid_argument(where + "shape_bound_b must lie in [0, 0.125], got " +
                                std::to_string(options.shape_bound_b));
  if (!(options.keep_below >= 0.0) || !std::isfinite(options.keep_below))
    throw std::invalid_argument(where + "keep_below must be ≥ 0, got " +
                                std::to_string(options.keep_below));
}

/// A crossing of a new segment with an existing constrained sub-edge c–d.
struct Crossing {
  double t = 0.0;  ///< position along the new segment, 0 at its start
  Point p;         ///< the crossing point, computed on c–d
  VertexHandle c, d;
};

}  // namespace

struct Triangulation::Impl {
  Cdtp cdt;
  int num_layers = 1;
  std::int64_t next_id = 0;
  /// Kind and layer mask of every inserted constraint. Sub-edges created by splits keep
  /// their parent constraints in contexts(va, vb), so this map never needs updating. It is
  /// looked up for every constrained edge of every extract, so it is hashed (a tree of
  /// pointers cost a cache miss per level) and never iterated.
  std::unordered_map<ConstraintId, Mark, ConstraintIdHash> marks;
  /// What the last extraction produced. The rows it gave every vertex and face are kept in
  /// their infos, so the next extraction can keep what an edit left alone (extract_after).
  struct Extracted {
    bool valid = false;
    std::int64_t next_id = 0;  ///< every vertex it holds has a smaller id
    int vertices = 0, faces = 0;
  };
  mutable Extracted extracted;

  std::uint32_t all_layers() const {
    return num_layers >= 32 ? ~std::uint32_t{0} : ((std::uint32_t{1} << num_layers) - 1u);
  }

  /// Inserts p (or finds the vertex already there) and gives a new vertex the next id.
  VertexHandle insert_point(const Point& p) {
    const VertexHandle v = cdt.insert(p);
    if (v->info().value < 0) v->info().value = next_id++;
    return v;
  }

  /// Gives ids to vertices CGAL made (Steiner points, intersections), in coordinate order so
  /// that the numbering depends on the geometry only.
  void assign_missing_ids() {
    std::vector<VertexHandle> fresh;
    for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v)
      if (v->info().value < 0) fresh.push_back(v);
    std::sort(fresh.begin(), fresh.end(), [](const VertexHandle& a, const VertexHandle& b) {
      return std::make_pair(a->point().x(), a->point().y()) <
             std::make_pair(b->point().x(), b->point().y());
    });
    for (const VertexHandle& v : fresh) v->info().value = next_id++;
  }

  /// Inserts the constraint a–b, records its mark and returns its id (null for a == b).
  /// CGAL keeps a separate context per constraint even when the edge is already
  /// constrained, so marks add up on shared edges.
  ConstraintId add_constraint(VertexHandle a, VertexHandle b, const Mark& mark) {
    if (a == b) return ConstraintId(nullptr);
    const ConstraintId cid = cdt.insert_constraint(a, b);
    if (cid != ConstraintId(nullptr)) marks[cid] = mark;
    return cid;
  }

  /// The merged mark of the constrained sub-edge a–b.
  Mark edge_mark(VertexHandle a, VertexHandle b) const {
    bool first = true;
    Mark m;
    for (auto it = cdt.contexts_begin(a, b); it != cdt.contexts_end(a, b); ++it) {
      const auto found = marks.find(it->id());
      const Mark here = found == marks.end() ? Mark{} : found->second;
      m = first ? here : merge(m, here);
      first = false;
    }
    return m;
  }

  /// In-domain marks by nesting depth: crossing a boundary constraint (outline or hole)
  /// enters or leaves the material, crossing a cut or notch does not. Needs no seed points.
  /// With `check`, compares instead of marking: true when every face already has its mark.
  bool mark_domain(bool check = false) {
    if (cdt.dimension() < 2) return true;
    bool same = true;
    std::unordered_map<FaceHandle, int, HandleHash> depth;
    depth.reserve(cdt.number_of_faces() * 2 + 8);
    std::deque<FaceHandle> current{cdt.infinite_face()}, next;
    depth[cdt.infinite_face()] = 0;
    for (int level = 0; !current.empty(); ++level) {
      while (!current.empty()) {
        const FaceHandle f = current.front();
        current.pop_front();
        if (check) {
          same = same && f->info().known && f->is_in_domain() == (level % 2 == 1);
        } else {
          f->set_in_domain(level % 2 == 1);
          f->info().known = true;
        }
        for (int i = 0; i < 3; ++i) {
          const FaceHandle n = f->neighbor(i);
          if (depth.count(n) != 0) continue;
          const bool wall =
              f->is_constrained(i) &&
              edge_mark(f->vertex(Cdtp::cw(i)), f->vertex(Cdtp::ccw(i))).kind == EdgeKind::Boundary;
          if (wall) {
            // Reached later from the next level unless a path without a wall gets there first.
            next.push_back(n);
          } else {
            depth[n] = level;
            current.push_back(n);
          }
        }
      }
      for (const FaceHandle& n : next) {
        if (depth.count(n) != 0) continue;
        depth[n] = level + 1;
        current.push_back(n);
      }
      next.clear();
    }
    return same;
  }

  /// The in-domain marks of the faces not known to be marked, from their marked neighbours:
  /// the same across a cut, a notch or an unconstrained edge, the opposite across a boundary.
  /// Delaunay flips never cross a constraint, so away from the vertices an edit inserted the
  /// faces CGAL kept keep their marks. Falls back to mark_domain() if some face has no marked
  /// neighbour to go by.
  void mark_new_faces() {
    if (cdt.dimension() < 2) return;
    std::vector<FaceHandle> pending;
    for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f)
      if (!f->info().known) pending.push_back(f);
    while (!pending.empty()) {
      std::size_t kept = 0;
      for (const FaceHandle& f : pending) {
        bool marked = false;
        for (int i = 0; i < 3 && !marked; ++i) {
          const FaceHandle n = f->neighbor(i);
          if (!n->info().known) continue;
          const bool wall =
              f->is_constrained(i) &&
              edge_mark(f->vertex(Cdtp::cw(i)), f->vertex(Cdtp::ccw(i))).kind == EdgeKind::Boundary;
          f->set_in_domain(wall != n->is_in_domain());
          f->info().known = marked = true;
        }
        if (!marked) pending[kept++] = f;
      }
      if (kept == pending.size()) {
        mark_domain();
        return;
      }
      pending.resize(kept);
    }
  }

  /// The existing vertex nearest to p within `snap` (ties to the smaller id), or none.
  VertexHandle nearest_within(const Point& p, double snap) const {
    VertexHandle best;
    double best_d2 = 0.0;
    for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
      const double d2 = CGAL::squared_distance(v->point(), p);
      if (d2 >= snap * snap) continue;
      if (best == VertexHandle() || d2 < best_d2 ||
          (d2 == best_d2 && v->info().value < best->info().value)) {
        best = v;
        best_d2 = d2;
      }
    }
    return best;
  }

  /// The end of a new segment at p: an existing vertex closer than `snap`, else the foot of
  /// p on a constrained edge closer than `snap` (so a crack that nearly reaches a boundary or
  /// another cut ends exactly on it instead of leaving a sliver), else a new vertex at p.
  VertexHandle snap_or_insert(const Point& p, double snap) {
    const VertexHandle near = nearest_within(p, snap);
    if (near != VertexHandle()) return near;
    VertexHandle c, d;
    Point foot;
    double best = snap;
    for (auto it = cdt.subconstraints_begin(); it != cdt.subconstraints_end(); ++it) {
      const Vec2 A = to_vec(it->first.first->point()), B = to_vec(it->first.second->point());
      const Vec2 P = to_vec(p);
      const double t = std::clamp((P - A).dot(B - A) / (B - A).squaredNorm(), 0.0, 1.0);
      const Vec2 F = A + t * (B - A);
      const double dist = (P - F).norm();
      if (dist < best) {
        best = dist;
        c = it->first.first;
        d = it->first.second;
        foot = to_point(F);
      }
    }
    if (c == VertexHandle()) return insert_point(p);
    if (std::sqrt(CGAL::squared_distance(foot, c->point())) < snap) return c;
    if (std::sqrt(CGAL::squared_distance(foot, d->point())) < snap) return d;
    FaceHandle f;
    int i = 0;
    const VertexHandle v =
        cdt.is_edge(c, d, f, i) ? cdt.insert(foot, Cdtp::EDGE, f, i) : cdt.insert(foot);
    if (v->info().value < 0) v->info().value = next_id++;
    return v;
  }

  /// The vertex not on `path` closest to the segment p–q, if closer than `snap`, with its
  /// foot strictly between p and q; else none.
  VertexHandle nearest_to_segment(VertexHandle p, VertexHandle q, double snap,
                                  const std::vector<VertexHandle>& path) const {
    const Vec2 P = to_vec(p->point()), Q = to_vec(q->point());
    const Vec2 PQ = Q - P;
    const double len2 = PQ.squaredNorm();
    VertexHandle best;
    double best_d2 = snap * snap;
    // A vertex outside the segment's box grown by 2·snap is more than snap from it even
    // after rounding: it is passed over before any arithmetic.
    const Vec2 lo = P.cwiseMin(Q).array() - 2.0 * snap, hi = P.cwiseMax(Q).array() + 2.0 * snap;
    for (auto it = cdt.finite_vertices_begin(); it != cdt.finite_vertices_end(); ++it) {
      const VertexHandle v = it;
      const Vec2 V = to_vec(v->point());
      if (V.x() < lo.x() || V.x() > hi.x() || V.y() < lo.y() || V.y() > hi.y()) continue;
      if (std::find(path.begin(), path.end(), v) != path.end()) continue;
      const double t = (V - P).dot(PQ) / len2;
      if (!(t > 0.0 && t < 1.0)) continue;
      const double d2 = (V - (P + t * PQ)).squaredNorm();
      if (d2 < best_d2 ||
          (d2 == best_d2 && best != VertexHandle() && v->info().value < best->info().value)) {
        best = v;
        best_d2 = d2;
      }
    }
    return best;
  }

  /// The path of a new segment a–b through existing vertices: every vertex closer than `snap`
  /// to a piece of the path joins it. A vertex left a rounding error beside a constraint
  /// (a crossing point on an older cut the new one runs along) would make a sliver that no
  /// refinement can remove, so the cut goes through such vertices instead of past them.
  std::vector<VertexHandle> route_through_vertices(VertexHandle a, VertexHandle b,
                                                   double snap) const {
    std::vector<VertexHandle> path{a, b};
    if (!(snap > 0.0)) return path;
    // Each round adds a vertex that is not on the path yet, so this ends.
    for (std::size_t k = 0; k + 1 < path.size();) {
      const VertexHandle w = nearest_to_segment(path[k], path[k + 1], snap, path);
      if (w == VertexHandle()) {
        ++k;
        continue;
      }
      path.insert(path.begin() + static_cast<std::ptrdiff_t>(k) + 1, w);
    }
    return path;
  }

  /// Splits every constrained sub-edge that the piece p–q crosses properly, at the crossing
  /// point, and returns the crossing vertices in order from p to q.
  std::vector<VertexHandle> split_crossed_edges(VertexHandle p, VertexHandle q, double snap) {
    const Point pa = p->point(), pb = q->point();

    // Collect proper crossings with existing constrained sub-edges.
    std::vector<Crossing> crossings;
    // Two segments that cross properly have overlapping boxes: a sub-edge whose box lies
    // apart (compared exactly, on the stored coordinates) is passed over before the
    // predicates.
    const double lx = std::min(pa.x(), pb.x()), hx = std::max(pa.x(), pb.x());
    const double ly = std::min(pa.y(), pb.y()), hy = std::max(pa.y(), pb.y());
    for (auto it = cdt.subconstraints_begin(); it != cdt.subconstraints_end(); ++it) {
      const VertexHandle c = it->first.first, d = it->first.second;
      const Point &pc = c->point(), &pd = d->point();
      if (std::max(pc.x(), pd.x()) < lx || std::min(pc.x(), pd.x()) > hx ||
          std::max(pc.y(), pd.y()) < ly || std::min(pc.y(), pd.y()) > hy)
        continue;
      const auto oc = CGAL::orientation(pa, pb, pc), od = CGAL::orientation(pa, pb, pd);
      const auto oa = CGAL::orientation(pc, pd, pa), ob = CGAL::orientation(pc, pd, pb);
      if (oc == CGAL::COLLINEAR || od == CGAL::COLLINEAR || oc == od) continue;
      if (oa == CGAL::COLLINEAR || ob == CGAL::COLLINEAR || oa == ob) continue;
      const Vec2 A = to_vec(pa), B = to_vec(pb), C = to_vec(pc), D = to_vec(pd);
      auto cross = [](const Vec2& u, const Vec2& w) { return u.x() * w.y() - u.y() * w.x(); };
      const double sc = cross(B - A, C - A), sd = cross(B - A, D - A);
      const double s = std::clamp(sc / (sc - sd), 0.0, 1.0);
      const double ta = cross(D - C, A - C), tb = cross(D - C, B - C);
      Crossing x;
      x.t = ta / (ta - tb);
      x.p = to_point(C + s * (D - C));
      x.c = c;
      x.d = d;
      crossings.push_back(x);
    }
    std::sort(crossings.begin(), crossings.end(), [](const Crossing& x, const Crossing& y) {
      return std::make_pair(x.t, std::make_pair(x.p.x(), x.p.y())) <
             std::make_pair(y.t, std::make_pair(y.p.x(), y.p.y()));
    });

    // Split the crossed edges, reusing an end of the crossed edge closer than `snap`.
    std::vector<VertexHandle> split;
    for (const Crossing& x : crossings) {
      VertexHandle v;
      const double dc = std::sqrt(CGAL::squared_distance(x.p, x.c->point()));
      const double dd = std::sqrt(CGAL::squared_distance(x.p, x.d->point()));
      if (std::min(dc, dd) < snap) {
        v = dc <= dd ? x.c : x.d;
      } else {
        FaceHandle f;
        int i = 0;
        v = cdt.is_edge(x.c, x.d, f, i) ? cdt.insert(x.p, Cdtp::EDGE, f, i) : cdt.insert(x.p);
        if (v->info().value < 0) v->info().value = next_id++;
      }
      if (v != p && v != q && (split.empty() || v != split.back())) split.push_back(v);
    }
    return split;
  }

  /// Inserts the segment a–b as a chain of constraints. The path first goes through every
  /// existing vertex closer than `snap` to it; then each piece splits the constrained
  /// sub-edges it crosses. Epick cannot construct intersections exactly, so a crossing point
  /// is computed in double on the crossed edge and inserted into that edge topologically; a
  /// crossing closer than `snap` to an end of the crossed edge reuses that vertex instead.
  /// Returns the vertices along the chain from a to b, including existing vertices it passes
  /// through.
  std::vector<VertexHandle> insert_segment(VertexHandle a, VertexHandle b, const Mark& mark,
                                           double snap) {
    if (a == b) return {};
    const std::vector<VertexHandle> path = route_through_vertices(a, b, snap);
    std::vector<VertexHandle> chain{a};
    for (std::size_t k = 0; k + 1 < path.size(); ++k) {
      for (const VertexHandle& v : split_crossed_edges(path[k], path[k + 1], snap))
        if (v != chain.back()) chain.push_back(v);
      if (path[k + 1] != chain.back()) chain.push_back(path[k + 1]);
    }

    std::vector<VertexHandle> along{a};
    for (std::size_t k = 0; k + 1 < chain.size(); ++k) {
      const ConstraintId cid = add_constraint(chain[k], chain[k + 1], mark);
      if (cid == ConstraintId(nullptr)) continue;
      for (auto v = cdt.vertices_in_constraint_begin(cid); v != cdt.vertices_in_constraint_end(cid);
           ++v)
        if (*v != along.back()) along.push_back(*v);
    }
    return along;
  }
};

Triangulation::Triangulation(const Domain& domain, int num_layers) : impl_(new Impl) {
  if (num_layers < 1 || num_layers > 32)
    throw Error(ErrorKind::InvalidScene, "layers",
                "got " + std::to_string(num_layers) + " layers, expected 1 to 32");
  if (domain.outline.size() < 3)
    throw Error(ErrorKind::InvalidScene, "outline",
                "got " + std::to_string(domain.outline.size()) +
                    " points, expected a polygon of at least 3");
  auto check_finite = [](const Vec2& p, const std::string& where) {
    if (!p.allFinite()) throw Error(ErrorKind::InvalidScene, where, "non-finite coordinate");
  };
  Impl& m = *impl_;
  m.num_layers = num_layers;

  // Closed polygons (outline, then holes) as boundary constraints, one per edge.
  auto insert_loop = [&](const std::vector<Vec2>& loop, const std::string& where) {
    std::vector<VertexHandle> v;
    for (const Vec2& p : loop) {
      check_finite(p, where);
      v.push_back(m.insert_point(to_point(p)));
    }
    for (std::size_t i = 0; i < v.size(); ++i)
      m.add_constraint(v[i], v[(i + 1) % v.size()], Mark{0, EdgeKind::Boundary});
  };
  insert_loop(domain.outline, "outline");
  for (std::size_t h = 0; h < domain.holes.size(); ++h)
    insert_loop(domain.holes[h], "holes/" + std::to_string(h));

  // Notches are cut in every layer. Endpoints closer than a relative 1e-9 to an existing
  // vertex or edge (a notch starting on the outline) land exactly on it.
  double extent = 0.0;
  for (const Vec2& p : domain.outline) extent = std::max(extent, p.cwiseAbs().maxCoeff());
  const double tiny = 1e-9 * std::max(extent, 1e-300);
  for (std::size_t n = 0; n < domain.notches.size(); ++n) {
    const std::string where = "notches/" + std::to_string(n);
    std::array<VertexHandle, 2> end;
    for (int k = 0; k < 2; ++k) {
      check_finite(domain.notches[n][k], where);
      const Point p = to_point(domain.notches[n][k]);
      end[k] = m.snap_or_insert(p, tiny);
    }
    m.insert_segment(end[0], end[1], Mark{m.all_layers(), EdgeKind::PreCut}, tiny);
  }
  m.assign_missing_ids();
  m.mark_domain();
}

Triangulation::~Triangulation() = default;
Triangulation::Triangulation(Triangulation&&) noexcept = default;
Triangulation& Triangulation::operator=(Triangulation&&) noexcept = default;

int Triangulation::num_layers() const { return impl_->num_layers; }

bool Triangulation::domain_marks_hold() const { return impl_->mark_domain(true); }

void Triangulation::refine(const RefineOptions& options, const SizingField& h) {
  check_options(options, "refine");
  Impl& m = *impl_;
  if (m.cdt.dimension() < 2) return;
  m.mark_domain();
  SizingCriteria criteria(options.shape_bound_b, options.max_edge, h ? &h : nullptr,
                          options.keep_below, m.cdt.geom_traits());
  // A new mesher every time: a mesher does not notice edits made to the triangulation since
  // it was built. Both keep our in-domain marks (holes, outline) instead of seeds.
  if (options.keep_below > 0.0) {
    // Delaunay_mesher_2's levels with the conformity test that spares short edges.
    using Edges = CGAL::Mesh_2::Refine_edges_with_clusters<Cdtp, ConformingUnlessShort>;
    using Faces = CGAL::Mesh_2::Refine_faces<Cdtp, SizingCriteria, Edges>;
    struct KeepBelow {  // set for this call only, also when the sizing field throws
      explicit KeepBelow(double l) { g_keep_below2 = l * l; }
      ~KeepBelow() { g_keep_below2 = 0.0; }
    } keep(options.keep_below);
    CGAL::Null_mesher_level null_level;
    CGAL::Null_mesh_visitor null_visitor;
    CGAL::Mesh_2::Clusters<Cdtp> clusters(m.cdt);
    Edges edges(m.cdt, clusters, null_level);
    Faces faces(m.cdt, criteria, edges);
    CGAL::Mesh_2::Refine_edges_visitor_from_faces<Faces> visitor(faces, edges, null_visitor);
    CGAL::Delaunay_mesher_2<Cdtp, SizingCriteria>::propagate_marks(m.cdt.infinite_face(), false);
    clusters.create_clusters();
    edges.scan_triangulation();
    faces.scan_triangulation();
    faces.refine(visitor);
  } else {
    CGAL::Delaunay_mesher_2<Cdtp, SizingCriteria> mesher(m.cdt, criteria);
    mesher.init(true);
    mesher.refine_mesh();
  }
  m.assign_missing_ids();
  m.mark_domain();
}

std::vector<std::int64_t> Triangulation::insert_cut(const Vec2& a, const Vec2& b,
                                                    std::uint32_t layer_mask,
                                                    double snap_distance) {
  Impl& m = *impl_;
  if (layer_mask == 0 || (layer_mask & ~m.all_layers()) != 0)
    throw std::invalid_argument("Triangulation::insert_cut: layer mask " +
                                std::to_string(layer_mask) + " does not fit " +
                                std::to_string(m.num_layers) + " layers");
  if (!a.allFinite() || !b.allFinite())
    throw std::invalid_argument("Triangulation::insert_cut: non-finite endpoint");
  const double snap = std::max(0.0, snap_distance);

  // Snap both endpoints, then split what the segment crosses and insert the chain.
  std::array<VertexHandle, 2> end;
  const std::array<Vec2, 2> p{a, b};
  for (int k = 0; k < 2; ++k) {
    const Point q = to_point(p[k]);
    end[k] = m.snap_or_insert(q, snap);
  }
  const std::vector<VertexHandle> chain =
      m.insert_segment(end[0], end[1], Mark{layer_mask, EdgeKind::Cut}, snap);
  m.assign_missing_ids();
  // A point put on a boundary edge (a crossing, a snapped end) splits it by a flip across the
  // edge, which may carry a face CGAL kept to the edge's other side: the faces at the cut's
  // vertices are marked again with the faces CGAL made.
  for (const VertexHandle& v : chain) {
    auto f = m.cdt.incident_faces(v);
    const auto done = f;
    do f->info().known = false;
    while (++f != done);
  }
  m.mark_new_faces();

  std::vector<std::int64_t> ids;
  ids.reserve(chain.size());
  for (const VertexHandle& v : chain) ids.push_back(v->info().value);
  return ids;
}

namespace {

/// v's neighbours, counter-clockwise.
std::vector<VertexHandle> ring_of(const Cdtp& cdt, VertexHandle v) {
  std::vector<VertexHandle> ring;
  auto c = cdt.incident_vertices(v);
  const auto done = c;
  do ring.push_back(c);
  while (++c != done);
  return ring;
}

/// The stable ids of a ring, rotated to start at the smallest (−2 for the infinite vertex).
std::vector<std::int64_t> ring_ids(const Cdtp& cdt, const std::vector<VertexHandle>& ring) {
  std::vector<std::int64_t> ids;
  for (const VertexHandle& u : ring) ids.push_back(cdt.is_infinite(u) ? -2 : u->info().value);
  std::rotate(ids.begin(), std::min_element(ids.begin(), ids.end()), ids.end());
  return ids;
}

}  // namespace

CoarsenResult Triangulation::coarsen(const std::vector<std::int64_t>& candidates,
                                     const RefineOptions& options, const SizingField& h) {
  check_options(options, "coarsen");
  Impl& m = *impl_;
  CoarsenResult result;
  if (candidates.empty() || m.cdt.dimension() < 2) return result;
  std::unordered_map<std::int64_t, VertexHandle> by_id;
  by_id.reserve(static_cast<std::size_t>(m.cdt.number_of_vertices()));
  for (auto v = m.cdt.finite_vertices_begin(); v != m.cdt.finite_vertices_end(); ++v)
    by_id.emplace(v->info().value, v);
  // All checked before the first removal, so a bad list leaves the triangulation as it was.
  std::vector<VertexHandle> tried;
  tried.reserve(candidates.size());
  for (const std::int64_t id : candidates) {
    const auto it = by_id.find(id);
    if (it == by_id.end())
      throw std::invalid_argument("Triangulation::coarsen: no vertex has id " + std::to_string(id) +
                                  " (or it is listed twice)");
    if (m.cdt.are_there_incident_constraints(it->second))
      throw std::invalid_argument("Triangulation::coarsen: vertex " + std::to_string(id) +
                                  " lies on a constraint");
    tried.push_back(it->second);
    by_id.erase(it);
  }

  std::unordered_set<VertexHandle, HandleHash> touched;  // neighbours of removed vertices
  for (const VertexHandle& v : tried) {
    if (touched.count(v) != 0) continue;
    const Point p = v->point();
    const std::int64_t id = v->info().value;
    const std::vector<VertexHandle> ring = ring_of(m.cdt, v);
    // The hole's faces are the faces at the ring that are not there now.
    std::unordered_set<FaceHandle, HandleHash> kept;
    for (const VertexHandle& u : ring) {
      auto f = m.cdt.incident_faces(u);
      const auto fdone = f;
      do
        if (!f->has_vertex(v)) kept.insert(f);
      while (++f != fdone);
    }
    m.cdt.remove(v);
    bool good = true;
    for (const VertexHandle& u : ring) {
      auto f = m.cdt.incident_faces(u);
      const auto fdone = f;
      do {
        if (kept.count(f) != 0) continue;
        double sine = 0.0, size = 0.0;
        good = good && !m.cdt.is_infinite(f) &&
               face_badness(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point(),
                            options.shape_bound_b, options.max_edge, &h,
                            options.keep_below * options.keep_below, sine,
                            size) == CGAL::Mesh_2::NOT_BAD;
      } while (++f != fdone && good);
      if (!good) break;
    }
    if (good) {
      result.removed.push_back(id);
      result.changed = true;
      touched.insert(ring.begin(), ring.end());
      continue;
    }
    const VertexHandle back = m.cdt.insert(p);
    back->info().value = id;
    // Handles of the ring survive the removal; only their order around `back` may differ.
    if (ring_ids(m.cdt, ring_of(m.cdt, back)) != ring_ids(m.cdt, ring)) result.changed = true;
  }
  // Faces made by the removals and the reinsertions carry no in-domain mark yet.
  m.mark_domain();
  return result;
}

namespace {

/// `t` rotated to start at its smallest entry (a CCW face keeps its orientation).
std::array<int, 3> canonical(std::array<int, 3> t) {
  std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
  return t;
}

/// Face f's vertex rows from the last extraction, canonical.
std::array<int, 3> face_rows(const FaceHandle& f) {
  return canonical({f->vertex(0)->info().row, f->vertex(1)->info().row, f->vertex(2)->info().row});
}

/// Constrained edges next to at least one in-domain face, with merged marks, between the
/// vertices' rows (which every vertex of an in-domain face must have). The sub-constraints
/// come with their contexts, so no edge is looked up in CGAL's map.
void collect_edges(const Cdtp& cdt,
                   const std::unordered_map<ConstraintId, Mark, ConstraintIdHash>& marks,
                   MaterialMesh& mesh) {
  mesh.edges.clear();
  for (auto it = cdt.subconstraints_begin(); it != cdt.subconstraints_end(); ++it) {
    const VertexHandle va = it->first.first, vb = it->first.second;
    FaceHandle f;
    int i = 0;
    if (!cdt.is_edge(va, vb, f, i)) continue;
    const FaceHandle g = f->neighbor(i);
    const bool touches =
        (!cdt.is_infinite(f) && f->is_in_domain()) || (!cdt.is_infinite(g) && g->is_in_domain());
    if (!touches) continue;
    Mark mark;
    bool first = true;
    for (auto& context : *it->second) {
      const auto found = marks.find(context.id());
      const Mark here = found == marks.end() ? Mark{} : found->second;
      mark = first ? here : merge(mark, here);
      first = false;
    }
    ConstrainedEdge ce;
    ce.va = std::min(va->info().row, vb->info().row);
    ce.vb = std::max(va->info().row, vb->info().row);
    ce.layer_mask = mark.mask;
    ce.kind = mark.kind;
    mesh.edges.push_back(ce);
  }
  std::sort(mesh.edges.begin(), mesh.edges.end(),
            [](const ConstrainedEdge& x, const ConstrainedEdge& y) {
              return std::make_pair(x.va, x.vb) < std::make_pair(y.va, y.vb);
            });
}

/// Sorts the in-domain faces of `cdt` into those still holding an old row of `previous`
/// (`holder`, by row: the face has that row, and the vertices that row had: CGAL edits some
/// faces in place) and those the edits made (`fresh`). A face out of the domain loses its row.
void split_kept_and_fresh_faces(const Cdtp& cdt, const MaterialMesh& previous,
                                std::vector<FaceHandle>& holder, std::vector<FaceHandle>& fresh) {
  const int nf_old = previous.num_faces();
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) {
      f->info().row = -1;
      continue;
    }
    const int r = f->info().row;
    if (r >= 0 && r < nf_old && holder[static_cast<std::size_t>(r)] == FaceHandle()) {
      const std::array<int, 3> t = face_rows(f);
      if (t[0] >= 0 && t[0] == previous.F(r, 0) && t[1] == previous.F(r, 1) &&
          t[2] == previous.F(r, 2)) {
        holder[static_cast<std::size_t>(r)] = f;
        continue;
      }
    }
    fresh.push_back(f);
  }
}

/// The vertices the `fresh` faces bring in, into `added` sorted by id. The vertices must be
/// the old ones, all still on some face, and new ones with ids from `next_id` on: then the
/// old rows stay and the new ones follow in id order, as a whole extraction would number
/// them. Returns false otherwise (a vertex removed, one outside the domain brought in): then
/// the mesh must be extracted whole.
bool collect_added_vertices(const MaterialMesh& previous, const std::vector<FaceHandle>& holder,
                            const std::vector<FaceHandle>& fresh, std::int64_t next_id,
                            std::vector<VertexHandle>& added) {
  const int nv_old = previous.num_vertices(), nf_old = previous.num_faces();
  std::vector<char> on_face(static_cast<std::size_t>(nv_old), 0);
  for (int r = 0; r < nf_old; ++r)
    if (holder[static_cast<std::size_t>(r)] != FaceHandle())
      for (int k = 0; k < 3; ++k) on_face[static_cast<std::size_t>(previous.F(r, k))] = 1;
  constexpr int kCollected = -2;
  for (const FaceHandle& f : fresh)
    for (int k = 0; k < 3; ++k) {
      const VertexHandle v = f->vertex(k);
      const int row = v->info().row;
      if (row >= nv_old) return false;
      if (row >= 0) {
        on_face[static_cast<std::size_t>(row)] = 1;
      } else if (row != kCollected) {
        if (v->info().value < next_id) return false;
        v->info().row = kCollected;
        added.push_back(v);
      }
    }
  if (std::find(on_face.begin(), on_face.end(), 0) != on_face.end()) return false;
  std::sort(added.begin(), added.end(), [](const VertexHandle& a, const VertexHandle& b) {
    return a->info().value < b->info().value;
  });
  return true;
}

/// A mesh of `nv` vertices: those of `previous` in their rows, then the `added` ones, each
/// given its new row.
MaterialMesh mesh_with_added_vertices(const MaterialMesh& previous,
                                      const std::vector<VertexHandle>& added, int nv) {
  const int nv_old = previous.num_vertices();
  MaterialMesh mesh;
  mesh.X.resize(nv, 2);
  mesh.X.topRows(nv_old) = previous.X;
  mesh.vertex_id = previous.vertex_id;
  for (std::size_t k = 0; k < added.size(); ++k) {
    const int r = nv_old + static_cast<int>(k);
    added[k]->info().row = r;
    mesh.X(r, 0) = added[k]->point().x();
    mesh.X(r, 1) = added[k]->point().y();
    mesh.vertex_id.push_back(added[k]->info().value);
  }
  return mesh;
}

/// Fills the faces of `mesh`: the old rows of `previous` that stayed (`holder`), in their
/// order, merged with the `fresh` faces sorted; each face's info gets its new row.
void merge_face_rows(const MaterialMesh& previous, const std::vector<FaceHandle>& holder,
                     const std::vector<FaceHandle>& fresh, MaterialMesh& mesh) {
  const int nf_old = previous.num_faces();
  std::vector<std::array<int, 4>> made(fresh.size());
  for (std::size_t i = 0; i < fresh.size(); ++i) {
    const std::array<int, 3> t = face_rows(fresh[i]);
    made[i] = {t[0], t[1], t[2], static_cast<int>(i)};
  }
  std::sort(made.begin(), made.end());
  const auto kept = static_cast<Eigen::Index>(std::count_if(
      holder.begin(), holder.end(), [](const FaceHandle& f) { return f != FaceHandle(); }));
  mesh.F.resize(kept + static_cast<Eigen::Index>(made.size()), 3);
  int out = 0;
  std::size_t a = 0;
  const auto emit_made = [&] {
    mesh.F.row(out) << made[a][0], made[a][1], made[a][2];
    fresh[static_cast<std::size_t>(made[a][3])]->info().row = out++;
    ++a;
  };
  for (int r = 0; r < nf_old; ++r) {
    if (holder[static_cast<std::size_t>(r)] == FaceHandle()) continue;
    const std::array<int, 3> old{previous.F(r, 0), previous.F(r, 1), previous.F(r, 2)};
    while (a < made.size() && std::array<int, 3>{made[a][0], made[a][1], made[a][2]} < old)
      emit_made();
    mesh.F.row(out) = previous.F.row(r);
    holder[static_cast<std::size_t>(r)]->info().row = out++;
  }
  while (a < made.size()) emit_made();
}

}  // namespace

MaterialMesh Triangulation::extract() const {
  const Impl& m = *impl_;
  MaterialMesh mesh;
  std::vector<FaceHandle> faces;
  for (auto f = m.cdt.finite_faces_begin(); f != m.cdt.finite_faces_end(); ++f) {
    f->info().row = -1;
    if (f->is_in_domain()) faces.push_back(f);
  }

  // Vertices touching an in-domain face, in stable-id order: ids are dense, so the vertices
  // are bucketed by id rather than sorted or hashed.
  const auto ids = static_cast<std::size_t>(m.next_id);
  std::vector<VertexHandle> by_id(ids);
  for (const FaceHandle& f : faces)
    for (int k = 0; k < 3; ++k)
      by_id[static_cast<std::size_t>(f->vertex(k)->info().value)] = f->vertex(k);
  for (auto v = m.cdt.finite_vertices_begin(); v != m.cdt.finite_vertices_end(); ++v)
    v->info().row = -1;
  int nv = 0;
  for (std::size_t id = 0; id < ids; ++id)
    if (by_id[id] != VertexHandle()) by_id[id]->info().row = nv++;
  mesh.X.resize(nv, 2);
  mesh.vertex_id.resize(static_cast<std::size_t>(nv));
  for (std::size_t id = 0; id < ids; ++id) {
    if (by_id[id] == VertexHandle()) continue;
    const Eigen::Index r = by_id[id]->info().row;
    mesh.X(r, 0) = by_id[id]->point().x();
    mesh.X(r, 1) = by_id[id]->point().y();
    mesh.vertex_id[static_cast<std::size_t>(r)] = static_cast<std::int64_t>(id);
  }

  // Faces CCW (as CGAL keeps them), rotated to start at their smallest row, sorted: bucketed
  // by that first row, then each (small) bucket sorted. The fourth entry says which face.
  std::vector<int> start(static_cast<std::size_t>(nv) + 1, 0);
  std::vector<std::array<int, 4>> tris(faces.size());
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const std::array<int, 3> t = face_rows(faces[i]);
    tris[i] = {t[0], t[1], t[2], static_cast<int>(i)};
    ++start[static_cast<std::size_t>(t[0]) + 1];
  }
  for (std::size_t v = 0; v + 1 < start.size(); ++v) start[v + 1] += start[v];
  std::vector<std::array<int, 4>> sorted(tris.size());
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (const auto& t : tris)
      sorted[static_cast<std::size_t>(fill[static_cast<std::size_t>(t[0])]++)] = t;
  }
  for (std::size_t v = 0; v + 1 < start.size(); ++v)
    std::sort(sorted.begin() + start[v], sorted.begin() + start[v + 1]);
  mesh.F.resize(static_cast<Eigen::Index>(sorted.size()), 3);
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      mesh.F(static_cast<Eigen::Index>(i), k) = sorted[i][static_cast<std::size_t>(k)];
    faces[static_cast<std::size_t>(sorted[i][3])]->info().row = static_cast<int>(i);
  }

  collect_edges(m.cdt, m.marks, mesh);
  m.extracted = {true, m.next_id, nv, mesh.num_faces()};
  return mesh;
}

MaterialMesh Triangulation::extract_after(const MaterialMesh& previous, bool* local) const {
  if (local != nullptr) *local = false;
  const Impl& m = *impl_;
  const int nv_old = previous.num_vertices(), nf_old = previous.num_faces();
  if (!m.extracted.valid || m.extracted.vertices != nv_old || m.extracted.faces != nf_old)
    return extract();

  // Every in-domain face is either still an old row or one the edits made.
  std::vector<FaceHandle> holder(static_cast<std::size_t>(nf_old));
  std::vector<FaceHandle> fresh;
  split_kept_and_fresh_faces(m.cdt, previous, holder, fresh);

  // The old vertices keep their rows and the new ones follow in id order, unless an edit
  // removed a vertex or brought one in from outside the domain.
  std::vector<VertexHandle> added;
  if (!collect_added_vertices(previous, holder, fresh, m.extracted.next_id, added))
    return extract();
  const int nv = nv_old + static_cast<int>(added.size());
  MaterialMesh mesh = mesh_with_added_vertices(previous, added, nv);

  // The old rows that stayed, in their order, merged with the new faces sorted.
  merge_face_rows(previous, holder, fresh, mesh);

  collect_edges(m.cdt, m.marks, mesh);
  m.extracted = {true, m.next_id, nv, mesh.num_faces()};
  if (local != nullptr) *local = true;
  return mesh;
}

}  // namespace lamina
