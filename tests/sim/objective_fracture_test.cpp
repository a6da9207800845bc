// Fracture inside the frame: the cut loop runs after every substep, so the frame rate is an
// output rate and nothing else.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cstdio>
#include <string>

#include "lamina/mesh/mesh_edges.hpp"
#include "sim/sim_fixture.hpp"

namespace lamina {
namespace {

/// A 10 × 15 cm sheet of default paper with a 2 cm notch from its left edge, its top and
/// bottom pulled 2 cm apart over 0.4 s, no gravity, at `fps` and `substeps`; by default
/// under "energy" with the cut loop after every substep.
Scene pulled_plate(
    double fps, int substeps,
    const std::string& fracture = R"({"criterion": "energy", "cut_every": "substep"})") {
  return test::scene_from(R"({"version": 1, "gravity": [0, 0, 0],
    "time": {"fps": )" + std::to_string(fps) +
                          R"(, "substeps": )" + std::to_string(substeps) + R"(},
    "materials": {"paper": {}},
    "sheet": {"size": [0.1, 0.15], "notches": [[[0.0, 0.075], [0.02, 0.075]]]},
    "fracture": )" + fracture +
                          R"(,
    "handles": [
      {"region": {"box": [[0.0, 0.0], [0.1, 0.01]]},
       "keyframes": [{"t": 0, "translate": [0, 0, 0]}, {"t": 0.4, "translate": [0, -0.01, 0]}]},
      {"region": {"box": [[0.0, 0.14], [0.1, 0.15]]},
       "keyframes": [{"t": 0, "translate": [0, 0, 0]}, {"t": 0.4, "translate": [0, 0.01, 0]}]}]})");
}

int total_cuts(const Simulation& sim) {
  int cuts = 0;
  for (const ConstrainedEdge& e : sim.mesh().edges) cuts += is_cut_in_layer(e, 0) ? 1 : 0;
  return cuts;
}

TEST(ObjectiveFracture, TheFrameRateIsOnlyAnOutputRate) {
  // The same Δt = 1/300 s written at 30 and at 60 frames a second: every second frame of the
  // 60 fps run is the 30 fps run's frame, bit for bit, through the tear.
  Simulation at30(pulled_plate(30, 10));
  Simulation at60(pulled_plate(60, 5));
  int cuts_seen = 0;
  for (int frame = 0; frame < 12; ++frame) {
    const FrameStats s30 = at30.advance_frame();
    const FrameStats s60a = at60.advance_frame();
    const FrameStats s60b = at60.advance_frame();
    EXPECT_EQ(s30.new_cuts, s60a.new_cuts + s60b.new_cuts) << frame;
    ASSERT_EQ(at30.state().x.rows(), at60.state().x.rows()) << frame;
    EXPECT_TRUE(at30.state().x == at60.state().x) << frame;
    EXPECT_TRUE(at30.state().v == at60.state().v) << frame;
    cuts_seen += s30.new_cuts;
  }
  EXPECT_GE(cuts_seen, 3);  // it tore within the frames compared
  EXPECT_EQ(total_cuts(at30), total_cuts(at60));
}

TEST(ObjectiveFracture, CuttingOncePerFrameMakesTheFrameRateMatter) {
  // The paper's loop (fracture.cut_every "frame") at the same Δt: the 60 fps run tests for
  // cracks twice as often, and the runs part.
  const std::string per_frame = R"({"criterion": "energy", "cut_every": "frame"})";
  Simulation at30(pulled_plate(30, 10, per_frame));
  Simulation at60(pulled_plate(60, 5, per_frame));
  bool differ = false;
  for (int frame = 0; frame < 12; ++frame) {
    at30.advance_frame();
    at60.advance_frame();
    at60.advance_frame();
    differ = differ || at30.state().x.rows() != at60.state().x.rows() ||
             !(at30.state().x == at60.state().x);
  }
  EXPECT_TRUE(differ);
}

// 12 frames of `scene` with 1 thread, which must cut at least 3 times, and with 2 threads,
// straight through and resumed from a checkpoint at frame 6: all three end on the same bits.
void expect_same_with_threads_and_resume(const Scene& scene) {
  Points3 one;
  int cuts = 0;
  {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
    Simulation sim(scene);
    for (int f = 0; f < 12; ++f) cuts += sim.advance_frame().new_cuts;
    one = sim.state().x;
  }
  ASSERT_GE(cuts, 3);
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

TEST(ObjectiveFracture, CuttingAfterEverySubstepIsTheSameWithOneAndTwoThreadsAndAfterResume) {
  expect_same_with_threads_and_resume(pulled_plate(30, 10));
}

// solver.reuse_coarse_levels: the multigrid's coarse levels serve up to 5 substeps. It must
// keep what the cut loop inside the frame promises, and build the levels where it says.
Scene reusing_coarse_levels(Scene scene) {
  scene.solver.reuse_coarse_levels = true;
  return scene;
}

TEST(CoarseLevelReuse, BuildsTheLevelsEveryFifthSubstepAndAfterEveryCut) {
  // 10 substeps a frame: built on substeps 0 and 5 of every frame, and on the substep after a
  // substep that cut, unless that is one of them anyway (a cut rebuilds the solvers). Without
  // reuse: on every substep.
  Simulation reuse(reusing_coarse_levels(pulled_plate(30, 10)));
  Simulation plain(pulled_plate(30, 10));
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
  Simulation at30(reusing_coarse_levels(pulled_plate(30, 10)));
  Simulation at60(reusing_coarse_levels(pulled_plate(60, 5)));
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
  expect_same_with_threads_and_resume(reusing_coarse_levels(pulled_plate(30, 10)));
}

TEST(CoarseLevelReuse, ChangesTheSolveOnlyWithinItsTolerance) {
  // Stale coarse levels precondition worse but PCG still stops at the same relative residual:
  // after 6 frames of the plate (fracture off) the two runs agree to far better than a
  // millimetre.
  Scene plain_scene = pulled_plate(30, 10);
  plain_scene.fracture.enabled = false;
  Simulation reuse(reusing_coarse_levels(plain_scene)), plain(plain_scene);
  long reuse_iterations = 0, plain_iterations = 0;
  for (int f = 0; f < 6; ++f) {
    reuse_iterations += reuse.advance_frame().pcg_iterations;
    plain_iterations += plain.advance_frame().pcg_iterations;
  }
  const double distance = (reuse.state().x - plain.state().x).rowwise().norm().maxCoeff();
  EXPECT_LT(distance, 1e-6);
  EXPECT_GT(distance, 0.0);  // the levels were reused: the solves differ in their last digits
  // Stale levels cost some iterations but not many (measured: 136 against 126).
  std::printf("PCG iterations over 6 frames: %ld reusing, %ld building every substep\n",
              reuse_iterations, plain_iterations);
  EXPECT_LT(static_cast<double>(reuse_iterations), 1.25 * static_cast<double>(plain_iterations));
}

}  // namespace
}  // namespace lamina
