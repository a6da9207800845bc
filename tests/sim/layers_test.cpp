// Several layers in whole runs (paper §8, Figure 2): attached layers pulled in-plane act as
// one sheet of their summed thickness, and no spring breaks doing it; a layer lying on a held
// one stays on it; two layers of different toughness torn out of plane crack along
// different edges and delaminate along the tear.
#include <gtest/gtest.h>

#include <map>

#include "sim_fixture.hpp"

namespace lamina {
namespace {

TEST(Layers, TwoAttachedLayersPullLikeOneSheetOfTheirSummedThickness) {
  // The uniaxial strip of KnownAnswers (0.5 m × 0.05 m, whole end columns held, the right end
  // moved 5 mm), made of two paper layers of half the thickness each, held in both layers.
  // The steady pull is E (d/2 + d/2) W ε: the same as one layer of thickness d. It needs the
  // stress stiffness: without it the stretched pair goes out of its plane at frame 13 and the
  // pull falls to 0.55 of this (docs/dynamics.md).
  const double E = 1.75e6, d = 0.25e-3, W = 0.05, L = 0.5, delta = 0.005;
  const Scene scene = test::scene_from(R"({
    "version": 1, "fracture": { "enabled": false }, "name": "stretch2", "gravity": [0, 0, 0],
    "time": { "fps": 30, "substeps": 10, "frames": 45 },
    "materials": { "half": { "youngs_modulus": 1.75e6, "thickness": 0.000125, "poisson_ratio": 0.18 } },
    "sheet": { "size": [0.5, 0.05], "layers": [ { "material": "half" }, { "material": "half" } ] },
    "mesh": { "max_edge": 0.0125, "min_edge": 0.0125 },
    "solver": { "pcg_tolerance": 1e-8, "stress_stiffness": true },
    "handles": [
      { "region": { "box": [[-0.001, -0.001], [0.0001, 0.051]] } },
      { "region": { "box": [[0.4999, -0.001], [0.501, 0.051]] },
        "keyframes": [ { "t": 0, "translate": [0, 0, 0] }, { "t": 0.5, "translate": [0.005, 0, 0] } ] }
    ]
  })");
  Simulation sim(scene);
  ASSERT_EQ(sim.model().num_layers(), 2);
  const int springs = static_cast<int>(sim.model().springs.size());
  ASSERT_GT(springs, 100);
  FrameStats st;
  for (int f = 0; f < scene.time.frames; ++f) st = sim.advance_frame();
  const double expected = E * d * W * (delta / L);
  ASSERT_EQ(st.handle_forces.size(), 2u);
  EXPECT_NEAR(st.handle_forces[1].x() / expected, 1.0, 0.03);
  EXPECT_NEAR(st.handle_forces[0].x() / expected, -1.0, 0.03);
  std::printf("pull %.5f N, expected %.5f N (ratio %.4f)\n", st.handle_forces[1].x(), expected,
              st.handle_forces[1].x() / expected);
  EXPECT_EQ(st.springs_alive, springs);
  EXPECT_EQ(st.layer_swaps, 0);
  // The layers stay one gap apart: every spring within the limiter's bounds.
  const double gap = scene.sheet.layer_gap;
  for (const Spring& s : sim.model().springs) {
    const double len = (sim.state().x.row(s.a) - sim.state().x.row(s.b)).norm();
    EXPECT_NEAR(len / gap, 1.0, 0.2 + 1e-9);
  }
}

TEST(Layers, ALayerLyingOnAHeldLayerStaysOnItUnderGravity) {
  // Layer 1 held flat everywhere, layer 0 free on top of it, gravity down. A spring that
  // only keeps its length makes each upper node an inverted pendulum of length Δ, which
  // topples within milliseconds; the adhesive (spring.hpp) holds it a gap above its partner
  // along the normal. Its sag under its own weight is m g / k ≈ 5 nm, 3e-5 of the gap.
  const Scene scene = test::scene_from(R"({
    "version": 1, "fracture": { "enabled": false }, "time": { "frames": 10 },
    "materials": { "paper": {} },
    "sheet": { "size": [0.2, 0.1], "layers": [ { "material": "paper" }, { "material": "paper" } ] },
    "mesh": { "max_edge": 0.02 },
    "handles": [ { "region": { "box": [[-0.001, -0.001], [0.201, 0.101]] }, "layers": [1] } ]
  })");
  Simulation sim(scene);
  int swaps = 0;
  for (int f = 0; f < scene.time.frames; ++f) swaps += sim.advance_frame().layer_swaps;
  EXPECT_EQ(swaps, 0);
  const double gap = scene.sheet.layer_gap;
  double worst = 0.0;
  for (const Spring& sp : sim.model().springs) {
    ASSERT_TRUE(sp.alive);
    const Vec3 d = (sim.state().x.row(sp.a) - sim.state().x.row(sp.b)).transpose();
    worst = std::max(worst, (d - gap * Vec3::UnitZ()).norm());
  }
  ASSERT_GT(sim.model().springs.size(), 20u);
  EXPECT_LT(worst, 1e-3 * gap);
}

