// Whole-run fracture: Mode I cracks run perpendicular to the load, fibres turn them, the
// threshold is sharp, relaxation keeps a sheet in few pieces, and tearing runs are
// reproducible across threads and checkpoints.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "lamina/fracture/fracture_criterion.hpp"
#include "lamina/fracture/separation_tensor.hpp"
#include "lamina/mesh/mesh_edges.hpp"
#include "lamina/scene/scene_io.hpp"
#include "sim/sim_fixture.hpp"

namespace lamina {
namespace {

struct PlateOptions {
  bool pull_along_y = true;  ///< grips on the bottom and top edges (else left and right)
  double pull = 0.0025;      ///< each grip moves this far outward, m (2.5 % strain in all)
  double ramp = 0.5;         ///< over this many seconds
  int frames = 10;
  std::string material = "{}";  ///< the material object
  std::string fracture = "{}";  ///< the fracture object
};

/// A 0.2 m square plate with a 3 cm notch from the middle of the edge the crack should start
/// on, gravity off, pulled apart in-plane by two grips.
std::string plate_scene(const PlateOptions& o) {
  const std::string notch =
      o.pull_along_y ? "[[0.0, 0.1], [0.03, 0.1]]" : "[[0.1, 0.0], [0.1, 0.03]]";
  const std::string a =
      o.pull_along_y ? "[[-0.01, -0.01], [0.21, 0.008]]" : "[[-0.01, -0.01], [0.008, 0.21]]";
  const std::string b =
      o.pull_along_y ? "[[-0.01, 0.192], [0.21, 0.21]]" : "[[0.192, -0.01], [0.21, 0.21]]";
  const std::string da = o.pull_along_y ? "[0, " + std::to_string(-o.pull) + ", 0]"
                                        : "[" + std::to_string(-o.pull) + ", 0, 0]";
  const std::string db = o.pull_along_y ? "[0, " + std::to_string(o.pull) + ", 0]"
                                        : "[" + std::to_string(o.pull) + ", 0, 0]";
  const std::string ramp = std::to_string(o.ramp);
  return R"({"version": 1, "seed": 5, "gravity": [0, 0, 0],
    "time": {"fps": 30, "substeps": 10, "frames": )" +
         std::to_string(o.frames) + R"(},
    "materials": {"paper": )" +
         o.material + R"(},
    "sheet": {"size": [0.2, 0.2], "notches": [)" +
         notch + R"(], "layers": [{"material": "paper"}]},
    "mesh": {"max_edge": 0.012, "min_edge": 0.005},
    "fracture": )" +
         o.fracture + R"(,
    "handles": [
      {"region": {"box": )" +
         a + R"(}, "keyframes": [{"t": 0, "translate": [0, 0, 0]},
                                                      {"t": )" +
         ramp + R"(, "translate": )" + da + R"(}]},
      {"region": {"box": )" +
         b + R"(}, "keyframes": [{"t": 0, "translate": [0, 0, 0]},
                                                      {"t": )" +
         ramp + R"(, "translate": )" + db + R"(}]}]})";
}

/// Principal direction (unit, mod π) of the crack vertices of layer 0 and how many there are.
Vec2 crack_direction(const MaterialMesh& mesh, int* count) {
  std::vector<char> on(static_cast<std::size_t>(mesh.num_vertices()), 0);
  for (const ConstrainedEdge& e : mesh.edges)
    if (e.kind == EdgeKind::Cut && is_cut_in_layer(e, 0))
      on[static_cast<std::size_t>(e.va)] = on[static_cast<std::size_t>(e.vb)] = 1;
  Vec2 mean = Vec2::Zero();
  int n = 0;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (on[static_cast<std::size_t>(v)]) {
      mean += Vec2(mesh.X.row(v));
      ++n;
    }
  *count = n;
  if (n < 2) return Vec2::Zero();
  mean /= n;
  Mat2 cov = Mat2::Zero();
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (on[static_cast<std::size_t>(v)]) {
      const Vec2 d = Vec2(mesh.X.row(v)) - mean;
      cov += d * d.transpose();
    }
  return largest_eigen(cov).direction;
}

double degrees_between(const Vec2& a, const Vec2& b) {
  return std::acos(std::min(1.0, std::abs(a.dot(b)))) * 180.0 / M_PI;
}

int total_nodes(const Simulation& sim) { return sim.model().num_nodes(); }

/// Runs `frames` frames. Every counted cut must separate something: it splits the node it
/// starts from, so the node count grows by at least the frame's cuts (a cut that snapped
/// back onto its own crack once counted 200 times a frame and changed nothing).
FrameStats run(Simulation& sim, int frames, int* cuts = nullptr) {
  FrameStats last;
  int total = 0;
  for (int f = 0; f < frames; ++f) {
    const int nodes_before = total_nodes(sim);
    last = sim.advance_frame();
    total += last.new_cuts;
    EXPECT_GE(total_nodes(sim) - nodes_before, last.new_cuts) << "frame " << last.frame;
    // The fracture stage splits into the cut loop and what follows it once (the solver
    // rebuild, strain limiting, contact), which only a frame that cut has.
    EXPECT_NEAR(last.cut_loop_ms + last.after_cuts_ms, last.fracture_ms,
                1e-9 * (1.0 + last.fracture_ms));
    EXPECT_GT(last.cut_loop_ms, 0.0);
    // The loop's own steps lie inside it; every frame tests its nodes, and a frame that cut
    // changed the topology (and relaxed, where relaxation is on).
    EXPECT_LE(last.tests_ms + last.topology_ms + last.relax_ms, last.cut_loop_ms);
    EXPECT_GT(last.tests_ms, 0.0);
    if (last.new_cuts > 0) {
      EXPECT_GT(last.after_cuts_ms, 0.0) << "frame " << last.frame;
      EXPECT_GT(last.topology_ms, 0.0) << "frame " << last.frame;
      EXPECT_GT(last.relax_ms + (sim.scene().fracture.relaxation ? 0.0 : 1.0), 0.0)
          << "frame " << last.frame;
    }
    const nlohmann::ordered_json split = to_json(last).at("fracture_split_ms");
    EXPECT_DOUBLE_EQ(split.at("tests").get<double>(), last.tests_ms);
    EXPECT_DOUBLE_EQ(split.at("topology").get<double>(), last.topology_ms);
    EXPECT_DOUBLE_EQ(split.at("relax").get<double>(), last.relax_ms);
  }
  if (cuts) *cuts = total;
  return last;
}

class ModeI : public ::testing::TestWithParam<bool> {};

TEST_P(ModeI, CrackRunsFromTheNotchTipPerpendicularToTheLoad) {
  // Under the default "energy" the 3 cm notch waits for Griffith's load, σ_c =
  // √(E·G_c/πa)/1.12 with G_c = σ_s²·4 cm/E: 0.58 of the strength, 2.0 % strain, which the
  // grips reach at frame 12. The ramp ends at frame 15 with 2.5 %.
  PlateOptions o;
  o.pull_along_y = GetParam();
  o.frames = 15;
  Simulation sim(test::scene_from(plate_scene(o)));
  int cuts = 0;
  const FrameStats last = run(sim, o.frames, &cuts);
  int vertices = 0;
  const Vec2 dir = crack_direction(sim.mesh(), &vertices);
  ASSERT_GT(cuts, 5) << "the plate must tear";
  ASSERT_GT(vertices, 6);
  const Vec2 expected = o.pull_along_y ? Vec2::UnitX() : Vec2::UnitY();
  EXPECT_LT(degrees_between(dir, expected), 10.0) << "crack direction " << dir.transpose();
  EXPECT_LE(last.fragments[0], 3) << "one crack, not a shattered plate";
}

INSTANTIATE_TEST_SUITE_P(Fracture, ModeI, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "LoadAlongY" : "LoadAlongX"; });

TEST(Fracture, NotchedPlateSceneTearsInOneCrackWhoseEveryCutSeparates) {
  // The shipped Mode I scene: its crack passes vertices closer than the snap distance, where
  // a cut from the tip used to snap back onto the crack and count 200 times a frame without
  // splitting anything. run() checks that every counted cut splits a node. The 8 cm notch
  // waits for Griffith's load: it first grows at frame 28, 25 cuts by frame 31 (measured), and
  // the crack crosses the plate at frame 33.
  Simulation sim(load_scene(test::source_dir() / "scenes" / "notched_plate.json"));
  int cuts = 0;
  run(sim, 26, &cuts);
  EXPECT_EQ(cuts, 0) << "below Griffith's load the notch does not grow";
  const FrameStats last = run(sim, 5, &cuts);
  EXPECT_GT(cuts, 8) << "the plate must tear from its notch";
  EXPECT_LT(cuts, 100) << "one crack, one element per cut: far fewer than the cap";
  EXPECT_EQ(last.fragments[0], 1) << "the crack has not crossed the plate by frame 31";
  int vertices = 0;
  EXPECT_LT(degrees_between(crack_direction(sim.mesh(), &vertices), Vec2::UnitX()), 10.0);
}

class Fibres : public ::testing::TestWithParam<const char*> {};

TEST_P(Fibres, At30DegreesTurnTheCrackTowardThem) {
  // Under "energy" the fibres scale a tip's √(G/G_c) as they scale the stress the tests see
  // (G_c / |A·n|⁴ for a crack opening along n), with the loop after every substep: the notch
  // starts to grow at frame 8 and its crack crosses the plate by frame 13 at 25° (measured).
  PlateOptions o;
  o.material = R"({"anisotropy": {"fibre_angle_deg": 30, "scales": [0.25, 1.5]}})";
  const bool energy = std::string(GetParam()) == "energy";
  o.fracture = energy ? R"({"criterion": "energy", "cut_every": "substep"})"
                      : R"({"criterion": "traction"})";
  o.pull = 0.002;
  if (energy) o.frames = 15;
  Simulation sim(test::scene_from(plate_scene(o)));
  int cuts = 0;
  run(sim, o.frames, &cuts);
  int vertices = 0;
  const Vec2 dir = crack_direction(sim.mesh(), &vertices);
  ASSERT_GT(cuts, 5);
  const Vec2 fibre(std::cos(M_PI / 6), std::sin(M_PI / 6));
  EXPECT_LT(degrees_between(dir, fibre), 15.0) << "crack direction " << dir.transpose();
  EXPECT_GT(degrees_between(dir, Vec2::UnitX()), 10.0) << "the fibres must turn the crack";
}

INSTANTIATE_TEST_SUITE_P(Fracture, Fibres, ::testing::Values("traction", "energy"),
                         [](const auto& info) { return std::string(info.param); });

TEST(Fracture, ThresholdIsSharp) {
  // Measure the largest ratio after one frame with fracture off; the frame's substeps do not
  // depend on fracture, so the same frame with the toughness just above that load does not
  // crack, and just below it cracks first at that very node.
  PlateOptions o;
  o.fracture = R"({"enabled": false})";
  o.pull = 0.02;
  const double toughness = 15.0;
  Simulation probe(test::scene_from(plate_scene(o)));
  probe.advance_frame();
  const MaterialMesh& mesh = probe.mesh();
  const VertexFans fans(mesh, 1);
  const LayerFractureFields fields =
      layer_fracture_fields(mesh, probe.scene().layer_material(0), LayerTextures{});
  const std::vector<Mat2> sep =
      separation_tensors(mesh, probe.layers()[0], layer_stress(probe.model(), probe.state().x, 0),
                         {}, probe.model().materials[0].elastic.thickness);
  const std::vector<NodeFracture> nodes =
      evaluate_nodes(mesh, probe.layers()[0], fans, 0, sep, fields.toughness,
                     FractureOptions::Criterion::Traction);
  double top = 0.0, second = 0.0;
  Vec2 where = Vec2::Zero();
  for (int n = 0; n < probe.layers()[0].num_nodes(); ++n) {
    const double r = nodes[static_cast<std::size_t>(n)].ratio;
    if (r > top) {
      second = top;
      top = r;
      where = mesh.X.row(probe.layers()[0].node_vertex[static_cast<std::size_t>(n)]);
    } else {
      second = std::max(second, r);
    }
  }
  ASSERT_GT(top, 0.05) << "the probe load must be a sizeable part of the toughness";
  ASSERT_LT(second, top * 0.99) << "the strongest node must stand out for this test";
  for (double factor : {1.005, 0.995}) {
    PlateOptions t = o;
    t.fracture = R"({"criterion": "traction", "cut_every": "frame"})";
    t.material = R"({"toughness": )" + std::to_string(toughness * top * factor) + "}";
    Simulation sim(test::scene_from(plate_scene(t)));
    const FrameStats st = sim.advance_frame();
    if (factor > 1.0) {
      EXPECT_EQ(st.new_cuts, 0) << "toughness just above the largest load";
    } else {
      ASSERT_GE(st.new_cuts, 1) << "toughness just below the largest load";
      EXPECT_EQ(st.cut_log[0].point, where);
      EXPECT_NEAR(st.cut_log[0].ratio, 1.0 / factor, 1e-3);
    }
  }
}

TEST(Fracture, RelaxationKeepsTheSheetInFewPiecesWithoutItItShatters) {
  // 6 % strain in 0.3 s, far past the 3.4 % at which the far field cracks: relaxed around
  // each cut, the crack from the notch runs ahead and unloads the plate; cut without
  // relaxation, every node over threshold breaks and the plate falls apart.
  PlateOptions o;
  o.pull = 0.006;
  o.ramp = 0.3;
  o.frames = 10;
  o.fracture = R"({"criterion": "traction", "cut_every": "frame", "relaxation": true,
                   "relaxation_radius": 0.012})";
  Simulation relaxed(test::scene_from(plate_scene(o)));
  const FrameStats a = run(relaxed, o.frames);
  o.fracture = R"({"criterion": "traction", "cut_every": "frame", "relaxation": false})";
  Simulation shattered(test::scene_from(plate_scene(o)));
  const FrameStats b = run(shattered, o.frames);
  EXPECT_LE(a.fragments[0], 4) << "relaxed";
  EXPECT_GE(b.fragments[0], 10) << "without relaxation";
  EXPECT_GT(b.fragments[0], 3 * a.fragments[0]);
  // Under the defaults the loop runs after every substep: each run finds few nodes over
  // threshold, and the dynamics carry the stress away between runs (measured: 58 cuts with
  // relaxation, 95 without, the plate whole after both).
  for (const char* relaxation : {"true", "false"}) {
    o.fracture = std::string(R"({"relaxation": )") + relaxation + "}";
    Simulation sim(test::scene_from(plate_scene(o)));
    int cuts = 0;
    const FrameStats d = run(sim, o.frames, &cuts);
    std::printf("defaults, relaxation %s: %d cuts, %d pieces\n", relaxation, cuts, d.fragments[0]);
    EXPECT_GT(cuts, 5) << relaxation;
    EXPECT_LE(d.fragments[0], 4) << relaxation;
  }
}

// solver.coarse_space: "auto" keeps the translations-only multigrid while the plate is whole
// and switches to rotations with smoothing once it is in pieces. The shattered plate of the
// test above runs alike under "auto" and "translations" until it first comes apart; from the
// next frame on, "auto" needs far fewer PCG iterations per frame. "rotations" differs from the
// first frame.
TEST(Fracture, ASheetInPiecesSolvesWithRotationsInTheCoarseLevels) {
  PlateOptions o;
  o.pull = 0.006;
  o.ramp = 0.3;
  o.frames = 6;
  o.fracture = R"({"criterion": "traction", "cut_every": "frame", "relaxation": false})";
  using C = SolverOptions::CoarseSpace;
  std::vector<FrameStats> runs[3];
  for (const C c : {C::Auto, C::Translations, C::Rotations}) {
    Scene scene = test::scene_from(plate_scene(o));
    scene.solver.coarse_space = c;
    Simulation sim(scene);
    const int frames = c == C::Rotations ? 1 : o.frames;
    for (int f = 0; f < frames; ++f) runs[static_cast<int>(c)].push_back(sim.advance_frame());
  }
  const auto& automatic = runs[static_cast<int>(C::Auto)];
  const auto& translations = runs[static_cast<int>(C::Translations)];
  const auto& rotations = runs[static_cast<int>(C::Rotations)];
  int split = -1;  // the first frame that ends in pieces
  for (int f = 0; f < o.frames && split < 0; ++f)
    if (translations[static_cast<std::size_t>(f)].fragments[0] > 1) split = f;
  ASSERT_GE(split, 1);
  ASSERT_LE(split, o.frames - 3);  // measured: frame 3, into 19 pieces
  for (int f = 0; f <= split; ++f)
    EXPECT_EQ(automatic[static_cast<std::size_t>(f)].pcg_iterations,
              translations[static_cast<std::size_t>(f)].pcg_iterations)
        << "frame " << f;
  EXPECT_NE(rotations[0].pcg_iterations, translations[0].pcg_iterations);
  int with = 0, without = 0;
  for (int f = split + 1; f < o.frames; ++f) {
    with += automatic[static_cast<std::size_t>(f)].pcg_iterations;
    without += translations[static_cast<std::size_t>(f)].pcg_iterations;
  }
  std::printf(
      "split at frame %d into %d pieces; PCG iterations after it: %d auto, %d "
      "translations\n",
      split, translations[static_cast<std::size_t>(split)].fragments[0], with, without);
  EXPECT_GE(automatic.back().fragments[0], 10);
  EXPECT_LT(2 * with, without);  // measured over frames 4 and 5: 1 208 against 4 164
}

TEST(Fracture, TearingIsTheSameWithOneAndTwoThreadsAndAfterACheckpoint) {
  // 4 % strain over 0.5 s: the notch reaches Griffith's load (2.0 %) near frame 8, so the
  // checkpoint after frame 7 comes as its crack starts.
  PlateOptions o;
  o.frames = 12;
  o.pull = 0.004;
  const Scene scene = test::scene_from(plate_scene(o));
  Points3 x1, x2;
  MaterialMesh m1;
  int cuts = 0;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    Simulation sim(scene);
    run(sim, o.frames, &cuts);
    x1 = sim.state().x;
    m1 = sim.mesh();
  }
  ASSERT_GT(cuts, 3);
  CheckpointData ckpt;
  {
    tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
    Simulation sim(scene);
    run(sim, 7);
    ckpt = sim.checkpoint("h");
    run(sim, o.frames - 7);
    x2 = sim.state().x;
    EXPECT_EQ(sim.mesh().X, m1.X);
    EXPECT_EQ(sim.mesh().F, m1.F);
  }
  ASSERT_EQ(x1.rows(), x2.rows());
  EXPECT_TRUE(x1 == x2) << "1 and 2 threads differ";
  Simulation resumed(scene, ckpt);
  run(resumed, o.frames - 7);
  ASSERT_EQ(resumed.state().x.rows(), x1.rows());
  EXPECT_TRUE(resumed.state().x == x1) << "the resumed run differs";
  EXPECT_EQ(resumed.mesh().F, m1.F);
}

}  // namespace
}  // namespace lamina
