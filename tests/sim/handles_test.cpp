// Handles that hold some layers only, in a whole run.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_fixture.hpp"

namespace lamina {
namespace {

// Two layers of paper, 0.2 m × 0.1 m, with a handle over the strip y ≥ 0.09 that holds the
// layers `layers` (JSON). The adhesive springs are made too weak to carry anything
// (1e-6 N/m: 1e-8 N at a 1 cm stretch, against a node weight of 3e-4 N) and their limits
// too wide to act ([0.001, 1000] × the gap), so an unheld layer falls freely; no damping or
// drag, so that free fall is exactly backward Euler's: after n steps z = ½ g Δt² n(n + 1).
// Gravity points from the held layer to the free one (`gravity_z` < 0 for layer 0 held, > 0
// for layer 1 held): the free layer falls away from the held one instead of through it,
// which the layer ordering rule would stop (docs/layers.md). Self-contact is off: the held
// layer, undamped, ripples with bending waves that reach the free layer 0.15 mm away (measured:
// within 0.068 mm by frame 2), and contact pushing them apart is right but no free fall.
Scene two_layer_scene(const std::string& layers, double gravity_z = -9.81) {
  return test::scene_from(R"({
    "version": 1, "fracture": { "enabled": false }, "time": { "frames": 5 },
    "contact": { "self": false },
    "gravity": [0, 0, )" + std::to_string(gravity_z) +
                          R"(],
    "materials": { "paper": { "rayleigh_alpha": 0, "air_drag": 1 } },
    "sheet": { "size": [0.2, 0.1], "layers": [ { "material": "paper" }, { "material": "paper" } ],
               "spring_stiffness": 1e-6, "spring_limit": [0.001, 1000] },
    "mesh": { "max_edge": 0.02 },
    "solver": { "pcg_tolerance": 1e-12 },
    "handles": [ { "region": { "box": [[-0.001, 0.09], [0.201, 0.101]] }, "layers": )" +
                          layers + R"( } ]
  })");
}

struct Strip {
  int held = 0;       // nodes in the strip that are exactly where they started
  int free_fall = 0;  // nodes in the strip that fell as a free body
  int other = 0;
};

// Counts, per layer, how the nodes in the handle's strip ended the run.
std::vector<Strip> run_and_classify(const Scene& scene) {
  Simulation sim(scene);
  const Points3 x0 = sim.state().x;
  for (int f = 0; f < scene.time.frames; ++f) sim.advance_frame();
  const double n = scene.time.frames * scene.time.substeps, dt = scene.time.dt(),
               g = scene.gravity.z();
  const double fall = 0.5 * g * dt * dt * n * (n + 1);  // ∓0.139 m
  std::vector<Strip> strips(2);
  for (int i = 0; i < sim.model().num_nodes(); ++i) {
    if (sim.mesh().X(sim.model().node_vertex[i], 1) < 0.09) continue;
    Strip& s = strips[sim.model().node_layer[i]];
    const Vec3 moved = (sim.state().x.row(i) - x0.row(i)).transpose();
    if (moved == Vec3::Zero())
      ++s.held;
    else if (std::abs(moved.z() - fall) < 1e-6 && moved.head<2>().norm() < 1e-6)
      ++s.free_fall;
    else
      ++s.other;
  }
  return strips;
}

/// Layer `held` of the strip stays put, bit for bit, and every node of the other layer falls
/// freely, one beside each held node.
void expect_only_layer_held(const std::vector<Strip>& s, int held) {
  const Strip& h = s[static_cast<std::size_t>(held)];
  const Strip& f = s[static_cast<std::size_t>(1 - held)];
  ASSERT_GT(h.held, 5);
  EXPECT_EQ(h.free_fall + h.other, 0);
  EXPECT_EQ(f.held + f.other, 0);
  EXPECT_EQ(f.free_fall, h.held);
}

TEST(Handles, AHandleOnLayerOneHoldsOnlyLayerOne) {
  const std::vector<Strip> s = run_and_classify(two_layer_scene("[1]", 9.81));
  // Every layer-1 node of the strip stays put, bit for bit; every layer-0 node beside it
  // rises the 0.139 m of a free body under upward gravity (to 1 µm: the springs' pull is 1e-6
  // of gravity).
  expect_only_layer_held(s, 1);
}

TEST(Handles, AHandleOnLayerZeroHoldsOnlyLayerZeroAndAllHoldsBoth) {
  // The same the other way round, so that a handle that holds "layer 1" whatever it is
  // given fails one of the two tests; and the control with every layer held.
  const std::vector<Strip> s = run_and_classify(two_layer_scene("[0]"));
  expect_only_layer_held(s, 0);
  const std::vector<Strip> all = run_and_classify(two_layer_scene("\"all\""));
  EXPECT_EQ(all[0].held, s[0].held);
  EXPECT_EQ(all[1].held, s[0].held);
  EXPECT_EQ(all[0].free_fall + all[1].free_fall + all[0].other + all[1].other, 0);
}

}  // namespace
}  // namespace lamina
