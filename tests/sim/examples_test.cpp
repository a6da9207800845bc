// The paper's examples as shipped in scenes/, shortened: what each must show in its stats.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "sim_fixture.hpp"

namespace lamina {
namespace {

// scenes/ball_penetration.json (paper Figures 1 and 7): a 0.4 kg ball of radius 0.2 m thrown
// at 5 m/s through a 1 m paper sheet held at its edges, for its first 80 frames (0.13 s; the
// scene runs the cut loop 600 times a second).
TEST(Examples, TheBallTearsThroughThePaperAndSlowsDoingIt) {
  const Scene scene =
      load_scene(test::source_dir() / "scenes" / "ball_penetration.json", {"time.frames=80"});
  ASSERT_EQ(scene.obstacles.size(), 1u);
  const double r = scene.obstacles[0].radius, v0 = scene.obstacles[0].velocity.norm();
  Simulation sim(scene);
  // The paper's mesh: triangles (by their longest edge) from 7.5 mm under the ball
  // (mesh.refine) to 60 mm.
  double smallest = 1.0, largest = 0.0;
  const MaterialMesh& m = sim.mesh();
  for (int f = 0; f < m.num_faces(); ++f) {
    double size = 0.0;
    for (int k = 0; k < 3; ++k)
      size = std::max(size, (Vec2(m.X.row(m.F(f, k))) - Vec2(m.X.row(m.F(f, (k + 1) % 3)))).norm());
    smallest = std::min(smallest, size);
    largest = std::max(largest, size);
  }
  const int triangles = sim.mesh().num_faces();
  // Its speed against the speed it would have had falling freely from the start.
  double slowest = v0, deepest = -1.0, least_share = 1.0;
  FrameStats last;
  for (int f = 0; f < scene.time.frames; ++f) {
    last = sim.advance_frame();
    ASSERT_EQ(last.obstacles.size(), 1u);
    const Vec3 c = last.obstacles[0].position, v = last.obstacles[0].velocity;
    slowest = std::min(slowest, v.norm());
    const double free_fall = v0 + scene.gravity.norm() * last.time;
    least_share = std::min(least_share, v.norm() / free_fall);
    // No sheet node inside the ball at the end of any frame (2 mm allowed).
    const Points3& x = sim.state().x;
    ASSERT_TRUE(x.allFinite()) << "frame " << last.frame;
    for (Eigen::Index i = 0; i < x.rows(); ++i)
      deepest = std::max(deepest, r - (Vec3(x.row(i)) - c).norm());
  }
  std::printf(
      "ball: first mesh %d triangles of %.4f to %.4f m; slowest %.2f m/s of %.2f (%.3f of "
      "free fall), at z = %.3f m; cuts %d, %d pieces, %d triangles; deepest node %.4f m "
      "inside\n",
      triangles, smallest, largest, slowest, v0, least_share, last.obstacles[0].position.z(),
      last.cuts[0], last.fragments[0], last.triangles, deepest);
  EXPECT_GT(smallest, 0.5 * 0.0075);  // Delaunay refinement meets h with triangles of 0.55-1 h
  EXPECT_LT(smallest, 0.0075);
  EXPECT_LE(largest, 0.06);
  EXPECT_GT(largest, 0.9 * 0.06);
  EXPECT_LT(deepest, 0.002);
  // The sheet tore, and the ball went through: its top is below the sheet's plane (z = 0).
  EXPECT_GT(last.cuts[0], 100);
  EXPECT_LT(last.obstacles[0].position.z() + r, 0.0);
  // It slowed as it tore through (gravity alone would have sped it up by 1.3 m/s): at its
  // slowest it had at most 95 % of its free-fall speed (measured 89 %: 4.87 m/s at frame 26,
  // against 5.43; 3.7 m/s before relaxation settled bending and springs too, which releases
  // the cut's stress more fully). And the sheet tore into a few petals, not scraps.
  EXPECT_LT(slowest, v0);
  EXPECT_LT(least_share, 0.95);
  EXPECT_LE(last.fragments[0], 10);
  // About the paper's 4 K triangles.
  EXPECT_GT(last.triangles, 3500);
  EXPECT_LT(last.triangles, 5000);
}

// scenes/paper_two_layer.json (paper Figure 6b): a 1 m two-layer paper sheet hanging from two
// grips that part and turn, for its first 26 frames (0.87 s): the tear has started from the
// notch in both layers, along paths of their own, and the layers have come apart along it.
TEST(Examples, TheTwoLayerPaperTearsInBothLayersAndDelaminates) {
  // Under "energy" the notch waits for Griffith's load: its cracks start at frame 13 and run
  // through frames 22–30 (measured).
  const Scene scene =
      load_scene(test::source_dir() / "scenes" / "paper_two_layer.json", {"time.frames=26"});
  Simulation sim(scene);
  ASSERT_EQ(sim.model().num_layers(), 2);
  const int springs = static_cast<int>(sim.model().springs.size());
  const int triangles = sim.mesh().num_faces();
  FrameStats last;
  for (int f = 0; f < scene.time.frames; ++f) {
    last = sim.advance_frame();
    ASSERT_TRUE(sim.state().x.allFinite()) << "frame " << last.frame;
  }
  int only0 = 0, only1 = 0;
  for (const ConstrainedEdge& e : sim.mesh().edges) {
    if (e.kind != EdgeKind::Cut) continue;
    only0 += e.layer_mask == 1u;
    only1 += e.layer_mask == 2u;
  }
  std::printf(
      "two layers: %d triangles at the start, %d now; cuts %d / %d (%d and %d in one "
      "layer only); %d pieces / %d; springs %d -> %d\n",
      triangles, last.triangles, last.cuts[0], last.cuts[1], only0, only1, last.fragments[0],
      last.fragments[1], springs, last.springs_alive);
  // About the paper's 5 K triangles per layer at the start (measured 5 572).
  EXPECT_GT(triangles, 4500);
  EXPECT_LT(triangles, 6500);
  // Both layers cracked beyond the notch (2 edges), each along a path of its own.
  ASSERT_EQ(last.cuts.size(), 2u);
  EXPECT_GE(last.cuts[0], 20);
  EXPECT_GE(last.cuts[1], 20);
  EXPECT_GE(only0, 5);
  EXPECT_GE(only1, 5);
  // The layers came apart along the tear: springs broke (cuts add springs with their
  // vertices, so they are counted at the end).
  int broken = 0;
  for (const Spring& sp : sim.model().springs) broken += sp.alive ? 0 : 1;
  EXPECT_GE(broken, 10);
  // The sheet is still in two large pieces per layer, whatever flakes the crack's lips shed:
  // they hold at least 98 % of each layer.
  for (int l = 0; l < 2; ++l) {
    const std::vector<double> pieces = test::piece_areas(sim, l);
    ASSERT_GE(pieces.size(), 1u);
    const double two = pieces[0] + (pieces.size() > 1 ? pieces[1] : 0.0);
    EXPECT_GT(two / sim.mesh().total_area(), 0.98) << "layer " << l;
    std::printf("layer %d: %zu pieces, the two largest %.4f of it\n", l, pieces.size(),
                two / sim.mesh().total_area());
  }
  (void)springs;
}

// scenes/refinement_comparison.json (paper Figure 3): a 1 m plate of about 2 K triangles with
// a notch, pulled apart; RE_MESH refines ahead of the crack as it runs. Under "energy" the
// notch first grows at frame 37 and the crack crosses the plate at frame 49 (measured). Its
// first 50 frames, and the size of its dense baseline.
TEST(Examples, TheRefinementComparisonRefinesAlongItsCrackAndItsBaselineIsDense) {
  const Scene scene =
      load_scene(test::source_dir() / "scenes" / "refinement_comparison.json", {"time.frames=50"});
  EXPECT_TRUE(scene.mesh.remesh);
  EXPECT_TRUE(scene.mesh.coarsen);
  Simulation sim(scene);
  const int start = sim.mesh().num_faces();
  int refined = 0, coarsened = 0;
  FrameStats last;
  for (int f = 0; f < scene.time.frames; ++f) {
    last = sim.advance_frame();
    refined += last.refined;
    coarsened += last.coarsened;
    ASSERT_TRUE(sim.state().x.allFinite()) << "frame " << last.frame;
  }
  // The crack's fine triangles lie along it: the faces at min_edge (or finer) are within
  // 0.12 m of a cut.
  const MaterialMesh& m = sim.mesh();
  std::vector<Vec2> crack;
  for (const ConstrainedEdge& e : m.edges)
    if (e.kind != EdgeKind::Boundary)
      crack.push_back(0.5 * (m.X.row(e.va) + m.X.row(e.vb)).transpose());
  int fine = 0, fine_far = 0;
  for (int f = 0; f < m.num_faces(); ++f) {
    double longest = 0.0;
    for (int k = 0; k < 3; ++k)
      longest = std::max(longest, (m.X.row(m.F(f, k)) - m.X.row(m.F(f, (k + 1) % 3))).norm());
    if (longest > 1.5 * scene.mesh.min_edge) continue;
    ++fine;
    const Vec2 c = (m.X.row(m.F(f, 0)) + m.X.row(m.F(f, 1)) + m.X.row(m.F(f, 2))).transpose() / 3.0;
    double nearest = 1e9;
    for (const Vec2& p : crack) nearest = std::min(nearest, (p - c).norm());
    fine_far += nearest > 0.12;
  }
  std::printf(
      "refinement comparison: %d triangles at the start, %d after %d frames; %d refined, %d "
      "coarsened; cuts %d, %d pieces; %d faces at min_edge, %d far from the crack\n",
      start, last.triangles, last.frame, refined, coarsened, last.cuts[0], last.fragments[0], fine,
      fine_far);
  // About the paper's 2 K triangles at the start (measured 2 150).
  EXPECT_GT(start, 1800);
  EXPECT_LT(start, 2500);
  EXPECT_GT(last.cuts[0], 40);  // the notch is 10 edges
  EXPECT_GT(refined, 200);
  EXPECT_GT(coarsened, 20);
  EXPECT_GT(fine, 300);
  EXPECT_EQ(fine_far, 0);
  // The dense baseline: uniform at min_edge, about the paper's 50 K triangles.
  const Scene dense = load_scene(test::source_dir() / "scenes" / "refinement_comparison.json",
                                 {"mesh.adaptive=false"});
  const int dense_triangles = Simulation(dense).mesh().num_faces();
  EXPECT_GT(dense_triangles, 45000);
  EXPECT_LT(dense_triangles, 55000);
}

}  // namespace
}  // namespace lamina
