// RE_MESH as a step over the sheet, without a Simulation: it refines where the sizing field of
// a crack tip asks, leaves a sheet with nothing to change alone, coarsens what the field no
// longer asks for but never a handle's vertices, and logs changes a replay repeats exactly.
#include "lamina/remesh/remesh_step.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>

#include "lamina/remesh/sizing.hpp"
#include "lamina/scene/scene_io.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

/// A 0.2 m square plate, no gravity, meshed at 2 cm and refined to 5 mm near cracks; `sheet`
/// adds to the sheet object, `coarsen` is mesh.coarsen, `handles` are the scene's handles.
Scene plate(const std::string& sheet, bool coarsen, const std::string& handles = "[]") {
  return parse_scene(R"({"version": 1, "seed": 3, "gravity": [0, 0, 0],
    "materials": {"paper": {}},
    "sheet": {"size": [0.2, 0.2], )" +
                         sheet + R"( "layers": [{"material": "paper"}]},
    "mesh": {"max_edge": 0.02, "min_edge": 0.005, "remesh": true, "coarsen": )" +
                         std::string(coarsen ? "true" : "false") + R"(},
    "handles": )" + handles +
                         "}",
                     "remesh_step_test.json", test::source_dir() / "tests" / "scenes");
}

SheetData make_sheet(const Scene& scene, const std::vector<TopologyOp>& ops) {
  return SheetData(scene, std::vector<LayerTextures>(scene.sheet.layers.size()), ops);
}

/// The same sheet built again from `sheet`'s change log.
void expect_replay_equal(const Scene& scene, const SheetData& sheet) {
  const SheetData replayed = make_sheet(scene, sheet.log);
  EXPECT_EQ(replayed.mesh.X, sheet.mesh.X);
  EXPECT_EQ(replayed.mesh.F, sheet.mesh.F);
  EXPECT_EQ(replayed.mesh.vertex_id, sheet.mesh.vertex_id);
}

TEST(RemeshStep, RefinesTheNotchTipToMinEdgeAndCarriesTheSheetOver) {
  const Scene scene = plate(R"("notches": [[[0.0, 0.1], [0.06, 0.1]]],)", false);
  // The first mesh without the notch ends' seeds: uniform at max_edge, so that RE_MESH has
  // the refinement to do.
  TopologyOp first = first_mesh_op(scene);
  first.sizing.seeds.clear();
  SheetData sheet = make_sheet(scene, {first});
  const int before = sheet.mesh.num_vertices();
  const Points3 x_before = sheet.state.x;
  const std::vector<std::int64_t> ids_before = sheet.mesh.vertex_id;

  const RemeshPlan plan = plan_remesh(sheet, scene);
  ASSERT_TRUE(plan.refine.has_value());
  EXPECT_EQ(plan.refine->kind, TopologyOp::Kind::Remesh);
  EXPECT_EQ(plan.refine->sizing.h_min, 0.005);
  EXPECT_EQ(plan.refine->sizing.h_max, 0.02);
  // The notch's inner end is a crack tip and seeds the field; its outer end lies on the
  // boundary and does not.
  const auto& seeds = plan.refine->sizing.seeds;
  EXPECT_NE(std::find(seeds.begin(), seeds.end(), Vec2(0.06, 0.1)), seeds.end());
  EXPECT_EQ(std::find(seeds.begin(), seeds.end(), Vec2(0.0, 0.1)), seeds.end());
  EXPECT_GT(oversized_faces(sheet.mesh, plan.refine->sizing, 0.0), 0);

  const RemeshReport report = remesh(sheet, scene);
  EXPECT_TRUE(report.changed);
  EXPECT_EQ(report.coarsened, 0);
  EXPECT_EQ(report.refined, sheet.mesh.num_vertices() - before);
  EXPECT_GT(report.refined, 20);
  EXPECT_EQ(oversized_faces(sheet.mesh, plan.refine->sizing, 0.0), 0);
  ASSERT_EQ(sheet.log.size(), 2u);
  EXPECT_EQ(sheet.log[1].kind, TopologyOp::Kind::Remesh);
  // Every old vertex kept its id and, at rest, its node where it was, bit for bit.
  for (std::size_t v = 0; v < ids_before.size(); ++v)
    EXPECT_TRUE(std::binary_search(sheet.mesh.vertex_id.begin(), sheet.mesh.vertex_id.end(),
                                   ids_before[v]));
  EXPECT_EQ(sheet.state.x.rows(), sheet.model.num_nodes());
  for (int n = 0; n < sheet.model.num_nodes(); ++n) {
    const Vec2 X = sheet.mesh.X.row(sheet.model.node_vertex[static_cast<std::size_t>(n)]);
    EXPECT_NEAR(sheet.state.x(n, 0), X.x(), 1e-15);
    EXPECT_NEAR(sheet.state.x(n, 1), X.y(), 1e-15);
  }
  EXPECT_GT(sheet.state.x.rows(), x_before.rows());
  expect_replay_equal(scene, sheet);

  // A second step has little left to do: the segment ahead of the tip is seeded along its
  // crack path, which the finer wedge shortens, and only that part moves.
  const RemeshReport again = remesh(sheet, scene);
  EXPECT_LT(again.refined, report.refined / 5);
}

