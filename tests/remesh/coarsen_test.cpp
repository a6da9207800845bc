// Coarsening, RE_MESH's other half (issue 10): where the sizing field allows larger triangles
// again, Steiner vertices go, the holes are refined back to quality, and nothing on a
// constraint, held by a handle or in a bent region is removed.
#include "lamina/remesh/coarsen.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "lamina/geometry/triangulation.hpp"
#include "lamina/mesh/invariants.hpp"
#include "lamina/mesh/layer_topology.hpp"
#include "lamina/remesh/sizing.hpp"

namespace lamina {
namespace {

constexpr double kMaxEdge = 0.08, kMinEdge = 0.005, kGradation = 0.4;
constexpr double kKeepBelow = 0.5 * kMinEdge;  // what RE_MESH's refinement leaves alone
const double kShapeB = std::pow(std::sin(20.7 * M_PI / 180.0), 2);

SizingSpec field(std::vector<Vec2> seeds) {
  MeshOptions o;
  o.max_edge = kMaxEdge;
  o.min_edge = kMinEdge;
  o.gradation = kGradation;
  return remesh_sizing(o, std::move(seeds));
}

RefineOptions remesh_options() {
  RefineOptions ro;
  ro.max_edge = kMaxEdge;
  ro.shape_bound_b = kShapeB;
  ro.keep_below = kKeepBelow;
  return ro;
}

void remesh(Triangulation& tri, const SizingSpec& h) {
  tri.refine(remesh_options(), [&h](const Vec2& p) { return h(p); });
}

CoarsenResult coarsen(Triangulation& tri, const std::vector<std::int64_t>& ids,
                      const SizingSpec& h) {
  return tri.coarsen(ids, remesh_options(), [&h](const Vec2& p) { return h(p); });
}

// A 1 m square in two layers, a notch from the left edge and a crack of layer 1 only that
// runs on from it, refined to min_edge around the crack's end and a segment ahead of it: the
// mesh RE_MESH leaves behind a tip.
Triangulation torn_plate() {
  Domain d;
  d.outline = {Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)};
  d.notches = {{Vec2(0, 0.5), Vec2(0.2, 0.5)}};
  Triangulation tri(d, 2);
  RefineOptions ro;
  ro.max_edge = kMaxEdge;
  tri.refine(ro);
  tri.insert_cut(Vec2(0.2, 0.5), Vec2(0.43, 0.53), 0b10u, 1e-4);
  std::vector<Vec2> seeds;
  for (int k = 0; k <= 16; ++k) seeds.emplace_back(0.43 + 0.005 * k, 0.53 + 0.0005 * k);
  remesh(tri, field(seeds));
  return tri;
}

// The coarsening functions with the mesh's fans built here (RE_MESH shares the frame's).
std::vector<double> deviation_of(const MaterialMesh& m, const std::vector<LayerTopology>& layers,
                                 const Points3& x) {
  return affine_deviation(m, VertexFans(m, 2), layers, x);
}
std::vector<std::int64_t> candidates_of(const MaterialMesh& m, const SizingSpec& h,
                                        const std::vector<char>& keep,
                                        const std::vector<double>& deviation,
                                        const CoarsenOptions& options) {
  return coarsening_vertices(m, VertexFans(m, 2), h, keep, deviation, options);
}

std::vector<LayerTopology> layers_of(const MaterialMesh& m) {
  return {build_layer_topology(m, 0), build_layer_topology(m, 1)};
}

// Node positions of an affine map of the material plane (a flat, evenly stretched sheet).
Points3 affine_nodes(const MaterialMesh& m, const std::vector<LayerTopology>& layers) {
  int rows = 0;
  for (const LayerTopology& t : layers) rows += t.num_nodes();
  Points3 x(rows, 3);
  int offset = 0;
  for (std::size_t l = 0; l < layers.size(); ++l) {
    for (int n = 0; n < layers[l].num_nodes(); ++n) {
      const Vec2 p = m.X.row(layers[l].node_vertex[static_cast<std::size_t>(n)]);
      x.row(offset + n) << 0.2 + 1.05 * p.x() + 0.1 * p.y(), -0.3 + 0.02 * p.x() + 0.97 * p.y(),
          0.5 + 0.3 * p.x() - 0.2 * p.y() - 1e-3 * static_cast<double>(l);
    }
    offset += layers[l].num_nodes();
  }
  return x;
}

// Total length of the constrained edges by (kind, layer mask).
std::map<std::pair<int, std::uint32_t>, double> constraint_lengths(const MaterialMesh& m) {
  std::map<std::pair<int, std::uint32_t>, double> len;
  for (const ConstrainedEdge& e : m.edges)
    len[{static_cast<int>(e.kind), e.layer_mask}] += (m.X.row(e.va) - m.X.row(e.vb)).norm();
  return len;
}

std::set<std::int64_t> ids_on_constraints(const MaterialMesh& m) {
  std::set<std::int64_t> ids;
  for (const ConstrainedEdge& e : m.edges)
    for (int v : {e.va, e.vb}) ids.insert(m.vertex_id[static_cast<std::size_t>(v)]);
  return ids;
}

double longest_edge(const MaterialMesh& m, int f) {
  double l = 0.0;
  for (int k = 0; k < 3; ++k)
    l = std::max(l, (m.X.row(m.F(f, k)) - m.X.row(m.F(f, (k + 1) % 3))).norm());
  return l;
}

TEST(Coarsen, AffineDeviationIsZeroOnAFlatSheetAndMeasuresABump) {
  const Triangulation tri = torn_plate();
  const MaterialMesh m = tri.extract();
  const std::vector<LayerTopology> layers = layers_of(m);
  Points3 x = affine_nodes(m, layers);
  std::vector<double> dev = deviation_of(m, layers, x);
  ASSERT_EQ(dev.size(), static_cast<std::size_t>(m.num_vertices()));
  // A vertex split in some layer has no single node there: every vertex on the notch or the
  // crack except the crack's far end, a tip in both layers.
  const std::set<std::int64_t> constrained = ids_on_constraints(m);
  std::set<int> on_cracks;
  for (const ConstrainedEdge& e : m.edges)
    if (e.kind != EdgeKind::Boundary) on_cracks.insert({e.va, e.vb});
  int interior = 0, split = 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (std::isinf(dev[static_cast<std::size_t>(v)])) {
      ++split;
      continue;
    }
    ++interior;
    EXPECT_LT(dev[static_cast<std::size_t>(v)], 1e-12) << "vertex " << v;
  }
  EXPECT_GT(interior, 500);
  EXPECT_EQ(split, static_cast<int>(on_cracks.size()) - 1);
  // Lift one interior node of layer 0 by 1 mm: its own deviation is that 1 mm (its ring is
  // still affine), and its neighbours', fitted through it, lie between 0 and 1 mm.
  int lifted = -1;
  for (int n = 0; n < layers[0].num_nodes() && lifted < 0; ++n) {
    const int v = layers[0].node_vertex[static_cast<std::size_t>(n)];
    if (constrained.count(m.vertex_id[static_cast<std::size_t>(v)]) == 0 &&
        (Vec2(m.X.row(v)) - Vec2(0.7, 0.3)).norm() < 0.05)
      lifted = n;
  }
  ASSERT_GE(lifted, 0);
  x(lifted, 2) += 1e-3;
  dev = deviation_of(m, layers, x);
  const int lv = layers[0].node_vertex[static_cast<std::size_t>(lifted)];
  EXPECT_NEAR(dev[static_cast<std::size_t>(lv)], 1e-3, 1e-12);
  int moved = 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    const double d = dev[static_cast<std::size_t>(v)];
    if (v == lv || std::isinf(d) || d < 1e-12) continue;
    ++moved;
    EXPECT_LT(d, 1e-3) << "vertex " << v;
  }
  EXPECT_GE(moved, 4);
}

