// State transfer across cuts and refinement: old nodes keep their state bit for bit, new
// vertices reproduce an affine field exactly, and splitting a node conserves momentum.
#include "lamina/fracture/state_transfer.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "lamina/core/rng.hpp"
#include "lamina/geometry/triangulation.hpp"
#include "lamina/physics/sheet_model.hpp"
#include "lamina/scene/scene_io.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

struct Sheet {
  MaterialMesh mesh;
  std::vector<LayerTopology> layers;
  SheetModel model;
};

Scene two_layer_scene() {
  return parse_scene(R"({"version": 1, "sheet": {"size": [1, 1],
      "layers": [{"material": "paper"}, {"material": "paper"}]},
      "materials": {"paper": {}}})",
                     "test.json", test::source_dir() / "tests" / "scenes");
}

Sheet build(const Scene& scene, const Triangulation& tri) {
  Sheet s;
  s.mesh = tri.extract();
  for (int l = 0; l < tri.num_layers(); ++l) s.layers.push_back(build_layer_topology(s.mesh, l));
  s.model = build_sheet_model(scene, s.mesh, s.layers);
  return s;
}

Vec3 affine_x(const Vec2& p, int layer) {
  return Vec3(0.3 + 1.1 * p.x() - 0.2 * p.y(), -0.4 + 0.15 * p.x() + 0.9 * p.y(),
              0.05 * p.x() + 0.07 * p.y() - 1e-3 * layer);
}
Vec3 affine_v(const Vec2& p) {
  return Vec3(2.0 * p.y() - 1.0, 0.5 - p.x(), 3.0 * p.x() * 0.1 + 0.2);
}

void fill_affine(const Sheet& s, Points3& x, Points3& v) {
  const int N = s.model.num_nodes();
  x.resize(N, 3);
  v.resize(N, 3);
  for (int n = 0; n < N; ++n) {
    const Vec2 p = s.mesh.X.row(s.model.node_vertex[static_cast<std::size_t>(n)]);
    x.row(n) = affine_x(p, s.model.node_layer[static_cast<std::size_t>(n)]).transpose();
    v.row(n) = affine_v(p).transpose();
  }
}

Triangulation square(int layers, double edge) {
  Domain d;
  d.outline = {Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)};
  Triangulation tri(d, layers);
  RefineOptions ro;
  ro.max_edge = edge;
  tri.refine(ro);
  return tri;
}

// Carries the affine state of `before` over to `after` and checks it node by node: a node
// copied from an old one has its state bit for bit and its layer, an interpolated one the
// affine field to 1e-13. Returns the transfer and counts both kinds.
TransferredState transfer_affine(const Sheet& before, const Sheet& after, const Points3& x,
                                 const Points3& v, int& copied, int& interpolated) {
  TransferredState t = transfer_state(SheetView{before.mesh, before.layers, before.model, x, v},
                                      after.mesh, after.layers, after.model);
  copied = interpolated = 0;
  for (int n = 0; n < after.model.num_nodes(); ++n) {
    const Vec2 p = after.mesh.X.row(after.model.node_vertex[static_cast<std::size_t>(n)]);
    const int src = t.source_node[static_cast<std::size_t>(n)];
    if (src >= 0) {
      ++copied;
      EXPECT_TRUE(t.x.row(n) == x.row(src) && t.v.row(n) == v.row(src)) << "node " << n;
      EXPECT_EQ(after.model.node_layer[static_cast<std::size_t>(n)],
                before.model.node_layer[static_cast<std::size_t>(src)]);
    } else {
      ++interpolated;
      const int layer = after.model.node_layer[static_cast<std::size_t>(n)];
      EXPECT_LT((t.x.row(n).transpose() - affine_x(p, layer)).norm(), 1e-13) << "node " << n;
      EXPECT_LT((t.v.row(n).transpose() - affine_v(p)).norm(), 1e-13) << "node " << n;
    }
  }
  return t;
}

TEST(StateTransfer, CutAndRefineReproduceAnAffineFieldAndKeepOldNodesBitForBit) {
  const Scene scene = two_layer_scene();
  Triangulation tri = square(2, 0.1);
  const Sheet before = build(scene, tri);
  Points3 x, v;
  fill_affine(before, x, v);
  // A crack through the middle of layer 0 that ends off every vertex, then refinement.
  tri.insert_cut(Vec2(0.23, 0.41), Vec2(0.71, 0.58), 1u, 1e-3);
  RefineOptions ro;
  ro.max_edge = 0.05;
  tri.refine(ro);
  const Sheet after = build(scene, tri);
  ASSERT_GT(after.mesh.num_vertices(), before.mesh.num_vertices() + 50);
  int copied = 0, interpolated = 0;
  const TransferredState t = transfer_affine(before, after, x, v, copied, interpolated);
  EXPECT_GT(copied, before.model.num_nodes() - 1);
  EXPECT_GT(interpolated, 100);
  // Old vertices keep exactly the positions they had.
  for (int n = 0; n < after.model.num_nodes(); ++n)
    if (t.source_node[static_cast<std::size_t>(n)] >= 0) {
      const Vec2 p = after.mesh.X.row(after.model.node_vertex[static_cast<std::size_t>(n)]);
      EXPECT_EQ(t.x.row(n),
                affine_x(p, after.model.node_layer[static_cast<std::size_t>(n)]).transpose());
    }
}

