// solver.reuse_coarse_levels: the multigrid's coarse levels serve up to 5 substeps. It must
// keep everything the run promises: the same bits with 1 and 2 threads, an exact resume, and
// the frame rate as an output rate; and it must build the levels on the substeps it says.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <string>

#include "sim/sim_fixture.hpp"

namespace lamina {
namespace {

/// A 10 × 15 cm sheet of default paper with a 2 cm notch from its left edge, its top and bottom
/// pulled 2 cm apart over 0.4 s, no gravity, at `fps` and `substeps`, reusing coarse levels.
Scene pulled_plate(double fps, int substeps) {
  Scene scene = test::scene_from(R"({"version": 1, "gravity": [0, 0, 0],
    "time": {"fps": )" + std::to_string(fps) +
                                 R"(, "substeps": )" + std::to_string(substeps) + R"(},
    "materials": {"paper": {}},
    "sheet": {"size": [0.1, 0.15], "notches": [[[0.0, 0.075], [0.02, 0.075]]]},
    "solver": {"reuse_coarse_levels": true},
    "handles": [
      {"region": {"box": [[0.0, 0.0], [0.1, 0.01]]},
       "keyframes": [{"t": 0, "translate": [0, 0, 0]}, {"t": 0.4, "translate": [0, -0.01, 0]}]},
      {"region": {"box": [[0.0, 0.14], [0.1, 0.15]]},
       "keyframes": [{"t": 0, "translate": [0, 0, 0]}, {"t": 0.4, "translate": [0, 0.01, 0]}]}]})");
  return scene;
}

TEST(CoarseLevelReuse, BuildsTheLevelsEveryFifthSubstepAndAfterEveryCut) {
  // 10 substeps a frame: built on substeps 0 and 5 of every frame, and on the substep after a
  // substep that cut, unless that is one of them anyway (a cut rebuilds the solvers). Without
  // reuse: on every substep.
  Simulation reuse(pulled_plate(30, 10));
  Scene plain_scene = pulled_plate(30, 10);
  plain_scene.solver.reuse_coarse_levels = false;
  Simulation plain(plain_scene);
  int cutting_frames = 0, built = 0;
  for (int f = 0; f < 12; ++f) {
    const FrameStats s = reuse.advance_frame();
    EXPECT_EQ(plain.advance_frame().coarse_levels_built, 10) << f;
    std::printf("frame %d: %d cuts, coarse levels built on %d substeps\n", f, s.new_cuts,
                s.coarse_levels_built);
    EXPECT_GE(s.coarse_levels_built, 2) << f;
    EXPECT_LE(s.coarse_levels_built, 10) << f;
    cutting_frames += s.new_cuts > 0 ? 1 : 0;
    built += s.coarse_levels_built;
  }
  EXPECT_GE(cutting_frames, 1);  // the plate tore within the frames checked
  // Rebuilds for cuts and for solves that needed more iterations than the fresh one come on
  // top of the 24 scheduled ones: measured 31 of the 120 substeps.
  EXPECT_LE(built, 40);
}

TEST(CoarseLevelReuse, TheFrameRateIsStillOnlyAnOutputRate) {
  // Δt = 1/300 s at 30 fps (10 substeps) and 60 fps (5): the levels are built on the same
  // substeps of the run, so every second 60 fps frame is the 30 fps frame, bit for bit.
  Simulation at30(pulled_plate(30, 10));
  Simulation at60(pulled_plate(60, 5));
  int cuts = 0;
  for (int frame = 0; frame < 12; ++frame) {
    cuts += at30.advance_frame().new_cuts;
    at60.advance_frame();
    at60.advance_frame();
    ASSERT_EQ(at30.state().x.rows(), at60.state().x.rows()) << frame;
    EXPECT_TRUE(at30.state().x == at60.state().x) << frame;
    EXPECT_TRUE(at30.state().v == at60.state().v) << frame;
  }
  EXPECT_GE(cuts, 3);
}

TEST(CoarseLevelReuse, IsTheSameWithOneAndTwoThreadsAndAfterResume) {
  const Scene scene = pulled_plate(30, 10);
  Points3 one;
  {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
    Simulation sim(scene);
    for (int f = 0; f < 12; ++f) sim.advance_frame();
    one = sim.state().x;
  }
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  Simulation sim(scene);
  for (int f = 0; f < 6; ++f) sim.advance_frame();
  const CheckpointData checkpoint = sim.checkpoint("h");
  for (int f = 6; f < 12; ++f) sim.advance_frame();
  ASSERT_EQ(sim.state().x.rows(), one.rows());
  EXPECT_TRUE(sim.state().x == one) << "1 and 2 threads differ";
  Simulation resumed(scene, checkpoint);
  for (int f = 6; f < 12; ++f) resumed.advance_frame();
  ASSERT_EQ(resumed.state().x.rows(), one.rows());
  EXPECT_TRUE(resumed.state().x == one) << "the resumed run differs";
}

TEST(CoarseLevelReuse, ChangesTheSolveOnlyWithinItsTolerance) {
  // Stale coarse levels precondition worse but PCG still stops at the same relative residual:
  // after 6 frames of the plate (fracture off) the two runs agree to far better than a
  // millimetre.
  Scene reuse_scene = pulled_plate(30, 10);
  reuse_scene.fracture.enabled = false;
  Scene plain_scene = reuse_scene;
  plain_scene.solver.reuse_coarse_levels = false;
  Simulation reuse(reuse_scene), plain(plain_scene);
  long reuse_iterations = 0, plain_iterations = 0;
  for (int f = 0; f < 6; ++f) {
    const FrameStats r = reuse.advance_frame(), p = plain.advance_frame();
    reuse_iterations += r.pcg_iterations;
    plain_iterations += p.pcg_iterations;
  }
  const double distance = (reuse.state().x - plain.state().x).rowwise().norm().maxCoeff();
  EXPECT_LT(distance, 1e-6);
  EXPECT_GT(distance, 0.0);  // the levels were reused: the solves differ in their last digits
  // Stale levels cost some iterations but not many (measured: see the printout).
  std::printf("PCG iterations over 6 frames: %ld reusing, %ld building every substep\n",
              reuse_iterations, plain_iterations);
  EXPECT_LT(static_cast<double>(reuse_iterations), 1.25 * static_cast<double>(plain_iterations));
}

}  // namespace
}  // namespace lamina
