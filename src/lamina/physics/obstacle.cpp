#include "lamina/physics/obstacle.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <tuple>

#include "lamina/core/error.hpp"
#include "lamina/core/parallel.hpp"

namespace lamina {
namespace {

/// A directed edge of a face, for matching the two faces of every edge.
struct HalfEdge {
  int lo, hi;    ///< vertex indices, lo < hi
  bool forward;  ///< the face runs lo → hi
  int face, k;   ///< edge k of face
};

/// For each half-edge 3f + k, the half-edge it pairs with, or -1 when the mesh is not a
/// closed, consistently oriented 2-manifold along that edge. Returns whether all pair up.
bool pair_half_edges(const Triangles& F, std::vector<int>* partner) {
  const int n = static_cast<int>(F.rows());
  std::vector<HalfEdge> edges;
  edges.reserve(static_cast<std::size_t>(3 * n));
  for (int f = 0; f < n; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      edges.push_back({std::min(a, b), std::max(a, b), a < b, f, k});
    }
  std::sort(edges.begin(), edges.end(), [](const HalfEdge& l, const HalfEdge& r) {
    return std::tie(l.lo, l.hi, l.face, l.k) < std::tie(r.lo, r.hi, r.face, r.k);
  });
  partner->assign(static_cast<std::size_t>(3 * n), -1);
  bool closed = true;
  std::size_t i = 0;
  while (i < edges.size()) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
    if (j - i == 2 && edges[i].forward != edges[i + 1].forward) {
      const int e0 = 3 * edges[i].face + edges[i].k, e1 = 3 * edges[i + 1].face + edges[i + 1].k;
      (*partner)[static_cast<std::size_t>(e0)] = e1;
      (*partner)[static_cast<std::size_t>(e1)] = e0;
    } else {
      closed = false;
    }
    i = j;
  }
  return closed;
}

/// The interior angle of a triangle at corner p between edges to q and r.
double corner_angle(const Vec3& p, const Vec3& q, const Vec3& r) {
  const Vec3 u = q - p, w = r - p;
  return std::atan2(u.cross(w).norm(), u.dot(w));
}

/// Per-chunk totals of the contact step, added in chunk order.
struct ContactPartial {
  int contacts = 0;
  std::vector<int> nodes;
  Vec3 impulse = Vec3::Zero();
  double max_penetration = 0.0;
};

/// The triangles of `mesh` with non-zero area (|F'|×3); throws Error(InvalidScene) naming
/// `where` for an index out of range or when none is left.
Triangles usable_triangles(const TriangleSoup& mesh, const std::string& where) {
  const Points3& V = mesh.V;
  // Keep the triangles with valid indices and non-zero area; the others have no normal.
  std::vector<int> keep;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int i = mesh.F(f, k);
      if (i < 0 || i >= V.rows())
        throw Error(ErrorKind::InvalidScene, where,
                    "triangle " + std::to_string(f) + " refers to vertex " + std::to_string(i) +
                        " of " + std::to_string(V.rows()));
    }
    const Vec3 a = V.row(mesh.F(f, 0)), b = V.row(mesh.F(f, 1)), c = V.row(mesh.F(f, 2));
    const Vec3 ab = b - a, ac = c - a;
    if (ab.cross(ac).norm() > 1e-14 * ab.norm() * ac.norm()) keep.push_back(static_cast<int>(f));
  }
  if (keep.empty())
    throw Error(ErrorKind::InvalidScene, where, "the mesh has no triangle with non-zero area");
  Triangles F(static_cast<Eigen::Index>(keep.size()), 3);
  for (std::size_t i = 0; i < keep.size(); ++i)
    F.row(static_cast<Eigen::Index>(i)) = mesh.F.row(keep[i]);
  return F;
}

/// One substep's contact with one obstacle, node by node (resolve_contacts' arrays: |N|×3
/// world positions and velocities, |N| masses, pinned flags and margins).
struct NodeContacts {
  const ObstacleShape& shape;
  const RigidPose& pose_start;
  const RigidPose& pose_end;
  const Vec3& obstacle_velocity;
  double friction;
  const std::vector<double>& node_margin;
  const Points3& x_start;
  Points3& x;
  Points3& v;
  const std::vector<double>& mass;
  const std::vector<char>& pinned;
  double shell_offset;  ///< from an open shell's mid-surface to its faces; 0 for solids
  Vec3 omega;           ///< the body's angular velocity over the substep
  Vec3 reference;       ///< the body's reference point at pose_end, which moves at
                        ///< obstacle_velocity

  /// Whether a node moving from local_start to local_end (local frame) needs moving out to
  /// `margin`; if so, where to (target), along which normal, and how deep it was.
  bool find_contact(const Vec3& local_start, const Vec3& local_end, double margin, Vec3& target,
                    Vec3& normal, double& depth) const {
    const double reach = margin + shell_offset;
    // Tunnelling first: a path that crosses into the body goes back to the side it came
    // from, onto the tangent plane at the crossing (outside a convex body), pushed out by
    // the margin.
    bool contact = false;
    SurfaceCrossing crossing;
    const bool start_outside =
        !shape.is_solid() || shape.local_signed_distance(local_start, nullptr) >= 0.0;
    if (start_outside && shape.first_crossing(local_start, local_end, &crossing)) {
      const double height = (local_end - crossing.point).dot(crossing.normal);
      if (height < reach) {
        contact = true;
        normal = crossing.normal;
        depth = std::max(0.0, shell_offset - height);
        target = local_end + (reach - height) * normal;
        // On a non-convex mesh the tangent plane may cut the body elsewhere: then the
        // crossing point itself is the safe place.
        if (shape.local_signed_distance(target, nullptr) < margin - 1e-9 * std::max(margin, 1e-3))
          target = crossing.point + reach * normal;
      }
    }
    if (!contact) {
      Vec3 n_end;
      const double d_end = shape.local_signed_distance(local_end, &n_end);
      if (d_end < margin) {
        contact = true;
        normal = n_end;
        depth = std::max(0.0, -d_end);
        target = local_end + (margin - d_end) * normal;
      }
    }
    return contact;
  }

