// The ordering rule in whole runs (paper §8): after every frame of a two-layer strip pushed
// into a fold, no alive spring points against its nodes' normal.
#include <gtest/gtest.h>

#include "lamina/physics/layer_order.hpp"
#include "sim_fixture.hpp"

namespace lamina {
namespace {

// A 0.3 m × 0.06 m strip of two paper layers whose short ends are pushed 0.12 m together in
// 0.6 s (both layers held), so it buckles up into a fold with the layers pressed together on
// its inside. `gap` is the layer gap.
Scene folded_strip(double gap) {
  return test::scene_from(R"({
    "version": 1, "fracture": { "enabled": false }, "time": { "frames": 15 },
    "materials": { "paper": { "youngs_modulus": 1e6, "thickness": 2e-4 } },
    "sheet": { "size": [0.3, 0.06], "layer_gap": )" +
                          std::to_string(gap) + R"(,
               "layers": [ { "material": "paper" }, { "material": "paper" } ] },
    "gravity": [0, 0, -9.81],
    "mesh": { "max_edge": 0.015 },
    "handles": [
      { "region": { "box": [[-0.001, -0.001], [0.011, 0.061]] },
        "keyframes": [ { "t": 0, "translate": [0, 0, 0] }, { "t": 0.6, "translate": [0.06, 0, 0] } ] },
      { "region": { "box": [[0.289, -0.001], [0.301, 0.061]] },
        "keyframes": [ { "t": 0, "translate": [0, 0, 0] }, { "t": 0.6, "translate": [-0.06, 0, 0] } ] } ]
  })");
}

TEST(LayerOrder, AFoldedTwoLayerStripKeepsItsLayersInOrder) {
  const Scene scene = folded_strip(0.15e-3);
  Simulation sim(scene);
  int swaps = 0;
  double rise = 0.0;
  for (int f = 0; f < scene.time.frames; ++f) {
    const FrameStats s = sim.advance_frame();
    swaps += s.layer_swaps;
    EXPECT_EQ(springs_out_of_order(sim.model(), sim.state().x), 0) << "frame " << s.frame;
    EXPECT_EQ(s.springs_alive_by_pair.size(), 1u);
    EXPECT_EQ(s.springs_alive_by_pair[0], s.springs_alive);
  }
  for (int n = 0; n < sim.model().num_nodes(); ++n)
    rise = std::max(rise, std::abs(sim.state().x(n, 2)));
  std::printf("fold height %.3f m, %d swaps\n", rise, swaps);
  EXPECT_GT(rise, 0.03);  // it did fold, out of its plane
}

TEST(LayerOrder, APatchOfTheLowerLayerPushedThroughTheUpperOneIsPutBackInOneFrame) {
  const Scene scene = folded_strip(0.15e-3);
  Simulation sim(scene);
  sim.advance_frame();
  // The state after frame 1 with the lower layer's nodes in the middle of the strip moved
  // one gap above their upper partners: crossed, at rest length.
  CheckpointData c = sim.checkpoint("h");
  const SheetModel& m = sim.model();
  int crossed = 0;
  for (const Spring& sp : m.springs) {
    const Vec2 X = sim.mesh().X.row(m.node_vertex[static_cast<std::size_t>(sp.a)]);
    if (std::abs(X.x() - 0.15) > 0.05) continue;
    const Vec3 n = (c.x.row(sp.a) - c.x.row(sp.b)).transpose();
    c.x.row(sp.b) = c.x.row(sp.a) + n.transpose();
    ++crossed;
  }
  ASSERT_GT(crossed, 30);
  Simulation pushed(scene, c);
  EXPECT_EQ(springs_out_of_order(pushed.model(), pushed.state().x), crossed);
  // The adhesive holds each upper node a gap above its partner along the normal, so its
  // force alone pulls the pair back through (within the first substep: its stiffness k I
  // is far above the nodes' mass over Δt²); the ordering rule is the safeguard for what
  // contact pushes through (tests/physics/layer_order_test.cpp).
  const FrameStats s = pushed.advance_frame();
  EXPECT_EQ(springs_out_of_order(pushed.model(), pushed.state().x), 0);
  for (const Spring& sp : m.springs) {
    const Vec3 d = (pushed.state().x.row(sp.a) - pushed.state().x.row(sp.b)).transpose();
    EXPECT_NEAR(d.norm(), scene.sheet.layer_gap, 0.05 * scene.sheet.layer_gap);
  }
  EXPECT_EQ(s.springs_alive, static_cast<int>(m.springs.size()));  // none broke doing it
}

}  // namespace
}  // namespace lamina
