// The plain scenes of tests/scenes/plain/, written with the defaults as a new user writes
// them, tear the way a person expects: into a few large pieces, nothing flying.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "lamina/scene/scene_io.hpp"
#include "sim/sim_fixture.hpp"

namespace lamina {
namespace {

struct Outcome {
  double max_kinetic = 0.0;  ///< the sheet's, J, over the run
  int cuts = 0;
  FrameStats last;
};

Outcome run_plain(Simulation& sim) {
  Outcome o;
  for (int f = 0; f < sim.scene().time.frames; ++f) {
    o.last = sim.advance_frame();
    o.max_kinetic = std::max(o.max_kinetic, o.last.energy_end.kinetic);
  }
  for (int c : o.last.cuts) o.cuts += c;
  return o;
}

Scene plain(const char* name) {
  return load_scene(test::source_dir() / "tests" / "scenes" / "plain" / name);
}

/// The two largest pieces' share of layer l's material area.
double two_largest(const Simulation& sim, int l) {
  const std::vector<double> p = test::piece_areas(sim, l);
  return (p.empty() ? 0.0 : p[0] + (p.size() > 1 ? p[1] : 0.0)) / sim.mesh().total_area();
}

TEST(PlainScenes, AStripTornByHandComesApartInTwo) {
  // Before the stress stiffness was on by default: 482 cuts, 183 pieces, the sheet's kinetic
  // energy up to 0.078 J. Measured now: 9 cuts, 2 pieces, at most 1.0 mJ.
  Simulation sim(plain("strip_tear.json"));
  const Outcome o = run_plain(sim);
  EXPECT_EQ(o.last.fragments[0], 2);
  EXPECT_GT(two_largest(sim, 0), 0.99);
  EXPECT_LE(o.cuts, 30);
  EXPECT_LT(o.max_kinetic, 0.01);
  std::printf("%d cuts, %d pieces, two largest %.4f, kinetic at most %.3e J\n", o.cuts,
              o.last.fragments[0], two_largest(sim, 0), o.max_kinetic);
}

TEST(PlainScenes, ATwoLayerStripTornByHandComesApartInTwoPerLayer) {
  // Before: 555 + 555 pieces and 17 s a frame. Measured now: 3 + 3, the third a sliver.
  Simulation sim(plain("strip_tear_two_layers.json"));
  const Outcome o = run_plain(sim);
  for (int l = 0; l < 2; ++l) {
    EXPECT_LE(o.last.fragments[static_cast<std::size_t>(l)], 4) << l;
    EXPECT_GT(two_largest(sim, l), 0.97) << l;
    std::printf("layer %d: %d pieces, two largest %.4f\n", l,
                o.last.fragments[static_cast<std::size_t>(l)], two_largest(sim, l));
  }
  EXPECT_LT(o.max_kinetic, 0.01);
}

TEST(PlainScenes, ABallThrownThroughAHeldSheetAt30FpsTearsAHole) {
  // A 0.5 kg ball at 6 m/s through a 40 cm sheet held on its edges, 30 fps: before, 763
  // pieces and 4.6 s a frame. Measured now: 11 pieces, one large, the ball through and
  // falling freely.
  Simulation sim(plain("ball.json"));
  const Outcome o = run_plain(sim);
  const ObstacleState& ball = sim.obstacles()[0];
  EXPECT_LT(ball.pose.apply(ball.shape->centroid()).z(), 0.0);  // through the sheet at 0.5 m
  EXPECT_LT(ball.velocity.z(), -6.0);                           // and falling, not caught
  EXPECT_LE(o.last.fragments[0], 20);
  const std::vector<double> p = test::piece_areas(sim, 0);
  EXPECT_GT(p[0] / sim.mesh().total_area(), 0.9);
  std::printf("%d pieces, the largest %.4f of the sheet; ball at %.3f m/s\n", o.last.fragments[0],
              p[0] / sim.mesh().total_area(), ball.velocity.z());
}

}  // namespace
}  // namespace lamina
