#include "lamina/physics/body_coupling.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "lamina/geometry/obj_reader.hpp"
#include "lamina/physics/keyframes.hpp"
#include "lamina/physics/membrane.hpp"

namespace lamina {
namespace {

/// A node within this many contact margins of a dynamic body (plus its chord allowance)
/// carries part of the body's mass in the next substep; contact leaves touching nodes at
/// one margin.
constexpr double kShareReach = 1.5;
/// A node within this many contact margins of a kinematic body (plus its chord allowance) at
/// a substep's start rests on it and is held against it in the solve; contact leaves touching
/// nodes at one margin, and a node farther off is still falling or leaving.
constexpr double kHoldReach = 1.1;
/// A node moving off a kinematic body by more than this fraction of its contact margin in a
/// substep is leaving it, not resting on it.
constexpr double kLeavingSpeed = 1e-3;
/// Passes of the cyclic projection in body_push.
constexpr int kPushPasses = 50;
/// A triangle touched by contact counts as a conflict when it ends the substep stretched
/// past the bound by more than this fraction.
constexpr double kConflictSlack = 1e-3;

}  // namespace

RigidPose kinematic_pose(const Obstacle& spec, const ObstacleState& body, double t) {
  return pose_at(spec.keyframes, t, body.reference);
}

int collide(const Obstacle& spec, ObstacleState& body, const RigidPose& end, const Vec3& velocity,
            double dt, const Points3& x_start, ContactSheet& sheet, std::vector<char>& touched) {
  const int N = static_cast<int>(sheet.x.rows());
  // A curved body keeps nodes farther off by how deep the flat triangles between them could
  // sag into it (ObstacleShape::chord_allowance), so the surface stays outside too. It is
  // measured where the nodes would end without contact, with the body where it ends.
  std::vector<double> margin =
      body.shape->chord_allowance(end, sheet.x, sheet.triangles, sheet.margin);
  if (margin.empty()) margin.assign(static_cast<std::size_t>(N), 0.0);
  for (double& m : margin) m += sheet.margin;
  const ContactResult c =
      resolve_contacts(*body.shape, body.pose, end, velocity, spec.friction, margin, dt, x_start,
                       sheet.x, sheet.v, sheet.mass, sheet.pinned);
  const ContactResult faces =
      resolve_face_contacts(*body.shape, body.pose, end, velocity, sheet.margin, x_start, sheet.x,
                            sheet.v, sheet.mass, sheet.pinned, sheet.triangles);
  // A face pushed off an edge may tip one of its corners into a face of the body: the nodes
  // are checked once more, so that no node ends inside.
  ContactResult again;
  if (faces.contacts > 0)
    again = resolve_contacts(*body.shape, end, end, velocity, spec.friction, margin, dt, sheet.x,
                             sheet.x, sheet.v, sheet.mass, sheet.pinned);
  for (int n : c.nodes) touched[static_cast<std::size_t>(n)] = 1;
  for (int n : faces.nodes) touched[static_cast<std::size_t>(n)] = 1;
  body.pose = end;
  if (spec.dynamic) {
    body.velocity = velocity - (c.impulse + faces.impulse + again.impulse) / spec.mass;
  } else {
    body.velocity = velocity;
  }
  return c.contacts + faces.contacts;
}

BodyShare body_share(const Obstacle& spec, const ObstacleState& body, const ContactSheet& sheet) {
  // Nodes within half a margin of where contact left them: the contact margin plus, on a
  // sphere, the chord allowance.
  std::vector<double> allowance =
      body.shape->chord_allowance(body.pose, sheet.x, sheet.triangles, sheet.margin);
  BodyShare b;
  b.velocity = body.velocity;
  for (int n = 0; n < static_cast<int>(sheet.x.rows()); ++n) {
    if (sheet.pinned[static_cast<std::size_t>(n)]) continue;
    const double reach = kShareReach * sheet.margin +
                         (allowance.empty() ? 0.0 : allowance[static_cast<std::size_t>(n)]);
    Vec3 normal;
    const double d = body.shape->signed_distance(body.pose, sheet.x.row(n).transpose(), &normal);
    if (d < reach) {
      b.nodes.push_back(n);
      b.normals.push_back(normal);
    }
  }
  // And the corners of triangles that an edge or a tip of the body rests on.
  face_contact_nodes(*body.shape, body.pose, sheet.x, sheet.pinned, sheet.triangles,
                     kShareReach * sheet.margin, &b.nodes, &b.normals);
  if (!b.nodes.empty()) b.mass_each = spec.mass / static_cast<double>(b.nodes.size());
  return b;
}

KinematicHolds kinematic_holds(const std::vector<Obstacle>& specs,
                               const std::vector<ObstacleState>& bodies, const ContactSheet& sheet,
                               double t1, double dt) {
  const std::size_t N = static_cast<std::size_t>(sheet.x.rows());
  // Per node: the nearest kinematic body in reach, by how far the node is past its margin.
  std::vector<double> best(N, std::numeric_limits<double>::infinity());
  std::vector<std::size_t> body(N, 0);
  std::vector<Vec3> normal(N, Vec3::Zero());
  std::vector<double> margin(N, 0.0);
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    if (specs[k].dynamic) continue;
    const ObstacleState& ob = bodies[k];
    const std::vector<double> allowance =
        ob.shape->chord_allowance(ob.pose, sheet.x, sheet.triangles, sheet.margin);
    for (std::size_t n = 0; n < N; ++n) {
      if (sheet.pinned[n]) continue;
      const double m = sheet.margin + (allowance.empty() ? 0.0 : allowance[n]);
      Vec3 nrm;
      const double d =
          ob.shape->signed_distance(ob.pose, sheet.x.row(static_cast<Eigen::Index>(n)), &nrm);
      if (d < kHoldReach * m && d - m < best[n]) {
        best[n] = d - m;
        body[n] = k;
        normal[n] = nrm;
        margin[n] = m;
      }
    }
  }
  // And the corners of triangles that a kinematic body's edge or tip rests on, held along
  // the direction the triangle is pushed off it.
  std::vector<int> listed;
  for (std::size_t n = 0; n < N; ++n)
    if (std::isfinite(best[n])) listed.push_back(static_cast<int>(n));
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    if (specs[k].dynamic) continue;
    std::vector<Vec3> normals(listed.size(), Vec3::Zero());
    const std::size_t before = listed.size();
    face_contact_nodes(*bodies[k].shape, bodies[k].pose, sheet.x, sheet.pinned, sheet.triangles,
                       kHoldReach * sheet.margin, &listed, &normals);
    for (std::size_t j = before; j < listed.size(); ++j) {
      const std::size_t n = static_cast<std::size_t>(listed[j]);
      best[n] = 0.0;
      body[n] = k;
      normal[n] = normals[j];
      margin[n] = sheet.margin;
    }
  }
  // Each kinematic body's motion over the substep: its reference point's start and velocity,
  // and the angular velocity ω that turns its start rotation into its end rotation.
  std::vector<Vec3> ref_start(bodies.size()), ref_velocity(bodies.size()), omega(bodies.size());
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    if (specs[k].dynamic) continue;
    const ObstacleState& ob = bodies[k];
    const RigidPose end = kinematic_pose(specs[k], ob, t1);
    ref_start[k] = ob.pose.apply(ob.reference);
    ref_velocity[k] = (end.apply(ob.reference) - ref_start[k]) / dt;
    const Eigen::AngleAxisd turn(Mat3(end.rotation * ob.pose.rotation.transpose()));
    omega[k] = (turn.angle() / dt) * turn.axis();
  }
  KinematicHolds out;
  for (std::size_t n = 0; n < N; ++n) {
    if (!std::isfinite(best[n])) continue;
    const std::size_t k = body[n];
    // The surface's velocity at the node: the reference point's, plus ω × r.
    const Vec3 x = sheet.x.row(static_cast<Eigen::Index>(n)).transpose();
    const Vec3 surface = ref_velocity[k] + omega[k].cross(x - ref_start[k]);
    // A node already leaving the surface is not resting on it (a held node's own speed along
    // the normal is zero to rounding, and rounding must not decide).
    const Vec3 v = sheet.v.row(static_cast<Eigen::Index>(n)).transpose();
    if ((v - surface).dot(normal[n]) > kLeavingSpeed * margin[n] / dt) continue;
    out.holds.nodes.push_back(static_cast<int>(n));
    out.holds.normals.push_back(normal[n]);
    out.holds.normal_speed.push_back(surface.dot(normal[n]));
    out.body.push_back(k);
    out.surface_velocity.push_back(surface);
  }
  return out;
}