TEST(Coarsen, ChoosesFlatUnheldSteinerVerticesFinerThanTheFieldFinestFirst) {
  const Triangulation tri = torn_plate();
  const MaterialMesh m = tri.extract();
  const std::vector<LayerTopology> layers = layers_of(m);
  const std::vector<double> flat = deviation_of(m, layers, affine_nodes(m, layers));
  const SizingSpec coarse = field({});
  const CoarsenOptions options;
  // Held: everything right of x = 0.5 (a handle's region); bent: a band below the crack.
  std::vector<char> held(static_cast<std::size_t>(m.num_vertices()), 0);
  std::vector<double> dev = flat;
  for (int v = 0; v < m.num_vertices(); ++v) {
    if (m.X(v, 0) > 0.5) held[static_cast<std::size_t>(v)] = 1;
    if (m.X(v, 1) > 0.44 && m.X(v, 1) < 0.48 && !std::isinf(dev[static_cast<std::size_t>(v)]))
      dev[static_cast<std::size_t>(v)] = 1e-3;  // more than 1 % of any edge coarsening takes
  }
  const std::vector<std::int64_t> removed = candidates_of(m, coarse, held, dev, options);
  ASSERT_GT(removed.size(), 30u);
  std::map<std::int64_t, int> row;
  for (int v = 0; v < m.num_vertices(); ++v) row[m.vertex_id[static_cast<std::size_t>(v)]] = v;
  const std::set<std::int64_t> constrained = ids_on_constraints(m);
  std::set<int> gone;
  for (std::int64_t id : removed) {
    ASSERT_EQ(row.count(id), 1u);
    const int v = row[id];
    gone.insert(v);
    EXPECT_EQ(constrained.count(id), 0u) << "vertex " << id << " lies on a constraint";
    EXPECT_FALSE(held[static_cast<std::size_t>(v)]) << "vertex " << id << " is held";
    EXPECT_FALSE(m.X(v, 1) > 0.44 && m.X(v, 1) < 0.48) << "vertex " << id << " is bent";
  }
  // Every chosen vertex's edges are shorter than 0.4 · max_edge, and none has a neighbour on
  // a constraint; they come finest first.
  std::map<int, double> longest;
  for (int f = 0; f < m.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = m.F(f, k), b = m.F(f, (k + 1) % 3);
      if (gone.count(a) == 0) continue;
      longest[a] = std::max(longest[a], (m.X.row(a) - m.X.row(b)).norm());
      EXPECT_EQ(constrained.count(m.vertex_id[static_cast<std::size_t>(b)]), 0u);
    }
  }
  for (std::size_t k = 0; k < removed.size(); ++k) {
    EXPECT_LT(longest[row[removed[k]]], options.below * kMaxEdge);
    if (k > 0) {
      EXPECT_LE(longest[row[removed[k - 1]]], longest[row[removed[k]]]);
    }
  }
  // Without the band and the handle the same mesh gives up more vertices. With a field that
  // still asks for min_edge at the crack's end (as before the tip moved on), few go near it.
  const std::vector<std::int64_t> unheld = candidates_of(m, coarse, {}, flat, options);
  EXPECT_GT(unheld.size(), removed.size() + 20);
  auto near_end = [&](const std::vector<std::int64_t>& ids) {
    int n = 0;
    for (std::int64_t id : ids) n += (Vec2(m.X.row(row[id])) - Vec2(0.43, 0.53)).norm() < 0.03;
    return n;
  };
  const SizingSpec tip_field = field({Vec2(0.43, 0.53)});
  const int tip_kept = near_end(candidates_of(m, tip_field, {}, flat, options));
  EXPECT_GT(near_end(unheld), 20);
  EXPECT_LT(tip_kept, near_end(unheld));
  // Coarsened as far as it goes under that field, the mesh still meets it everywhere.
  Triangulation again = torn_plate();
  for (int round = 0; round < 40; ++round) {
    const MaterialMesh now = again.extract();
    const std::vector<LayerTopology> l = layers_of(now);
    const std::vector<std::int64_t> tried =
        candidates_of(now, tip_field, {}, deviation_of(now, l, affine_nodes(now, l)), options);
    if (tried.empty() || coarsen(again, tried, tip_field).removed.empty()) break;
  }
  const MaterialMesh done = again.extract();
  EXPECT_LT(done.num_faces(), m.num_faces());
  for (int f = 0; f < done.num_faces(); ++f) {
    const Vec2 c =
        (done.X.row(done.F(f, 0)) + done.X.row(done.F(f, 1)) + done.X.row(done.F(f, 2))) / 3.0;
    EXPECT_LE(longest_edge(done, f), tip_field(c) * (1 + 1e-9)) << "face " << f;
  }
}

