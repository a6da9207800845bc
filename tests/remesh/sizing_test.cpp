// RE_MESH's sizing field and the refinement it drives (paper §7): min_edge at the seeds, a
// field no steeper than its gradation, crack tips found per layer, and a refinement that
// meets the field, keeps every old vertex and every cut mark, and stops at keep_below in the
// corners where cracks meet at small angles.
#include "lamina/remesh/sizing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>

#include "lamina/geometry/triangulation.hpp"
#include "lamina/mesh/layer_topology.hpp"
#include "lamina/mesh/mesh_edges.hpp"

namespace lamina {
namespace {

MeshOptions options() {
  MeshOptions o;
  o.max_edge = 0.08;
  o.min_edge = 0.01;
  o.gradation = 0.4;
  return o;
}

TEST(Sizing, FieldIsMinEdgeAtItsSeedsCappedAndNoSteeperThanItsGradation) {
  const MeshOptions o = options();
  const SizingSpec h = remesh_sizing(o, {Vec2(0.2, 0.3), Vec2(0.7, 0.7), Vec2(0.2, 0.3)});
  ASSERT_EQ(h.seeds.size(), 2u);  // the repeated seed is kept once
  EXPECT_EQ(h(Vec2(0.2, 0.3)), o.min_edge);
  EXPECT_EQ(h(Vec2(0.7, 0.7)), o.min_edge);
  // 0.05 m from the nearest seed: min_edge + gradation · 0.05.
  EXPECT_NEAR(h(Vec2(0.25, 0.3)), 0.01 + 0.4 * 0.05, 1e-15);
  EXPECT_EQ(h(Vec2(5, 5)), o.max_edge);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.2, 1.2);
  double steepest = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const Vec2 p(u(rng), u(rng)), q(u(rng), u(rng));
    steepest = std::max(steepest, std::abs(h(p) - h(q)) / (p - q).norm());
  }
  EXPECT_LE(steepest, o.gradation + 1e-12);
  EXPECT_GT(steepest, 0.9 * o.gradation);  // the bound is reached, not just respected
  // No seeds: max_edge everywhere.
  EXPECT_EQ(remesh_sizing(o, {})(Vec2(0.2, 0.3)), o.max_edge);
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

int vertex_at(const MaterialMesh& m, const Vec2& p) {
  for (int v = 0; v < m.num_vertices(); ++v)
    if ((Vec2(m.X.row(v)) - p).norm() < 1e-12) return v;
  return -1;
}

TEST(Sizing, CrackTipsAreTheInteriorEndsOfEachLayersCuts) {
  Triangulation tri = square(2, 0.1);
  tri.insert_cut(Vec2(0.3, 0.5), Vec2(0.7, 0.5), 0b01, 1e-3);  // inside, layer 0
  tri.insert_cut(Vec2(0.0, 0.2), Vec2(0.4, 0.2), 0b10, 1e-3);  // from the edge, layer 1
  const MaterialMesh m = tri.extract();
  const int a = vertex_at(m, Vec2(0.3, 0.5)), b = vertex_at(m, Vec2(0.7, 0.5));
  const int c = vertex_at(m, Vec2(0.0, 0.2)), d = vertex_at(m, Vec2(0.4, 0.2));
  ASSERT_TRUE(a >= 0 && b >= 0 && c >= 0 && d >= 0);
  const std::vector<char> t0 = crack_tips(m, 0), t1 = crack_tips(m, 1);
  int tips0 = 0, tips1 = 0;
  for (int v = 0; v < m.num_vertices(); ++v) {
    tips0 += t0[static_cast<std::size_t>(v)];
    tips1 += t1[static_cast<std::size_t>(v)];
  }
  EXPECT_EQ(tips0, 2);
  EXPECT_TRUE(t0[static_cast<std::size_t>(a)] && t0[static_cast<std::size_t>(b)]);
  EXPECT_EQ(tips1, 1);  // the end on the sheet's edge is no tip
  EXPECT_TRUE(t1[static_cast<std::size_t>(d)] && !t1[static_cast<std::size_t>(c)]);
}

// Two cracks from one point 4° apart, the case that made plain Delaunay refinement pack
// ever smaller triangles into the corner.
struct Fan {
  Triangulation tri = square(1, 0.08);
  Fan() {
    const Vec2 o(0.3, 0.5);
    for (double deg : {0.0, 4.0}) {
      const double a = deg * M_PI / 180.0;
      tri.insert_cut(o, o + 0.4 * Vec2(std::cos(a), std::sin(a)), 1u, 1e-3);
    }
  }
};

SizingSpec fan_field(const MaterialMesh& m) {
  std::vector<Vec2> seeds;
  const std::vector<char> tips = crack_tips(m, 0);
  for (int v = 0; v < m.num_vertices(); ++v)
    if (tips[static_cast<std::size_t>(v)]) seeds.push_back(m.X.row(v));
  seeds.push_back(Vec2(0.3, 0.5));
  return remesh_sizing(options(), seeds);
}

double shortest_edge(const MaterialMesh& m) {
  double s = 1e300;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      s = std::min(s, (Vec2(m.X.row(m.F(f, k))) - Vec2(m.X.row(m.F(f, (k + 1) % 3)))).norm());
  return s;
}

double cut_length(const MaterialMesh& m) {
  double len = 0.0;
  for (const ConstrainedEdge& e : m.edges)
    if (is_cut_in_layer(e, 0)) len += (Vec2(m.X.row(e.va)) - Vec2(m.X.row(e.vb))).norm();
  return len;
}

TEST(Remesh, RefinementMeetsTheFieldKeepsOldVerticesAndMarksAndStopsAtKeepBelow) {
  Fan fan;
  const MaterialMesh before = fan.tri.extract();
  const SizingSpec h = fan_field(before);
  ASSERT_GT(oversized_faces(before, h, 0.0), 10);
  RefineOptions ro;
  ro.max_edge = 0.08;
  ro.keep_below = 0.5 * h.h_min;
  fan.tri.refine(ro, [&](const Vec2& p) { return h(p); });
  const MaterialMesh after = fan.tri.extract();
  EXPECT_GT(after.num_faces(), before.num_faces() + 100);
  // Every triangle meets the field at its centroid.
  EXPECT_EQ(oversized_faces(after, h, 1e-9), 0);
  // Old vertices stay where they were, by id, bit for bit; the area is the square's.
  std::map<std::int64_t, Vec2> old;
  for (int v = 0; v < before.num_vertices(); ++v)
    old[before.vertex_id[static_cast<std::size_t>(v)]] = before.X.row(v);
  int kept = 0;
  for (int v = 0; v < after.num_vertices(); ++v) {
    const auto it = old.find(after.vertex_id[static_cast<std::size_t>(v)]);
    if (it == old.end()) continue;
    ++kept;
    EXPECT_TRUE(Vec2(after.X.row(v)) == it->second) << "vertex " << it->first << " moved";
  }
  EXPECT_EQ(kept, before.num_vertices());
  EXPECT_NEAR(after.total_area(), 1.0, 1e-12);
  // The cuts are split, not lost: their pieces still add up to the two 0.4 m cracks.
  EXPECT_NEAR(cut_length(after), 0.8, 1e-9);
  EXPECT_NEAR(cut_length(before), 0.8, 1e-9);
  // The √2 bound holds for every triangle not finer than keep_below; the others lie in the
  // narrow wedge between the two cracks, and are few.
  int exempt = 0;
  for (int f = 0; f < after.num_faces(); ++f) {
    double angle = M_PI, shortest = 1e300;
    for (int k = 0; k < 3; ++k) {
      const Vec2 p = after.X.row(after.F(f, k)), q = after.X.row(after.F(f, (k + 1) % 3)),
                 r = after.X.row(after.F(f, (k + 2) % 3));
      shortest = std::min(shortest, (q - p).norm());
      angle = std::min(
          angle, std::acos(std::clamp((q - p).normalized().dot((r - p).normalized()), -1.0, 1.0)));
    }
    if (shortest < ro.keep_below) {
      ++exempt;
      continue;
    }
    EXPECT_GE(angle * 180.0 / M_PI, 20.7 - 1e-6) << "face " << f;
  }
  EXPECT_LT(exempt, after.num_faces() / 10);
  // Refinement made no edge shorter than the cuts already had, or than keep_below where the
  // 4° wedge is keep_below wide.
  EXPECT_GE(shortest_edge(after),
            std::min(shortest_edge(before), ro.keep_below * std::sin(4.0 * M_PI / 180.0)));
}

TEST(Remesh, KeepBelowSparesTheNarrowWedgeBetweenCracks) {
  // The control: without keep_below the same field splits the wedge's skinny triangles for
  // their shape too, and makes more of them.
  Fan plain, kept;
  const SizingSpec h = fan_field(plain.tri.extract());
  RefineOptions ro;
  ro.max_edge = 0.08;
  plain.tri.refine(ro, [&](const Vec2& p) { return h(p); });
  ro.keep_below = 0.5 * h.h_min;
  kept.tri.refine(ro, [&](const Vec2& p) { return h(p); });
  const MaterialMesh a = plain.tri.extract(), b = kept.tri.extract();
  EXPECT_GT(a.num_faces(), b.num_faces() + 50);
}

TEST(Remesh, ACutInLayer1LeavesLayer0JoinedBeforeAndAfterRefinement) {
  // A crack across the middle of a two-layer sheet, cut in layer 1 only: layer 1 splits into
  // two pieces along it, layer 0 keeps one node per vertex, and refinement (which splits the
  // crack's edges) changes neither.
  Triangulation tri = square(2, 0.08);
  tri.insert_cut(Vec2(0.0, 0.5), Vec2(1.0, 0.5), 0b10, 1e-3);
  int crack_vertices = 0;
  for (int pass = 0; pass < 2; ++pass) {
    const MaterialMesh m = tri.extract();
    const LayerTopology l0 = build_layer_topology(m, 0), l1 = build_layer_topology(m, 1);
    // Vertices on the crack, its ends on the sheet's edge included (the cut bends through
    // vertices within the snap distance, so they are found by their edges, not by y = 0.5).
    std::vector<char> touched(static_cast<std::size_t>(m.num_vertices()), 0);
    for (const ConstrainedEdge& e : m.edges) {
      if (!is_cut_in_layer(e, 1)) continue;
      EXPECT_FALSE(is_cut_in_layer(e, 0));
      touched[static_cast<std::size_t>(e.va)] = touched[static_cast<std::size_t>(e.vb)] = 1;
    }
    int on_crack = 0;
    for (char t : touched) on_crack += t;
    // The cut itself adds its two ends (and the vertices it snaps through); refinement then
    // splits its edges near the middle, where the field asks for min_edge.
    ASSERT_GE(on_crack, pass == 0 ? 2 : crack_vertices + 10);
    crack_vertices = on_crack;
    EXPECT_EQ(l0.num_nodes(), m.num_vertices()) << "pass " << pass;
    EXPECT_EQ(count_fragments(m, l0), 1);
    // Each crack vertex has a node on either side in layer 1.
    EXPECT_EQ(l1.num_nodes(), m.num_vertices() + on_crack) << "pass " << pass;
    EXPECT_EQ(count_fragments(m, l1), 2);
    if (pass == 0) {
      const SizingSpec h = remesh_sizing(options(), {Vec2(0.5, 0.5)});
      RefineOptions ro;
      ro.max_edge = 0.08;
      ro.keep_below = 0.5 * h.h_min;
      const int before = m.num_vertices();
      tri.refine(ro, [&](const Vec2& p) { return h(p); });
      ASSERT_GT(tri.extract().num_vertices(), before + 20);
    }
  }
}

TEST(Remesh, ANegativeKeepBelowIsRefused) {
  Triangulation tri = square(1, 0.2);
  RefineOptions ro;
  ro.keep_below = -1.0;
  EXPECT_THROW(tri.refine(ro), std::invalid_argument);
}

}  // namespace
}  // namespace lamina

