// Fracture inside the frame: the cut loop runs after every substep, so the frame rate is an
// output rate and nothing else.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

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

TEST(ObjectiveFracture, CuttingAfterEverySubstepIsTheSameWithOneAndTwoThreadsAndAfterResume) {
  const Scene scene = pulled_plate(30, 10);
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

}  // namespace
}  // namespace lamina
