// The cut loop on a small sheet, without a Simulation: the strongest node cracks first, a
// refused node stays refused for the loop, relaxation frees exactly the chosen nodes, and a
// cut that separates nothing is not counted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "lamina/fracture/cut_loop.hpp"
#include "lamina/fracture/node_tests.hpp"
#include "lamina/fracture/sheet.hpp"
#include "lamina/fracture/stress_relaxation.hpp"
#include "lamina/mesh/mesh_edges.hpp"
#include "lamina/physics/integrator.hpp"
#include "lamina/scene/scene_io.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

/// A 0.2 m square plate with a 6 cm notch from its left edge at mid-height, no gravity, on a
/// uniform 1 cm mesh; `fracture` is the scene's fracture object, `handles` its handles. These
/// tests check the loop's mechanics (order, refusals, relaxation, speed), whose ratios the
/// comments work out under "traction": a `fracture` that names no criterion gets it.
Scene plate(const std::string& fracture, const std::string& material = "{}",
            const std::string& handles = "[]") {
  Scene scene = parse_scene(R"({"version": 1, "seed": 3, "gravity": [0, 0, 0],
    "materials": {"paper": )" + material +
                                R"(},
    "sheet": {"size": [0.2, 0.2], "notches": [[[0.0, 0.1], [0.06, 0.1]]],
              "layers": [{"material": "paper"}]},
    "mesh": {"max_edge": 0.01, "min_edge": 0.01},
    "handles": )" + handles +
                                R"(,
    "fracture": )" + fracture + "}",
                            "cut_loop_test.json", test::source_dir() / "tests" / "scenes");
  if (fracture.find("\"criterion\"") == std::string::npos)
    scene.fracture.criterion = FractureOptions::Criterion::Traction;
  return scene;
}

/// The first mesh's op: the scene's domain refined uniformly to max_edge.
TopologyOp first_mesh(const Scene& scene) {
  TopologyOp op;
  op.kind = TopologyOp::Kind::Refine;
  op.max_edge = scene.mesh.max_edge;
  const double sin_min = std::sin(scene.mesh.min_angle_deg * M_PI / 180.0);
  op.shape_bound_b = sin_min * sin_min;
  op.sizing.h_max = op.sizing.h_min = scene.mesh.max_edge;
  op.sizing.gradation = scene.mesh.gradation;
  return op;
}

/// Paper weak enough that 0.95 % strain across the notch pulls the plate's nodes just past
/// their threshold (ratios about 1.08) and the notch tip's twice as far.
constexpr const char* kWeakPaper = R"({"toughness": 4})";

SheetData make_sheet(const Scene& scene) {
  return SheetData(scene, std::vector<LayerTextures>(scene.sheet.layers.size()),
                   {first_mesh(scene)});
}

/// Stretches the sheet at rest by `strain` across the notch (along y) and by a tenth of it
/// along x, so that the notch tip is the strongest node and the others differ.
void stretch(SheetData& sheet, double strain) {
  for (int n = 0; n < sheet.model.num_nodes(); ++n) {
    sheet.state.x(n, 0) *= 1.0 + 0.1 * strain;
    sheet.state.x(n, 1) *= 1.0 + strain;
  }
}

/// Every node's full fracture test of layer 0.
std::vector<NodeFracture> tests_of(const SheetData& sheet, const Scene& scene) {
  return fracture_tests(sheet, 0, scene.fracture.criterion);
}

int nodes_over(const std::vector<NodeFracture>& tests) {
  return static_cast<int>(
      std::count_if(tests.begin(), tests.end(), [](const NodeFracture& t) { return t.ratio > 1; }));
}

TEST(CutLoop, CutsTheStrongestNodeFirst) {
  const Scene scene = plate(R"({"max_cuts_per_frame": 1, "relaxation": false})", kWeakPaper);
  SheetData sheet = make_sheet(scene);
  stretch(sheet, 0.0095);
  const std::vector<NodeFracture> tests = tests_of(sheet, scene);
  ASSERT_GT(nodes_over(tests), 3);
  const auto best = std::max_element(
      tests.begin(), tests.end(),
      [](const NodeFracture& a, const NodeFracture& b) { return a.ratio < b.ratio; });
  const int nodes_before = sheet.layers[0].num_nodes();

  const CutLoopReport report = run_cut_loop(sheet, scene);

  ASSERT_EQ(report.cuts.size(), 1u);
  EXPECT_TRUE(report.refused.empty());
  EXPECT_TRUE(report.changed);
  // Exactly the node with the largest ratio of the full tests, and its own numbers.
  EXPECT_EQ(report.cuts[0].ratio, best->ratio);
  EXPECT_EQ(report.cuts[0].point, best->path.origin);
  EXPECT_EQ(report.cuts[0].direction, best->path.direction);
  // The notch tip: the crack continues the notch along x.
  EXPECT_NEAR(report.cuts[0].point.x(), 0.06, 1e-12);
  EXPECT_NEAR(report.cuts[0].point.y(), 0.1, 1e-12);
  EXPECT_GT(std::abs(report.cuts[0].direction.x()), 0.99);
  EXPECT_GT(sheet.layers[0].num_nodes(), nodes_before);
  EXPECT_EQ(sheet.log.size(), 1u + 1u);  // the first mesh, then the cut's one ray
}