TEST(StateTransfer, SplittingANodeConservesMomentumAndGivesBothHalvesItsState) {
  const Scene scene = two_layer_scene();
  Triangulation tri = square(2, 0.1);
  const Sheet before = build(scene, tri);
  // Random velocities, so only exact bookkeeping conserves momentum.
  Rng rng(7);
  Points3 x, v;
  fill_affine(before, x, v);
  for (Eigen::Index i = 0; i < v.size(); ++i) v.data()[i] = rng.uniform(-1, 1);
  // An interior vertex and two neighbours on roughly opposite sides: cutting along both
  // edges splits it without adding a vertex.
  const MaterialMesh& m = before.mesh;
  int centre = -1;
  for (int k = 0; k < m.num_vertices() && centre < 0; ++k)
    if ((Vec2(m.X.row(k)) - Vec2(0.5, 0.5)).norm() < 0.08) centre = k;
  ASSERT_GE(centre, 0);
  std::vector<int> ring;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      if (m.F(f, k) == centre) ring.push_back(m.F(f, (k + 1) % 3));
  const Vec2 c = m.X.row(centre);
  int a = ring[0], b = ring[0];
  double best = 2.0;
  for (int u : ring)
    for (int w : ring) {
      const double cosine =
          (Vec2(m.X.row(u)) - c).normalized().dot((Vec2(m.X.row(w)) - c).normalized());
      if (cosine < best) {
        best = cosine;
        a = u;
        b = w;
      }
    }
  tri.insert_cut(m.X.row(a), c, 1u, 1e-6);
  tri.insert_cut(c, m.X.row(b), 1u, 1e-6);
  const Sheet after = build(scene, tri);
  ASSERT_EQ(after.mesh.num_vertices(), before.mesh.num_vertices());
  ASSERT_EQ(after.model.num_nodes(), before.model.num_nodes() + 1) << "one node split in layer 0";
  const TransferredState t =
      transfer_state(SheetView{before.mesh, before.layers, before.model, x, v}, after.mesh,
                     after.layers, after.model);
  Vec3 p0 = Vec3::Zero(), p1 = Vec3::Zero();
  for (int n = 0; n < before.model.num_nodes(); ++n)
    p0 += before.model.mass[static_cast<std::size_t>(n)] * v.row(n).transpose();
  for (int n = 0; n < after.model.num_nodes(); ++n)
    p1 += after.model.mass[static_cast<std::size_t>(n)] * t.v.row(n).transpose();
  EXPECT_LT((p1 - p0).norm(), 1e-15 * std::max(1.0, p0.norm()) + 1e-17);
  // Both halves of the split vertex carry the old node's state.
  int halves = 0;
  for (int n = 0; n < after.layers[0].num_nodes(); ++n)
    if (after.layers[0].node_vertex[static_cast<std::size_t>(n)] == centre) {
      ++halves;
      const int src = t.source_node[static_cast<std::size_t>(n)];
      ASSERT_GE(src, 0);
      EXPECT_EQ(before.model.node_vertex[static_cast<std::size_t>(src)], centre);
      EXPECT_EQ(t.v.row(n), v.row(src));
    }
  EXPECT_EQ(halves, 2);
}

