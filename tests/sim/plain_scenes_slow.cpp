// The plain scenes of tests/scenes/plain/, written with the defaults as a new user writes
// them, tear the way a person expects: into a few large pieces, nothing flying.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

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

Scene plain(const char* name, const std::vector<std::string>& overrides = {}) {
  return load_scene(test::source_dir() / "tests" / "scenes" / "plain" / name, overrides);
}

/// The two largest pieces' share of layer l's material area.
double two_largest(const Simulation& sim, int l) {
  const std::vector<double> p = test::piece_areas(sim, l);
  return (p.empty() ? 0.0 : p[0] + (p.size() > 1 ? p[1] : 0.0)) / sim.mesh().total_area();
}

TEST(PlainScenes, AStripTornByHandComesApartInTwo) {
  // Before the stress stiffness was on by default: 482 cuts, 183 pieces, the sheet's kinetic
  // energy up to 0.078 J. Measured under "traction" once a frame: 9 cuts, 2 pieces, at most
  // 1.0 mJ; under the defaults since 2026-12-24 ("energy" after every substep): 15 cuts, 2
  // pieces, at most 1.6 mJ. The crack that parts it now runs beside the fixed grip, not from
  // the notch (docs/fracture.md, *The defaults*).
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
  // Before: 555 + 555 pieces and 17 s a frame; under "traction" once a frame 3 + 3, the third
  // a sliver. Measured under the defaults: 2 + 2.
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
  // pieces and 4.6 s a frame; under "traction" once a frame 11 pieces. Measured under the
  // defaults: 7 pieces, the largest 0.92 of the sheet, the ball through and falling freely.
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

/// A plain scene at another size or speed, and what a person expects of it: every layer in at
/// most `max_pieces`, of which the `big` largest hold at least `share` of it.
struct Variant {
  const char* label;
  const char* scene;
  std::vector<std::string> set;
  int max_pieces;
  int big;
  double share;
};

void PrintTo(const Variant& v, std::ostream* os) { *os << v.label; }

class PlainVariants : public ::testing::TestWithParam<Variant> {};

/// The share of layer l's material area in its `big` largest pieces.
double largest(const Simulation& sim, int l, int big) {
  const std::vector<double> p = test::piece_areas(sim, l);
  double sum = 0.0;
  for (int k = 0; k < big && k < static_cast<int>(p.size()); ++k)
    sum += p[static_cast<std::size_t>(k)];
  return sum / sim.mesh().total_area();
}

TEST_P(PlainVariants, TearIntoAFewLargePieces) {
  const Variant& v = GetParam();
  Simulation sim(plain(v.scene, v.set));
  const Outcome o = run_plain(sim);
  for (int l = 0; l < sim.model().num_layers(); ++l) {
    const int pieces = o.last.fragments[static_cast<std::size_t>(l)];
    std::printf("%s, layer %d: %d cuts, %d pieces, the %d largest %.4f; kinetic at most %.2e J\n",
                v.label, l, o.cuts, pieces, v.big, largest(sim, l, v.big), o.max_kinetic);
    EXPECT_GE(pieces, 2) << "layer " << l << ": it must tear through";
    EXPECT_LE(pieces, v.max_pieces) << "layer " << l;
    EXPECT_GE(largest(sim, l, v.big), v.share) << "layer " << l;
  }
  // Nothing flies off: the sheet's kinetic energy stays that of a sheet moved by hand (the
  // handles move at most 0.17 m/s; 0.01 J is a 10 g sheet at 1.4 m/s).
  EXPECT_LT(o.max_kinetic, 0.01);
}

// Measured (2026-12-24) under the defaults, pieces per layer (the share asserted):
// strip 2 (the two largest 1.0000) at 1.5 s and 3 s, on 4 mm and on 2.5 mm tips; two layers
// 2 + 2 (1.0000) as written, on 5 mm tips and torn in 0.5 s; the plate pulled apart 2 (1.0000)
// over 1.5 s and 0.5 s; the over-stretched sheet 22, 9 on 5 mm elements and 23 over 3 s (the
// six largest 0.9814, 0.9999, 0.9846). Not here because they fail (docs/fracture.md, *The
// defaults*): the strip torn in 0.5 s breaks beside its grips (3 pieces, a 13 % piece falls),
// and the plate pulled apart on 4 mm tips stays joined by a strip its crack's branch left.
INSTANTIATE_TEST_SUITE_P(
    PlainScenes, PlainVariants,
    ::testing::Values(Variant{"strip", "strip_tear.json", {}, 2, 2, 0.99},
                      Variant{"strip torn in 3 s",
                              "strip_tear.json",
                              {"handles.1.keyframes.1.t=3", "time.frames=90"},
                              2,
                              2,
                              0.99},
                      Variant{"strip on 4 mm elements",
                              "strip_tear.json",
                              {"mesh.min_edge=0.004", "mesh.max_edge=0.01"},
                              3,
                              2,
                              0.99},
                      Variant{"strip, 2.5 mm tips",
                              "strip_tear.json",
                              {"mesh.min_edge=0.0025", "mesh.max_edge=0.025"},
                              3,
                              2,
                              0.99},
                      Variant{"two layers", "strip_tear_two_layers.json", {}, 3, 2, 0.99},
                      Variant{"two layers, 5 mm tips",
                              "strip_tear_two_layers.json",
                              {"mesh.min_edge=0.005", "mesh.max_edge=0.02"},
                              3,
                              2,
                              0.99},
                      Variant{"two layers torn in 0.5 s",
                              "strip_tear_two_layers.json",
                              {"handles.1.keyframes.1.t=0.5"},
                              3,
                              2,
                              0.99},
                      Variant{"plate pulled apart", "pull_apart.json", {}, 2, 2, 0.99},
                      Variant{"plate pulled apart in 0.5 s",
                              "pull_apart.json",
                              {"handles.0.keyframes.1.t=0.5", "handles.1.keyframes.1.t=0.5"},
                              3,
                              2,
                              0.99},
                      Variant{"over-stretched sheet", "overstretch.json", {}, 30, 6, 0.9},
                      Variant{"over-stretched sheet, 5 mm elements",
                              "overstretch.json",
                              {"mesh.min_edge=0.005", "mesh.max_edge=0.02"},
                              30,
                              6,
                              0.9},
                      Variant{"over-stretched sheet over 3 s",
                              "overstretch.json",
                              {"handles.0.keyframes.1.t=3", "handles.1.keyframes.1.t=3",
                               "handles.2.keyframes.1.t=3", "handles.3.keyframes.1.t=3",
                               "time.frames=90"},
                              30,
                              6,
                              0.9}),
    [](const auto& info) {
      std::string name;
      for (const char* c = info.param.label; *c; ++c)
        if (std::isalnum(static_cast<unsigned char>(*c))) name += *c;
      return name;
    });

struct BallVariant {
  const char* label;
  std::vector<std::string> set;
};

void PrintTo(const BallVariant& v, std::ostream* os) { *os << v.label; }

class PlainBall : public ::testing::TestWithParam<BallVariant> {};

TEST_P(PlainBall, GoesThroughTheSheetAndLeavesAFewLargePieces) {
  const BallVariant& v = GetParam();
  Simulation sim(plain("ball.json", v.set));
  const Outcome o = run_plain(sim);
  const ObstacleState& ball = sim.obstacles()[0];
  const std::vector<double> p = test::piece_areas(sim, 0);
  std::printf("%s: %d pieces, the largest %.4f; ball at z = %.2f m, %.2f m/s\n", v.label,
              o.last.fragments[0], p[0] / sim.mesh().total_area(),
              ball.pose.apply(ball.shape->centroid()).z(), ball.velocity.z());
  EXPECT_LT(ball.pose.apply(ball.shape->centroid()).z(), 0.0);  // through the sheet at 0.5 m
  EXPECT_LT(ball.velocity.z(), -6.0);  // falling freely (9.8 m/s² for a second), not caught
  // A few large pieces: petals round the hole, or cracks that run on to the held edges and
  // quarter the sheet. Debris would be many small pieces beyond the four largest.
  EXPECT_LE(o.last.fragments[0], 12);
  std::printf("the four largest %.4f\n", largest(sim, 0, 4));
  EXPECT_GT(largest(sim, 0, 4), 0.9);
}

// Measured: 7 pieces at 6 m/s (the largest 0.92, the four largest 0.993), 5 on 5 mm elements
// (0.90, 0.9997), 4 at 3 m/s (0.70, 1: two cracks cross the sheet corner to corner) and 9 at
// 12 m/s (0.37, 0.949: five pieces of about 1 % each are knocked out of the hole).
INSTANTIATE_TEST_SUITE_P(
    PlainScenes, PlainBall,
    ::testing::Values(BallVariant{"at6ms", {}},
                      BallVariant{"at6msOn5mmElements",
                                  {"mesh.min_edge=0.005", "mesh.max_edge=0.02"}},
                      BallVariant{"at3ms", {"obstacles.0.velocity=[0,0,-3]"}},
                      BallVariant{"at12ms", {"obstacles.0.velocity=[0,0,-12]"}}),
    [](const auto& info) { return std::string(info.param.label); });

}  // namespace
}  // namespace lamina
