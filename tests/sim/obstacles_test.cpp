// Sheet against obstacles through the whole pipeline: nothing ends a substep inside, and a
// dynamic ball gives momentum to the sheet it hits.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "lamina/scene/scene_io.hpp"
#include "lamina/sim/frame_stats.hpp"
#include "sim_fixture.hpp"

namespace lamina {
namespace {

constexpr double kNone = -std::numeric_limits<double>::infinity();

struct Case {
  const char* name;
  const char* obstacle;
  /// The least distance every point of every triangle must keep from the obstacle, or
  /// −infinity where it is not promised (box edges and mesh edges are not covered by the
  /// chord allowance, docs/dynamics.md).
  double face_clearance;
};

class Drape : public ::testing::TestWithParam<Case> {};

TEST_P(Drape, NoNodeOrFaceEndsASubstepInsideTheObstacle) {
  // A sheet dropped from 5 cm onto the obstacle; one substep per frame, so every substep is
  // checked. The sheet falls ~0.4 m in the 0.3 s simulated, well into the obstacle's space.
  const std::string json = std::string(R"({
    "version": 1, "fracture": { "enabled": false }, "time": { "fps": 300, "substeps": 1, "frames": 90 },
    "materials": { "paper": {} },
    "sheet": { "size": [0.4, 0.4], "placement": { "origin": [-0.2, -0.2, 0.05] } },
    "mesh": { "max_edge": 0.04 },
    "obstacles": [ )") + GetParam().obstacle +
                           "] }";
  Simulation sim(test::scene_from(json));
  double worst_node = 1e9, worst_face = 1e9;
  int touching_frames = 0;
  for (int f = 0; f < 90; ++f) {
    const FrameStats st = sim.advance_frame();
    touching_frames += st.contacts > 0;
    const ObstacleState& ob = sim.obstacles()[0];
    const Points3& x = sim.state().x;
    for (int n = 0; n < sim.model().num_nodes(); ++n)
      worst_node =
          std::min(worst_node, ob.shape->signed_distance(ob.pose, x.row(n).transpose(), nullptr));
    if (GetParam().face_clearance == kNone) continue;
    for (const MembraneElement& el : sim.model().elements) {
      const int m = 12;  // barycentric grid with the centroid and edge midpoints
      for (int i = 0; i <= m; ++i)
        for (int j = 0; i + j <= m; ++j) {
          const double a = double(i) / m, b = double(j) / m;
          const Vec3 p =
              (a * x.row(el.nodes[0]) + b * x.row(el.nodes[1]) + (1 - a - b) * x.row(el.nodes[2]))
                  .transpose();
          worst_face = std::min(worst_face, ob.shape->signed_distance(ob.pose, p, nullptr));
        }
    }
  }
  EXPECT_GT(touching_frames, 30) << "the sheet must actually rest on the obstacle";
  EXPECT_GE(worst_node, -1e-9) << "a node ended a substep inside";
  EXPECT_GE(worst_face, GetParam().face_clearance) << "a triangle dipped into the obstacle";
}

// Face clearances: on the ball at least 0.4 of the 0.5 mm contact margin (measured 0.499 mm;
// −2.0 mm without the chord allowance; not all of it, as the allowance is measured before
// contact moves the nodes); on the plane, which is flat, the whole margin.
INSTANTIATE_TEST_SUITE_P(
    Shapes, Drape,
    ::testing::Values(
        Case{"sphere", R"({ "type": "sphere", "center": [0, 0, -0.1], "radius": 0.1 })", 0.4e-3},
        Case{"plane", R"({ "type": "plane", "point": [0, 0, -0.02], "normal": [0, 0.2, 1] })",
             0.5e-3 - 1e-12},
        Case{"box", R"({ "type": "box", "center": [0, 0, -0.1], "size": [0.2, 0.15, 0.2] })",
             kNone},
        Case{"mesh", R"({ "type": "mesh", "path": "assets/cube.obj",
                                        "keyframes": [ { "t": 0, "translate": [0, 0, -0.55], "rotate_deg": [0, 0, 30] } ] })",
             kNone},
        Case{"moving_box", R"({ "type": "box", "center": [0, 0, -0.3], "size": [0.1, 0.1, 0.1],
                                              "keyframes": [ { "t": 0, "translate": [0, 0, 0] },
                                                             { "t": 0.3, "translate": [0, 0, 0.5] } ] })",
             kNone}),
    [](const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.name); });

