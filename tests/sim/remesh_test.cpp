// RE_MESH in a whole run (mesh.remesh): the notched plate refines around its crack tip as it
// tears and coarsens again behind it, every frame's change is in the topology log, and a run
// resumed from a checkpoint replays it to the same bytes.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <vector>

#include "lamina/scene/scene_io.hpp"
#include "lamina/sim/simulation.hpp"
#include "sim_fixture.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

/// The shipped notched plate with RE_MESH, torn under "traction" once a frame and seeding
/// refinement at half the threshold: the setting these tests measured RE_MESH's mechanics in
/// (refining, coarsening, replay) before "energy" became the default. Under "energy" the notch
/// waits for frame 28; RE_MESH under the defaults is tested on refinement_comparison.json
/// (examples_test.cpp).
Scene remeshed_plate(int frames) {
  Scene s = load_scene(test::source_dir() / "scenes" / "notched_plate.json");
  s.fracture.criterion = FractureOptions::Criterion::Traction;
  s.fracture.cut_every = FractureOptions::CutEvery::Frame;
  s.mesh.refine_fraction = 0.5;
  s.mesh.remesh = true;
  s.time.frames = frames;
  return s;
}

TEST(Remesh, NotchedPlateRefinesAtItsTipAndResumesToTheSameBytes) {
  const Scene scene = remeshed_plate(12);
  Points3 x1;
  MaterialMesh m1;
  int refined = 0, coarsened = 0, cuts = 0, refining_frames = 0;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    Simulation sim(scene);
    const int start = sim.mesh().num_vertices();
    for (int f = 0; f < scene.time.frames; ++f) {
      const int before = sim.mesh().num_vertices();
      const FrameStats s = sim.advance_frame();
      refined += s.refined;
      coarsened += s.coarsened;
      refining_frames += s.refined > 0 ? 1 : 0;
      cuts += s.new_cuts;
      // Cuts add their own vertices; what RE_MESH adds and removes is counted apart.
      EXPECT_GE(sim.mesh().num_vertices(), before + s.refined - s.coarsened);
    }
    // A frame with nothing to refine logs no change: one Remesh op per refining frame.
    int logged = 0;
    for (const TopologyOp& op : sim.checkpoint("h").topology)
      logged += op.kind == TopologyOp::Kind::Remesh ? 1 : 0;
    EXPECT_EQ(logged, refining_frames);
    x1 = sim.state().x;
    m1 = sim.mesh();
    EXPECT_GT(m1.num_vertices(), start + refined - coarsened - 1);
  }
  EXPECT_GT(refined, 20);
  EXPECT_GE(refining_frames, 3);
  EXPECT_GT(cuts, 3);
  // Every face within 1 cm of the notch tip (0.08, 0.2), where the crack starts, is at
  // min_edge (plus gradation · 1 cm) or finer by the end.
  int near_tip = 0;
  for (int f = 0; f < m1.num_faces(); ++f) {
    const Vec2 a = m1.X.row(m1.F(f, 0)), b = m1.X.row(m1.F(f, 1)), c = m1.X.row(m1.F(f, 2));
    if (((a + b + c) / 3.0 - Vec2(0.08, 0.2)).norm() > 0.01) continue;
    ++near_tip;
    EXPECT_LE(std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()}),
              (scene.mesh.min_edge + scene.mesh.gradation * 0.01) * (1 + 1e-9));
  }
  EXPECT_GT(near_tip, 8);
  CheckpointData ckpt;
  {
    tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
    Simulation sim(scene);
    for (int f = 0; f < 7; ++f) sim.advance_frame();
    ckpt = sim.checkpoint("h");
    for (int f = 7; f < scene.time.frames; ++f) sim.advance_frame();
    EXPECT_TRUE(sim.state().x == x1) << "1 and 2 threads differ";
  }
  int remesh_ops = 0;
  for (const TopologyOp& op : ckpt.topology) remesh_ops += op.kind == TopologyOp::Kind::Remesh;
  EXPECT_GE(remesh_ops, 1);
  Simulation resumed(scene, ckpt);
  for (int f = 7; f < scene.time.frames; ++f) resumed.advance_frame();
  ASSERT_EQ(resumed.state().x.rows(), x1.rows());
  EXPECT_TRUE(resumed.state().x == x1) << "the resumed run differs";
  EXPECT_EQ(resumed.mesh().F, m1.F);
}