/// The material point of the vertex with stable id `id`.
Vec2 vertex_point(const MaterialMesh& mesh, std::int64_t id) {
  const auto it = std::lower_bound(mesh.vertex_id.begin(), mesh.vertex_id.end(), id);
  EXPECT_TRUE(it != mesh.vertex_id.end() && *it == id);
  return mesh.X.row(it - mesh.vertex_id.begin());
}

TEST(CutLoop, RefusedNodesStayRefusedAndCutsThatSeparateNothingAreNotCounted) {
  // Cracks must reach 8.5 mm into their wedges on a 1 cm mesh: the notch tip, the strongest
  // node, and many others are refused; a node cut three times over snaps its fourth cut onto
  // the cracks already there.
  const Scene scene =
      plate(R"({"max_cuts_per_frame": 6, "relaxation": false, "min_vertex_distance": 0.0085})",
            kWeakPaper);
  SheetData sheet = make_sheet(scene);
  stretch(sheet, 0.0095);
  double tip_ratio = 0.0;
  for (const NodeFracture& t : tests_of(sheet, scene))
    if (t.path.origin == Vec2(0.06, 0.1)) tip_ratio = t.ratio;
  ASSERT_GT(tip_ratio, 2.0);
  const int nodes_before = sheet.layers[0].num_nodes();

  const CutLoopReport report = run_cut_loop(sheet, scene);

  ASSERT_EQ(report.cuts.size(), 6u);
  ASSERT_GT(report.refused.size(), 10u);
  // The notch tip (vertex 5: the outline's four corners, a hole-free domain, then the notch's
  // two ends) is refused first, before any cut, and nothing cut after it is stronger.
  EXPECT_EQ(report.refused[0].vertex_id, 5);
  EXPECT_EQ(report.refused[0].after_cuts, 0);
  EXPECT_EQ(report.refused[0].reason, RefusedNode::Reason::NearConstraint);
  EXPECT_EQ(vertex_point(sheet.mesh, 5), Vec2(0.06, 0.1));
  for (const CutRecord& c : report.cuts) EXPECT_LT(c.ratio, tip_ratio);
  // Each refused node is refused once and never cut after it was refused.
  std::set<std::int64_t> seen;
  int separates_nothing = 0;
  for (const RefusedNode& r : report.refused) {
    EXPECT_TRUE(seen.insert(r.vertex_id).second) << "vertex " << r.vertex_id << " refused twice";
    const Vec2 p = vertex_point(sheet.mesh, r.vertex_id);
    for (std::size_t k = static_cast<std::size_t>(r.after_cuts); k < report.cuts.size(); ++k)
      EXPECT_NE(report.cuts[k].point, p) << "vertex " << r.vertex_id << " cut after refusal";
    if (r.reason == RefusedNode::Reason::SeparatesNothing) ++separates_nothing;
  }
  // The cut that split nothing changed the mesh but added no node and took no place among the
  // six: the counted cuts account for every node the layer gained.
  EXPECT_GE(separates_nothing, 1);
  EXPECT_TRUE(report.changed);
  int added = 0;
  for (const CutRecord& c : report.cuts) {
    EXPECT_GE(c.nodes_added, 1);
    added += c.nodes_added;
  }
  EXPECT_EQ(sheet.layers[0].num_nodes() - nodes_before, added);
}

TEST(CutLoop, RefusingEveryNodeLeavesTheSheetAsItWas) {
  const Scene scene = plate(R"({"relaxation": false, "min_vertex_distance": 0.05})", kWeakPaper);
  SheetData sheet = make_sheet(scene);
  stretch(sheet, 0.0095);
  const int over = nodes_over(tests_of(sheet, scene));
  ASSERT_GT(over, 100);
  const Points3 x = sheet.state.x;

  const CutLoopReport report = run_cut_loop(sheet, scene);

  EXPECT_TRUE(report.cuts.empty());
  EXPECT_EQ(static_cast<int>(report.refused.size()), over);
  EXPECT_FALSE(report.changed);
  EXPECT_EQ(sheet.log.size(), 1u);
  EXPECT_EQ(sheet.state.x, x);
}