void finish_holds(const std::vector<Obstacle>& specs, const KinematicHolds& holds, double dt,
                  ContactSheet& sheet) {
  const SurfaceHolds& h = holds.holds;
  for (std::size_t k = 0; k < h.force.size(); ++k) {
    const int i = h.nodes[k];
    const Vec3& n = h.normals[k];
    const double m = sheet.mass[static_cast<std::size_t>(i)];
    if (h.force[k] < 0.0) {
      sheet.v.row(i) -= (h.force[k] * dt / m) * n.transpose();
      continue;
    }
    const Vec3 v_rel = sheet.v.row(i).transpose() - holds.surface_velocity[k];
    const Vec3 across = v_rel - v_rel.dot(n) * n;
    const double speed = across.norm();
    if (!(speed > 0.0)) continue;
    const double taken = std::min(speed, specs[holds.body[k]].friction * h.force[k] * dt / m);
    sheet.v.row(i) -= (taken / speed) * across.transpose();
  }
}

int count_held(const KinematicHolds& holds, const std::vector<char>& touched) {
  int count = 0;
  for (std::size_t k = 0; k < holds.holds.force.size(); ++k)
    count += !touched[static_cast<std::size_t>(holds.holds.nodes[k])];
  return count;
}

BodyShares body_shares(const std::vector<Obstacle>& specs, const std::vector<ObstacleState>& bodies,
                       const ContactSheet& sheet) {
  BodyShares out;
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    if (!specs[k].dynamic) continue;
    BodyShare b = body_share(specs[k], bodies[k], sheet);
    if (b.nodes.empty()) continue;
    out.shares.push_back(std::move(b));
    out.body.push_back(k);
  }
  return out;
}