TEST(Remesh, IsOffByDefaultAndThenAddsNothing) {
  Scene s = load_scene(test::source_dir() / "scenes" / "notched_plate.json");
  EXPECT_FALSE(s.mesh.remesh);
  Simulation sim(s);
  int refined = 0;
  for (int f = 0; f < 9; ++f) refined += sim.advance_frame().refined;
  EXPECT_EQ(refined, 0);
}

// The plate tears through in about 30 frames. Refinement follows the tip; once the crack has
// crossed the plate nothing asks for min_edge any more and coarsening takes much of the
// refinement back, without touching a vertex on a cut, the outline or a grip.
TEST(Remesh, CoarseningTakesTheRefinementBackOnceTheTipHasPassedAndResumesToTheSameBytes) {
  const Scene scene = remeshed_plate(38);
  int peak = 0, coarsened = 0;
  Points3 x1;
  MaterialMesh m1;
  CheckpointData ckpt;
  {
    Simulation sim(scene);
    for (int f = 0; f < scene.time.frames; ++f) {
      // What must survive this frame's RE_MESH: vertices on constraints and under grips.
      std::set<std::int64_t> fixed;
      const MaterialMesh& before = sim.mesh();
      for (const ConstrainedEdge& e : before.edges)
        for (int v : {e.va, e.vb}) fixed.insert(before.vertex_id[static_cast<std::size_t>(v)]);
      for (const Handle& h : scene.handles)
        for (int v = 0; v < before.num_vertices(); ++v)
          if (h.region.contains(before.X.row(v)))
            fixed.insert(before.vertex_id[static_cast<std::size_t>(v)]);
      const FrameStats s = sim.advance_frame();
      const std::set<std::int64_t> now(sim.mesh().vertex_id.begin(), sim.mesh().vertex_id.end());
      for (std::int64_t id : fixed) EXPECT_EQ(now.count(id), 1u) << "frame " << f << " id " << id;
      peak = std::max(peak, s.triangles);
      coarsened += s.coarsened;
      if (f + 1 == 31) ckpt = sim.checkpoint("h");
    }
    x1 = sim.state().x;
    m1 = sim.mesh();
  }
  // Measured: a peak of 5 185 triangles at frame 28, 3 913 at frame 38 (3 877 at 45), and
  // 1 300 vertices removed.
  EXPECT_GT(peak, 4500);
  EXPECT_LT(m1.num_faces(), 0.8 * peak);
  EXPECT_GT(coarsened, 800);
  int coarsen_ops = 0;
  for (const TopologyOp& op : ckpt.topology) coarsen_ops += op.kind == TopologyOp::Kind::Coarsen;
  EXPECT_GT(coarsen_ops, 10);
  Simulation resumed(scene, ckpt);
  for (int f = 31; f < scene.time.frames; ++f) resumed.advance_frame();
  EXPECT_EQ(resumed.mesh().F, m1.F);
  ASSERT_EQ(resumed.state().x.rows(), x1.rows());
  EXPECT_TRUE(resumed.state().x == x1) << "the resumed run differs";
}

TEST(Remesh, WithoutCoarseningTheMeshOnlyGrows) {
  Scene scene = remeshed_plate(20);
  scene.mesh.coarsen = false;
  Simulation sim(scene);
  int last = sim.mesh().num_faces(), refined = 0;
  for (int f = 0; f < scene.time.frames; ++f) {
    const FrameStats s = sim.advance_frame();
    EXPECT_EQ(s.coarsened, 0);
    EXPECT_GE(s.triangles, last) << "frame " << f;
    last = s.triangles;
    refined += s.refined;
  }
  EXPECT_GT(refined, 100);
  for (const TopologyOp& op : sim.checkpoint("h").topology)
    EXPECT_NE(op.kind, TopologyOp::Kind::Coarsen);
}