/// The vertex ids of every cut edge (not the notch) of layer 0: the crack's vertices.
std::vector<std::int64_t> crack_vertex_ids(const MaterialMesh& mesh) {
  std::set<std::int64_t> ids;
  for (const ConstrainedEdge& e : mesh.edges)
    if (e.kind == EdgeKind::Cut && (e.layer_mask & 1u)) {
      ids.insert(mesh.vertex_id[static_cast<std::size_t>(e.va)]);
      ids.insert(mesh.vertex_id[static_cast<std::size_t>(e.vb)]);
    }
  return {ids.begin(), ids.end()};
}

TEST(CutLoop, RelaxationFreesExactlyTheNodesNearTheNewCrack) {
  for (const double radius : {0.0, 0.025}) {
    const std::string held = R"({"max_cuts_per_frame": 1, "relaxation": %s,
                                "relaxation_radius": )" +
                             std::to_string(radius) + "}";
    auto with = [&](const char* relaxation) {
      std::string f = held;
      f.replace(f.find("%s"), 2, relaxation);
      // A grip holds nodes within the radius of the crack: relaxation leaves them.
      return plate(f, kWeakPaper, R"([{"region": {"box": [[0.065, 0.08], [0.075, 0.09]]}}])");
    };
    const Scene relaxed_scene = with("true"), plain_scene = with("false");
    SheetData relaxed = make_sheet(relaxed_scene), plain = make_sheet(plain_scene);
    stretch(relaxed, 0.0095);
    stretch(plain, 0.0095);
    const CutLoopReport r = run_cut_loop(relaxed, relaxed_scene);
    const CutLoopReport p = run_cut_loop(plain, plain_scene);
    ASSERT_EQ(r.cuts.size(), 1u);
    ASSERT_EQ(p.cuts.size(), 1u);
    ASSERT_EQ(relaxed.mesh.F, plain.mesh.F);
    EXPECT_GT(r.relax_iterations, 0);
    EXPECT_EQ(p.relax_iterations, 0);

    // The nodes relaxation frees, found afresh: unpinned, in layer 0, on the crack or within
    // the radius of one of its vertices.
    const std::vector<std::int64_t> ids = crack_vertex_ids(plain.mesh);
    ASSERT_GE(ids.size(), 2u);
    std::vector<Vec2> crack;
    for (std::int64_t id : ids) crack.push_back(vertex_point(plain.mesh, id));
    const std::vector<char> free =
        relaxation_nodes(plain.mesh, plain.model, plain.held.pinned, 0, ids, radius);
    int freed = 0, moved = 0, held_near = 0;
    for (int n = 0; n < plain.model.num_nodes(); ++n) {
      const Vec2 X = plain.mesh.X.row(plain.model.node_vertex[static_cast<std::size_t>(n)]);
      double d = 1e9;
      for (const Vec2& c : crack) d = std::min(d, (X - c).norm());
      const bool held = plain.held.pinned[static_cast<std::size_t>(n)] != 0;
      const bool expected = !held && (radius > 0.0 ? d <= radius : d == 0.0);
      EXPECT_EQ(free[static_cast<std::size_t>(n)] != 0, expected) << "node " << n;
      const bool did_move = relaxed.state.x.row(n) != plain.state.x.row(n);
      EXPECT_EQ(did_move, expected) << "node " << n;
      freed += expected ? 1 : 0;
      held_near += held && d <= radius ? 1 : 0;
      moved += did_move ? 1 : 0;
    }
    EXPECT_EQ(moved, freed);
    if (radius > 0.0) {
      EXPECT_GE(held_near, 2);  // the grip did keep nodes out
    }
    EXPECT_GE(freed, radius > 0.0 ? 20 : 1);
  }
}

/// Elastic energy (membrane, bending, springs) of the sheet, J.
double elastic_energy(const SheetData& sheet) {
  return Integrator(sheet.model, AmgOptions{}).elastic_energy(sheet.model, sheet.state.x);
}

/// Kinetic plus elastic energy of the sheet, J.
double sheet_energy(const SheetData& sheet) {
  double kinetic = 0.0;
  for (int n = 0; n < sheet.model.num_nodes(); ++n)
    kinetic +=
        0.5 * sheet.model.mass[static_cast<std::size_t>(n)] * sheet.state.v.row(n).squaredNorm();
  return kinetic + elastic_energy(sheet);
}