TEST(Coarsen, RemovingAndRefiningKeepsEveryInvariantUntilTheMeshIsCoarseAgain) {
  Triangulation tri = torn_plate();
  const MaterialMesh fine = tri.extract();
  const double area = fine.total_area();
  const auto lengths = constraint_lengths(fine);
  const std::set<std::int64_t> constrained = ids_on_constraints(fine);
  // The tip has moved on: no seeds left, h = max_edge everywhere.
  const SizingSpec coarse = field({});
  std::set<std::int64_t> removed_ever;
  int rounds = 0;
  MaterialMesh m = fine;
  for (; rounds < 40; ++rounds) {
    const std::vector<LayerTopology> layers = layers_of(m);
    const std::vector<std::int64_t> tried = candidates_of(
        m, coarse, {}, deviation_of(m, layers, affine_nodes(m, layers)), CoarsenOptions{});
    if (tried.empty()) break;
    const CoarsenResult r = coarsen(tri, tried, coarse);
    const std::vector<std::int64_t>& removed = r.removed;
    if (removed.empty()) break;
    removed_ever.insert(removed.begin(), removed.end());
    SCOPED_TRACE("round " + std::to_string(rounds));
    // No two removed vertices were neighbours.
    std::map<std::int64_t, int> row;
    for (int v = 0; v < m.num_vertices(); ++v) row[m.vertex_id[static_cast<std::size_t>(v)]] = v;
    const std::set<std::int64_t> gone(removed.begin(), removed.end());
    for (int f = 0; f < m.num_faces(); ++f)
      for (int k = 0; k < 3; ++k)
        EXPECT_FALSE(gone.count(m.vertex_id[static_cast<std::size_t>(m.F(f, k))]) &&
                     gone.count(m.vertex_id[static_cast<std::size_t>(m.F(f, (k + 1) % 3))]))
            << "two neighbours removed";
    // The holes already meet the field and the quality bound: refinement adds nothing.
    const int faces_after_coarsening = tri.extract().num_faces();
    remesh(tri, coarse);
    m = tri.extract();
    EXPECT_EQ(m.num_faces(), faces_after_coarsening);
    const InvariantReport report = check_material_mesh(m, 2, area);
    ASSERT_TRUE(report.ok()) << report.summary();
    for (int l = 0; l < 2; ++l) {
      const InvariantReport t = check_layer_topology(m, build_layer_topology(m, l), l);
      ASSERT_TRUE(t.ok()) << t.summary();
    }
    // The cracks and the outline are the same lengths with the same marks.
    const auto now = constraint_lengths(m);
    ASSERT_EQ(now.size(), lengths.size());
    for (const auto& [key, len] : lengths) EXPECT_NEAR(now.at(key), len, 1e-12);
    // Every vertex on a constraint is still there, every removed one is gone for good.
    const std::set<std::int64_t> after(m.vertex_id.begin(), m.vertex_id.end());
    for (std::int64_t id : constrained) EXPECT_EQ(after.count(id), 1u) << "vertex " << id;
    for (std::int64_t id : removed) EXPECT_EQ(after.count(id), 0u) << "vertex " << id;
    // Every face meets the field; every face not finer than keep_below meets the √2 bound.
    for (int f = 0; f < m.num_faces(); ++f) {
      EXPECT_LE(longest_edge(m, f), kMaxEdge * (1 + 1e-9)) << "face " << f;
      double shortest = 1e300;
      for (int k = 0; k < 3; ++k)
        shortest = std::min(shortest, (m.X.row(m.F(f, k)) - m.X.row(m.F(f, (k + 1) % 3))).norm());
      if (shortest < kKeepBelow) continue;
      const Vec2 a = m.X.row(m.F(f, 0)), b = m.X.row(m.F(f, 1)), c = m.X.row(m.F(f, 2));
      double smallest = M_PI;
      for (const auto& [p, q, s] : {std::tuple{a, b, c}, std::tuple{b, c, a}, std::tuple{c, a, b}})
        smallest = std::min(
            smallest,
            std::acos(std::clamp((q - p).normalized().dot((s - p).normalized()), -1., 1.)));
      EXPECT_GE(smallest * 180.0 / M_PI, 20.7 - 1e-6) << "face " << f;
    }
  }
  EXPECT_LT(rounds, 40) << "coarsening did not settle";
  EXPECT_GE(rounds, 3);
  // The crack's own vertices (at min_edge) keep a graded strip along it, so the mesh to
  // compare with is a fresh one of the same constraints: the outline and every constrained
  // piece of the notch and the crack, refined at max_edge (909 triangles). Coarsening comes
  // back to within a tenth of it (956).
  Domain d;
  d.outline = {Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)};
  Triangulation fresh(d, 2);
  for (const ConstrainedEdge& e : fine.edges)
    if (e.kind != EdgeKind::Boundary)
      fresh.insert_cut(fine.X.row(e.va), fine.X.row(e.vb), e.layer_mask, 0.0);
  remesh(fresh, coarse);
  const int ideal = fresh.extract().num_faces();
  EXPECT_LT(m.num_faces(), 1.1 * ideal);
  EXPECT_GT(fine.num_faces(), 1.4 * m.num_faces());
  // Away from the crack (more than 0.1 m from any constraint other than the outline) every
  // face is at least half of max_edge long: the refinement there is gone.
  int far = 0;
  for (int f = 0; f < m.num_faces(); ++f) {
    const Vec2 c = (m.X.row(m.F(f, 0)) + m.X.row(m.F(f, 1)) + m.X.row(m.F(f, 2))) / 3.0;
    const double to_crack = std::min((c - Vec2(0.3, 0.51)).norm(), (c - Vec2(0.43, 0.53)).norm());
    if (to_crack < 0.25 || c.y() < 0.1 || c.y() > 0.9 || c.x() > 0.9) continue;
    ++far;
    EXPECT_GT(longest_edge(m, f), 0.5 * kMaxEdge) << "face " << f;
  }
  EXPECT_GT(far, 40);
}