  /// One node: moves it out and updates its velocity and the chunk totals if in contact.
  void treat(std::ptrdiff_t i, ContactPartial& total) const {
    if (pinned[static_cast<std::size_t>(i)]) return;
    const double margin = node_margin[static_cast<std::size_t>(i)];
    const Vec3 local_start = pose_start.apply_inverse(x_start.row(i).transpose());
    const Vec3 local_end = pose_end.apply_inverse(x.row(i).transpose());
    Vec3 target, normal;
    double depth = 0.0;
    if (!find_contact(local_start, local_end, margin, target, normal, depth)) return;

    // A few more normal projections settle nodes near concave features or edges.
    for (int it = 0; it < 4; ++it) {
      Vec3 n_now;
      const double d_now = shape.local_signed_distance(target, &n_now);
      if (d_now >= margin) break;
      target += (margin - d_now) * n_now;
      normal = n_now;
    }
    x.row(i) = pose_end.apply(target).transpose();

    // Velocity response relative to the body's surface where the node ends: a spinning
    // body drags the sheet by friction at its ω × r surface speed.
    const Vec3 n_world = pose_end.rotate(normal);
    const Vec3 surface_velocity =
        obstacle_velocity + omega.cross(Vec3(x.row(i).transpose()) - reference);
    const Vec3 v_old = v.row(i).transpose();
    const Vec3 v_rel = v_old - surface_velocity;
    const double vn = v_rel.dot(n_world);
    Vec3 v_new = v_old;
    if (vn < 0.0) {
      // Inelastic: the approaching normal speed is removed; Coulomb friction takes up to
      // μ·|Δv_n| of tangential speed and never reverses it.
      const Vec3 v_tan = v_rel - vn * n_world;
      const double speed = v_tan.norm();
      const double keep = speed > 0.0 ? std::max(0.0, 1.0 - friction * (-vn) / speed) : 0.0;
      v_new = surface_velocity + keep * v_tan;
      v.row(i) = v_new.transpose();
    }
    total.contacts += 1;
    total.nodes.push_back(static_cast<int>(i));
    total.impulse += mass[static_cast<std::size_t>(i)] * (v_new - v_old);
    total.max_penetration = std::max(total.max_penetration, depth);
  }
};

}  // namespace

ObstacleShape::ObstacleShape(const Obstacle& obstacle, const TriangleSoup* mesh,
                             double shell_half_thickness)
    : type_(obstacle.type), shell_half_thickness_(shell_half_thickness) {
  switch (type_) {
    case Obstacle::Type::Sphere:
      if (!(obstacle.radius > 0.0) || !std::isfinite(obstacle.radius))
        throw Error(ErrorKind::InvalidScene, "obstacle",
                    "a sphere needs a positive radius, got " + std::to_string(obstacle.radius));
      center_ = obstacle.center;
      radius_ = obstacle.radius;
      centroid_ = center_;
      return;
    case Obstacle::Type::Plane: {
      const double len = obstacle.normal.norm();
      if (!(len > 0.0) || !std::isfinite(len))
        throw Error(ErrorKind::InvalidScene, "obstacle", "a plane needs a non-zero normal");
      point_ = obstacle.point;
      normal_ = obstacle.normal / len;
      centroid_ = point_;
      return;
    }
    case Obstacle::Type::Box:
      if (!(obstacle.size.minCoeff() > 0.0) || !obstacle.size.allFinite())
        throw Error(ErrorKind::InvalidScene, "obstacle", "a box needs three positive extents");
      center_ = obstacle.center;
      half_ = 0.5 * obstacle.size;
      centroid_ = center_;
      set_box_edges();
      return;
    case Obstacle::Type::Mesh:
      break;
  }

  const std::string where = obstacle.path.empty() ? std::string("obstacle") : obstacle.path;
  if (!mesh) throw Error(ErrorKind::InvalidScene, where, "a mesh obstacle needs its triangles");
  if (!(shell_half_thickness >= 0.0))
    throw Error(ErrorKind::InvalidScene, where, "the shell half-thickness must be ≥ 0");
  set_mesh(*mesh, where);
}

void ObstacleShape::set_box_edges() {
  // Twelve edges: along each axis, one for each sign pair of the other two.
  for (int axis = 0; axis < 3; ++axis)
    for (int s1 = -1; s1 <= 1; s1 += 2)
      for (int s2 = -1; s2 <= 1; s2 += 2) {
        Vec3 sign = Vec3::Zero();
        sign[(axis + 1) % 3] = s1;
        sign[(axis + 2) % 3] = s2;
        Vec3 a = center_ + sign.cwiseProduct(half_), b = a;
        a[axis] -= half_[axis];
        b[axis] += half_[axis];
        box_edges_.push_back({a, b, sign.normalized()});
      }
  feature_bounds_ = Eigen::AlignedBox3d(center_ - half_, center_ + half_);
}

