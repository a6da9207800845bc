#include "lamina/mesh/invariants.hpp"

#include <gtest/gtest.h>

#include "lamina/mesh/layer_topology.hpp"
#include "mesh/grid_mesh.hpp"

namespace lamina {
namespace {

/// True when some reported problem contains `text`.
bool mentions(const InvariantReport& r, const std::string& text) {
  for (const std::string& p : r.problems)
    if (p.find(text) != std::string::npos) return true;
  return false;
}

TEST(Invariants, ValidGridPasses) {
  MaterialMesh m = test::grid_mesh(5);
  test::add_slit(m, 5, 2, 3, 0b01, EdgeKind::PreCut);
  const InvariantReport r = check_material_mesh(m, 2, 1.0);
  EXPECT_TRUE(r.ok()) << r.summary();
  EXPECT_EQ(r.summary(), "all invariants hold");
  for (int l = 0; l < 2; ++l)
    EXPECT_TRUE(check_layer_topology(m, build_layer_topology(m, l), l).ok());
}

TEST(Invariants, FlippedFaceIsReported) {
  MaterialMesh m = test::grid_mesh(3);
  std::swap(m.F(4, 1), m.F(4, 2));
  const InvariantReport r = check_material_mesh(m, 1);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(mentions(r, "face 4 has signed area")) << r.summary();
  EXPECT_TRUE(mentions(r, "disagree on orientation")) << r.summary();
}

TEST(Invariants, OutOfRangeIndexIsReported) {
  MaterialMesh m = test::grid_mesh(3);
  m.F(2, 0) = m.num_vertices();
  const InvariantReport r = check_material_mesh(m, 1);
  EXPECT_TRUE(mentions(r, "face 2 corner 0 has vertex 16")) << r.summary();
  MaterialMesh e = test::grid_mesh(3);
  e.edges.push_back({-1, 3, 1, EdgeKind::Cut});
  EXPECT_TRUE(mentions(check_material_mesh(e, 1), "out of range"));
}

TEST(Invariants, ConstrainedEdgeThatIsNoMeshEdgeIsReported) {
  MaterialMesh m = test::grid_mesh(3);
  // Vertices 1 (1/3, 0) and 4 (0, 1/3) face each other across the falling diagonal, which
  // the grid does not have.
  m.edges.push_back({1, 4, 0b1, EdgeKind::Cut});
  const InvariantReport r = check_material_mesh(m, 1);
  EXPECT_TRUE(mentions(r, "constrained edge 1-4 is not an edge of the mesh")) << r.summary();
}

TEST(Invariants, MarksAndKindsAreChecked) {
  MaterialMesh m = test::grid_mesh(3);
  m.edges.push_back({5, 6, 0b100, EdgeKind::Cut});    // layer 2 of a 2-layer sheet
  m.edges.push_back({6, 10, 0, EdgeKind::PreCut});    // cut in no layer
  m.edges.push_back({9, 10, 0, EdgeKind::Boundary});  // interior edge called boundary
  m.edges.push_back({0, 1, 0, EdgeKind::Boundary});   // listed twice
  m.edges[0].layer_mask = 1;                          // boundary edge with a mask
  const InvariantReport r = check_material_mesh(m, 2);
  EXPECT_TRUE(mentions(r, "has mask 4 beyond 2 layers")) << r.summary();
  EXPECT_TRUE(mentions(r, "pre-cut edge 6-10 is cut in no layer")) << r.summary();
  EXPECT_TRUE(mentions(r, "boundary edge 9-10 has 2 faces")) << r.summary();
  EXPECT_TRUE(mentions(r, "constrained edge 0-1 is listed twice")) << r.summary();
  EXPECT_TRUE(mentions(r, "boundary edge 0-1 carries mask 1")) << r.summary();
}

TEST(Invariants, UnconstrainedBorderAndWrongAreaAreReported) {
  MaterialMesh m = test::grid_mesh(3);
  m.edges.erase(m.edges.begin());  // bottom edge 0-1 loses its boundary constraint
  const InvariantReport r = check_material_mesh(m, 1, 1.5);
  EXPECT_TRUE(mentions(r, "border edge 0-1 is not a boundary constraint")) << r.summary();
  EXPECT_TRUE(mentions(r, "total area 1 differs from expected 1.5")) << r.summary();
  EXPECT_TRUE(check_material_mesh(test::grid_mesh(3), 1, 1.0 + 1e-12).ok());
}

TEST(Invariants, NonManifoldEdgeIsReported) {
  MaterialMesh m = test::grid_mesh(2);
  // A third face on the interior edge 0-4.
  m.X.conservativeResize(m.X.rows() + 1, 2);
  m.X.row(m.X.rows() - 1) << 0.3, 0.1;
  m.vertex_id.push_back(99);
  m.F.conservativeResize(m.F.rows() + 1, 3);
  m.F.row(m.F.rows() - 1) << 0, 9, 4;
  EXPECT_TRUE(mentions(check_material_mesh(m, 1), "edge 0-4 has 3 faces"));
}

TEST(Invariants, BrokenLayerTopologyIsReported) {
  const MaterialMesh m = test::grid_mesh(3);
  LayerTopology t = build_layer_topology(m, 0);
  ASSERT_TRUE(check_layer_topology(m, t, 0).ok());

  LayerTopology wrong_vertex = t;
  wrong_vertex.corner_node(0, 0) = wrong_vertex.corner_node(0, 1);
  EXPECT_TRUE(mentions(check_layer_topology(m, wrong_vertex, 0), "face 0 corner 0 is at vertex"));

  LayerTopology out_of_range = t;
  out_of_range.corner_node(3, 2) = t.num_nodes();
  EXPECT_TRUE(mentions(check_layer_topology(m, out_of_range, 0), "outside [0, 16)"));

  // A node split off where no edge is cut: face 0 (0, 1, 5) gets its own node at vertex 5.
  LayerTopology split = t;
  split.node_vertex.push_back(5);
  for (int k = 0; k < 3; ++k)
    if (m.F(0, k) == 5) split.corner_node(0, k) = split.num_nodes() - 1;
  const InvariantReport r = check_layer_topology(m, split, 0);
  EXPECT_TRUE(mentions(r, "across uncut edge")) << r.summary();

  LayerTopology unused = t;
  unused.node_vertex.push_back(0);
  EXPECT_TRUE(mentions(check_layer_topology(m, unused, 0), "is used by no face corner"));
}

TEST(Invariants, TwoFansSharingANodeAreReported) {
  // Two triangles meeting only at vertex 0, both given the same node there: a bow tie.
  MaterialMesh m;
  m.X.resize(5, 2);
  m.X << 0, 0, 1, 0, 0, 1, -1, 0, 0, -1;
  m.vertex_id = {0, 1, 2, 3, 4};
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 0, 3, 4;
  const LayerTopology t = build_layer_topology(m, 0);
  // Wedges are fans: the two triangles give vertex 0 two nodes.
  EXPECT_EQ(t.num_nodes(), 6);
  LayerTopology glued = t;
  glued.corner_node(1, 0) = glued.corner_node(0, 0);
  glued.node_vertex.erase(glued.node_vertex.begin() + 1);
  for (int f = 0; f < 2; ++f)
    for (int k = 0; k < 3; ++k)
      if (glued.corner_node(f, k) > 1) --glued.corner_node(f, k);
  const InvariantReport r = check_layer_topology(m, glued, 0);
  EXPECT_TRUE(mentions(r, "has faces in more than one fan")) << r.summary();
}

}  // namespace
}  // namespace lamina