TEST(DynamicBall, BallDroppedOnHeldSheetSlowsDownAndPushesTheSheet) {
  // A 0.2 kg ball falls from 10 cm onto a sheet held at its four corners.
  const Scene scene = test::scene_from(R"({
    "version": 1, "fracture": { "enabled": false }, "time": { "fps": 60, "substeps": 10, "frames": 24 },
    "materials": { "paper": {} },
    "sheet": { "size": [0.4, 0.4], "placement": { "origin": [-0.2, -0.2, 0] } },
    "mesh": { "max_edge": 0.03 },
    "handles": [
      { "region": { "circle": { "center": [0, 0], "radius": 0.02 } } },
      { "region": { "circle": { "center": [0.4, 0], "radius": 0.02 } } },
      { "region": { "circle": { "center": [0, 0.4], "radius": 0.02 } } },
      { "region": { "circle": { "center": [0.4, 0.4], "radius": 0.02 } } } ],
    "obstacles": [ { "type": "sphere", "center": [0, 0, 0.15], "radius": 0.05, "dynamic": true, "mass": 0.2,
                     "velocity": [0, 0, 0] } ]
  })");
  Simulation sim(scene);
  double hit_time = -1.0;
  for (int f = 0; f < scene.time.frames; ++f) {
    const FrameStats st = sim.advance_frame();
    if (hit_time < 0 && st.contacts > 0) hit_time = sim.time();
  }
  ASSERT_GT(hit_time, 0.0) << "the ball never reached the sheet";
  // Free fall would give v = −g t by now; the sheet has taken momentum from the ball.
  const double free_fall = -9.81 * sim.time();
  const double vz = sim.obstacles()[0].velocity.z();
  EXPECT_GT(vz, free_fall + 0.5) << "ball velocity " << vz << " vs free fall " << free_fall;
  // The ball rests on (or bounces in) the sheet: it is above where it would be in free fall.
  const double z = sim.obstacles()[0].pose.translation.z() + 0.15;
  EXPECT_GT(z, 0.15 - 0.5 * 9.81 * sim.time() * sim.time() + 0.05);
  // And the sheet under it sagged.
  EXPECT_LT(sim.state().x.col(2).minCoeff(), -0.01);
}

// stats.jsonl splits the dynamics stage into assembly, setup, PCG, strain limiting and
// contact: each part is a real share of the stage, they add up to no more than it, and with a
// body on the sheet contact takes time too.
TEST(DynamicBall, TheDynamicsSplitAddsUpToTheStage) {
  const Scene scene = test::scene_from(R"({
    "version": 1, "fracture": { "enabled": false }, "time": { "fps": 60, "substeps": 10, "frames": 4 },
    "materials": { "paper": {} },
    "sheet": { "size": [0.4, 0.4], "placement": { "origin": [-0.2, -0.2, 0] } },
    "mesh": { "max_edge": 0.03 },
    "handles": [ { "region": { "circle": { "center": [0, 0], "radius": 0.02 } } } ],
    "obstacles": [ { "type": "sphere", "center": [0.2, 0.2, 0.0], "radius": 0.05 } ]
  })");
  Simulation sim(scene);
  for (int f = 0; f < scene.time.frames; ++f) {
    const FrameStats st = sim.advance_frame();
    SCOPED_TRACE("frame " + std::to_string(st.frame));
    for (double part : {st.assembly_ms, st.setup_ms, st.pcg_ms, st.limit_ms, st.contact_ms})
      EXPECT_GT(part, 0.0);
    const double sum = st.assembly_ms + st.setup_ms + st.pcg_ms + st.limit_ms + st.contact_ms;
    EXPECT_LE(sum, st.dynamics_ms);
    // The steps are most of the stage; the rest is bookkeeping (targets, springs, order).
    EXPECT_GT(sum, 0.5 * st.dynamics_ms);
    const nlohmann::ordered_json j = to_json(st);
    const auto& split = j.at("dynamics_split_ms");
    EXPECT_DOUBLE_EQ(split.at("pcg").get<double>(), st.pcg_ms);
    EXPECT_NEAR(split.at("other").get<double>(), st.dynamics_ms - sum, 1e-9 * st.dynamics_ms);
  }
}

