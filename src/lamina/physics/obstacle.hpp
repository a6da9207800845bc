#pragma once
/// Obstacle geometry and sheet–obstacle contact (DESIGN §5.3): signed distances to spheres,
/// planes, boxes and triangle meshes, and the contact step that leaves no sheet node inside
/// an obstacle at the end of a substep.
#include <array>
#include <string>
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/geometry/triangle_soup.hpp"
#include "lamina/physics/bvh.hpp"
#include "lamina/physics/rigid_pose.hpp"
#include "lamina/scene/scene.hpp"

namespace lamina {

/// Where a segment (in the shape's local frame) first crosses into an obstacle: for a
/// solid its surface, for an open mesh its mid-surface.
struct SurfaceCrossing {
  double t = 0.0;              ///< segment parameter in [0, 1]
  Vec3 point = Vec3::Zero();   ///< local crossing point
  Vec3 normal = Vec3::Zero();  ///< local unit normal facing the segment's start
};

/// The geometry of one obstacle in its local frame, which is the world frame at t = 0:
/// a pose maps it to where the obstacle is now.
///  - sphere: `center`, `radius`;
///  - plane: `point`, unit `normal`; the solid is the half-space behind the normal;
///  - box: axis-aligned in the local frame, centred at `center`, full extents `size`;
///  - mesh: triangles with a BVH. A closed, consistently oriented mesh is a solid (its
///    winding is made outward) signed by angle-weighted pseudo-normals; any other mesh is an
///    open shell of half-thickness `shell_half_thickness`: distance |d| − half-thickness.
class ObstacleShape {
 public:
  /// Builds the shape of `obstacle`; a mesh obstacle needs `mesh` (V |V|×3, F |F|×3, e.g.
  /// from read_obj). Zero-area triangles are dropped. Throws Error(InvalidScene) naming
  /// obstacle.path for a mesh with no usable triangles or bad indices, and for a
  /// non-positive radius or box size.
  explicit ObstacleShape(const Obstacle& obstacle, const TriangleSoup* mesh = nullptr,
                         double shell_half_thickness = 0.0);

  Obstacle::Type type() const { return type_; }
  /// True for sphere, plane, box and closed meshes; false for open meshes.
  bool is_solid() const { return solid_; }
  /// A reference point of the body in its local frame: sphere or box centre, the plane's
  /// point, a mesh's volume centroid (closed) or area centroid (open). Keyframe pivots
  /// default to it.
  Vec3 centroid() const { return centroid_; }
  /// Half-thickness of an open mesh's shell (m); 0 for solids.
  double shell_half_thickness() const { return solid_ ? 0.0 : shell_half_thickness_; }
  /// The mesh's BVH (empty for analytic shapes), in the local frame.
  const TriangleBvh& bvh() const { return bvh_; }

  /// How much farther than `margin` each node must be kept off the obstacle at `pose` so
  /// that the flat triangles between nodes stay `margin` off as well; one entry per row of
  /// x (world positions), from the triangles (node indices into x), or empty when corners
  /// at the margin already suffice (planes, box faces, mesh triangles: box edges and corners
  /// and a mesh's curvature between its triangles are not covered).
  /// On a sphere of radius R and centre c: for corners vₖ = c + ρuₖ (unit uₖ) and any point
  /// p = Σ λₖvₖ of the triangle, with q the centre of its smallest enclosing circle (radius r),
  ///   |p − c|² = Σ λₖ|vₖ − c|² − Σ λₖ|vₖ − p|²  and  Σ λₖ|vₖ − p|² ≤ Σ λₖ|vₖ − q|² ≤ r²,
  /// and r = ρr̂ with r̂ the enclosing radius of u₀u₁u₂, so |p − c| ≥ ρ·√(1 − r̂²). Corners
  /// at ρ = (R + margin)/√(1 − r̂²) keep the whole triangle out; a node gets the largest such
  /// ρ − R − margin over its triangles, capped at the size r of the triangle (a triangle
  /// about as large as the sphere cannot wrap it anyway). Triangles too far out to reach the
  /// margin are skipped.
  std::vector<double> chord_allowance(const RigidPose& pose, const Points3& x,
                                      const std::vector<std::array<int, 3>>& triangles,
                                      double margin) const;