namespace lamina {
namespace {

// A refine region's seeds (mesh.refine) stand for the region itself, seen from the sheet's box
// [0, 1]²: every point of the box is as far from the seeds as from the region, give or take
// spacing/√2, up to the reach; no seed lies outside the region; and a region far larger than
// the sheet costs seeds for the sheet's part only.
TEST(Sizing, RegionSeedsCoverTheirRegionToWithinHalfADiagonal) {
  Region circle;
  circle.kind = Region::Kind::Circle;
  circle.center = Vec2(0.5, 0.4);
  circle.radius = 0.085;
  Region box;
  box.box = {Vec2(0.1, 0.2), Vec2(0.33, 0.27)};
  // A circle of radius 50 m whose rim crosses the sheet at x ≈ 0.4, and a box that sticks out.
  Region huge;
  huge.kind = Region::Kind::Circle;
  huge.center = Vec2(50.4, 0.5);
  huge.radius = 50.0;
  Region sticking_out;
  sticking_out.box = {Vec2(-3.0, 0.6), Vec2(0.2, 9.0)};
  const double spacing = 0.004, reach = 0.3;
  const Vec2 lo(0.0, 0.0), hi(1.0, 1.0);
  std::mt19937 rng(5);
  for (const Region& r : {circle, box, huge, sticking_out}) {
    std::vector<Vec2> seeds;
    add_region_seeds(r, spacing, lo, hi, reach, seeds);
    // The part of the region within a spacing of the box, at one seed per spacing², and the
    // rim: at most 0.6 m² here, 38 K seeds.
    EXPECT_LT(seeds.size(), 40000u);
    const auto nearest = [&](const Vec2& p) {
      double d = std::numeric_limits<double>::infinity();
      for (const Vec2& s : seeds) d = std::min(d, (p - s).norm());
      return d;
    };
    const auto to_region = [&](const Vec2& p) {
      if (r.kind == Region::Kind::Circle) return std::max(0.0, (p - r.center).norm() - r.radius);
      const Vec2 q = p.cwiseMax(r.box[0]).cwiseMin(r.box[1]);
      return (p - q).norm();
    };
    for (const Vec2& s : seeds) EXPECT_LE(to_region(s), 1e-9) << s.transpose();
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int inside = 0, checked = 0;
    for (int k = 0; k < 1500; ++k) {
      const Vec2 p(u(rng), u(rng));
      const double d = nearest(p), exact = to_region(p);
      if (exact > reach) continue;
      ++checked;
      EXPECT_GE(d, exact - 1e-9);
      EXPECT_LE(d, exact + spacing / std::sqrt(2.0) + 1e-9) << p.transpose();
      inside += exact == 0.0;
    }
    EXPECT_GT(inside, 20);            // the sample reached into the region
    EXPECT_GT(checked, inside + 20);  // and around it
  }
  // A region thinner than the spacing still gets seeds along both of its sides.
  Region strip;
  strip.box = {Vec2(0.0, 0.5), Vec2(1.0, 0.501)};
  std::vector<Vec2> seeds;
  add_region_seeds(strip, spacing, lo, hi, reach, seeds);
  EXPECT_GE(seeds.size(), 2u * 250u);
}

}  // namespace
}  // namespace lamina