Vec3 body_push(const BodyShare& share, const Points3& x, const Points3& x_before) {
  // Node i went δᵢ = xᵢ − x_beforeᵢ; into the body by pᵢ = max(0, −δᵢ·nᵢ). The push s is
  // the smallest with s·(−nᵢ) ≥ pᵢ for every i (each node back outside): Dykstra's cyclic
  // projections onto those half-spaces, which converge to the least-norm point, so an
  // uneven mesh does not tilt the push the way plain cyclic projection would.
  const std::size_t n = share.nodes.size();
  std::vector<double> depth(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 d = (x.row(share.nodes[i]) - x_before.row(share.nodes[i])).transpose();
    depth[i] = std::max(0.0, -d.dot(share.normals[i]));
  }
  Vec3 s = Vec3::Zero();
  std::vector<Vec3> carry(n, Vec3::Zero());
  for (int pass = 0; pass < kPushPasses; ++pass) {
    double moved = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 z = s + carry[i];
      const double excess = z.dot(share.normals[i]) + depth[i];
      const Vec3 next = excess > 0.0 ? Vec3(z - excess * share.normals[i]) : z;
      carry[i] = z - next;
      moved = std::max(moved, (next - s).norm());
      s = next;
    }
    if (!(moved > 1e-12)) break;
  }
  return s;
}

void apply_solve_impulses(const std::vector<Obstacle>& specs, const BodyShares& shares,
                          const Vec3& gravity, double dt, std::vector<ObstacleState>& bodies) {
  for (std::size_t k = 0; k < bodies.size(); ++k)
    if (specs[k].dynamic) bodies[k].velocity += dt * gravity;
  for (std::size_t j = 0; j < shares.shares.size(); ++j) {
    const std::size_t k = shares.body[j];
    bodies[k].velocity += shares.shares[j].solve_impulse / specs[k].mass;
  }
}

int advance_dynamic_bodies(const std::vector<Obstacle>& specs, double dt, const Points3& x_start,
                           std::vector<ObstacleState>& bodies, ContactSheet& sheet,
                           std::vector<char>& touched) {
  int contacts = 0;
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    if (!specs[k].dynamic) continue;
    RigidPose end = bodies[k].pose;
    end.translation += dt * bodies[k].velocity;
    contacts += collide(specs[k], bodies[k], end, bodies[k].velocity, dt, x_start, sheet, touched);
  }
  return contacts;
}

std::vector<Vec3> stop_bodies_by_limiter(const std::vector<Obstacle>& specs,
                                         const BodyShares& shares, const Points3& x,
                                         const Points3& x_unlimited, double dt,
                                         const std::vector<Vec3>& limiter_taken, int substeps,
                                         std::vector<ObstacleState>& bodies,
                                         std::vector<Vec3>& handle_forces) {
  std::vector<Vec3> limiter_shift(bodies.size(), Vec3::Zero());
  for (std::size_t j = 0; j < shares.shares.size(); ++j) {
    const std::size_t k = shares.body[j];
    ObstacleState& ob = bodies[k];
    const Vec3 shift = body_push(shares.shares[j], x, x_unlimited);
    const double len = shift.norm();
    if (!(len > 0.0)) continue;
    // The limiter may at most stop the body's approach within this substep: a projection
    // that also undoes earlier over-stretch must not throw the body back (strain limiting
    // is inelastic; without this cap a paper hammock acts as a trampoline). What is left
    // stays as stretch past the bound, for the sheet's elasticity and later substeps.
    const Vec3 dir = shift / len;
    const double taken = std::min(len, dt * std::max(0.0, -ob.velocity.dot(dir)));
    const Vec3 dv = (taken / dt) * dir;
    ob.velocity += dv;
    limiter_shift[k] = taken * dir;
    // The handles that held the sheet take the impulse, in proportion to what each took
    // from the projections (equally if none did).
    const Vec3 impulse = specs[k].mass * dv;
    double total = 0.0;
    for (const Vec3& h : limiter_taken) total += h.norm();
    for (std::size_t h = 0; h < handle_forces.size(); ++h) {
      const double part = total > 0.0 ? limiter_taken[h].norm() / total
                                      : 1.0 / static_cast<double>(handle_forces.size());
      handle_forces[h] += part * impulse / dt / substeps;
    }
  }
  return limiter_shift;
}