void ObstacleShape::set_mesh(const TriangleSoup& mesh, const std::string& where) {
  const Points3& V = mesh.V;
  if (!V.allFinite())
    throw Error(ErrorKind::InvalidScene, where, "the mesh has non-finite vertex coordinates");
  Triangles F = usable_triangles(mesh, where);
  const int nf = static_cast<int>(F.rows());

  // A closed mesh is a solid; make its winding outward (positive volume).
  std::vector<int> partner;
  solid_ = pair_half_edges(F, &partner);
  auto volume6 = [&]() {
    double v6 = 0.0;
    for (int f = 0; f < nf; ++f)
      v6 += Vec3(V.row(F(f, 0))).dot(Vec3(V.row(F(f, 1))).cross(Vec3(V.row(F(f, 2)))));
    return v6;
  };
  if (solid_ && volume6() < 0.0) {
    F.col(1).swap(F.col(2));
    pair_half_edges(F, &partner);
  }

  set_mesh_normals(V, F, partner);
  bvh_ = TriangleBvh(V, F);
  // Each edge once: the half-edge whose partner has the higher index keeps it.
  mesh_edge_owner_.assign(static_cast<std::size_t>(3 * nf), 0);
  for (int e = 0; e < 3 * nf; ++e) {
    const int other = partner[static_cast<std::size_t>(e)];
    mesh_edge_owner_[static_cast<std::size_t>(e)] = (other < 0 || e < other) ? 1 : 0;
  }
  if (solid_) feature_bounds_ = bvh_.bounds();
}

void ObstacleShape::set_mesh_normals(const Points3& V, const Triangles& F,
                                     const std::vector<int>& partner) {
  const int nf = static_cast<int>(F.rows());
  // Face normals, then the angle-weighted pseudo-normals of edges and vertices.
  face_normal_.resize(static_cast<std::size_t>(nf));
  vertex_normal_.assign(static_cast<std::size_t>(V.rows()), Vec3::Zero());
  Vec3 weighted = Vec3::Zero();
  double weight = 0.0;
  for (int f = 0; f < nf; ++f) {
    const Vec3 p[3] = {V.row(F(f, 0)), V.row(F(f, 1)), V.row(F(f, 2))};
    const Vec3 n = (p[1] - p[0]).cross(p[2] - p[0]);
    const double area2 = n.norm();
    face_normal_[static_cast<std::size_t>(f)] = n / area2;
    for (int k = 0; k < 3; ++k)
      vertex_normal_[static_cast<std::size_t>(F(f, k))] +=
          corner_angle(p[k], p[(k + 1) % 3], p[(k + 2) % 3]) * (n / area2);
    if (solid_) {
      // Volume centroid: each face spans a tetrahedron with the origin.
      const double v6 = p[0].dot(p[1].cross(p[2]));
      weighted += v6 * (p[0] + p[1] + p[2]) / 4.0;
      weight += v6;
    } else {
      weighted += area2 * (p[0] + p[1] + p[2]) / 3.0;
      weight += area2;
    }
  }
  centroid_ = weighted / weight;
  edge_normal_.resize(static_cast<std::size_t>(3 * nf));
  for (int e = 0; e < 3 * nf; ++e) {
    const Vec3& own = face_normal_[static_cast<std::size_t>(e / 3)];
    const int other = partner[static_cast<std::size_t>(e)];
    edge_normal_[static_cast<std::size_t>(e)] =
        other < 0 ? own : Vec3(own + face_normal_[static_cast<std::size_t>(other / 3)]);
  }
}

void ObstacleShape::feature_edges_near(const Eigen::AlignedBox3d& box,
                                       std::vector<FeatureEdge>* out) const {
  if (type_ == Obstacle::Type::Box) {
    for (const FeatureEdge& e : box_edges_) {
      Eigen::AlignedBox3d eb(e.a);
      eb.extend(e.b);
      if (eb.intersects(box)) out->push_back(e);
    }
    return;
  }
  if (type_ != Obstacle::Type::Mesh || !solid_) return;
  std::vector<int> tris;
  bvh_.triangles_in_box(box, &tris);
  const Points3& V = bvh_.vertices();
  const Triangles& F = bvh_.triangles();
  for (int f : tris)
    for (int k = 0; k < 3; ++k) {
      const std::size_t e = static_cast<std::size_t>(3 * f + k);
      if (!mesh_edge_owner_[e]) continue;
      const Vec3 a = V.row(F(f, k)).transpose(), b = V.row(F(f, (k + 1) % 3)).transpose();
      Eigen::AlignedBox3d eb(a);
      eb.extend(b);
      if (eb.intersects(box)) out->push_back({a, b, edge_normal_[e].normalized()});
    }
}

double ObstacleShape::signed_distance(const RigidPose& pose, const Vec3& p, Vec3* normal) const {
  Vec3 local_normal;
  const double d = local_signed_distance(pose.apply_inverse(p), normal ? &local_normal : nullptr);
  if (normal) *normal = pose.rotate(local_normal);
  return d;
}