TEST(Coarsen, AConstraintVertexOrUnknownIdIsRefusedAndABadHoleIsPutBack) {
  Triangulation tri = torn_plate();
  const MaterialMesh m = tri.extract();
  const std::int64_t on_cut = *ids_on_constraints(m).rbegin();
  const std::vector<LayerTopology> layers = layers_of(m);
  const SizingSpec coarse = field({});
  const std::vector<std::int64_t> tried = candidates_of(
      m, coarse, {}, deviation_of(m, layers, affine_nodes(m, layers)), CoarsenOptions{});
  ASSERT_FALSE(tried.empty());
  const std::int64_t interior = tried.front();
  EXPECT_THROW(coarsen(tri, {interior, on_cut}, coarse), std::invalid_argument);
  EXPECT_THROW(coarsen(tri, {interior, 1'000'000'000}, coarse), std::invalid_argument);
  EXPECT_THROW(coarsen(tri, {interior, interior}, coarse), std::invalid_argument);
  const MaterialMesh same = tri.extract();
  EXPECT_EQ(same.F, m.F);
  EXPECT_EQ(same.vertex_id, m.vertex_id);
  // Vertices whose holes would be too large for the field are put back where they were; the
  // triangulation reports a change exactly when it differs.
  RefineOptions tiny = remesh_options();
  tiny.max_edge = 1e-3;
  const CoarsenResult kept = tri.coarsen(tried, tiny);
  EXPECT_TRUE(kept.removed.empty());
  const MaterialMesh back = tri.extract();
  EXPECT_EQ(back.vertex_id, m.vertex_id);
  EXPECT_EQ(back.X, m.X);
  EXPECT_EQ(kept.changed, !(back.F == m.F));
  const CoarsenResult gone = coarsen(tri, {interior}, coarse);
  EXPECT_EQ(gone.removed, std::vector<std::int64_t>{interior});
  EXPECT_TRUE(gone.changed);
  EXPECT_EQ(tri.extract().num_vertices(), m.num_vertices() - 1);
}

}  // namespace
}  // namespace lamina
