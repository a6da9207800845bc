#pragma once
/// The sheet and the scene's bodies within one substep (paper §5.3, docs/dynamics.md):
/// obstacles push the sheet out where they move to (resolve_contacts, resolve_face_contacts),
/// dynamic bodies take the reaction and lend their mass to the nodes that touch them
/// (BodyShare), and where strain limiting pulls contact nodes into a body the body is pushed
/// back with them. Free functions over the bodies' states and the sheet's arrays; the
/// obstacles' specs (scene.obstacles) and states are parallel arrays.
#include <array>
#include <memory>
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/physics/integrator.hpp"
#include "lamina/physics/obstacle.hpp"
#include "lamina/physics/rigid_pose.hpp"
#include "lamina/physics/sheet_model.hpp"
#include "lamina/scene/scene.hpp"

namespace lamina {

/// An obstacle's shape and motion.
struct ObstacleState {
  std::shared_ptr<const ObstacleShape> shape;
  RigidPose pose;                 ///< now
  Vec3 velocity = Vec3::Zero();   ///< linear velocity of the reference point now
  Vec3 reference = Vec3::Zero();  ///< the reference point in the shape's own frame (its centroid)
};

/// The sheet as contact with bodies sees it: views of the simulation's arrays.
struct ContactSheet {
  Points3& x;                                        ///< |N|×3 positions
  Points3& v;                                        ///< |N|×3 velocities
  const std::vector<double>& mass;                   ///< |N|
  const std::vector<char>& pinned;                   ///< |N|
  const std::vector<std::array<int, 3>>& triangles;  ///< the membrane elements' nodes
  double margin;                                     ///< contact keeps nodes this far off, m
};

/// The dynamic bodies' shares of the substep, and the body (obstacle index) of each.
struct BodyShares {
  std::vector<BodyShare> shares;
  std::vector<std::size_t> body;
};

/// The nodes that rest on kinematic bodies at the substep's start, held against them in the
/// velocity solve (SurfaceHolds), with the body and its surface's velocity at each.
struct KinematicHolds {
  SurfaceHolds holds;
  std::vector<std::size_t> body;       ///< obstacle index of each hold
  std::vector<Vec3> surface_velocity;  ///< the body's surface velocity at each node, m/s
};

/// Where kinematic obstacle `body` is at time t (its keyframes about its reference point).
RigidPose kinematic_pose(const Obstacle& spec, const ObstacleState& body, double t);

/// The scene's obstacles at t = 0: shapes in their own frame (mesh obstacles read from their
/// OBJ files, offset by `contact_margin`), kinematic ones posed at t = 0.
std::vector<ObstacleState> place_obstacles(const Scene& scene, double contact_margin);

/// Obstacle `body` moves from its pose to `end` with `velocity`: the sheet's nodes (paths from
/// x_start) and faces are pushed out, a dynamic body takes the reaction, `touched` (|N|) marks
/// the nodes moved. Returns the number of contacts.
int collide(const Obstacle& spec, ObstacleState& body, const RigidPose& end, const Vec3& velocity,
            double dt, const Points3& x_start, ContactSheet& sheet, std::vector<char>& touched);

/// The nodes touching dynamic obstacle `body` and its mass split among them.
BodyShare body_share(const Obstacle& spec, const ObstacleState& body, const ContactSheet& sheet);

/// The unpinned nodes resting on a kinematic body where the substep from t1 − dt to t1
/// starts, each held against its nearest body: along the body's normal it moves with the
/// surface. Resting are nodes within a tenth of their contact margin of it, and the corners
/// of triangles its edges and tips bear on (face_contact_nodes), held along the direction
/// their triangle is pushed off; a node already moving away from the surface is not.
KinematicHolds kinematic_holds(const std::vector<Obstacle>& specs,
                               const std::vector<ObstacleState>& bodies, const ContactSheet& sheet,
                               double t1, double dt);

/// The holds after the solve. Coulomb friction: each pressed node's speed across its normal,
/// relative to the surface, drops by at most μ·force·Δt/m (never reversed). A hold that
/// pulled its node onto the body (SurfaceHolds::force < 0) gives the node back the speed away
/// from it that the pull took, so that it leaves and is not held again.
void finish_holds(const std::vector<Obstacle>& specs, const KinematicHolds& holds, double dt,
                  ContactSheet& sheet);

/// The nodes held through the solve that contact did not push out afterwards (`touched`,
/// |N|): the rest of the substep's node contacts with kinematic bodies.
int count_held(const KinematicHolds& holds, const std::vector<char>& touched);

/// Every dynamic body's share, for the bodies that touch the sheet.
BodyShares body_shares(const std::vector<Obstacle>& specs, const std::vector<ObstacleState>& bodies,
                       const ContactSheet& sheet);

/// How far a dynamic body must move for the share's nodes, which the strain limiter moved
/// from x_before to x, to be outside it again: the smallest such translation.
Vec3 body_push(const BodyShare& share, const Points3& x, const Points3& x_before);

/// Dynamic bodies after the velocity solve: gravity over dt, and the impulse the sheet gave
/// each through its share.
void apply_solve_impulses(const std::vector<Obstacle>& specs, const BodyShares& shares,
                          const Vec3& gravity, double dt, std::vector<ObstacleState>& bodies);

/// Every dynamic body moves on by its velocity over dt and pushes the sheet out where it
/// ends. Returns the contacts.
int advance_dynamic_bodies(const std::vector<Obstacle>& specs, double dt, const Points3& x_start,
                           std::vector<ObstacleState>& bodies, ContactSheet& sheet,
                           std::vector<char>& touched);

/// Where strain limiting (from x_unlimited to sheet.x) pulled a share's nodes into its dynamic
/// body, the body is pushed back out with them, at most as far as it approached the sheet in
/// this substep; its momentum goes to the handles in proportion to what each took from the
/// limiter (`limiter_taken`, added to `handle_forces` averaged over `substeps`). Returns per
/// obstacle the translation it was given (zero for the others).
std::vector<Vec3> stop_bodies_by_limiter(const std::vector<Obstacle>& specs,
                                         const BodyShares& shares, const Points3& x,
                                         const Points3& x_unlimited, double dt,
                                         const std::vector<Vec3>& limiter_taken, int substeps,
                                         std::vector<ObstacleState>& bodies,
                                         std::vector<Vec3>& handle_forces);

/// Every body where it ends the substep at t1 (a dynamic one moved by `limiter_shift`, a
/// kinematic one at its keyframed pose) pushes the sheet out once more, paths from x_start.
/// Returns the contacts.
int settle_bodies(const std::vector<Obstacle>& specs, const std::vector<Vec3>& limiter_shift,
                  double t1, double dt, const Points3& x_start, std::vector<ObstacleState>& bodies,
                  ContactSheet& sheet, std::vector<char>& touched);

/// Every body where it stands at time t pushes the sheet out (after the sheet moved without
/// seeing them); a kinematic body with its keyframed velocity over [t − dt, t]. With
/// `moving_only`, only the bodies that moved over [t − dt, t] (dynamic ones with a velocity,
/// kinematic ones whose keyframes moved them). Returns the contacts.
int push_sheet_out(const std::vector<Obstacle>& specs, double t, double dt,
                   std::vector<ObstacleState>& bodies, ContactSheet& sheet,
                   bool moving_only = false);

/// After self-contact moved nodes: every body that moved over [t − dt, t] (a flap making room
/// beside a rising box may have been moved into it) pushes the nodes inside it out, to its
/// surface only (no margin). A body at rest is left alone: a sheet lying on a floor, pushed a
/// little into the floor's margin by a flap landing on it, is met by the floor before the
/// next substep's self-contact, not pushed back through the flap now. Returns the contacts.
int push_out_of_moving_bodies(const std::vector<Obstacle>& specs, double t, double dt,
                              std::vector<ObstacleState>& bodies, ContactSheet sheet);

/// Membrane elements with a node in `touched` (|N| flags) stretched past `stretch_hi` by more
/// than a small slack: where contact and strain limiting could not both hold.
int count_conflicts(const SheetModel& model, const Points3& x, const std::vector<char>& touched,
                    double stretch_hi);

}  // namespace lamina