double ObstacleShape::local_signed_distance(const Vec3& p, Vec3* normal) const {
  switch (type_) {
    case Obstacle::Type::Sphere: {
      const Vec3 r = p - center_;
      const double len = r.norm();
      if (normal) *normal = len > 0.0 ? Vec3(r / len) : Vec3::UnitZ();
      return len - radius_;
    }
    case Obstacle::Type::Plane:
      if (normal) *normal = normal_;
      return (p - point_).dot(normal_);
    case Obstacle::Type::Box: {
      const Vec3 q = p - center_;
      const Vec3 excess = q.cwiseAbs() - half_;
      const Vec3 sign = q.unaryExpr([](double c) { return c < 0.0 ? -1.0 : 1.0; });
      if (excess.maxCoeff() > 0.0) {
        // Outside: the distance to the nearest face, edge or corner.
        const Vec3 out = excess.cwiseMax(0.0);
        const double d = out.norm();
        if (normal) *normal = sign.cwiseProduct(out) / d;
        return d;
      }
      // Inside: the nearest face; the lower axis wins a tie so the answer is reproducible.
      int axis = 0;
      for (int i = 1; i < 3; ++i)
        if (excess[i] > excess[axis]) axis = i;
      if (normal) *normal = sign[axis] * Vec3::Unit(axis);
      return excess[axis];
    }
    case Obstacle::Type::Mesh:
      return mesh_signed_distance(p, normal);
  }
  return 0.0;
}

double ObstacleShape::mesh_signed_distance(const Vec3& p, Vec3* normal) const {
  const BvhClosestHit hit = bvh_.closest_point(p);
  const Vec3 diff = p - hit.point;
  const double dist = std::sqrt(hit.squared_distance);
  const std::size_t f = static_cast<std::size_t>(hit.triangle);
  // On the surface the direction to the closest point is noise; fall back to the normal.
  const bool on_surface = !(dist > 1e-14 * (1.0 + p.cwiseAbs().maxCoeff()));
  if (!solid_) {
    if (normal) *normal = on_surface ? face_normal_[f] : Vec3(diff / dist);
    return dist - shell_half_thickness_;
  }
  Vec3 pseudo;
  switch (hit.feature.kind) {
    case TriangleFeature::Kind::Face:
      pseudo = face_normal_[f];
      break;
    case TriangleFeature::Kind::Edge:
      pseudo = edge_normal_[3 * f + static_cast<std::size_t>(hit.feature.index)];
      break;
    case TriangleFeature::Kind::Vertex:
      pseudo = vertex_normal_[static_cast<std::size_t>(
          bvh_.triangles()(hit.triangle, hit.feature.index))];
      break;
  }
  // Bærentzen & Aanæs: the angle-weighted pseudo-normal of the closest feature signs the
  // distance correctly for any point of a closed, outward-oriented mesh.
  const double sign = diff.dot(pseudo) >= 0.0 ? 1.0 : -1.0;
  if (normal) *normal = on_surface ? Vec3(pseudo.normalized()) : Vec3(sign * diff / dist);
  return sign * dist;
}

bool ObstacleShape::first_crossing(const Vec3& a, const Vec3& b, SurfaceCrossing* crossing) const {
  const Vec3 d = b - a;
  switch (type_) {
    case Obstacle::Type::Sphere: {
      // |a + t d − c|² = r²; the smaller root, written so it is stable for t near 0.
      const Vec3 ac = a - center_;
      const double A = d.squaredNorm(), B = ac.dot(d), C = ac.squaredNorm() - radius_ * radius_;
      if (!(A > 0.0) || C < 0.0 || B >= 0.0) return false;
      const double disc = B * B - A * C;
      if (disc < 0.0) return false;
      const double t = C / (-B + std::sqrt(disc));
      if (t > 1.0) return false;
      crossing->t = t;
      crossing->point = a + t * d;
      crossing->normal = (crossing->point - center_).normalized();
      return true;
    }
    case Obstacle::Type::Plane: {
      const double da = (a - point_).dot(normal_), db = (b - point_).dot(normal_);
      if (da < 0.0 || db >= 0.0) return false;
      crossing->t = da / (da - db);
      crossing->point = a + crossing->t * d;
      crossing->normal = normal_;
      return true;
    }
    case Obstacle::Type::Box: {
      // Slab test; the entry face is the axis that is entered last.
      const Vec3 q = a - center_;
      double t_enter = -std::numeric_limits<double>::infinity();
      double t_exit = std::numeric_limits<double>::infinity();
      int axis = -1;
      for (int i = 0; i < 3; ++i) {
        if (d[i] == 0.0) {
          if (std::abs(q[i]) > half_[i]) return false;
          continue;
        }
        double t0 = (-half_[i] - q[i]) / d[i], t1 = (half_[i] - q[i]) / d[i];
        if (t0 > t1) std::swap(t0, t1);
        if (t0 > t_enter) {
          t_enter = t0;
          axis = i;
        }
        t_exit = std::min(t_exit, t1);
      }
      // t_enter < 0 means a already lies within every slab, i.e. on the surface moving along
      // it: not an entry (the end position is still checked against the margin).
      if (axis < 0 || t_enter < 0.0 || t_enter > t_exit || t_enter > 1.0) return false;
      crossing->t = t_enter;
      crossing->point = a + crossing->t * d;
      crossing->normal = (d[axis] > 0.0 ? -1.0 : 1.0) * Vec3::Unit(axis);
      return true;
    }
    case Obstacle::Type::Mesh: {
      const BvhSegmentHit hit = bvh_.first_hit(a, b);
      if (hit.triangle < 0) return false;
      const Vec3& n = face_normal_[static_cast<std::size_t>(hit.triangle)];
      const double dn = d.dot(n);
      // A solid's first crossing must be an entry; an exit means a started inside.
      if (solid_ && dn >= 0.0) return false;
      crossing->t = hit.t;
      crossing->point = hit.point;
      crossing->normal = dn < 0.0 ? n : Vec3(-n);
      return true;
    }
  }
  return false;
}