// A sheet on a plane inclined at θ = 20° (tan θ = 0.364), mass damping and air drag off:
// with μ = 0.6 it stays put; with μ = 0.2 it slides down with a = g (sin θ − μ cos θ) =
// 1.51 m/s², ½ a t² = 0.189 m in 0.5 s. Coulomb friction comes from contact alone here: the
// nodes rest on the plane and are held on it in the solve, and each loses μ·F·Δt/m of sliding
// speed a substep, F = m g cos θ its holding force.
TEST(Friction, SheetOnAnInclineSticksOrSlidesAsMuAgainstTanTheta) {
  const double theta = 20.0 * M_PI / 180.0, g = 9.81, T = 0.5;
  const Vec3 normal(std::sin(theta), 0, std::cos(theta)),
      down(std::cos(theta), 0, -std::sin(theta));
  for (const double mu : {0.6, 0.2}) {
    Simulation sim(test::scene_from(R"({
      "version": 1, "fracture": { "enabled": false }, "time": { "fps": 30, "substeps": 10, "frames": 15 },
      "materials": { "paper": { "rayleigh_alpha": 0, "air_drag": 1 } },
      "sheet": { "size": [0.1, 0.1],
                 "placement": { "origin": [0.000342, 0, 0.00094], "rotation_deg": [0, 20, 0] } },
      "mesh": { "max_edge": 0.02 },
      "obstacles": [ { "type": "plane", "point": [0, 0, 0], "normal": [0.342020143, 0, 0.939692621],
                       "friction": )" +
                                    std::to_string(mu) + R"( } ] })"));
    const Vec3 start = sim.state().x.colwise().mean().transpose();
    for (int f = 0; f < sim.scene().time.frames; ++f) sim.advance_frame();
    const Vec3 moved = sim.state().x.colwise().mean().transpose() - start;
    const Vec3 v = sim.state().v.colwise().mean().transpose();
    const double along = moved.dot(down);
    // It stays on the plane, at the contact margin.
    EXPECT_NEAR(sim.state().x.colwise().mean().dot(normal.transpose()), 0.5e-3, 1e-5);
    if (mu > std::tan(theta)) {
      // Stuck: no sliding speed left. Friction acts on the velocity after the solve, so each
      // substep's gravity step down the slope, g sin θ Δt², stays: 150 of them creep 5.6 mm,
      // at constant speed, not accelerating.
      EXPECT_LT(std::abs(v.dot(down)), 1e-6) << "mu " << mu;
      EXPECT_NEAR(along, 150 * g * std::sin(theta) * std::pow(1.0 / 300, 2), 1e-3) << "mu " << mu;
    } else {
      const double a = g * (std::sin(theta) - mu * std::cos(theta));
      EXPECT_NEAR(v.dot(down) / (a * T), 1.0, 0.05) << "mu " << mu;
      EXPECT_NEAR(along / (0.5 * a * T * T), 1.0, 0.1) << "mu " << mu;
    }
  }
}

// A 0.1 m sheet lying on a box that turns 90° about the vertical through the sheet's
// centre in 1 s (ω = π/2 rad/s), mass damping and air drag off. The box's centre does not
// move: only its surface velocity ω × r can carry the sheet. With μ = 0.6 friction holds
// the corners (ω² r = 0.17 m/s² against μ g = 5.9 m/s²) and the sheet turns with the box;
// without friction nothing turns it.
TEST(Friction, SheetOnATurningBoxTurnsWithItOnlyByFriction) {
  for (const double mu : {0.6, 0.0}) {
    Simulation sim(test::scene_from(R"({
      "version": 1, "fracture": { "enabled": false }, "time": { "fps": 30, "substeps": 10, "frames": 30 },
      "materials": { "paper": { "rayleigh_alpha": 0, "air_drag": 1 } },
      "sheet": { "size": [0.1, 0.1], "placement": { "origin": [0, 0, 0.0005] } },
      "mesh": { "max_edge": 0.02 },
      "obstacles": [ { "type": "box", "center": [0.05, 0.05, -0.05], "size": [0.4, 0.4, 0.1],
                       "friction": )" +
                                    std::to_string(mu) + R"(,
                       "keyframes": [ { "t": 0 }, { "t": 1, "rotate_deg": [0, 0, 90] } ] } ] })"));
    const Points3 x0 = sim.state().x;
    for (int f = 0; f < sim.scene().time.frames; ++f) sim.advance_frame();
    // Each node's turn about the axis (0.05, 0.05), from where it started.
    const Vec2 axis(0.05, 0.05);
    double mean = 0.0, lo = 1e9, hi = -1e9;
    int n = 0;
    for (int i = 0; i < sim.model().num_nodes(); ++i) {
      const Vec2 a = x0.row(i).head<2>().transpose() - axis;
      const Vec2 b = sim.state().x.row(i).head<2>().transpose() - axis;
      if (a.norm() < 0.02) continue;  // too near the axis to read an angle
      const double turn = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b)) * 180.0 / M_PI;
      mean += turn, lo = std::min(lo, turn), hi = std::max(hi, turn), ++n;
    }
    ASSERT_GT(n, 20);
    mean /= n;
    // It stays on the box, at the contact margin.
    EXPECT_NEAR(sim.state().x.col(2).mean(), 0.5e-3, 1e-5) << "mu " << mu;
    if (mu > 0) {
      // Measured 89.30°, every node within 0.001° of it: the box starts at full speed and
      // the sheet slips until friction has brought it up to ω r, about ω² r / (2 μ g) =
      // 0.6° at the mean radius.
      EXPECT_NEAR(mean, 90.0, 1.5);
      EXPECT_LT(hi - lo, 0.1) << "turned as one piece";
    } else {
      EXPECT_LT(std::abs(mean), 0.01);  // measured 1e-11°
    }
  }
}

