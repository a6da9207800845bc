// The ordering rule between layers (paper §8): springs that point against their nodes'
// normal are swapped back, with the pair's momentum kept (mirrored where one node is pinned);
// broken springs and springs pinned at both ends are left.
#include "lamina/physics/layer_order.hpp"

#include <gtest/gtest.h>

#include "grid_fixture.hpp"

namespace lamina {
namespace {

struct TwoLayers {
  TwoLayers() : mesh(test::grid_mesh(0.1, 0.1, 4, 4)) {
    Scene scene = test::paper_scene();
    scene.sheet.layers.push_back(scene.sheet.layers.front());
    scene.sheet.layers[1].material = scene.sheet.layers[0].material;
    gap = scene.sheet.layer_gap;
    model =
        build_sheet_model(scene, mesh, std::vector<LayerTopology>(2, test::uncut_topology(mesh)));
    pinned.assign(static_cast<std::size_t>(model.num_nodes()), 0);
    x.resize(model.num_nodes(), 3);
    for (int n = 0; n < model.num_nodes(); ++n) {
      const Vec2 X = mesh.X.row(model.node_vertex[static_cast<std::size_t>(n)]);
      x.row(n) << X.x(), X.y(), -gap * model.node_layer[static_cast<std::size_t>(n)];
    }
    v = Points3::Zero(model.num_nodes(), 3);
  }
  MaterialMesh mesh;
  double gap = 0.0;
  SheetModel model;
  std::vector<char> pinned;
  Points3 x, v;
};

TEST(LayerOrder, NormalsOfAFlatSheetPointUpInEveryLayer) {
  TwoLayers s;
  const Points3 n = node_normals(s.model, s.x);
  for (int i = 0; i < s.model.num_nodes(); ++i)
    EXPECT_LT((Vec3(n.row(i)) - Vec3::UnitZ()).norm(), 1e-12) << "node " << i;
  EXPECT_EQ(springs_out_of_order(s.model, s.x), 0);
}

TEST(LayerOrder, CrossedSpringsAreSwappedBackWithTheirMomentum) {
  TwoLayers s;
  ASSERT_GT(s.gap, 0.0);
  ASSERT_EQ(s.model.springs.size(), 25u);
  // Springs 3 and 7: the lower node 2 gaps above the upper one, moving up through it.
  for (int k : {3, 7}) {
    const Spring& sp = s.model.springs[static_cast<std::size_t>(k)];
    s.x(sp.b, 2) = s.x(sp.a, 2) + 2.0 * s.gap;
    s.v.row(sp.a) << 0.1, 0.0, -0.3;
    s.v.row(sp.b) << 0.0, 0.2, 0.5;
  }
  // Spring 11 is crossed too but broken, spring 13 crossed with both nodes pinned: both
  // stay. Spring 12 is crossed with its upper node pinned: its lower node is mirrored.
  for (int k : {11, 12, 13}) {
    const Spring& sp = s.model.springs[static_cast<std::size_t>(k)];
    s.x(sp.b, 2) = s.x(sp.a, 2) + 2.0 * s.gap;
  }
  const Spring& held = s.model.springs[12];
  s.x(held.b, 0) += 0.3 * s.gap;  // tilted, so the mirror is not just a flip of z
  s.v.row(held.a) << 0.0, 0.0, 0.1;
  s.v.row(held.b) << 0.2, 0.0, 0.7;
  s.model.springs[11].alive = false;
  s.pinned[static_cast<std::size_t>(held.a)] = 1;
  s.pinned[static_cast<std::size_t>(s.model.springs[13].a)] = 1;
  s.pinned[static_cast<std::size_t>(s.model.springs[13].b)] = 1;
  EXPECT_EQ(springs_out_of_order(s.model, s.x), 4);  // 3, 7, 12 and 13; 11 is broken
  const Points3 x0 = s.x, v0 = s.v;
  EXPECT_EQ(order_layers(s.model, s.pinned, s.x, s.v), 3);
  for (int k : {3, 7}) {
    const Spring& sp = s.model.springs[static_cast<std::size_t>(k)];
    // Positions exchanged exactly; the pair now moves together with the momentum it had.
    EXPECT_TRUE(s.x.row(sp.a) == x0.row(sp.b) && s.x.row(sp.b) == x0.row(sp.a));
    const double ma = s.model.mass[static_cast<std::size_t>(sp.a)];
    const double mb = s.model.mass[static_cast<std::size_t>(sp.b)];
    const Vec3 p0 = ma * Vec3(v0.row(sp.a)) + mb * Vec3(v0.row(sp.b));
    const Vec3 p1 = ma * Vec3(s.v.row(sp.a)) + mb * Vec3(s.v.row(sp.b));
    EXPECT_LT((p1 - p0).norm(), 1e-15);
    EXPECT_TRUE(s.v.row(sp.a) == s.v.row(sp.b));
    EXPECT_GT(s.x(sp.a, 2) - s.x(sp.b, 2), 0.0);
  }
  // The free node is mirrored about the plane through the pinned one normal to their mean
  // normal (the spring keeps its length, now on the right side), and its velocity relative
  // to the pinned node loses its normal part.
  const Points3 n0 = node_normals(s.model, x0);
  const Vec3 n = (Vec3(n0.row(held.a)) + Vec3(n0.row(held.b))).normalized();
  EXPECT_GT(n.z(), 0.99);
  const Vec3 d0 = Vec3(x0.row(held.b)) - Vec3(x0.row(held.a));
  const Vec3 d1 = Vec3(s.x.row(held.b)) - Vec3(x0.row(held.a));
  EXPECT_TRUE(s.x.row(held.a) == x0.row(held.a) && s.v.row(held.a) == v0.row(held.a));
  EXPECT_LT((d1 - (d0 - 2.0 * d0.dot(n) * n)).norm(), 1e-15);
  EXPECT_NEAR(d1.norm(), d0.norm(), 1e-15);
  EXPECT_NEAR(d1.dot(n), -d0.dot(n), 1e-15);
  EXPECT_LT(d1.dot(n), -1.9 * s.gap);
  const Vec3 rel = Vec3(s.v.row(held.b)) - Vec3(v0.row(held.a));
  const Vec3 rel0 = Vec3(v0.row(held.b)) - Vec3(v0.row(held.a));
  EXPECT_NEAR(rel.dot(n), 0.0, 1e-15);
  EXPECT_LT((rel - (rel0 - rel0.dot(n) * n)).norm(), 1e-15);
  for (int k : {11, 13}) {
    const Spring& sp = s.model.springs[static_cast<std::size_t>(k)];
    EXPECT_TRUE(s.x.row(sp.a) == x0.row(sp.a) && s.x.row(sp.b) == x0.row(sp.b));
  }
  EXPECT_EQ(springs_out_of_order(s.model, s.x), 1);  // only the one pinned at both ends
}

TEST(LayerOrder, ASheetTurnedOverKeepsItsOrderRelativeToItsOwnNormal) {
  // Rotated 180° about x the sheet's normal points down and layer 1 lies above layer 0:
  // still in order, nothing is swapped. The control: the same sheet with z mirrored only
  // (layer 1 above, normal still up) is entirely out of order.
  TwoLayers s;
  Points3 turned = s.x;
  turned.col(1) *= -1.0;
  turned.col(2) *= -1.0;
  EXPECT_EQ(springs_out_of_order(s.model, turned), 0);
  Points3 mirrored = s.x;
  mirrored.col(2) *= -1.0;
  EXPECT_EQ(springs_out_of_order(s.model, mirrored), 25);
  EXPECT_EQ(order_layers(s.model, s.pinned, mirrored, s.v), 25);
  EXPECT_EQ(springs_out_of_order(s.model, mirrored), 0);
}

}  // namespace
}  // namespace lamina