ContactResult resolve_contacts(const ObstacleShape& shape, const RigidPose& pose_start,
                               const RigidPose& pose_end, const Vec3& obstacle_velocity,
                               double friction, double margin, double dt, const Points3& x_start,
                               Points3& x, Points3& v, const std::vector<double>& mass,
                               const std::vector<char>& pinned) {
  return resolve_contacts(shape, pose_start, pose_end, obstacle_velocity, friction,
                          std::vector<double>(static_cast<std::size_t>(x.rows()), margin), dt,
                          x_start, x, v, mass, pinned);
}

ContactResult resolve_contacts(const ObstacleShape& shape, const RigidPose& pose_start,
                               const RigidPose& pose_end, const Vec3& obstacle_velocity,
                               double friction, const std::vector<double>& node_margin, double dt,
                               const Points3& x_start, Points3& x, Points3& v,
                               const std::vector<double>& mass, const std::vector<char>& pinned) {
  const std::ptrdiff_t n = x.rows();
  if (x_start.rows() != n || v.rows() != n || static_cast<std::ptrdiff_t>(mass.size()) != n ||
      static_cast<std::ptrdiff_t>(pinned.size()) != n ||
      static_cast<std::ptrdiff_t>(node_margin.size()) != n)
    throw Error(ErrorKind::Simulation, "resolve_contacts",
                "x_start, x, v, mass, pinned and margin must all have one entry per node");
  const bool margins_ok = std::all_of(node_margin.begin(), node_margin.end(),
                                      [](double m) { return m >= 0.0 && std::isfinite(m); });
  if (!(dt > 0.0) || !margins_ok || !(friction >= 0.0))
    throw Error(ErrorKind::Simulation, "resolve_contacts",
                "needs dt > 0, finite margins ≥ 0 and friction ≥ 0");

  // An open shell's distances are measured from its mid-surface, its faces sit at ±shell.
  const double shell_offset = shape.is_solid() ? 0.0 : shape.shell_half_thickness();

  // The body turns by R_end·R_startᵀ over the substep: angular velocity ω = angle·axis / dt,
  // about its reference point (ObstacleShape::centroid), whose velocity is obstacle_velocity.
  // A surface point p moves at obstacle_velocity + ω × (p − reference).
  const Eigen::AngleAxisd turn(Mat3(pose_end.rotation * pose_start.rotation.transpose()));
  const Vec3 omega = (turn.angle() / dt) * turn.axis();
  const Vec3 reference = pose_end.apply(shape.centroid());
  const NodeContacts contacts{
      shape, pose_start, pose_end, obstacle_velocity, friction, node_margin, x_start, x,
      v,     mass,       pinned,   shell_offset,      omega,    reference};

  // Fixed chunks, summed in chunk order: the same bits for any number of threads.
  const std::ptrdiff_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<ContactPartial> partial(static_cast<std::size_t>(chunks));
  tbb::parallel_for(std::ptrdiff_t(0), chunks, [&](std::ptrdiff_t c) {
    const std::ptrdiff_t lo = c * kChunk, hi = std::min(n, lo + kChunk);
    ContactPartial& total = partial[static_cast<std::size_t>(c)];
    for (std::ptrdiff_t i = lo; i < hi; ++i) contacts.treat(i, total);
  });
  ContactResult result;
  for (const ContactPartial& p : partial) {
    result.contacts += p.contacts;
    result.nodes.insert(result.nodes.end(), p.nodes.begin(), p.nodes.end());
    result.impulse += p.impulse;
    result.max_penetration = std::max(result.max_penetration, p.max_penetration);
  }
  return result;
}

std::vector<double> ObstacleShape::chord_allowance(const RigidPose& pose, const Points3& x,
                                                   const std::vector<std::array<int, 3>>& triangles,
                                                   double margin) const {
  if (type_ != Obstacle::Type::Sphere) return {};
  const Vec3 c = pose.apply(center_);
  const double reach = radius_ + margin;
  std::vector<double> allowance(static_cast<std::size_t>(x.rows()), 0.0);
  for (const auto& t : triangles) {
    const Vec3 v0 = x.row(t[0]).transpose(), v1 = x.row(t[1]).transpose(),
               v2 = x.row(t[2]).transpose();
    const double n0 = (v0 - c).norm(), n1 = (v1 - c).norm(), n2 = (v2 - c).norm();
    // No point of a triangle is farther from a corner than its longest edge: a triangle
    // that far out cannot come within the margin, and its corners need nothing for it.
    const double longest = std::sqrt(
        std::max({(v1 - v0).squaredNorm(), (v2 - v1).squaredNorm(), (v0 - v2).squaredNorm()}));
    if (std::min({n0, n1, n2}) - longest > reach) continue;
    if (!(n0 > 0.0 && n1 > 0.0 && n2 > 0.0)) continue;  // a corner at the centre: no direction
    const double u2 = enclosing_radius_sq((v0 - c) / n0, (v1 - c) / n1, (v2 - c) / n2);
    const double cap = std::sqrt(enclosing_radius_sq(v0, v1, v2));
    const double need = u2 < 1.0 ? std::min(reach / std::sqrt(1.0 - u2) - reach, cap) : cap;
    for (int n : t) {
      double& a = allowance[static_cast<std::size_t>(n)];
      a = std::max(a, need);
    }
  }
  return allowance;
}