TEST(CutLoop, NoCutAddsEnergyInAViolentTear) {
  // Three times the strain that starts the tear, with the sheet moving: every node is over
  // its threshold. Each call of the loop makes one cut and relaxes it.
  const Scene scene = plate(R"({"max_cuts_per_frame": 1, "relaxation_radius": 0.02})", kWeakPaper);
  SheetData sheet = make_sheet(scene);
  stretch(sheet, 0.03);
  for (int n = 0; n < sheet.model.num_nodes(); ++n)
    sheet.state.v.row(n) = Vec3(0.0, 0.5 * sheet.state.x(n, 1), 0.02);
  ASSERT_GT(nodes_over(tests_of(sheet, scene)), 500);
  int cuts = 0;
  double released = 0.0;
  for (int k = 0; k < 40; ++k) {
    const double before = sheet_energy(sheet), elastic_before = elastic_energy(sheet);
    const CutLoopReport report = run_cut_loop(sheet, scene);
    const double after = sheet_energy(sheet), elastic_after = elastic_energy(sheet);
    cuts += static_cast<int>(report.cuts.size());
    EXPECT_LE(after, before * (1.0 + 1e-12)) << "cut " << k << " added " << after - before << " J";
    // The elastic energy the sheet lost is, to 10 %, what the cut's relaxation
    // reports having released: inserting the crack re-triangulates a few faces around it, and
    // the new faces interpolate the old ones' deformation only approximately (up to 5.4 % of the
    // release here, either way).
    ASSERT_EQ(report.cuts.size(), 1u);
    EXPECT_NEAR(report.cuts[0].released_energy, elastic_before - elastic_after,
                0.1 * (elastic_before - elastic_after))
        << k;
    EXPECT_GT(report.cuts[0].dissipated_energy, 0.0);
    released += before - after;
  }
  EXPECT_EQ(cuts, 40);
  EXPECT_GT(released, 0.0);
}

TEST(CutLoop, UnderEitherCriterionTheSheetsEnergyNeverRisesFromCutToCut) {
  // The same violent tear, sixty cuts in one run of the loop: the report's energy, the
  // sheet's kinetic plus elastic energy before the run and after each cut and its
  // relaxation, never rises, and it agrees with the energy measured here.
  for (const char* criterion : {"traction", "energy"}) {
    SCOPED_TRACE(criterion);
    const Scene scene = plate(std::string(R"({"criterion": ")") + criterion +
                                  R"(", "max_cuts_per_frame": 60, "relaxation_radius": 0.02})",
                              kWeakPaper);
    SheetData sheet = make_sheet(scene);
    stretch(sheet, 0.03);
    for (int n = 0; n < sheet.model.num_nodes(); ++n)
      sheet.state.v.row(n) = Vec3(0.0, 0.5 * sheet.state.x(n, 1), 0.02);
    const double before = sheet_energy(sheet);
    const CutLoopReport report = run_cut_loop(sheet, scene);
    ASSERT_GE(report.cuts.size(), 20u);
    ASSERT_EQ(report.energy.size(), report.cuts.size() + 1);
    EXPECT_NEAR(report.energy.front(), before, 1e-9 * before);
    EXPECT_NEAR(report.energy.back(), sheet_energy(sheet), 1e-9 * before);
    for (std::size_t k = 1; k < report.energy.size(); ++k)
      EXPECT_LE(report.energy[k], report.energy[k - 1] * (1.0 + 1e-12))
          << "cut " << k << " added " << report.energy[k] - report.energy[k - 1] << " J";
    EXPECT_LT(report.energy.back(), 0.9 * before);
  }
}

/// The largest material distance from `from` of the cuts' points.
double farthest_cut(const CutLoopReport& report, const Vec2& from) {
  double d = 0.0;
  for (const CutRecord& cut : report.cuts) d = std::max(d, (cut.point - from).norm());
  return d;
}

/// The plate of weak_plate_at stretched 0.8 % across its notch: only the notch's end is over
/// its threshold, and without relaxation each new tip is too.
SheetData weak_stretched_plate(const Scene& scene) {
  SheetData sheet = make_sheet(scene);
  stretch(sheet, 0.008);
  return sheet;
}
/// The weak plate without relaxation, its cracks at most `speed` m/s.
Scene weak_plate_at(double speed) {
  return plate(R"({"relaxation": false, "max_crack_speed": )" + std::to_string(speed) + "}",
               kWeakPaper);
}
const Vec2 kNotchEnd(0.06, 0.1);