// Paper Figure 2b: a 0.2 m × 0.1 m sheet of two layers, notched 1 cm at the middle of its top
// edge, layer 0 half as tough as layer 1. The top strips left and right of the notch are held
// in both layers; `lift` moves the right one 8 cm out of the plane in 0.5 s (a tear, mode
// III), `slide` 1 mm in-plane away from the notch (the control, below any threshold). The
// 15 frames are the lift's half second.
Scene two_layer_tear(const std::string& translate) {
  return test::scene_from(R"({
    "version": 1, "time": { "frames": 15 },
    "materials": { "weak": { "toughness": 60 }, "strong": { "toughness": 120 } },
    "sheet": { "size": [0.2, 0.1], "notches": [[[0.1, 0.1], [0.1, 0.09]]],
               "layers": [ { "material": "weak" }, { "material": "strong" } ] },
    "mesh": { "max_edge": 0.015, "min_edge": 0.0075 },
    "fracture": { "max_cuts_per_frame": 20 },
    "handles": [
      { "region": { "box": [[0, 0.07], [0.09, 0.1]] } },
      { "region": { "box": [[0.11, 0.07], [0.2, 0.1]] },
        "keyframes": [ { "t": 0, "translate": [0, 0, 0] }, { "t": 0.5, "translate": )" +
                          translate + R"( } ] } ]
  })");
}

// The tear is chaotic: a change of the solver within its tolerance moves single cuts, and a
// run's details (which edges, how many pieces, the smallest angle) with them. The two tests
// below therefore look at the same tear under four lifts of the grip and assert what holds
// over all of them, with the totals.
const char* const kLifts[] = {"[0, 0, 0.07]", "[0, 0, 0.08]", "[0, 0, 0.09]", "[0, 0, 0.1]"};

TEST(Layers, TwoLayersOfDifferentToughnessTearOutOfPlaneAlongDifferentEdges) {
  int broken_total = 0, near_total = 0;
  int cuts_total[2] = {0, 0}, only_total[2] = {0, 0};
  for (const char* lift : kLifts) {
    SCOPED_TRACE(std::string("lift ") + lift);
    const Scene scene = two_layer_tear(lift);
    Simulation sim(scene);
    const int springs = static_cast<int>(sim.model().springs.size());
    FrameStats last;
    for (int f = 0; f < scene.time.frames; ++f) last = sim.advance_frame();
    // Both layers cracked beyond the notch (one edge at this size). Under "energy" the strong
    // layer, twice the toughness, takes four times the fracture energy: it tears less.
    ASSERT_EQ(last.cuts.size(), 2u);
    EXPECT_GE(last.cuts[0], 5);
    EXPECT_GE(last.cuts[1], 4);
    // Along different paths: many edges are cut in one layer only, each way.
    const MaterialMesh& m = sim.mesh();
    int only0 = 0, only1 = 0;
    std::vector<Vec2> tear;  // material points on cracks made during the run
    for (const ConstrainedEdge& e : m.edges) {
      if (e.kind != EdgeKind::Cut) continue;
      only0 += e.layer_mask == 1u;
      only1 += e.layer_mask == 2u;
      tear.push_back(0.5 * (m.X.row(e.va) + m.X.row(e.vb)).transpose());
    }
    EXPECT_GE(only0, 2);
    EXPECT_GE(only1, 2);
    cuts_total[0] += last.cuts[0];
    cuts_total[1] += last.cuts[1];
    only_total[0] += only0;
    only_total[1] += only1;
    // Springs broke, and along the tear.
    EXPECT_LE(last.springs_alive, springs - 10);
    int broken = 0, near_tear = 0;
    for (const Spring& sp : sim.model().springs) {
      if (sp.alive) continue;
      ++broken;
      const Vec2 X = m.X.row(sim.model().node_vertex[static_cast<std::size_t>(sp.a)]).transpose();
      double nearest = 1e9;
      for (const Vec2& p : tear) nearest = std::min(nearest, (p - X).norm());
      near_tear += nearest < 0.025;
    }
    std::printf(
        "lift %s: cuts %d / %d, layer 0 only %d, layer 1 only %d, springs %d -> %d, "
        "%d of %d broken within 2.5 cm of a crack\n",
        lift, last.cuts[0], last.cuts[1], only0, only1, springs, last.springs_alive, near_tear,
        broken);
    EXPECT_EQ(broken, static_cast<int>(sim.model().springs.size()) - last.springs_alive);
    broken_total += broken;
    near_total += near_tear;
  }
  // Measured over the four lifts: 71 and 50 cuts, 59 and 38 of them in one layer only.
  EXPECT_GE(cuts_total[0], 40);
  EXPECT_GE(cuts_total[1], 30);
  EXPECT_GE(only_total[0], 25);
  EXPECT_GE(only_total[1], 20);
  // Measured 397 of 592 (67 %; 64–71 % per lift). The others sit at the corners of the lifted
  // handle, where the sheet kinks over its edge once the lift is complete.
  EXPECT_GE(near_total, 0.55 * broken_total);
}

// Two layers crack along nearby lines; each crack adds vertices where it crosses edges, and
// the shared triangulation keeps them all. With fracture.snap_fraction a crack end within a
// quarter of its reach of a vertex ends on it, so the two cracks share vertices instead of
// leaving slivers between them: the same tears, with fewer of their smallest triangles.
TEST(Layers, SnappingToNearbyVerticesKeepsTwoLayersCracksFromLeavingSlivers) {
  struct Tear {
    double shortest = 1e9;  // shortest edge, m
    int slivers = 0;        // faces with an angle under 10°
    std::vector<int> cuts;
  };
  auto tear = [](const char* lift, double snap_fraction) {
    Scene scene = two_layer_tear(lift);
    scene.fracture.snap_fraction = snap_fraction;
    Simulation sim(scene);
    FrameStats last;
    for (int f = 0; f < scene.time.frames; ++f) last = sim.advance_frame();
    const MaterialMesh& m = sim.mesh();
    Tear t;
    for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
      double smallest = M_PI;
      for (int k = 0; k < 3; ++k) {
        const Vec2 a = m.X.row(m.F(f, k)), b = m.X.row(m.F(f, (k + 1) % 3)),
                   c = m.X.row(m.F(f, (k + 2) % 3));
        t.shortest = std::min(t.shortest, (b - a).norm());
        const Vec2 u = b - a, w = c - a;
        smallest =
            std::min(smallest, std::atan2(std::abs(u.x() * w.y() - u.y() * w.x()), u.dot(w)));
      }
      t.slivers += smallest < 10.0 * M_PI / 180.0;
    }
    t.cuts = last.cuts;
    return t;
  };
  int slivers[2] = {0, 0};
  double shortest[2] = {1e9, 1e9};
  for (const char* lift : kLifts) {
    SCOPED_TRACE(std::string("lift ") + lift);
    const Tear plain = tear(lift, 0.0), snapped = tear(lift, 0.25);
    std::printf(
        "lift %s: snap 0: shortest edge %.2e m, %d faces under 10 deg, cuts %d/%d; "
        "snap 0.25: %.2e m, %d faces, cuts %d/%d\n",
        lift, plain.shortest, plain.slivers, plain.cuts[0], plain.cuts[1], snapped.shortest,
        snapped.slivers, snapped.cuts[0], snapped.cuts[1]);
    // Snapping still tears both layers beyond the 1 cm notch (one 7.5 mm element; 3 to 22
    // cuts per layer over the lifts, measured).
    ASSERT_EQ(snapped.cuts.size(), 2u);
    EXPECT_GE(snapped.cuts[0], 3);
    EXPECT_GE(snapped.cuts[1], 3);
    slivers[0] += plain.slivers;
    slivers[1] += snapped.slivers;
    shortest[0] = std::min(shortest[0], plain.shortest);
    shortest[1] = std::min(shortest[1], snapped.shortest);
  }
  std::printf("faces under 10 deg over the four lifts: %d without snapping, %d with\n", slivers[0],
              slivers[1]);
  // Measured under "energy" after every substep: 11 against 0 faces, and a shortest edge of
  // 1.04 mm against 1.05 mm (under "traction" once a frame, with 10 frames of the lift: 19
  // against 6 faces, 1.01 mm against 1.04 mm).
  EXPECT_LT(slivers[1], slivers[0]);
  EXPECT_GE(shortest[1], shortest[0]);
}

TEST(Layers, TheSameSheetPulledInPlaneBelowThresholdKeepsEverySpring) {
  const Scene scene = two_layer_tear("[0.001, 0, 0]");
  Simulation sim(scene);
  FrameStats last;
  int cuts = 0;
  for (int f = 0; f < scene.time.frames; ++f) {
    last = sim.advance_frame();
    cuts += last.new_cuts;
  }
  EXPECT_EQ(cuts, 0);
  EXPECT_EQ(last.springs_alive, static_cast<int>(sim.model().springs.size()));
  // It was loaded: the handle pulls the sheet towards +x (measured 0.54 N).
  ASSERT_EQ(last.handle_forces.size(), 2u);
  EXPECT_GT(last.handle_forces[1].x(), 0.25);
}

// Delamination lasts: once every spring at a material vertex is broken, every spring there
// stays broken, through the frame's cuts and through RE_MESH's refinement and coarsening.
TEST(Layers, BrokenSpringsStayBrokenThroughCutsRefinementAndCoarsening) {
  Scene scene = two_layer_tear("[0, 0, 0.09]");
  scene.mesh.remesh = true;
  scene.mesh.min_edge = 0.004;
  // Seeding at half the threshold refines (and then coarsens) more of the sheet around the
  // tear than the default 0.8 (40 vertices refined, 3 coarsened): more to carry springs across.
  scene.mesh.refine_fraction = 0.5;
  scene.time.frames = 16;
  Simulation sim(scene);
  auto detached = [&sim] {
    // Vertex ids whose springs are all broken, and those with a spring alive.
    std::map<std::int64_t, bool> all_broken;
    for (const Spring& sp : sim.model().springs) {
      const std::int64_t id = sim.mesh().vertex_id[static_cast<std::size_t>(
          sim.model().node_vertex[static_cast<std::size_t>(sp.a)])];
      const auto it = all_broken.emplace(id, !sp.alive).first;
      it->second = it->second && !sp.alive;
    }
    return all_broken;
  };
  int refined = 0, coarsened = 0, cuts = 0, kept = 0;
  std::map<std::int64_t, bool> before = detached();
  for (int f = 0; f < scene.time.frames; ++f) {
    const FrameStats s = sim.advance_frame();
    refined += s.refined;
    coarsened += s.coarsened;
    cuts += s.new_cuts;
    const std::map<std::int64_t, bool> now = detached();
    for (const auto& [id, broken] : before) {
      const auto it = now.find(id);
      if (!broken || it == now.end()) continue;
      ++kept;
      EXPECT_TRUE(it->second) << "frame " << f << ": vertex " << id << " re-attached";
    }
    before = now;
  }
  std::printf("refined %d, coarsened %d, cuts %d, detached vertices followed %d\n", refined,
              coarsened, cuts, kept);
  EXPECT_GT(refined, 50);
  EXPECT_GT(coarsened, 5);
  EXPECT_GT(cuts, 10);
  // Measured under "traction" once a frame: 913 vertices refined, 11 coarsened, 262 cuts,
  // 5 758 checks. The small sheet
  // stays loaded, so little of its refinement can go; tests/fracture/state_transfer_test.cpp
  // coarsens a delaminated sheet wholesale.
  EXPECT_GT(kept, 1000);  // vertex-frames that were detached and checked again
}

}  // namespace
}  // namespace lamina