namespace {

/// The part [t0, t1] of segment a + t(b − a), t in [0, 1], inside the infinite prism over
/// triangle P (unit normal n); false if none.
bool clip_to_prism(const Vec3& a, const Vec3& b, const Vec3 P[3], const Vec3& n, double* t0,
                   double* t1) {
  *t0 = 0.0;
  *t1 = 1.0;
  const Vec3 d = b - a;
  for (int i = 0; i < 3; ++i) {
    const Vec3& p = P[i];
    const Vec3& q = P[(i + 1) % 3];
    Vec3 inward = n.cross(q - p);
    if (inward.dot(P[(i + 2) % 3] - p) < 0.0) inward = -inward;
    const double s0 = (a - p).dot(inward), ds = d.dot(inward);
    if (ds == 0.0) {
      if (s0 < 0.0) return false;
      continue;
    }
    const double t = -s0 / ds;
    if (ds > 0.0) {
      *t0 = std::max(*t0, t);
    } else {
      *t1 = std::min(*t1, t);
    }
    if (*t0 > *t1) return false;
  }
  return true;
}

/// Barycentric coordinates of q (in the plane of P) over P.
Vec3 barycentric(const Vec3& q, const Vec3 P[3]) {
  const Vec3 e0 = P[1] - P[0], e1 = P[2] - P[0], r = q - P[0];
  const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1);
  const double d20 = r.dot(e0), d21 = r.dot(e1);
  const double den = d00 * d11 - d01 * d01;
  const double b1 = (d11 * d20 - d01 * d21) / den, b2 = (d00 * d21 - d01 * d20) / den;
  return Vec3(1.0 - b1 - b2, b1, b2);
}

/// Where the line p + s·dir (unit dir, local frame) is in the body: the smallest and largest s
/// at which it enters the surface, from either end (for a convex body, the segment the line
/// has inside it; for another, a span that holds every piece). False if the line misses.
bool line_extent(const ObstacleShape& shape, const Vec3& p, const Vec3& dir, double* lo,
                 double* hi) {
  const Eigen::AlignedBox3d& b = shape.feature_bounds();
  // Far enough that both ends are outside the body.
  const double L = (b.center() - p).norm() + b.diagonal().norm() + 1.0;
  SurfaceCrossing from_below, from_above;
  if (!shape.first_crossing(p - L * dir, p + L * dir, &from_below)) return false;
  if (!shape.first_crossing(p + L * dir, p - L * dir, &from_above)) return false;
  *lo = -L + 2.0 * L * from_below.t;
  *hi = L - 2.0 * L * from_above.t;
  return *lo <= *hi;
}

/// Pushes a triangle by the deepest of its contacts with nearby feature edges (local frame).
struct FacePush {
  double depth = 0.0;  ///< how far the point q must move along `direction`
  Vec3 direction = Vec3::Zero();
  Vec3 lambda = Vec3::Zero();  ///< q's barycentric coordinates
};

/// The push that takes triangle P (local frame, unit normal n_t) out of the body along ±n_t
/// to `margin`, the shorter way, when the body's part over P reaches within `margin` of its
/// plane; depth 0 when it does not. `edges` are the body's feature edges near P.
FacePush overlap_push(const ObstacleShape& shape, const Vec3 P[3], const Vec3& n_t,
                      const std::vector<ObstacleShape::FeatureEdge>& edges, double margin) {
  FacePush best;
  // The body's edges over T, clipped to T's prism: their highest and lowest points along
  // n_t. Where they reach both within `margin` of T's sides the body cuts through T, and T
  // moves the shorter way out (up past the highest, or down past the lowest): the
  // separating test on T's normal axis.
  double h_max = -std::numeric_limits<double>::infinity(), h_min = -h_max;
  Vec3 p_max = Vec3::Zero(), p_min = Vec3::Zero();
  bool edge_in_prism = false;
  for (const auto& e : edges) {
    double t0, t1;
    if (!clip_to_prism(e.a, e.b, P, n_t, &t0, &t1)) continue;
    edge_in_prism = true;
    for (const double t : {t0, t1}) {
      const Vec3 p = e.a + t * (e.b - e.a);
      const double h = (p - P[0]).dot(n_t);
      if (h > h_max) h_max = h, p_max = p;
      if (h < h_min) h_min = h, p_min = p;
    }
  }
  // The body's part in the prism (a convex polyhedron for a convex body) has its highest
  // and lowest points at a body corner in the prism, an edge crossing a side of the
  // prism, or a face crossing one of the prism's edges, the lines along n_t through T's
  // corners. The edges alone miss the last kind: under a box's bottom edge the box's
  // faces rise far above the edge, and "the shorter way out" past the edge alone led
  // into the box.
  bool corner_extreme_max = false, corner_extreme_min = false;
  if (edge_in_prism)
    for (int k = 0; k < 3; ++k) {
      double lo, hi;
      if (!line_extent(shape, P[k], n_t, &lo, &hi)) continue;
      if (hi > h_max) h_max = hi, p_max = P[k] + hi * n_t, corner_extreme_max = true;
      if (lo < h_min) h_min = lo, p_min = P[k] + lo * n_t, corner_extreme_min = true;
    }
  if (h_max > -margin && h_min < margin) {
    const bool up = h_max + margin <= margin - h_min;
    const double depth = up ? h_max + margin : margin - h_min;
    const Vec3 p = up ? p_max : p_min;
    const Vec3 q = p - (p - P[0]).dot(n_t) * n_t;
    // A corner of T is outside already (the node pass); its line's extreme needs no check.
    if ((up ? corner_extreme_max : corner_extreme_min) ||
        shape.local_signed_distance(q, nullptr) < margin) {
      best.depth = depth;
      best.direction = up ? n_t : Vec3(-n_t);
      best.lambda = barycentric(q, P);
    }
  }
  return best;
}