  /// Signed distance from world point p to the obstacle at `pose` (negative inside), and
  /// if `normal` is not null the outward unit normal there (the distance's gradient) in
  /// world coordinates.
  double signed_distance(const RigidPose& pose, const Vec3& p, Vec3* normal) const;
  /// The same in the local frame.
  double local_signed_distance(const Vec3& p, Vec3* normal) const;

  /// The first crossing of the local segment a → b into the obstacle, given that a is not
  /// inside a solid: entry into a solid's surface, or any crossing of an open mesh's
  /// mid-surface. False if there is none.
  bool first_crossing(const Vec3& a, const Vec3& b, SurfaceCrossing* crossing) const;

  /// A straight edge of a solid's surface (local frame) with its outward pseudo-normal:
  /// a box's 12 edges, a closed mesh's edges. Spheres and planes have none.
  struct FeatureEdge {
    Vec3 a, b;
    Vec3 normal;  ///< unit, outward
  };
  /// The edges whose bounding box overlaps `box` (local frame), appended to `out`.
  void feature_edges_near(const Eigen::AlignedBox3d& box, std::vector<FeatureEdge>* out) const;
  /// A local box holding every feature edge (empty when there are none).
  const Eigen::AlignedBox3d& feature_bounds() const { return feature_bounds_; }

 private:
  double mesh_signed_distance(const Vec3& p, Vec3* normal) const;
  /// A box's twelve edges and feature bounds, from center_ and half_.
  void set_box_edges();
  /// A mesh obstacle from `mesh` (its usable triangles; errors name `where`): winding,
  /// normals, centroid, BVH and edges.
  void set_mesh(const TriangleSoup& mesh, const std::string& where);
  /// Face, edge and vertex normals and the centroid of mesh (V |V|×3, F |F|×3) whose
  /// half-edges pair up as `partner` (3|F|, −1 for none).
  void set_mesh_normals(const Points3& V, const Triangles& F, const std::vector<int>& partner);