// Coarsening tries that remove nothing still leave CGAL's faces in another order, and the
// next refinement splits faces of equal quality in that order; the log must hold them, or a
// replay meshes differently. On refinement_comparison the first such replay failed at frame 23
// (`lamina resume` exited 74: "replaying its topology changes gave a different material
// mesh"). Every frame's log from 18 to 24 must replay, and the run resumed at 23 must match.
TEST(Remesh, CheckpointsReplayAfterCoarseningTriesThatRemovedNothing) {
  Scene scene = load_scene(test::source_dir() / "scenes" / "refinement_comparison.json");
  scene.time.frames = 24;
  std::vector<CheckpointData> saved;
  int tries = 0;
  Points3 x1;
  MaterialMesh m1;
  {
    Simulation sim(scene);
    for (int f = 0; f < scene.time.frames; ++f) {
      sim.advance_frame();
      if (f + 1 >= 18) saved.push_back(sim.checkpoint("h"));
    }
    for (const TopologyOp& op : sim.checkpoint("h").topology)
      tries += op.kind == TopologyOp::Kind::Coarsen ? 1 : 0;
    x1 = sim.state().x;
    m1 = sim.mesh();
  }
  EXPECT_GT(tries, 5);
  for (const CheckpointData& c : saved) {
    if (c.frame == 23) {
      Simulation resumed(scene, c);
      resumed.advance_frame();
      EXPECT_EQ(resumed.mesh().F, m1.F);
      ASSERT_EQ(resumed.state().x.rows(), x1.rows());
      EXPECT_TRUE(resumed.state().x == x1) << "the resumed run differs";
    } else {
      EXPECT_NO_THROW(Simulation(scene, c)) << "frame " << c.frame;
    }
  }
}

// The cut segments (kind Cut) of a mesh that lie within x ≤ x_max.
std::vector<std::array<Vec2, 2>> crack_segments(const MaterialMesh& m, double x_max) {
  std::vector<std::array<Vec2, 2>> out;
  for (const ConstrainedEdge& e : m.edges) {
    if (e.kind != EdgeKind::Cut) continue;
    const Vec2 a = m.X.row(e.va), b = m.X.row(e.vb);
    if (std::max(a.x(), b.x()) <= x_max) out.push_back({a, b});
  }
  return out;
}

// The largest distance from a point of `from` (sampled every 0.5 mm) to the segments of `to`.
double directed_hausdorff(const std::vector<std::array<Vec2, 2>>& from,
                          const std::vector<std::array<Vec2, 2>>& to) {
  double worst = 0.0;
  for (const auto& [a, b] : from) {
    const int n = std::max(1, static_cast<int>((b - a).norm() / 5e-4));
    for (int i = 0; i <= n; ++i) {
      const Vec2 p = a + (b - a) * (static_cast<double>(i) / n);
      double nearest = std::numeric_limits<double>::infinity();
      for (const auto& [c, d] : to) {
        const double t = std::clamp((p - c).dot(d - c) / (d - c).squaredNorm(), 0.0, 1.0);
        nearest = std::min(nearest, (p - (c + t * (d - c))).norm());
      }
      worst = std::max(worst, nearest);
    }
  }
  return worst;
}