TEST(StateTransfer, BrokenSpringsStayBrokenAndNewVerticesAmongThemStartBroken) {
  const Scene scene = two_layer_scene();
  Triangulation tri = square(2, 0.1);
  Sheet before = build(scene, tri);
  Points3 x, v;
  fill_affine(before, x, v);
  // Break every spring in the left half of the sheet.
  int broken = 0;
  for (Spring& s : before.model.springs)
    if (before.mesh.X(before.model.node_vertex[static_cast<std::size_t>(s.a)], 0) < 0.5) {
      s.alive = false;
      ++broken;
    }
  ASSERT_GT(broken, 20);
  RefineOptions ro;
  ro.max_edge = 0.04;
  tri.refine(ro);
  const Sheet after = build(scene, tri);
  const TransferredState t =
      transfer_state(SheetView{before.mesh, before.layers, before.model, x, v}, after.mesh,
                     after.layers, after.model);
  int new_left = 0;
  for (std::size_t k = 0; k < after.model.springs.size(); ++k) {
    const Spring& s = after.model.springs[k];
    const double u = after.mesh.X(after.model.node_vertex[static_cast<std::size_t>(s.a)], 0);
    // Strictly inside either half, a spring takes that half's state.
    if (u < 0.45) {
      EXPECT_EQ(t.spring_alive[k], 0) << "spring at u = " << u;
      new_left += t.source_node[static_cast<std::size_t>(s.a)] < 0 ? 1 : 0;
    }
    if (u > 0.62) {
      EXPECT_EQ(t.spring_alive[k], 1) << "spring at u = " << u;
    }
  }
  EXPECT_GT(new_left, 50) << "refinement inserted vertices among the broken springs";
}

TEST(StateTransfer, CoarseningKeepsSurvivorsBitForBitAndDelaminationAsItWas) {
  const Scene scene = two_layer_scene();
  Triangulation tri = square(2, 0.1);
  RefineOptions fine;
  fine.max_edge = 0.025;
  tri.refine(fine);
  Sheet before = build(scene, tri);
  Points3 x, v;
  fill_affine(before, x, v);
  for (Spring& s : before.model.springs)
    if (before.mesh.X(before.model.node_vertex[static_cast<std::size_t>(s.a)], 0) < 0.5)
      s.alive = false;
  // Remove every interior vertex none of whose neighbours is removed or on the outline (the
  // triangulation skips neighbours itself; the list is independent so that all of it goes).
  const MaterialMesh& m = before.mesh;
  std::vector<char> outline(static_cast<std::size_t>(m.num_vertices()), 0), taken = outline;
  for (const ConstrainedEdge& e : m.edges)
    outline[static_cast<std::size_t>(e.va)] = outline[static_cast<std::size_t>(e.vb)] = 1;
  std::vector<std::vector<int>> ring(static_cast<std::size_t>(m.num_vertices()));
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      for (int j = 1; j < 3; ++j)
        ring[static_cast<std::size_t>(m.F(f, k))].push_back(m.F(f, (k + j) % 3));
  std::vector<std::int64_t> removed;
  for (int w = 0; w < m.num_vertices(); ++w) {
    bool free = !outline[static_cast<std::size_t>(w)];
    for (int u : ring[static_cast<std::size_t>(w)])
      free = free && !outline[static_cast<std::size_t>(u)] && !taken[static_cast<std::size_t>(u)];
    if (!free) continue;
    taken[static_cast<std::size_t>(w)] = 1;
    removed.push_back(m.vertex_id[static_cast<std::size_t>(w)]);
  }
  ASSERT_GT(removed.size(), 200u);
  // Every hole is small enough for 0.1 m; a refinement to 3.5 cm then puts new vertices into
  // the larger ones, to be interpolated.
  RefineOptions any_shape;
  any_shape.max_edge = 0.1;
  any_shape.shape_bound_b = 0.0;
  ASSERT_EQ(tri.coarsen(removed, any_shape).removed, removed);
  RefineOptions coarse;
  coarse.max_edge = 0.035;
  tri.refine(coarse);
  const Sheet after = build(scene, tri);
  ASSERT_LT(after.mesh.num_vertices(), m.num_vertices() - 150);
  int copied = 0, interpolated = 0;
  const TransferredState t = transfer_affine(before, after, x, v, copied, interpolated);
  // Measured: 6 274 nodes copied, 86 interpolated.
  std::printf("coarsening: %d nodes copied, %d interpolated\n", copied, interpolated);
  EXPECT_GT(copied, after.model.num_nodes() * 3 / 4);
  EXPECT_GT(interpolated, 50);
  // The springs that were broken stay broken, the whole ones whole: delamination neither
  // heals nor spreads when the mesh under it coarsens.
  int left = 0, right = 0;
  for (std::size_t k = 0; k < after.model.springs.size(); ++k) {
    const Spring& s = after.model.springs[k];
    const double u = after.mesh.X(after.model.node_vertex[static_cast<std::size_t>(s.a)], 0);
    if (u < 0.49) {
      ++left;
      EXPECT_EQ(t.spring_alive[k], 0) << "spring at u = " << u;
    }
    if (u > 0.6) {
      ++right;
      EXPECT_EQ(t.spring_alive[k], 1) << "spring at u = " << u;
    }
  }
  EXPECT_GT(left, 50);
  EXPECT_GT(right, 50);
}

}  // namespace
}  // namespace lamina
