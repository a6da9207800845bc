#include "lamina/mesh/layer_topology.hpp"

#include <gtest/gtest.h>

#include "lamina/mesh/invariants.hpp"
#include "mesh/grid_mesh.hpp"

namespace lamina {
namespace {

std::vector<int> nodes_per_vertex(const MaterialMesh& m, const LayerTopology& t) {
  std::vector<int> c(static_cast<std::size_t>(m.num_vertices()), 0);
  for (int v : t.node_vertex) ++c[v];
  return c;
}

TEST(LayerTopology, UncutGridHasOneNodePerVertex) {
  const MaterialMesh m = test::grid_mesh(4);
  const LayerTopology t = build_layer_topology(m, 0);
  ASSERT_EQ(t.num_nodes(), 25);
  // Canonical numbering: one node per vertex, so node n is vertex n.
  for (int n = 0; n < 25; ++n) EXPECT_EQ(t.node_vertex[n], n);
  EXPECT_TRUE(t.corner_node == m.F);
  EXPECT_EQ(count_fragments(m, t), 1);
  EXPECT_TRUE(check_layer_topology(m, t, 0).ok());
}

TEST(LayerTopology, NotchGivesTwoNodesAlongItAndOneAtItsTip) {
  const int n = 8;
  MaterialMesh m = test::grid_mesh(n);
  test::add_slit(m, n, 4, 5, 0b1, EdgeKind::PreCut);  // (0, 0.5) to (0.625, 0.5)
  const LayerTopology t = build_layer_topology(m, 0);
  const std::vector<int> per = nodes_per_vertex(m, t);
  const int side = n + 1;
  for (int i = 0; i <= 5; ++i) EXPECT_EQ(per[4 * side + i], i == 5 ? 1 : 2) << "column " << i;
  EXPECT_EQ(t.num_nodes(), m.num_vertices() + 5);
  EXPECT_EQ(count_fragments(m, t), 1);
  EXPECT_TRUE(check_layer_topology(m, t, 0).ok()) << check_layer_topology(m, t, 0).summary();
  EXPECT_TRUE(check_material_mesh(m, 1, 1.0).ok()) << check_material_mesh(m, 1, 1.0).summary();

  // The faces just above and below the slit use different nodes at a slit vertex.
  const int v = 4 * side + 2;
  int above = -1, below = -1;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      if (m.F(f, k) == v) {
        const double cy = (m.X(m.F(f, 0), 1) + m.X(m.F(f, 1), 1) + m.X(m.F(f, 2), 1)) / 3;
        (cy > 0.5 ? above : below) = t.corner_node(f, k);
      }
  EXPECT_NE(above, below);
}

TEST(LayerTopology, SlitAcrossTheSheetMakesTwoFragments) {
  const int n = 6;
  MaterialMesh m = test::grid_mesh(n);
  test::add_slit(m, n, 3, n, 0b1, EdgeKind::PreCut);
  const LayerTopology t = build_layer_topology(m, 0);
  EXPECT_EQ(t.num_nodes(), m.num_vertices() + n + 1);
  EXPECT_EQ(count_fragments(m, t), 2);
  EXPECT_TRUE(check_layer_topology(m, t, 0).ok());
}

TEST(LayerTopology, CutOnlyAffectsTheLayersInItsMask) {
  const int n = 6;
  MaterialMesh m = test::grid_mesh(n);
  test::add_slit(m, n, 3, n, 0b10, EdgeKind::Cut);
  const LayerTopology l0 = build_layer_topology(m, 0);
  const LayerTopology l1 = build_layer_topology(m, 1);
  const LayerTopology l2 = build_layer_topology(m, 2);
  EXPECT_EQ(l0.num_nodes(), m.num_vertices());
  EXPECT_EQ(l1.num_nodes(), m.num_vertices() + n + 1);
  EXPECT_EQ(l2.num_nodes(), m.num_vertices());
  EXPECT_EQ(count_fragments(m, l0), 1);
  EXPECT_EQ(count_fragments(m, l1), 2);
  EXPECT_TRUE(check_layer_topology(m, l1, 1).ok());
  EXPECT_TRUE(check_material_mesh(m, 2, 1.0).ok());
}

TEST(LayerTopology, NodesAreNumberedByVertexThenSmallestFace) {
  const int n = 4;
  MaterialMesh m = test::grid_mesh(n);
  test::add_slit(m, n, 2, 2, 0b1, EdgeKind::Cut);
  const LayerTopology t = build_layer_topology(m, 0);
  // Order of (vertex, smallest face using the node) must increase with the node index.
  std::vector<int> smallest(static_cast<std::size_t>(t.num_nodes()), m.num_faces());
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      smallest[t.corner_node(f, k)] = std::min(smallest[t.corner_node(f, k)], f);
  for (int i = 1; i < t.num_nodes(); ++i)
    EXPECT_LT(std::make_pair(t.node_vertex[i - 1], smallest[i - 1]),
              std::make_pair(t.node_vertex[i], smallest[i]));
  // Rebuilding gives the same arrays.
  const LayerTopology again = build_layer_topology(m, 0);
  EXPECT_TRUE(again.corner_node == t.corner_node);
  EXPECT_EQ(again.node_vertex, t.node_vertex);
}

TEST(LayerTopology, BoundaryEdgesDoNotSplitWedges) {
  // A boundary mark on an interior edge is ignored by the wedges (only cuts split them).
  MaterialMesh m = test::grid_mesh(2);
  m.edges.push_back({1, 4, 0b1, EdgeKind::Boundary});
  EXPECT_EQ(build_layer_topology(m, 0).num_nodes(), m.num_vertices());
}

}  // namespace
}  // namespace lamina