TEST(CutLoop, ACrackRunsNoFurtherInOneRunThanItsSpeedAllows) {
  // Only the notch tip is over its threshold, and without relaxation each new tip is too:
  // unchecked the crack runs from the notch across the plate in one run. At 2.5 m/s over a
  // run standing for 10 ms it may grow 2.5 cm; the nodes beyond wait for the next run.
  const Scene scene = weak_plate_at(2.5);
  const Vec2 notch_tip = kNotchEnd;
  SheetData free_run = weak_stretched_plate(scene);
  const CutLoopReport unchecked = run_cut_loop(free_run, scene, CutBudget{200, 0.0});
  ASSERT_GT(farthest_cut(unchecked, notch_tip), 0.05);

  SheetData sheet = weak_stretched_plate(scene);
  const CutLoopReport report = run_cut_loop(sheet, scene, CutBudget{200, 0.01, 0.01});
  ASSERT_GE(report.cuts.size(), 1u);
  // The cut points are crack origins; the crack's far end is at most 2.5 cm from the notch.
  EXPECT_LT(farthest_cut(report, notch_tip), 0.025);
  EXPECT_LT(report.cuts.size(), unchecked.cuts.size());
  const bool waited = std::any_of(report.refused.begin(), report.refused.end(), [](const auto& r) {
    return r.reason == RefusedNode::Reason::OutrunsWaves;
  });
  EXPECT_TRUE(waited);
  // The next run, 10 ms on, carries on from where the crack stopped.
  const CutLoopReport next = run_cut_loop(sheet, scene, CutBudget{200, 0.01, 0.02});
  EXPECT_GE(next.cuts.size(), 1u);
}

TEST(CutLoop, AStepLongerThanARunAllowsIsTakenOnceItsCrackHasWaitedForIt) {
  // At 0.2 m/s a run of 10 ms allows 2 mm, and every step of the crack is a wedge of the
  // 1 cm mesh. The notch's end steps at once (no crack has reached it yet); each new tip then
  // waits at its vertex for the time its own step takes at 0.2 m/s, 50 ms a centimetre.
  const Scene scene = weak_plate_at(0.2);
  const Vec2 notch_tip = kNotchEnd;
  SheetData sheet = weak_stretched_plate(scene);
  int cuts = 0, runs_with_cuts = 0;
  for (int k = 1; k <= 30; ++k) {
    const double t = 0.01 * k;
    const CutLoopReport report = run_cut_loop(sheet, scene, CutBudget{200, 0.01, t});
    cuts += static_cast<int>(report.cuts.size());
    if (!report.cuts.empty()) ++runs_with_cuts;
    // A cut starts where the crack already is: its origin is at most the first step's reach
    // (one wedge, under 2 cm) plus what 0.2 m/s covers since the first run from the notch.
    for (const CutRecord& cut : report.cuts)
      EXPECT_LE((cut.point - notch_tip).norm(), 0.02 + 0.2 * (t - 0.01) + 1e-12) << "t = " << t;
    for (const CrackArrival& a : sheet.crack_arrivals) EXPECT_LE(a.time, t + 1e-12);
  }
  // It grew (a step of a wedge never fits in one run, so it grew by waiting), a step or two a
  // run at most and never all at once: 30 runs of 2 mm are 6 cm, six wedges.
  EXPECT_GE(cuts, 3);
  EXPECT_GE(runs_with_cuts, 3);
  EXPECT_LE(cuts, 12);
}

TEST(CutLoop, TheDefaultCrackSpeedIsTheRayleighWaveSpeed) {
  // Table 1 paper: E 1.75 MPa, ν 0.18, ρ 800 kg/m³: c_s = √(E / 2(1+ν)ρ) = 30.45 m/s and
  // c_R = c_s·(0.862 + 1.14·0.18)/1.18 = 27.5 m/s, 9.2 cm in a 1/300 s substep.
  const Scene scene = plate("{}");
  EXPECT_NEAR(max_crack_speed(scene, 0), 27.53, 0.01);
  const CutBudget budget = cut_budget(scene, 30, 0.5);
  EXPECT_EQ(budget.max_cuts, 170);
  EXPECT_DOUBLE_EQ(budget.interval, scene.time.dt());  // fracture.cut_every "substep"
  EXPECT_DOUBLE_EQ(budget.time, 0.5);
  const Scene every_frame = plate(R"({"cut_every": "frame"})");
  EXPECT_DOUBLE_EQ(cut_budget(every_frame, 0, 0.0).interval, 1.0 / every_frame.time.fps);
}

}  // namespace
}  // namespace lamina