// The same notched plate torn with RE_MESH (2 K triangles, refined to min_edge 6 mm around
// the tip) and densely (22 K triangles at 6 mm everywhere): the cracks follow the same path.
// Compared where both have run, up to x = 0.25 m (the notch ends at 0.08), after 26 frames.
// Measured: 18.9 mm there since relaxation settles bending and springs with the membrane
// (2026-12-24; 9.0 mm before, and over the whole plate, once both had crossed it, 11.9 mm,
// against 36 mm for the plate without RE_MESH, whose crack misses the dense one's branches).
// The bound is 4 min_edge until the path's objectivity is restored (docs/remeshing.md).
TEST(Remesh, TheNotchedPlateCracksAlongTheDensePathWithinFourMinEdges) {
  Scene adaptive = remeshed_plate(26);
  Scene dense = adaptive;
  dense.mesh.adaptive = false;
  double reach[2] = {0.0, 0.0};
  std::vector<std::array<Vec2, 2>> cracks[2];
  int triangles[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    Simulation sim(k == 0 ? adaptive : dense);
    triangles[k] = sim.mesh().num_faces();
    for (int f = 0; f < adaptive.time.frames; ++f) sim.advance_frame();
    for (const auto& s : crack_segments(sim.mesh(), 1.0))
      reach[k] = std::max({reach[k], s[0].x(), s[1].x()});
    cracks[k] = crack_segments(sim.mesh(), 0.25);
  }
  const double h =
      std::max(directed_hausdorff(cracks[0], cracks[1]), directed_hausdorff(cracks[1], cracks[0]));
  std::printf(
      "adaptive %d / dense %d triangles at the start; cracks reach x = %.3f / %.3f m; "
      "Hausdorff distance up to x = 0.25 m: %.4f m\n",
      triangles[0], triangles[1], reach[0], reach[1], h);
  EXPECT_LT(triangles[0] * 8, triangles[1]);
  EXPECT_GT(reach[0], 0.26);  // both cracks have run past the compared stretch
  EXPECT_GT(reach[1], 0.26);
  EXPECT_GT(cracks[0].size(), 30u);
  EXPECT_GT(cracks[1].size(), 30u);
  EXPECT_LT(h, 4.0 * adaptive.mesh.min_edge);
}

}  // namespace
}  // namespace lamina

