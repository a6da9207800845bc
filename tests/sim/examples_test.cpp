// The paper's examples as shipped in scenes/, shortened: what each must show in its stats.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_fixture.hpp"

namespace lamina {
namespace {

// scenes/ball_penetration.json (paper Figures 1 and 7): a 0.4 kg ball of radius 0.2 m thrown
// at 5 m/s through a 1 m paper sheet held at its edges, for its first 8 frames (0.13 s).
TEST(Examples, TheBallTearsThroughThePaperAndSlowsDoingIt) {
  const Scene scene =
      load_scene(test::source_dir() / "scenes" / "ball_penetration.json", {"time.frames=8"});
  ASSERT_EQ(scene.obstacles.size(), 1u);
  const double r = scene.obstacles[0].radius, v0 = scene.obstacles[0].velocity.norm();
  Simulation sim(scene);
  double slowest = v0, deepest = -1.0;
  FrameStats last;
  for (int f = 0; f < scene.time.frames; ++f) {
    last = sim.advance_frame();
    ASSERT_EQ(last.obstacles.size(), 1u);
    const Vec3 c = last.obstacles[0].position, v = last.obstacles[0].velocity;
    slowest = std::min(slowest, v.norm());
    // No sheet node inside the ball at the end of any frame (2 mm allowed).
    const Points3& x = sim.state().x;
    ASSERT_TRUE(x.allFinite()) << "frame " << last.frame;
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      deepest = std::max(deepest, r - (Vec3(x.row(i)) - c).norm());
  }
  std::printf(
      "ball: slowest %.2f m/s of %.2f, at z = %.3f m; cuts %d, %d pieces, %d triangles; "
      "deepest node %.4f m inside\n",
      slowest, v0, last.obstacles[0].position.z(), last.cuts[0], last.fragments[0], last.triangles,
      deepest);
  EXPECT_LT(deepest, 0.002);
  // The sheet tore, and the ball went through: its top is below the sheet's plane (z = 0).
  EXPECT_GT(last.cuts[0], 50);
  EXPECT_LT(last.obstacles[0].position.z() + r, 0.0);
  // It slowed as it tore through (gravity alone would have sped it up by 1.3 m/s).
  EXPECT_LT(slowest, 0.85 * v0);
  EXPECT_GT(last.triangles, 1000);
  EXPECT_LT(last.triangles, 6000);
}

}  // namespace
}  // namespace lamina