  Obstacle::Type type_;
  bool solid_ = true;
  Vec3 center_ = Vec3::Zero();
  double radius_ = 0.0;
  Vec3 point_ = Vec3::Zero();
  Vec3 normal_ = Vec3::UnitZ();
  Vec3 half_ = Vec3::Zero();
  double shell_half_thickness_ = 0.0;
  Vec3 centroid_ = Vec3::Zero();
  TriangleBvh bvh_;
  std::vector<Vec3> face_normal_;       ///< |F| unit normals (outward for solids)
  std::vector<Vec3> edge_normal_;       ///< 3|F|: pseudo-normal of edge k of face f at 3f + k
  std::vector<Vec3> vertex_normal_;     ///< |V| angle-weighted pseudo-normals
  std::vector<FeatureEdge> box_edges_;  ///< a box's 12 edges
  std::vector<int> mesh_edge_owner_;    ///< 3|F|: 1 where half-edge 3f + k is the one kept
  Eigen::AlignedBox3d feature_bounds_;
};

/// What one contact step did.
struct ContactResult {
  int contacts = 0;        ///< nodes that were moved or had their velocity changed
  std::vector<int> nodes;  ///< those nodes, ascending
  Vec3 impulse = Vec3::Zero();  ///< Σ mᵢ Δvᵢ received by the sheet (N·s); the body gets −impulse
  double max_penetration = 0.0;  ///< deepest a node was below the surface before projection
                                 ///< (m; measured on the side it came from)
};

/// Sheet–obstacle contact for one substep. For every node i with pinned[i] == 0:
///  - the path x_start(i) → x(i) is taken into the obstacle's local frame with pose_start⁻¹
///    and pose_end⁻¹ respectively, so the relative motion of a moving body is what is tested;
///  - if that path crosses into the obstacle (tunnelling through a thin box, a plane or a
///    mesh included), x(i) is put back on the side it came from, on the tangent plane of the
///    crossing point pushed out by `margin`; otherwise, if x(i) ends within `margin` of the
///    obstacle at pose_end, it is projected along the normal to distance `margin`;
///  - the velocity relative to the body's surface where the node ends loses its approaching
///    normal component (inelastic), and its tangential part shrinks by friction·|Δv_n|, not
///    past zero. The surface moves at obstacle_velocity (that of the reference point
///    ObstacleShape::centroid) plus ω × (x − reference), ω the angular velocity that turns
///    pose_start's rotation into pose_end's over dt.
/// Afterwards every treated node is at signed distance ≥ margin at pose_end (exactly so for
/// the analytic shapes; for meshes up to features narrower than the margin).
/// x_start, x, v are |N|×3 world arrays; mass and pinned have |N| entries; dt > 0 is the
/// substep (s), so −impulse / dt is the mean contact force on the body. Parallel over
/// nodes with results independent of the thread count.
ContactResult resolve_contacts(const ObstacleShape& shape, const RigidPose& pose_start,
                               const RigidPose& pose_end, const Vec3& obstacle_velocity,
                               double friction, double margin, double dt, const Points3& x_start,
                               Points3& x, Points3& v, const std::vector<double>& mass,
                               const std::vector<char>& pinned);

/// As above with a margin per node (|N| entries, each finite and ≥ 0): node i is kept
/// margin[i] off the surface, e.g. margin + ObstacleShape::chord_allowance.
ContactResult resolve_contacts(const ObstacleShape& shape, const RigidPose& pose_start,
                               const RigidPose& pose_end, const Vec3& obstacle_velocity,
                               double friction, const std::vector<double>& margin, double dt,
                               const Points3& x_start, Points3& x, Points3& v,
                               const std::vector<double>& mass, const std::vector<char>& pinned);

/// Face contact for one substep, after resolve_contacts has put the nodes outside: keeps
/// the sheet's triangles (node indices into x) off a solid's edges and corners, which can
/// poke through a triangle whose corners are all outside (a box edge under a sheet, a mesh's
/// ridge), and catches a corner that passed through a triangle during the substep (a fast
/// body). In the body's frame at pose_end, for each triangle T with unit normal n:
///  - an edge of the body (ObstacleShape::FeatureEdge) clipped to T's prism whose highest
///    point p lies above T's plane by h > −margin, along n oriented by the edge's outward
///    normal, while the point q below it on T is within `margin` of the body: T moves along n
///    by h + margin;
///  - a corner that was on one side of T at the start of the substep (relative motion,
///    poses as in resolve_contacts) and is on the other at the end, inside T's prism: T moves
///    back over it, to `margin` on the side it came from.
/// T moves as a point of it would: node k by λₖ/Σλⱼ² of the push, λ the barycentric
/// coordinates of q over T's free corners (pinned nodes stay). Three Gauss–Seidel passes
/// over the triangles in index order, then each moved node loses the velocity with which it
/// approaches the body along its push (inelastic, frictionless); the impulse is returned as in
/// resolve_contacts. Spheres (kept off by the chord allowance), planes (flat) and open
/// meshes are left alone: the result is empty.
ContactResult resolve_face_contacts(const ObstacleShape& shape, const RigidPose& pose_start,
                                    const RigidPose& pose_end, const Vec3& obstacle_velocity,
                                    double margin, const Points3& x_start, Points3& x, Points3& v,
                                    const std::vector<double>& mass,
                                    const std::vector<char>& pinned,
                                    const std::vector<std::array<int, 3>>& triangles);

/// The nodes through whose triangles a solid's edges and corners bear on the sheet, which
/// the node test misses (a box edge or a mesh tip resting on a triangle whose corners are
/// centimetres off the body). For each triangle (node indices into x, world positions at
/// `pose`) that resolve_face_contacts would push at margin `reach`, each free corner with a
/// positive share (barycentric coordinate) of the contact point is appended to `nodes` once,
/// with the unit world direction the triangle would be pushed, away from the body, to
/// `normals`. Nodes already in `nodes` are skipped. Spheres, planes and open meshes add none.
void face_contact_nodes(const ObstacleShape& shape, const RigidPose& pose, const Points3& x,
                        const std::vector<char>& pinned,
                        const std::vector<std::array<int, 3>>& triangles, double reach,
                        std::vector<int>* nodes, std::vector<Vec3>* normals);

/// r², the squared radius of the smallest circle enclosing triangle abc: the circumradius² of
/// an acute triangle, (longest edge / 2)² otherwise. Finite for degenerate triangles.
double enclosing_radius_sq(const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace lamina