// A sheet pressed between a floor and a box that comes down to 0.8 mm above it: less than
// the two 0.5 mm contact margins, so both cannot hold. Whichever obstacle is met last, no
// node may end inside either body: under the box every node ends in the gap. Not yet met
// for a gap narrower than one margin: at 0.3 mm the obstacle met last pushes nodes 0.5 mm
// off itself and into the other (measured: into the floor with the box last, into the box
// with the floor last; docs/dynamics.md).
TEST(Squeeze, NodeBetweenTwoObstaclesEndsInTheGapNotInsideEither) {
  const std::string floor = R"({ "type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1] })";
  const std::string box = R"({ "type": "box", "center": [0.1, 0.1, 0.065], "size": [0.1, 0.1, 0.1],
      "keyframes": [ { "t": 0, "translate": [0, 0, 0] }, { "t": 0.3, "translate": [0, 0, -0.0142] } ] })";
  for (const bool box_last : {true, false}) {
    Simulation sim(test::scene_from(R"({
      "version": 1, "fracture": { "enabled": false }, "gravity": [0, 0, 0], "time": { "fps": 30, "substeps": 10, "frames": 12 },
      "materials": { "paper": {} },
      "sheet": { "size": [0.2, 0.2], "placement": { "origin": [0, 0, 0.01] } },
      "mesh": { "max_edge": 0.02 },
      "obstacles": [ )" + (box_last ? floor + ", " + box : box + ", " + floor) +
                                    R"( ] })"));
    for (int f = 0; f < sim.scene().time.frames; ++f) sim.advance_frame();
    int under = 0;
    for (int n = 0; n < sim.model().num_nodes(); ++n) {
      const Vec3 x = sim.state().x.row(n).transpose();
      ASSERT_TRUE(x.allFinite());
      EXPECT_GE(x.z(), 0.0) << "node " << n << " inside the floor, box last " << box_last;
      const bool below_box = std::abs(x.x() - 0.1) < 0.05 && std::abs(x.y() - 0.1) < 0.05;
      if (!below_box) continue;
      ++under;
      EXPECT_LE(x.z(), 0.0008 + 1e-12) << "node " << n << " inside the box, box last " << box_last;
    }
    EXPECT_GT(under, 10);
  }
}