/// The push back over the deepest corner of `edges` that crossed triangle T during the
/// substep (relative motion): T spans S (unit normal n_s) at the start and P (n_t) at the
/// end, its corners having moved at most `travel`. Depth 0 if no corner crossed.
FacePush crossing_push(const Vec3 P[3], const Vec3 S[3], const Vec3& n_t, const Vec3& n_s,
                       double travel, const std::vector<ObstacleShape::FeatureEdge>& edges,
                       double margin) {
  FacePush crossed;
  for (const auto& e : edges) {
    // Corners that crossed T during the substep (relative motion): on opposite sides of
    // T's plane at the start and the end, over T both times, and no farther from it than
    // T moved (a turning triangle swings its plane past far points without meeting them).
    for (const Vec3& c : {e.a, e.b}) {
      const double before = (c - S[0]).dot(n_s), after = (c - P[0]).dot(n_t);
      if (!(before * after < 0.0)) continue;
      if (std::abs(before) + std::abs(after) > travel + margin) continue;
      const Vec3 q = c - after * n_t;
      const Vec3 lambda = barycentric(q, P);
      if (lambda.minCoeff() < 0.0 || barycentric(c - before * n_s, S).minCoeff() < 0.0) continue;
      const double side = before > 0.0 ? 1.0 : -1.0;
      const double depth = std::abs(after) + margin;
      if (depth > crossed.depth) {
        crossed.depth = depth;
        crossed.direction = -side * n_t;  // T moves past the corner, back to where it was
        crossed.lambda = lambda;
      }
    }
  }
  return crossed;
}

/// Moves the free corners of triangle t (local positions `local`, total moves `push`, |N|
/// each) as a point of it would move by `best`; false if its free corners carry none of it.
bool move_triangle(const std::array<int, 3>& t, const FacePush& best,
                   const std::vector<char>& pinned, std::vector<Vec3>& local,
                   std::vector<Vec3>& push) {
  double norm2 = 0.0;
  for (int k = 0; k < 3; ++k)
    if (!pinned[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])])
      norm2 += best.lambda[k] * best.lambda[k];
  if (!(norm2 > 1e-12)) return false;
  for (int k = 0; k < 3; ++k) {
    const std::size_t n = static_cast<std::size_t>(t[static_cast<std::size_t>(k)]);
    if (pinned[n]) continue;
    const Vec3 d = (best.lambda[k] / norm2 * best.depth) * best.direction;
    local[n] += d;
    push[n] += d;
  }
  return true;
}

/// One triangle t of a face-contact pass: pushes it off the body's feature edges (found
/// into `edges`) when they poke through it or crossed it; `reach` is the box the body's
/// features can touch. Returns whether it moved.
bool push_triangle(const ObstacleShape& shape, const std::array<int, 3>& t, double margin,
                   const Eigen::AlignedBox3d& reach, const std::vector<char>& pinned,
                   const std::vector<Vec3>& local_start, std::vector<Vec3>& local,
                   std::vector<Vec3>& push, std::vector<ObstacleShape::FeatureEdge>& edges) {
  Vec3 P[3], S[3];
  Eigen::AlignedBox3d box;
  bool any_free = false;
  for (int k = 0; k < 3; ++k) {
    P[k] = local[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
    S[k] = local_start[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
    box.extend(P[k]);
    box.extend(S[k]);
    any_free = any_free || !pinned[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])];
  }
  if (!any_free || !box.intersects(reach)) return false;
  const Vec3 cross = (P[1] - P[0]).cross(P[2] - P[0]);
  const Vec3 cross_start = (S[1] - S[0]).cross(S[2] - S[0]);
  if (!(cross.norm() > 0.0) || !(cross_start.norm() > 0.0)) return false;
  const Vec3 n_t = cross.normalized(), n_s = cross_start.normalized();
  double travel = 0.0;  // how far T's corners moved relative to the body
  for (int k = 0; k < 3; ++k) travel = std::max(travel, (P[k] - S[k]).norm());
  box.min().array() -= margin;
  box.max().array() += margin;
  edges.clear();
  shape.feature_edges_near(box, &edges);
  FacePush best = overlap_push(shape, P, n_t, edges, margin);
  // A corner's crossing says which side T belongs on: it wins.
  const FacePush crossed = crossing_push(P, S, n_t, n_s, travel, edges, margin);
  if (crossed.depth > 0.0) best = crossed;
  if (best.depth <= 0.0) return false;
  return move_triangle(t, best, pinned, local, push);
}

}  // namespace

