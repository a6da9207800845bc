// Self-contact in whole runs: no triangles through each other in shipped scenes that pass
// through themselves without it, and the same bytes with one and two threads and on resume.
#include <tbb/global_control.h>

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "sim/sim_fixture.hpp"

namespace lamina {
namespace {

/// A 60 × 8 cm strip on the floor, its left end held; its right end is carried over on a
/// half turn about y and laid on the left end, one gap (2 × contact.thickness) above it.
Scene folded_strip(double thickness) {
  const double z0 = 5e-4;  // the floor's contact margin for this sheet
  const std::string pivot = "[0.3, 0.04, " + std::to_string(z0 + thickness) + "]";
  return test::scene_from(R"({
    "version": 1, "name": "fold",
    "time": {"fps": 30, "substeps": 10, "frames": 60},
    "materials": {"paper": {}},
    "sheet": {"size": [0.6, 0.08], "placement": {"origin": [0, 0, )" +
                          std::to_string(z0) + R"(]},
              "layers": [{"material": "paper"}]},
    "mesh": {"max_edge": 0.01, "min_edge": 0.01},
    "fracture": {"enabled": false},
    "contact": {"self": true, "thickness": )" +
                          std::to_string(thickness) + R"(},
    "handles": [
      {"region": {"box": [[0, 0], [0.02, 0.08]]}},
      {"region": {"box": [[0.58, 0], [0.6, 0.08]]},
       "keyframes": [{"t": 0, "rotate_deg": [0, 0, 0], "pivot": )" +
                          pivot + R"(},
                     {"t": 1, "rotate_deg": [0, -180, 0], "pivot": )" +
                          pivot + R"(}]}],
    "obstacles": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "friction": 0.5}]
  })");
}

/// Crossing triangle pairs summed over every frame of a shipped scene.
int crossings_over_run(const std::string& scene, const std::vector<std::string>& overrides,
                       int frames) {
  Simulation sim(load_scene(test::source_dir() / "scenes" / scene, overrides));
  int crossings = 0;
  for (int f = 0; f < frames; ++f) crossings += sim.advance_frame().self_intersections.total();
  return crossings;
}

TEST(SelfContact, NoTrianglesPassThroughEachOtherInTheDrapeAndTheBall) {
  // Without self-contact the drape's folds on the floor pass through each other from frame
  // 9 (up to 63 pairs a frame) and the ball's petals from frame 12 (up to 69).
  EXPECT_GT(crossings_over_run("drape.json", {}, 20), 0);
  EXPECT_EQ(crossings_over_run("drape.json", {"contact.self=true"}, 60), 0);
  EXPECT_EQ(crossings_over_run("ball_penetration.json", {"contact.self=true"}, 36), 0);
}

TEST(SelfContact, TheFoldIsTheSameWithOneAndTwoThreadsAndAfterResume) {
  const Scene scene = folded_strip(5e-4);
  Points3 one;
  int hits = 0;
  {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
    Simulation sim(scene);
    for (int f = 0; f < 36; ++f) {
      const FrameStats s = sim.advance_frame();
      hits += s.self_contact.contacts + s.self_contact.ccd_hits;
    }
    one = sim.state().x;
  }
  ASSERT_GT(hits, 0);
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 2);
  Simulation sim(scene);
  for (int f = 0; f < 27; ++f) sim.advance_frame();
  const CheckpointData checkpoint = sim.checkpoint("h");
  for (int f = 27; f < 36; ++f) sim.advance_frame();
  EXPECT_TRUE(sim.state().x == one) << "1 and 2 threads differ";
  Simulation resumed(scene, checkpoint);
  for (int f = 27; f < 36; ++f) resumed.advance_frame();
  EXPECT_TRUE(resumed.state().x == one) << "the resumed run differs";
}

}  // namespace
}  // namespace lamina