// tests/scenes/plain/rod_fold.json: a 90 × 40 cm sheet of the default paper dropped 3.5 cm
// onto a 3 cm square rod, a floor below, folding over the rod and onto the floor. Contact
// that only pushed nodes back out after the solve pumped energy into it: at 2 cm elements
// the stretch reached 12.6 by frame 8, and the sheet's energy 31 J from the 0.24 J it was
// dropped with. With the resting nodes held inside the solve it comes to rest (measured:
// stretch at most 1.054, no contact–limiter conflict, the energy never rising by more than
// 0.18 mJ a frame, kinetic energy 0.08 mJ at frame 30, no crossing). Fracture off: under the
// defaults the sheet also tears where it creases on the floor (docs/dynamics.md, *Contact
// held in the solve*).
TEST(RodFold, ASheetDroppedOverARodComesToRestWithoutContactPumpingEnergy) {
  Scene scene = load_scene(test::source_dir() / "tests" / "scenes" / "plain" / "rod_fold.json",
                           {"fracture.enabled=false"});
  Simulation sim(scene);
  double previous = std::numeric_limits<double>::infinity();
  FrameStats st;
  for (int f = 0; f < scene.time.frames; ++f) {
    st = sim.advance_frame();
    ASSERT_LT(st.max_stretch, 1.1) << "frame " << f + 1;
    EXPECT_EQ(st.contact_limit_conflicts, 0) << "frame " << f + 1;
    // Where it folds onto itself on the floor, self-contact keeps it apart (up to 327
    // contacts a frame, measured).
    EXPECT_EQ(st.self_intersections.total(), 0) << "frame " << f + 1;
    EXPECT_LT(std::abs(st.energy_flows.contact), 0.1) << "frame " << f + 1;
    const double total = st.energy_end.total();
    EXPECT_LT(total, previous + 1e-3) << "frame " << f + 1;
    previous = total;
  }
  EXPECT_GT(st.contacts, 1000);            // it lies on the rod and the floor
  EXPECT_LT(st.energy_end.kinetic, 3e-4);  // of the 0.24 J it was dropped with
  // It hangs over the rod: no node above the rod's footprint is inside it (below its top face,
  // 0.3 m, and the contact margin), and some rest on that face (the 4 cm elements also tent
  // over its edges, up to 1.2 cm; nodes far below are the sheet's ends, slid under the rod on
  // the floor).
  int over = 0, on_top = 0;
  for (int n = 0; n < sim.model().num_nodes(); ++n) {
    const Vec3 x = sim.state().x.row(n).transpose();
    if (std::abs(x.x()) < 0.015 && std::abs(x.y()) < 0.15 && x.z() > 0.2) {
      ++over;
      EXPECT_GE(x.z(), 0.3005 - 1e-6) << "node " << n;
      on_top += x.z() < 0.3005 + 1e-3 ? 1 : 0;
    }
  }
  EXPECT_GT(over, 10);
  EXPECT_GT(on_top, 3);
}

// A sheet lying on the floor, one edge lifted 10 cm in 0.5 s: held nodes let go of the floor
// as soon as the sheet pulls them off it, and the rest stays on the floor.
TEST(RodFold, HeldNodesLetGoWhenTheSheetPullsThemOffTheFloor) {
  Simulation sim(test::scene_from(R"({
    "version": 1, "fracture": { "enabled": false }, "time": { "frames": 15 },
    "materials": { "paper": {} },
    "sheet": { "size": [0.3, 0.2], "placement": { "origin": [0, 0, 0.0005] } },
    "mesh": { "max_edge": 0.02 },
    "handles": [ { "region": { "box": [[0.28, 0.0], [0.3, 0.2]]},
                   "keyframes": [ { "t": 0, "translate": [0, 0, 0] }, { "t": 0.5, "translate": [0, 0, 0.1] } ] } ],
    "obstacles": [ { "type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1] } ]
  })"));
  FrameStats st;
  double stretch = 0.0;
  for (int f = 0; f < 15; ++f) {
    st = sim.advance_frame();
    stretch = std::max(stretch, st.max_stretch);
  }
  // Let go, the sheet peels off the floor as it is lifted: measured 1.019 at most. Holds that
  // kept the nodes on the floor until the strain limiter tore them off left it at the
  // limiter's bound, 1.1.
  EXPECT_LT(stretch, 1.05);
  double near_edge = 0.0, far_edge = 1.0;
  for (int n = 0; n < sim.model().num_nodes(); ++n) {
    const Vec2 u = sim.mesh().X.row(sim.model().node_vertex[static_cast<std::size_t>(n)]);
    const double z = sim.state().x(n, 2);
    if (std::abs(u.x() - 0.25) < 0.011) near_edge = std::max(near_edge, z);
    if (u.x() < 0.05) far_edge = std::min(far_edge, z);
  }
  // 3 cm from the lifted edge the sheet is off the floor by centimetres; its far end lies on it.
  EXPECT_GT(near_edge, 0.02);
  EXPECT_NEAR(far_edge, 0.5e-3, 1e-6);
  EXPECT_GT(st.contacts, 0);
}

}  // namespace
}  // namespace lamina