TEST(RemeshStep, LeavesAWholeSheetAtRestAlone) {
  const Scene scene = plate("", false);
  SheetData sheet = make_sheet(scene, {first_mesh_op(scene)});
  const MaterialMesh mesh = sheet.mesh;
  const RemeshPlan plan = plan_remesh(sheet, scene);
  EXPECT_FALSE(plan.refine.has_value());
  EXPECT_FALSE(plan.coarsen.has_value());
  const RemeshReport report = remesh(sheet, scene);
  EXPECT_FALSE(report.changed);
  EXPECT_EQ(sheet.log.size(), 1u);
  EXPECT_EQ(sheet.mesh.F, mesh.F);
}

TEST(RemeshStep, CoarsensWhatTheFieldNoLongerAsksForButKeepsTheHandlesVertices) {
  const Scene scene = plate("", true, R"([{"region": {"box": [[-0.01, -0.01], [0.21, 0.03]]}}])");
  // The first mesh at min_edge everywhere: finer than a sheet with no crack needs.
  TopologyOp fine = first_mesh_op(scene);
  fine.max_edge = 0.005;
  fine.sizing.h_max = 0.005;
  SheetData sheet = make_sheet(scene, {fine});
  const int before = sheet.mesh.num_vertices();
  std::set<std::int64_t> held;
  for (int n = 0; n < sheet.model.num_nodes(); ++n)
    if (sheet.held.pinned[static_cast<std::size_t>(n)])
      held.insert(sheet.mesh.vertex_id[static_cast<std::size_t>(
          sheet.model.node_vertex[static_cast<std::size_t>(n)])]);
  ASSERT_GT(held.size(), 100u);

  const RemeshPlan plan = plan_remesh(sheet, scene);
  ASSERT_TRUE(plan.coarsen.has_value());
  EXPECT_FALSE(plan.refine.has_value());
  for (std::int64_t id : plan.coarsen->candidates) EXPECT_EQ(held.count(id), 0u) << id;

  const RemeshReport report = remesh(sheet, scene);
  EXPECT_TRUE(report.changed);
  EXPECT_GT(report.coarsened, 50);
  EXPECT_EQ(sheet.mesh.num_vertices(), before - report.coarsened + report.refined);
  for (std::int64_t id : held)
    EXPECT_TRUE(std::binary_search(sheet.mesh.vertex_id.begin(), sheet.mesh.vertex_id.end(), id))
        << "held vertex " << id << " removed";
  // The handle still holds its nodes after the sheet was built again.
  int pinned = 0;
  for (char p : sheet.held.pinned) pinned += p;
  EXPECT_EQ(static_cast<std::size_t>(pinned), held.size());
  ASSERT_EQ(sheet.log.size(), 2u);
  EXPECT_EQ(sheet.log[1].kind, TopologyOp::Kind::Coarsen);
  expect_replay_equal(scene, sheet);
}

}  // namespace
}  // namespace lamina