namespace lamina {
namespace {

// mesh.refine: the first mesh is at min_edge inside each region (within the field's bound:
// seeds half an edge apart put every point within 0.35 min_edge of one, so h ≤ min_edge +
// gradation · 0.35 min_edge there), graded out to max_edge, and a resumed run builds it again
// from its checkpoint, vertex for vertex.
TEST(FirstMesh, IsAtMinEdgeInsideARefineRegionAndGradedToMaxEdgeAway) {
  const Scene scene = test::scene_from(R"({
    "version": 1, "materials": {"paper": {}}, "sheet": {"size": [1, 1]},
    "mesh": {"max_edge": 0.06, "min_edge": 0.0075, "gradation": 0.5,
             "refine": [{"circle": {"center": [0.5, 0.5], "radius": 0.085}},
                        {"box": [[0.05, 0.05], [0.25, 0.1]]}]}})");
  const Simulation sim(scene);
  const MaterialMesh& m = sim.mesh();
  const Region& disc = scene.mesh.refine[0];
  const Region& box = scene.mesh.refine[1];
  const double bound = scene.mesh.min_edge * (1.0 + 0.5 * 0.5 / std::sqrt(2.0));
  int in_disc = 0, in_box = 0, far = 0, far_coarse = 0;
  double longest_inside = 0.0;
  for (int f = 0; f < m.num_faces(); ++f) {
    const Vec2 a = m.X.row(m.F(f, 0)), b = m.X.row(m.F(f, 1)), c = m.X.row(m.F(f, 2));
    const Vec2 g = (a + b + c) / 3.0;
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    if (disc.contains(g) || box.contains(g)) {
      in_disc += disc.contains(g);
      in_box += box.contains(g);
      longest_inside = std::max(longest_inside, longest);
    } else if ((g - disc.center).norm() > disc.radius + 0.15 && g.y() > 0.3) {
      // Over 0.15 m from either region, where the field is max_edge.
      ++far;
      far_coarse += longest > 0.5 * scene.mesh.max_edge;
    }
  }
  std::printf(
      "%d triangles: %d in the disc, %d in the box, longest there %.4f m; %d of %d far "
      "ones over half max_edge\n",
      m.num_faces(), in_disc, in_box, longest_inside, far_coarse, far);
  EXPECT_LE(longest_inside, bound);
  // At max_edge the disc's 0.0227 m² would hold about 15 triangles and the box's 0.01 m² about
  // 6; at min_edge they hold 1 720 and 774 (measured; 2.3 / h² per m² would give 930 and 410,
  // the refinement meeting its bound with edges shorter than h).
  EXPECT_GT(in_disc, 900);
  EXPECT_GT(in_box, 400);
  EXPECT_GT(far, 100);
  EXPECT_GT(far_coarse, 0.9 * far);
  // The same first mesh again from the checkpoint's log (the Refine op keeps its field).
  const Simulation again(scene, sim.checkpoint("h"));
  EXPECT_TRUE(again.mesh().X == m.X);
  EXPECT_TRUE(again.mesh().F == m.F);
  // Without the regions the same sheet is one coarse mesh.
  Scene plain = scene;
  plain.mesh.refine.clear();
  EXPECT_LT(Simulation(plain).mesh().num_faces(), m.num_faces() - 1000);
}

// RE_MESH with coarsening keeps a refine region fine: on a sheet falling freely nothing nears
// its threshold, so without the region's seeds coarsening would take its vertices away.
TEST(FirstMesh, ARefineRegionStaysFineUnderCoarsening) {
  const Scene scene = test::scene_from(R"({
    "version": 1, "materials": {"paper": {}}, "sheet": {"size": [1, 1]},
    "time": {"frames": 3},
    "mesh": {"max_edge": 0.06, "min_edge": 0.0075, "remesh": true, "coarsen": true,
             "refine": [{"circle": {"center": [0.5, 0.5], "radius": 0.085}}]}})");
  const Region& disc = scene.mesh.refine[0];
  // The faces whose centroids lie in the disc, and the longest edge among them.
  const auto in_disc = [&](const MaterialMesh& m) {
    int count = 0;
    double longest = 0.0;
    for (int f = 0; f < m.num_faces(); ++f) {
      const Vec2 a = m.X.row(m.F(f, 0)), b = m.X.row(m.F(f, 1)), c = m.X.row(m.F(f, 2));
      if (!disc.contains((a + b + c) / 3.0)) continue;
      ++count;
      longest = std::max({longest, (b - a).norm(), (c - b).norm(), (a - c).norm()});
    }
    return std::make_pair(count, longest);
  };
  Simulation sim(scene);
  const auto [at_start, longest_at_start] = in_disc(sim.mesh());
  int coarsened = 0;
  for (int f = 0; f < scene.time.frames; ++f) coarsened += sim.advance_frame().coarsened;
  const auto [at_end, longest_at_end] = in_disc(sim.mesh());
  std::printf(
      "disc: %d faces (longest %.4f m) at the start, %d (%.4f m) after %d frames; %d "
      "vertices coarsened in all\n",
      at_start, longest_at_start, at_end, longest_at_end, scene.time.frames, coarsened);
  EXPECT_LE(longest_at_end, scene.mesh.min_edge * (1.0 + 0.5 * 0.5 / std::sqrt(2.0)));
  EXPECT_GE(at_end, at_start - 10);
  // The same sheet with its region refined but left out of RE_MESH's field: what the run
  // would do if coarsening did not know the region.
  Scene unseeded = scene;
  unseeded.mesh.remesh = false;
  Simulation first(unseeded);
  Scene later = scene;
  later.mesh.refine.clear();
  later.mesh.remesh = true;
  Simulation bare(later, first.checkpoint("h"));
  int removed = 0;
  for (int f = 0; f < scene.time.frames; ++f) removed += bare.advance_frame().coarsened;
  std::printf(
      "without the region in RE_MESH's field: %d vertices coarsened, %d faces left in "
      "the disc\n",
      removed, in_disc(bare.mesh()).first);
  EXPECT_GT(removed, 100);
  EXPECT_LT(in_disc(bare.mesh()).first, at_start / 2);
}

}  // namespace
}  // namespace lamina
