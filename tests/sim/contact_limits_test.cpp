// Contact and strain limits that hold together: a heavy body dropped on a sheet held at two
// edges is caught (at 5 and 20 m/s), rests where the strain bound lets it sag, never has a
// sheet face inside it, and exchanges momentum with the sheet and the handles; handles that
// pull further than the bound allows stretch the sheet without collapsing a triangle.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "lamina/physics/closest_point_triangle.hpp"
#include "sim_fixture.hpp"

namespace lamina {
namespace {

/// A 1 m × 1 m Table 1 paper sheet with 6 cm edges held along x = 0 and x = 1, in the plane
/// z = 0, and one dynamic 8 kg obstacle (`body`: its shape fields) coming down at `speed`. One
/// substep per frame (dt = 1/300 s) so every substep is checked.
std::string hammock(const std::string& body, double speed, int frames,
                    const std::string& material = "{}") {
  return R"({
    "version": 1, "fracture": { "enabled": false }, "time": { "fps": 300, "substeps": 1, "frames": )" +
         std::to_string(frames) + R"( },
    "materials": { "paper": )" +
         material + R"( },
    "sheet": { "size": [1, 1] },
    "mesh": { "max_edge": 0.06, "min_edge": 0.06, "adaptive": false },
    "handles": [ { "region": { "box": [[-0.01, -0.01], [0.03, 1.01]] } },
                 { "region": { "box": [[0.97, -0.01], [1.01, 1.01]] } } ],
    "obstacles": [ { )" +
         body + R"(, "dynamic": true, "mass": 8, "friction": 0.3,
                     "velocity": [0, 0, )" +
         std::to_string(-speed) + R"(] } ] })";
}

/// How far below its supports (a span w apart, both at z = 0) a point can be pushed when the
/// material line through it may be at most L long: two straight lines to the point are the
/// shortest such line, 2·√((w/2)² + D²) ≤ L. A body resting on the sheet has its lowest point
/// on (the outside of) that line.
double deepest_point(double w, double L) { return std::sqrt(0.25 * L * L - 0.25 * w * w); }

/// The deepest any point of any sheet triangle is inside the obstacle (≤ 0 if none is), by
/// the exact closest point to a sphere's centre, or on a barycentric grid for other shapes.
double deepest_face_point(const Simulation& sim) {
  const ObstacleState& ob = sim.obstacles()[0];
  const Points3& x = sim.state().x;
  const Obstacle& spec = sim.scene().obstacles[0];
  double worst = -1e9;
  for (const MembraneElement& el : sim.model().elements) {
    const Vec3 a = x.row(el.nodes[0]), b = x.row(el.nodes[1]), c = x.row(el.nodes[2]);
    if (spec.type == Obstacle::Type::Sphere) {
      const Vec3 centre = ob.pose.apply(spec.center);
      const Vec3 q = closest_point_triangle(centre, a, b, c, nullptr);
      worst = std::max(worst, spec.radius - (q - centre).norm());
      continue;
    }
    const int m = 10;
    for (int i = 0; i <= m; ++i)
      for (int j = 0; i + j <= m; ++j) {
        const double u = double(i) / m, v = double(j) / m;
        const Vec3 p = u * a + v * b + (1 - u - v) * c;
        worst = std::max(worst, -ob.shape->signed_distance(ob.pose, p, nullptr));
      }
  }
  return worst;
}

struct Drop {
  const char* name;
  std::string body;
  double speed;
  double half_height;  ///< from the body's reference point to its lowest point (m)
  double rest_speed;   ///< the body's speed at the end is below this (m/s)
  /// How deep a sheet face may be inside the body at the end of a substep (m; negative:
  /// how far outside at least). The chord allowance (ball) and the face pass (box, mesh) keep
  /// every face point the 0.5 mm contact margin outside (measured: 0.50 mm on all four,
  /// 0.65 mm on the octahedron); the bound asks for half of it.
  double face_depth;
};

class HeavyBody : public ::testing::TestWithParam<Drop> {};

TEST_P(HeavyBody, IsCaughtByTheIntactSheetAndRestsInIt) {
  const Drop& drop = GetParam();
  // 0.6 s: the impact, then the body settling in the sheet.
  Simulation sim(test::scene_from(hammock(drop.body, drop.speed, 180)));
  const Scene& scene = sim.scene();
  double deepest_face = -1e9, highest_stretch = 1.0;
  for (int f = 0; f < scene.time.frames; ++f) {
    const FrameStats st = sim.advance_frame();
    highest_stretch = std::max(highest_stretch, st.max_stretch);
    // Checking faces costs a pass over the mesh: every third substep, and all of the first
    // 30 (the impact).
    if (f < 30 || f % 3 == 0) deepest_face = std::max(deepest_face, deepest_face_point(sim));
  }
  const ObstacleState& ob = sim.obstacles()[0];
  const Vec3 centre = ob.pose.apply(sim.obstacles()[0].shape->centroid());
  // Caught: at rest in the sheet, not below it.
  EXPECT_LT(ob.velocity.norm(), drop.rest_speed) << "still moving at " << ob.velocity.transpose();
  const double lowest = centre.z() - drop.half_height;
  // Resting where the strain bound lets the sheet sag: the free 0.94 m of material between
  // the handles may be at most strain_limit·0.94 m long (2 % allowed for the overshoot that
  // max_stretch reports, and the contact margin).
  const double free_span = 0.94;
  const double L = scene.solver.strain_limit.y() * free_span * 1.02;
  EXPECT_GT(lowest, -deepest_point(free_span, L) - 2e-3)
      << "sagged deeper than the strain bound allows";
  EXPECT_LT(lowest, -0.02) << "the body must rest in the sheet, pressing it down";
  // No sheet face inside the body at the end of a substep, to the case's bound.
  EXPECT_LT(deepest_face, drop.face_depth) << "a face ended a substep inside the body";
  // The sheet was stretched by the catch and the bound held it (conflicts aside).
  EXPECT_LT(highest_stretch, 3.0);
}

INSTANTIATE_TEST_SUITE_P(
    Bodies, HeavyBody,
    ::testing::Values(
        Drop{"ball", R"("type": "sphere", "center": [0.5, 0.5, 0.25], "radius": 0.2)", 5.0, 0.2,
             0.1, -2.5e-4},
        // Caught at 20 m/s, the ball keeps rolling to and fro in the hammock for seconds at
        // 0.04–0.32 m/s (measured to 1.2 s, with the stress stiffness on or off): caught is
        // below 2 % of the speed it came in at, under 1/2500 of its kinetic energy.
        Drop{"fast_ball", R"("type": "sphere", "center": [0.5, 0.5, 0.25], "radius": 0.2)", 20.0,
             0.2, 0.4, -2.5e-4},
        Drop{"box", R"("type": "box", "center": [0.5, 0.5, 0.2], "size": [0.3, 0.3, 0.3])", 5.0,
             0.15, 0.2, -2.5e-4},
        // An octahedron standing on its tip: a vertex that pokes between the sheet's nodes.
        Drop{"mesh", R"("type": "mesh", "path": "assets/octahedron.obj")", 5.0, 0.2, 0.2, -2.5e-4}),
    [](const ::testing::TestParamInfo<Drop>& i) { return std::string(i.param.name); });

/// Total momentum of the sheet (every node, pinned ones included) and the bodies, N·s.
Vec3 total_momentum(const Simulation& sim) {
  Vec3 p = Vec3::Zero();
  for (int n = 0; n < sim.model().num_nodes(); ++n)
    p += sim.model().mass[static_cast<std::size_t>(n)] * sim.state().v.row(n).transpose();
  for (std::size_t k = 0; k < sim.obstacles().size(); ++k)
    p += sim.scene().obstacles[k].mass * sim.obstacles()[k].velocity;
  return p;
}

double total_mass(const Simulation& sim) {
  double m = 0.0;
  for (double mi : sim.model().mass) m += mi;
  for (const Obstacle& o : sim.scene().obstacles) m += o.mass;
  return m;
}

// The first impact of the 8 kg ball at 5 m/s. With mass damping and air drag off (both act
// against absolute velocity, forces from outside the sheet and body) the only outside
// forces are gravity and the handles, so over the impact window
//   Δ(sheet + body momentum) = (M + m) g T + Σ handle impulses,
// and the momentum the body loses beyond what gravity gives it must be what the sheet and
// the handles took. Measured: the ball loses 50.4 N·s, and 0.015 N·s of the total change
// (0.03 %) is not accounted for. The issue asks for 5 %; the bound is 0.25 %, which a body
// that ignores what the sheet does to its share in the solve already breaks (0.6 %).
TEST(HeavyBodyMomentum, WhatTheBallLosesOnImpactTheSheetAndHandlesTake) {
  const double speed = 5.0;
  // 0.05 m of free fall to the sheet at 5 m/s: contact from frame 4, the ball stopped by
  // frame 19 (measured). The window runs to frame 20.
  const int frames = 20;
  Simulation sim(
      test::scene_from(hammock(R"("type": "sphere", "center": [0.5, 0.5, 0.25], "radius": 0.2)",
                               speed, frames, R"({ "rayleigh_alpha": 0, "air_drag": 1 })")));
  const Scene& scene = sim.scene();
  const double M = scene.obstacles[0].mass;
  const Vec3 p0 = total_momentum(sim);
  const Vec3 body0 = M * sim.obstacles()[0].velocity;
  Vec3 handles = Vec3::Zero();
  for (int f = 0; f < frames; ++f) {
    const FrameStats st = sim.advance_frame();
    for (const Vec3& h : st.handle_forces) handles += h / scene.time.fps;
  }
  const double T = frames / scene.time.fps;
  const Vec3 gravity = total_mass(sim) * scene.gravity * T;
  const Vec3 body1 = M * sim.obstacles()[0].velocity;
  // What the body lost beyond gravity's pull on it: the sheet's push.
  const Vec3 body_loss = body1 - body0 - M * scene.gravity * T;
  ASSERT_GT(body_loss.z(), 0.5 * M * speed) << "the window must hold most of the catch";
  const Vec3 unexplained = (total_momentum(sim) - p0) - gravity - handles;
  EXPECT_LT(unexplained.norm(), 0.0025 * body_loss.norm())
      << "momentum change " << (total_momentum(sim) - p0).transpose() << ", gravity "
      << gravity.transpose() << ", handles " << handles.transpose() << ", body lost "
      << body_loss.transpose();
}

/// A notched 0.4 m plate, gravity off, 4 mm to 3 cm edges, its two sides pulled apart by
/// 20 % in-plane: twice what the 10 % stretch bound allows.
std::string over_pull(const std::string& layers, const std::string& outline) {
  return R"({
    "version": 1, "fracture": { "enabled": false }, "gravity": [0, 0, 0], "time": { "fps": 30, "substeps": 10, "frames": 60 },
    "materials": { "paper": {} },
    "sheet": { )" +
         outline + R"(, "layers": )" + layers + R"( },
    "mesh": { "max_edge": 0.03, "min_edge": 0.004 },
    "handles": [
      { "region": { "box": [[-0.01, -0.01], [0.02, 0.41]] },
        "keyframes": [ { "t": 0, "translate": [0, 0, 0] }, { "t": 2, "translate": [-0.04, 0, 0] } ] },
      { "region": { "box": [[0.38, -0.01], [0.41, 0.41]] },
        "keyframes": [ { "t": 0, "translate": [0, 0, 0] }, { "t": 2, "translate": [0.04, 0, 0] } ] } ] })";
}

struct Pull {
  const char* name;
  std::string layers;
  std::string outline;
};

class OverConstrainedPull : public ::testing::TestWithParam<Pull> {};

TEST_P(OverConstrainedPull, RunsToTheEndStretchedPastTheBoundWithoutCollapse) {
  Simulation sim(test::scene_from(over_pull(GetParam().layers, GetParam().outline)));
  double smallest = 1.0, largest = 1.0;
  FrameStats last;
  for (int f = 0; f < sim.scene().time.frames; ++f) {
    last = sim.advance_frame();  // throws (fails the test) if the run fails
    smallest = std::min(smallest, last.min_stretch);
    largest = std::max(largest, last.max_stretch);
  }
  EXPECT_EQ(sim.frame(), 60);
  // No triangle squeezed: the smaller singular value stays above 0.5 in every frame.
  EXPECT_GT(smallest, 0.5);
  // The handles ask for 20 %: max_stretch reports the overshoot past the 1.1 bound.
  EXPECT_GT(last.max_stretch, 1.15);
  EXPECT_TRUE(std::isfinite(largest));
}

INSTANTIATE_TEST_SUITE_P(
    Sheets, OverConstrainedPull,
    ::testing::Values(Pull{"one_layer", R"([ { "material": "paper" } ])",
                           R"("size": [0.4, 0.4], "notches": [ [[0.2, 0.0], [0.2, 0.08]] ])"},
                      Pull{"two_layers", R"([ { "material": "paper" }, { "material": "paper" } ])",
                           R"("size": [0.4, 0.4], "notches": [ [[0.2, 0.0], [0.2, 0.08]] ])"},
                      // A trouser: a strip cut along most of its length, its legs pulled apart.
                      Pull{"trouser", R"([ { "material": "paper" } ])",
                           R"("size": [0.4, 0.4], "notches": [ [[0.0, 0.2], [0.25, 0.2]] ])"}),
    [](const ::testing::TestParamInfo<Pull>& i) { return std::string(i.param.name); });

}  // namespace
}  // namespace lamina