ContactResult resolve_face_contacts(const ObstacleShape& shape, const RigidPose& pose_start,
                                    const RigidPose& pose_end, const Vec3& obstacle_velocity,
                                    double margin, const Points3& x_start, Points3& x, Points3& v,
                                    const std::vector<double>& mass,
                                    const std::vector<char>& pinned,
                                    const std::vector<std::array<int, 3>>& triangles) {
  ContactResult result;
  if (shape.feature_bounds().isEmpty()) return result;
  const std::ptrdiff_t N = x.rows();
  Eigen::AlignedBox3d reach = shape.feature_bounds();
  reach.min().array() -= margin;
  reach.max().array() += margin;
  // Local positions at the start (relative motion) and the end; the end ones are moved.
  std::vector<Vec3> local(static_cast<std::size_t>(N)), local_start(static_cast<std::size_t>(N));
  for (std::ptrdiff_t i = 0; i < N; ++i) {
    local[static_cast<std::size_t>(i)] = pose_end.apply_inverse(x.row(i).transpose());
    local_start[static_cast<std::size_t>(i)] = pose_start.apply_inverse(x_start.row(i).transpose());
  }
  std::vector<Vec3> push(static_cast<std::size_t>(N), Vec3::Zero());  // total move per node
  std::vector<ObstacleShape::FeatureEdge> edges;
  constexpr int kPasses = 8;
  for (int pass = 0; pass < kPasses; ++pass) {
    bool moved_any = false;
    for (const auto& t : triangles)
      if (push_triangle(shape, t, margin, reach, pinned, local_start, local, push, edges))
        moved_any = true;
    if (!moved_any) break;
  }
  for (std::ptrdiff_t i = 0; i < N; ++i) {
    const Vec3& d = push[static_cast<std::size_t>(i)];
    if (!(d.squaredNorm() > 0.0)) continue;
    x.row(i) = pose_end.apply(local[static_cast<std::size_t>(i)]).transpose();
    const Vec3 u = pose_end.rotate(d.normalized());
    const Vec3 v_old = v.row(i).transpose();
    const double vn = (v_old - obstacle_velocity).dot(u);
    Vec3 v_new = v_old;
    if (vn < 0.0) v_new -= vn * u;
    v.row(i) = v_new.transpose();
    result.contacts += 1;
    result.nodes.push_back(static_cast<int>(i));
    result.impulse += mass[static_cast<std::size_t>(i)] * (v_new - v_old);
  }
  return result;
}

void face_contact_nodes(const ObstacleShape& shape, const RigidPose& pose, const Points3& x,
                        const std::vector<char>& pinned,
                        const std::vector<std::array<int, 3>>& triangles, double reach,
                        std::vector<int>* nodes, std::vector<Vec3>* normals) {
  if (shape.feature_bounds().isEmpty()) return;
  Eigen::AlignedBox3d near = shape.feature_bounds();
  near.min().array() -= reach;
  near.max().array() += reach;
  std::vector<char> listed(static_cast<std::size_t>(x.rows()), 0);
  for (int n : *nodes) listed[static_cast<std::size_t>(n)] = 1;
  std::vector<ObstacleShape::FeatureEdge> edges;
  for (const auto& t : triangles) {
    Vec3 P[3];
    Eigen::AlignedBox3d box;
    for (int k = 0; k < 3; ++k) {
      P[k] = pose.apply_inverse(x.row(t[static_cast<std::size_t>(k)]).transpose());
      box.extend(P[k]);
    }
    if (!box.intersects(near)) continue;
    const Vec3 cross = (P[1] - P[0]).cross(P[2] - P[0]);
    if (!(cross.norm() > 0.0)) continue;
    box.min().array() -= reach;
    box.max().array() += reach;
    edges.clear();
    shape.feature_edges_near(box, &edges);
    if (edges.empty()) continue;
    const FacePush push = overlap_push(shape, P, cross.normalized(), edges, reach);
    if (!(push.depth > 0.0)) continue;
    for (int k = 0; k < 3; ++k) {
      const std::size_t n = static_cast<std::size_t>(t[static_cast<std::size_t>(k)]);
      if (pinned[n] || listed[n] || !(push.lambda[k] > 0.0)) continue;
      listed[n] = 1;
      nodes->push_back(static_cast<int>(n));
      normals->push_back(pose.rotate(push.direction));
    }
  }
}

double enclosing_radius_sq(const Vec3& a, const Vec3& b, const Vec3& c) {
  // Squared sides, longest last.
  std::array<double, 3> e = {(b - c).squaredNorm(), (c - a).squaredNorm(), (a - b).squaredNorm()};
  std::sort(e.begin(), e.end());
  // A right or obtuse triangle sits in the circle on its longest side.
  if (e[2] >= e[0] + e[1]) return 0.25 * e[2];
  // Acute: the circumradius, R² = a²b²c² / (16 A²) with 16 A² = 4|(b − a) × (c − a)|².
  const double area4 = 4.0 * (b - a).cross(c - a).squaredNorm();
  return e[0] * e[1] * e[2] / area4;
}

}  // namespace lamina