int settle_bodies(const std::vector<Obstacle>& specs, const std::vector<Vec3>& limiter_shift,
                  double t1, double dt, const Points3& x_start, std::vector<ObstacleState>& bodies,
                  ContactSheet& sheet, std::vector<char>& touched) {
  int contacts = 0;
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    const ObstacleState& ob = bodies[k];
    RigidPose end;
    Vec3 vel;
    if (specs[k].dynamic) {
      end = ob.pose;
      end.translation += limiter_shift[k];
      vel = ob.velocity;
    } else {
      end = kinematic_pose(specs[k], ob, t1);
      vel = (end.apply(ob.reference) - ob.pose.apply(ob.reference)) / dt;
    }
    contacts += collide(specs[k], bodies[k], end, vel, dt, x_start, sheet, touched);
  }
  return contacts;
}

int push_sheet_out(const std::vector<Obstacle>& specs, double t, double dt,
                   std::vector<ObstacleState>& bodies, ContactSheet& sheet, bool moving_only) {
  std::vector<char> touched(static_cast<std::size_t>(sheet.x.rows()), 0);
  const Points3 x_now = sheet.x;
  int contacts = 0;
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    Vec3 vel = bodies[k].velocity;
    bool moved = vel.squaredNorm() > 0.0;
    if (!specs[k].dynamic) {
      const Vec3 c = bodies[k].reference;
      const RigidPose before = kinematic_pose(specs[k], bodies[k], t - dt);
      const RigidPose now = kinematic_pose(specs[k], bodies[k], t);
      vel = (now.apply(c) - before.apply(c)) / dt;
      moved = vel.squaredNorm() > 0.0 || now.rotation != before.rotation;
    }
    if (moving_only && !moved) continue;
    contacts += collide(specs[k], bodies[k], bodies[k].pose, vel, dt, x_now, sheet, touched);
  }
  return contacts;
}

int push_out_of_moving_bodies(const std::vector<Obstacle>& specs, double t, double dt,
                              std::vector<ObstacleState>& bodies, ContactSheet sheet) {
  sheet.margin = 0.0;
  return push_sheet_out(specs, t, dt, bodies, sheet, true);
}

int count_conflicts(const SheetModel& model, const Points3& x, const std::vector<char>& touched,
                    double stretch_hi) {
  const double hi = stretch_hi * (1.0 + kConflictSlack);
  int conflicts = 0;
  for (const MembraneElement& el : model.elements) {
    if (!touched[static_cast<std::size_t>(el.nodes[0])] &&
        !touched[static_cast<std::size_t>(el.nodes[1])] &&
        !touched[static_cast<std::size_t>(el.nodes[2])])
      continue;
    const double s1 =
        membrane_kinematics(x.row(el.nodes[0]), x.row(el.nodes[1]), x.row(el.nodes[2]), el.rest)
            .singular_values.x();
    conflicts += s1 > hi ? 1 : 0;
  }
  return conflicts;
}

std::vector<ObstacleState> place_obstacles(const Scene& scene, double contact_margin) {
  std::vector<ObstacleState> bodies;
  for (const Obstacle& o : scene.obstacles) {
    std::shared_ptr<ObstacleShape> shape;
    if (o.type == Obstacle::Type::Mesh) {
      const TriangleSoup soup = read_obj(o.path);
      shape = std::make_shared<ObstacleShape>(o, &soup, contact_margin);
    } else {
      shape = std::make_shared<ObstacleShape>(o);
    }
    ObstacleState st;
    st.shape = shape;
    st.velocity = o.dynamic ? o.velocity : Vec3::Zero();
    st.reference = shape->centroid();
    bodies.push_back(st);
  }
  for (std::size_t k = 0; k < bodies.size(); ++k)
    if (!scene.obstacles[k].dynamic)
      bodies[k].pose = kinematic_pose(scene.obstacles[k], bodies[k], 0.0);
  return bodies;
}

}  // namespace lamina
