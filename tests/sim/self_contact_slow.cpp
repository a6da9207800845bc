// Self-contact in whole runs: known answers (a sheet folded onto itself rests two contact
// thicknesses apart; a flap on a slope holds below the friction angle and slides above it
// with Coulomb's deceleration), no triangles through each other in shipped scenes that pass
// through themselves without it, and the same bytes with one and two threads and on resume.
#include <tbb/global_control.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "sim/sim_fixture.hpp"

namespace lamina {
namespace {

/// A 60 × 8 cm strip on the floor, its left end held; its right end is carried over on a
/// half turn about y and held over the left end.
Scene folded_strip(double thickness) {
  const double z0 = 5e-4;  // the floor's contact margin for this sheet
  // The held end is laid down 3 gaps above the lower one; the free part settles on its own.
  const std::string pivot = "[0.3, 0.04, " + std::to_string(z0 + 3 * thickness) + "]";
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

TEST(SelfContact, ASheetFoldedOntoItselfRestsTwoContactThicknessesApart) {
  const double thickness = 5e-4;
  Simulation sim(folded_strip(thickness));
  int crossings = 0;
  for (int f = 0; f < sim.scene().time.frames; ++f)
    crossings += sim.advance_frame().self_intersections.total();
  EXPECT_EQ(crossings, 0);
  // Where the upper half lies flat on the lower one (material u in [0.32, 0.45] over
  // u < 0.25; the loop is near u = 0.27), each upper node's height over the lower node
  // nearest it in the plane, within 4 mm.
  std::vector<double> rise;
  const int nn = sim.model().num_nodes();
  auto u_of = [&](int n) {
    return sim.mesh().X(sim.model().node_vertex[static_cast<std::size_t>(n)], 0);
  };
  for (int n = 0; n < nn; ++n) {
    if (u_of(n) < 0.32 || u_of(n) > 0.45) continue;
    int best = -1;
    double best_d2 = 0.004 * 0.004;
    for (int m = 0; m < nn; ++m) {
      if (u_of(m) >= 0.25) continue;
      const double d2 =
          (sim.state().x.row(n).head<2>() - sim.state().x.row(m).head<2>()).squaredNorm();
      if (d2 < best_d2) best = m, best_d2 = d2;
    }
    if (best >= 0) rise.push_back(sim.state().x(n, 2) - sim.state().x(best, 2));
  }
  ASSERT_GT(rise.size(), 100u);
  std::nth_element(rise.begin(), rise.begin() + static_cast<std::ptrdiff_t>(rise.size() / 2),
                   rise.end());
  const double median = rise[rise.size() / 2];
  // Measured 1.057 mm over a 1 mm gap: the nearest lower node is not exactly beneath.
  EXPECT_NEAR(median, 2 * thickness, 0.1 * 2 * thickness);
  std::printf("upper half %.4f mm above the lower one (gap %.4f mm), %zu nodes\n", 1e3 * median,
              2e3 * thickness, rise.size());
}

/// A 30 cm two-layer sheet on weak springs: its lower layer is held and dropped 1 mm within a
/// substep, so the springs break and the upper layer lands on it; gravity tilted by
/// `slope_deg` about y, and no damping or drag to slow the slide.
Scene flap_on_slope(double slope_deg) {
  const double a = slope_deg * M_PI / 180.0;
  const std::string g = "[" + std::to_string(9.81 * std::sin(a)) + ", 0, " +
                        std::to_string(-9.81 * std::cos(a)) + "]";
  return test::scene_from(R"({
    "version": 1, "name": "slope", "gravity": )" +
                          g + R"(,
    "time": {"fps": 30, "substeps": 10, "frames": 10},
    "materials": {"paper": {"rayleigh_alpha": 0, "air_drag": 1}},
    "sheet": {"size": [0.3, 0.3], "spring_break": 1.0001, "spring_stiffness": 1,
              "layers": [{"material": "paper"}, {"material": "paper"}]},
    "mesh": {"max_edge": 0.03, "min_edge": 0.03},
    "fracture": {"enabled": false},
    "contact": {"self": true, "friction": 0.3},
    "handles": [{"region": {"box": [[0, 0], [0.3, 0.3]]}, "layers": [1],
                 "keyframes": [{"t": 0, "translate": [0, 0, 0]},
                               {"t": 0.0034, "translate": [0, 0, -0.001]}]}]
  })");
}

/// The upper layer's mean velocity along the slope (x), m/s.
double slide_speed(const Simulation& sim) {
  const int n0 = sim.model().node_offset[0], n1 = sim.model().node_offset[1];
  double v = 0.0;
  for (int n = n0; n < n1; ++n) v += sim.state().v(n, 0);
  return v / (n1 - n0);
}

TEST(SelfContact, AFlapOnATiltedSheetHoldsBelowTheFrictionAngleAndSlidesAbove) {
  const double mu = 0.3;  // friction angle 16.7°
  for (const double slope : {10.0, 25.0}) {
    Simulation sim(flap_on_slope(slope));
    // Landed by frame 2; by frame 5 the flap has slid 4 cm, and later its overhang, pulled
    // but not pressed, makes it run faster.
    for (int f = 0; f < 2; ++f) sim.advance_frame();
    int alive = 0;
    for (const Spring& spring : sim.model().springs) alive += spring.alive ? 1 : 0;
    ASSERT_EQ(alive, 0) << "the layers are still held";
    const double v4 = slide_speed(sim);
    for (int f = 2; f < 5; ++f) sim.advance_frame();
    const double v10 = slide_speed(sim), t = 3.0 / 30.0;
    const double a = slope * M_PI / 180.0;
    if (std::tan(a) < mu) {
      EXPECT_LT(std::abs(v10), 1e-3) << slope;
    } else {
      // Coulomb: a = g (sin θ − μ cos θ); measured 1.469 m/s² against 1.478.
      const double want = 9.81 * (std::sin(a) - mu * std::cos(a));
      EXPECT_NEAR((v10 - v4) / t, want, 0.1 * want) << slope;
    }
    std::printf("slope %.0f°: speed %.4f → %.4f m/s\n", slope, v4, v10);
  }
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
  EXPECT_GT(crossings_over_run("drape.json", {"contact.self=false"}, 20), 0);
  EXPECT_EQ(crossings_over_run("drape.json", {}, 60), 0);
  EXPECT_EQ(crossings_over_run("ball_penetration.json", {}, 36), 0);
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
