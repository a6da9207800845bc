// Random cuts in a refined square, with refinement between batches of cuts (issue 9).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <random>
#include <set>
#include <unordered_map>
#include <vector>

#include "geometry/mesh_fixtures.hpp"
#include "geometry/random_cuts.hpp"
#include "lamina/geometry/triangulation.hpp"
#include "lamina/mesh/invariants.hpp"
#include "lamina/mesh/layer_topology.hpp"

namespace lamina {
namespace {

using test::CutSquare;
using test::DrawOrder;
using test::expect_same_mesh;
using test::RandomCut;

constexpr double kPi = 3.14159265358979323846;
constexpr double kSnap = 1e-3;
/// fracture.min_crack_angle_deg's default.
constexpr double kMinCrackAngleDeg = 11.25;
/// The refinement's shape bound b = 0.125 as an angle: asin(√0.125) = 20.705°.
const double kShapeBoundDeg = std::asin(std::sqrt(0.125)) * 180.0 / kPi;

/// Row of each stable id in the mesh.
std::unordered_map<std::int64_t, int> rows_by_id(const MaterialMesh& m) {
  std::unordered_map<std::int64_t, int> row;
  for (int i = 0; i < m.num_vertices(); ++i) row[m.vertex_id[i]] = i;
  return row;
}

/// Smallest angle (degrees) between two consecutive constrained edges around vertex v; 360
/// when fewer than two constrained edges meet there.
double smallest_constraint_angle_deg(const MaterialMesh& m, int v) {
  std::vector<double> dir;
  for (const ConstrainedEdge& e : m.edges) {
    if (e.va != v && e.vb != v) continue;
    const int u = e.va == v ? e.vb : e.va;
    dir.push_back(std::atan2(m.X(u, 1) - m.X(v, 1), m.X(u, 0) - m.X(v, 0)));
  }
  if (dir.size() < 2) return 360.0;
  std::sort(dir.begin(), dir.end());
  double smallest = dir.front() + 2.0 * kPi - dir.back();
  for (std::size_t k = 1; k < dir.size(); ++k) smallest = std::min(smallest, dir[k] - dir[k - 1]);
  return smallest * 180.0 / kPi;
}

/// Distance from vertex v to the nearest other vertex.
double nearest_other_vertex(const MaterialMesh& m, int v) {
  double best = std::numeric_limits<double>::infinity();
  for (int u = 0; u < m.num_vertices(); ++u)
    if (u != v) best = std::min(best, (m.X.row(u) - m.X.row(v)).norm());
  return best;
}

/// Interior angle (degrees) of face f at its corner k.
double corner_angle_deg(const MaterialMesh& m, int f, int k) {
  const Vec2 p = m.X.row(m.F(f, k)).transpose();
  const Vec2 a = m.X.row(m.F(f, (k + 1) % 3)).transpose() - p;
  const Vec2 b = m.X.row(m.F(f, (k + 2) % 3)).transpose() - p;
  return std::atan2(std::abs(a.x() * b.y() - a.y() * b.x()), a.dot(b)) * 180.0 / kPi;
}

TEST(RandomCuts, Seed14RefinesAfter300CutsAsTheIssueDrewThem) {
  // The program of issue 9 drew the start as Vec2(u(rng), u(rng)), which g++ evaluates right
  // to left: y first. Before the fix the refine after cut 300 never returned.
  CutSquare s(14, DrawOrder::YFirst);
  for (int k = 1; k <= 300; ++k) {
    s.cut();
    if (k % 100 == 0) s.refine();
  }
  const MaterialMesh m = s.t.extract();
  const InvariantReport r = check_material_mesh(m, 2, 1.0);
  EXPECT_TRUE(r.ok()) << r.summary();
  EXPECT_LE(m.max_edge_length(), 0.03);
}

/// extract_after keeps the faces a cut left alone and merges in the ones it made: its arrays
/// are those of a whole extraction after every single cut, after runs of 10 cuts extracted
/// one after the other, and after refinement. A coarsening removes vertices, so the mesh is
/// then extracted whole, again with the same arrays.
TEST(RandomCuts, ExtractingWhatTheCutsChangedGivesTheWholeExtraction) {
  CutSquare s(11, DrawOrder::XFirst);
  MaterialMesh previous = s.t.extract();
  int local_count = 0;
  for (int k = 1; k <= 240; ++k) {
    SCOPED_TRACE("cut " + std::to_string(k));
    s.cut();
    if (k % 120 == 0) s.refine();
    bool local = false;
    previous = s.t.extract_after(previous, &local);
    local_count += local ? 1 : 0;
    // Every cut for the first 60, then every 10th: the runs between take their rows from
    // extract_after alone.
    if (k <= 60 || k % 10 == 0) {
      const MaterialMesh whole = s.t.extract();
      expect_same_mesh(previous, whole);
      if (::testing::Test::HasFailure()) return;
    }
  }
  EXPECT_EQ(local_count, 240);

  // Coarsening: the vertices on no constraint, tried under a field twice as coarse.
  const std::set<int> on_constraint = [&] {
    std::set<int> v;
    for (const ConstrainedEdge& e : previous.edges) v.insert({e.va, e.vb});
    return v;
  }();
  std::vector<std::int64_t> candidates;
  for (int v = 0; v < previous.num_vertices(); ++v)
    if (on_constraint.count(v) == 0) candidates.push_back(previous.vertex_id[v]);
  RefineOptions coarse;
  coarse.max_edge = 0.06;
  const CoarsenResult r = s.t.coarsen(candidates, coarse);
  ASSERT_FALSE(r.removed.empty());
  bool local = true;
  const MaterialMesh after = s.t.extract_after(previous, &local);
  EXPECT_FALSE(local);
  expect_same_mesh(after, s.t.extract());
  // And the cuts after it are local again.
  s.cut();
  const MaterialMesh next = s.t.extract_after(after, &local);
  EXPECT_TRUE(local);
  expect_same_mesh(next, s.t.extract());
}

/// 500 cuts, each followed by the checks of every invariant, with a refine after every 100.
TEST(RandomCuts, FiveHundredCutsKeepEveryInvariant) {
  CutSquare s(7, DrawOrder::XFirst);
  MaterialMesh before = s.t.extract();
  int checked_new = 0, checked_edges = 0, checked_small_corners = 0;
  double closest_new = std::numeric_limits<double>::infinity();
  double sharpest_new = 360.0;
  for (int k = 1; k <= 500; ++k) {
    const std::set<std::int64_t> old_ids(before.vertex_id.begin(), before.vertex_id.end());
    const RandomCut c = s.cut();
    const MaterialMesh m = s.t.extract();
    SCOPED_TRACE("cut " + std::to_string(k));
    // The cut marked only the faces around it: the marks are those of a whole marking.
    ASSERT_TRUE(s.t.domain_marks_hold());

    // Orientation, area, manifoldness, marks that fit the layers; manifold per layer. The
    // whole-mesh checks run after every 10th cut, the checks of what the cut made after each.
    if (k % 10 == 0) {
      const InvariantReport r = check_material_mesh(m, 2, 1.0);
      ASSERT_TRUE(r.ok()) << r.summary();
      for (int l = 0; l < 2; ++l) {
        const InvariantReport lr = check_layer_topology(m, build_layer_topology(m, l), l);
        ASSERT_TRUE(lr.ok()) << "layer " << l << ": " << lr.summary();
      }
    }

    // Every piece of the cut inside the sheet is a constrained edge cut in the cut's layers.
    const std::unordered_map<std::int64_t, int> row = rows_by_id(m);
    for (std::size_t i = 0; i + 1 < c.ids.size(); ++i) {
      const auto a = row.find(c.ids[i]), b = row.find(c.ids[i + 1]);
      if (a == row.end() || b == row.end()) continue;  // a piece outside the sheet
      const int va = std::min(a->second, b->second), vb = std::max(a->second, b->second);
      const auto e = std::find_if(m.edges.begin(), m.edges.end(), [&](const ConstrainedEdge& x) {
        return x.va == va && x.vb == vb;
      });
      ASSERT_NE(e, m.edges.end()) << "piece " << i << " of the cut is not a constrained edge";
      if (e->kind != EdgeKind::Boundary) {
        EXPECT_EQ(e->layer_mask & c.mask, c.mask) << "piece " << i;
      }
      ++checked_edges;
    }

    // Vertices this cut made (crossings, and ends that did not snap): at least the snap
    // distance from every other vertex, and no two constraints at a sharp angle there.
    for (std::size_t i = 0; i < c.ids.size(); ++i) {
      const auto it = row.find(c.ids[i]);
      if (it == row.end() || old_ids.count(c.ids[i]) != 0) continue;
      const int v = it->second;
      const Vec2 x = m.X.row(v).transpose();
      const bool end = i == 0 || i + 1 == c.ids.size();
      if (end && x != (i == 0 ? c.a : c.b)) continue;  // a snapped end
      const double d = nearest_other_vertex(m, v);
      closest_new = std::min(closest_new, d);
      EXPECT_GE(d, kSnap * (1 - 1e-9)) << "new vertex " << c.ids[i] << " at " << x.transpose();
      // insert_cut does not refuse a shallow crossing (fracture refuses such branches, DESIGN
      // §5.5), so this bound is measured on this sequence: 22.6° with the fix, 9.7° before it.
      const double angle = smallest_constraint_angle_deg(m, v);
      EXPECT_GE(angle, kMinCrackAngleDeg) << "new vertex " << c.ids[i] << " at " << x.transpose();
      sharpest_new = std::min(sharpest_new, angle);
      ++checked_new;
    }

    if (k % 100 == 0) {
      s.refine();
      const MaterialMesh g = s.t.extract();
      const InvariantReport gr = check_material_mesh(g, 2, 1.0);
      ASSERT_TRUE(gr.ok()) << "after refine: " << gr.summary();
      for (int l = 0; l < 2; ++l) {
        const InvariantReport lr = check_layer_topology(g, build_layer_topology(g, l), l);
        ASSERT_TRUE(lr.ok()) << "after refine, layer " << l << ": " << lr.summary();
      }
      EXPECT_LE(g.max_edge_length(), 0.03);
      // A triangle angle below the shape bound only where two constraints meet at < 60°,
      // which Delaunay refinement cannot improve.
      for (int f = 0; f < g.num_faces(); ++f)
        for (int q = 0; q < 3; ++q) {
          if (corner_angle_deg(g, f, q) >= kShapeBoundDeg) continue;
          ++checked_small_corners;
          EXPECT_LT(smallest_constraint_angle_deg(g, g.F(f, q)), 60.0)
              << "face " << f << " corner " << q << " angle " << corner_angle_deg(g, f, q);
        }
      before = g;
    } else {
      before = m;
    }
  }
  std::cout << "500 cuts: " << before.num_faces() << " faces; " << checked_edges
            << " cut pieces and " << checked_new << " new vertices checked; closest new vertex "
            << closest_new << " m from another; sharpest constraint angle at a new vertex "
            << sharpest_new << "°; " << checked_small_corners << " corners below " << kShapeBoundDeg
            << "°\n";
  EXPECT_GT(checked_new, 200);
}

}  // namespace
}  // namespace lamina
