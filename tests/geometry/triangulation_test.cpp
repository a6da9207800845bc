#include "lamina/geometry/triangulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>

#include "geometry/mesh_fixtures.hpp"
#include "lamina/core/error.hpp"
#include "lamina/core/hash.hpp"
#include "lamina/mesh/invariants.hpp"

namespace lamina {
namespace {

// b = 0.125 is sin² of the smallest angle: asin(√0.125) = 20.705°.
constexpr double kMinAngleDeg = 20.7;

TEST(Triangulation, StableIdsFollowInsertionOrderBeforeRefinement) {
  const Domain d = test::unit_square();
  const Triangulation t(d, 1);
  const MaterialMesh m = t.extract();
  ASSERT_EQ(m.num_vertices(), 4);
  EXPECT_EQ(m.num_faces(), 2);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(m.vertex_id[i], i);
    EXPECT_EQ(m.X(i, 0), d.outline[i].x());
    EXPECT_EQ(m.X(i, 1), d.outline[i].y());
  }
  ASSERT_EQ(m.edges.size(), 4u);
  for (const ConstrainedEdge& e : m.edges) {
    EXPECT_EQ(e.kind, EdgeKind::Boundary);
    EXPECT_EQ(e.layer_mask, 0u);
    EXPECT_LT(e.va, e.vb);
  }
  EXPECT_NEAR(m.total_area(), 1.0, 1e-15);
}

TEST(Triangulation, SquareMeetsShapeAndSizeBounds) {
  Triangulation t(test::unit_square(), 1);
  RefineOptions opt;
  opt.max_edge = 0.05;
  t.refine(opt);
  const MaterialMesh m = t.extract();
  std::cout << "square max_edge 0.05: " << m.num_faces() << " triangles, " << m.num_vertices()
            << " vertices, min angle " << m.min_angle_deg() << "°, longest edge "
            << m.max_edge_length() << "\n";
  EXPECT_GE(m.min_angle_deg(), kMinAngleDeg);
  EXPECT_LE(m.max_edge_length(), opt.max_edge);
  EXPECT_NEAR(m.total_area(), 1.0, 1e-12);
  // A uniform mesh of edge ≤ 0.05 needs at least 1 / (√3/4 · 0.05²) ≈ 924 triangles.
  EXPECT_GE(m.num_faces(), 924);
  EXPECT_LE(m.num_faces(), 4000);
  const InvariantReport r = check_material_mesh(m, 1, 1.0);
  EXPECT_TRUE(r.ok()) << r.summary();
}

TEST(Triangulation, LShapeWithHoleMeetsShapeAndSizeBounds) {
  const Domain d = test::l_shape_with_hole();
  const double area = 3.0 - 0.25;  // the L minus the hole
  Triangulation t(d, 1);
  RefineOptions opt;
  opt.max_edge = 0.08;
  t.refine(opt);
  const MaterialMesh m = t.extract();
  std::cout << "L with hole max_edge 0.08: " << m.num_faces() << " triangles, min angle "
            << m.min_angle_deg() << "°\n";
  EXPECT_GE(m.min_angle_deg(), kMinAngleDeg);
  EXPECT_LE(m.max_edge_length(), opt.max_edge);
  EXPECT_NEAR(m.total_area(), area, 1e-12 * area);
  // No face inside the hole or in the missing quadrant.
  for (int f = 0; f < m.num_faces(); ++f) {
    const Vec2 c = (m.X.row(m.F(f, 0)) + m.X.row(m.F(f, 1)) + m.X.row(m.F(f, 2))) / 3.0;
    EXPECT_FALSE(test::inside(d.holes[0], c)) << "face " << f << " in the hole";
    EXPECT_TRUE(test::inside(d.outline, c)) << "face " << f << " outside the outline";
  }
  // The boundary is 8 + 2 m of outline and hole; every boundary edge is ≤ max_edge.
  double boundary = 0.0;
  for (const ConstrainedEdge& e : m.edges) {
    EXPECT_EQ(e.kind, EdgeKind::Boundary);
    boundary += (m.X.row(e.va) - m.X.row(e.vb)).norm();
  }
  EXPECT_NEAR(boundary, 10.0, 1e-12);
  const InvariantReport r = check_material_mesh(m, 1, area);
  EXPECT_TRUE(r.ok()) << r.summary();
}

TEST(Triangulation, SizingFieldGradesTowardsAPoint) {
  const Vec2 c(0.5, 0.5);
  const double h_min = 0.01, h_max = 0.2;
  const SizingField h = [&](const Vec2& p) {
    return std::min(h_max, h_min + 0.5 * (p - c).norm());
  };
  RefineOptions opt;
  opt.max_edge = h_max;
  Triangulation graded(test::unit_square(), 1);
  graded.refine(opt, h);
  const MaterialMesh g = graded.extract();

  // Mean longest edge of faces near the point and far from it.
  double near_sum = 0, far_sum = 0;
  int near_n = 0, far_n = 0;
  for (int f = 0; f < g.num_faces(); ++f) {
    const Vec2 m = (g.X.row(g.F(f, 0)) + g.X.row(g.F(f, 1)) + g.X.row(g.F(f, 2))) / 3.0;
    double longest = 0;
    for (int k = 0; k < 3; ++k)
      longest = std::max(longest, (g.X.row(g.F(f, k)) - g.X.row(g.F(f, (k + 1) % 3))).norm());
    // Every face honours h at its centroid.
    EXPECT_LE(longest, h(m) * (1 + 1e-12));
    if ((m - c).norm() < 0.03) {
      near_sum += longest;
      ++near_n;
    } else if ((m - c).norm() > 0.4) {
      far_sum += longest;
      ++far_n;
    }
  }
  ASSERT_GT(near_n, 10);
  ASSERT_GT(far_n, 10);
  const double near_mean = near_sum / near_n, far_mean = far_sum / far_n;
  std::cout << "graded: " << g.num_faces() << " triangles (near mean edge " << near_mean << ", far "
            << far_mean << ")\n";
  EXPECT_LE(near_mean, 0.025);
  EXPECT_GE(far_mean, 4 * near_mean);
  // A uniform mesh at h_min needs at least 1 / (√3/4 · h_min²) ≈ 23094 triangles (the slow
  // test meshes it: about 50k).
  EXPECT_LT(g.num_faces() * 10, 1.0 / (std::sqrt(3.0) / 4 * h_min * h_min));
  EXPECT_GE(g.min_angle_deg(), kMinAngleDeg);
  EXPECT_NEAR(g.total_area(), 1.0, 1e-12);
  EXPECT_TRUE(check_material_mesh(g, 1, 1.0).ok());
}

TEST(Triangulation, RefinementKeepsExistingVertices) {
  Triangulation t(test::l_shape_with_hole(), 1);
  RefineOptions opt;
  opt.max_edge = 0.3;
  t.refine(opt);
  const MaterialMesh before = t.extract();
  opt.max_edge = 0.1;
  t.refine(opt, [](const Vec2& p) { return 0.02 + 0.2 * std::abs(p.x() - 1.0); });
  const MaterialMesh after = t.extract();
  ASSERT_GT(after.num_vertices(), 2 * before.num_vertices());

  std::map<std::int64_t, int> row_after;
  for (int i = 0; i < after.num_vertices(); ++i) row_after[after.vertex_id[i]] = i;
  const std::int64_t max_before = before.vertex_id.back();
  for (int i = 0; i < before.num_vertices(); ++i) {
    const auto it = row_after.find(before.vertex_id[i]);
    ASSERT_NE(it, row_after.end()) << "vertex id " << before.vertex_id[i] << " vanished";
    EXPECT_EQ(after.X(it->second, 0), before.X(i, 0));
    EXPECT_EQ(after.X(it->second, 1), before.X(i, 1));
  }
  // New vertices get ids after every old one; rows stay sorted by id.
  int fresh = 0;
  for (int i = 0; i < after.num_vertices(); ++i) {
    if (i > 0) {
      EXPECT_LT(after.vertex_id[i - 1], after.vertex_id[i]);
    }
    fresh += after.vertex_id[i] > max_before;
  }
  EXPECT_EQ(fresh, after.num_vertices() - before.num_vertices());
  EXPECT_TRUE(check_material_mesh(after, 1, 2.75).ok());
}

/// A mesh with a notch, a refinement, a cut across the notch and a second refinement.
MaterialMesh build_busy_mesh() {
  Domain d = test::unit_square();
  d.notches = {{Vec2(0.0, 0.5), Vec2(0.6, 0.5)}};
  Triangulation t(d, 2);
  RefineOptions opt;
  opt.max_edge = 0.08;
  t.refine(opt);
  t.insert_cut(Vec2(0.3, 0.2), Vec2(0.35, 0.8), 0b01, 1e-3);
  t.refine(opt, [](const Vec2& p) { return 0.01 + 0.3 * (p - Vec2(0.3, 0.5)).norm(); });
  return t.extract();
}

TEST(Triangulation, ExtractionIsDeterministic) {
  const MaterialMesh a = build_busy_mesh();
  const MaterialMesh b = build_busy_mesh();
  ASSERT_GT(a.num_faces(), 100);
  test::expect_same_mesh(a, b);
  if (::testing::Test::HasFatalFailure()) return;
  // Canonical layout: faces start at their smallest vertex and are sorted; edges sorted.
  for (int f = 0; f < a.num_faces(); ++f) {
    EXPECT_LT(a.F(f, 0), a.F(f, 1));
    EXPECT_LT(a.F(f, 0), a.F(f, 2));
    if (f > 0) {
      const auto prev = std::make_tuple(a.F(f - 1, 0), a.F(f - 1, 1), a.F(f - 1, 2));
      EXPECT_LT(prev, std::make_tuple(a.F(f, 0), a.F(f, 1), a.F(f, 2)));
    }
  }
  for (std::size_t i = 1; i < a.edges.size(); ++i)
    EXPECT_LT(std::make_pair(a.edges[i - 1].va, a.edges[i - 1].vb),
              std::make_pair(a.edges[i].va, a.edges[i].vb));
  EXPECT_TRUE(check_material_mesh(a, 2, 1.0).ok()) << check_material_mesh(a, 2, 1.0).summary();
  // The faces tile the unit square exactly (the notch and cut add no area).
  EXPECT_NEAR(a.total_area(), 1.0, 1e-12);
  // And the bytes are the ones recorded, as every process and build of this code makes
  // them (release and the sanitizer build alike: no FMA, no address-dependent order). Rows
  // in descending stable-id order pass every check above but fail here. A deliberate change
  // of the triangulation's output (refinement, CGAL) changes the value: check the new mesh,
  // then record it.
  const std::string bytes(reinterpret_cast<const char*>(a.X.data()), a.X.size() * sizeof(double));
  const std::string faces(reinterpret_cast<const char*>(a.F.data()), a.F.size() * sizeof(int));
  EXPECT_EQ(a.num_faces(), 1228);
  EXPECT_EQ(a.num_vertices(), 650);
  EXPECT_EQ(hex64(fnv1a64(bytes) ^ (fnv1a64(faces) * 31)), "2561a9c3e38cecb0");
}

TEST(Triangulation, RejectsBadInput) {
  Domain two_points;
  two_points.outline = {{0, 0}, {1, 0}};
  EXPECT_THROW(Triangulation(two_points, 1), Error);
  EXPECT_THROW(Triangulation(test::unit_square(), 0), Error);
  EXPECT_THROW(Triangulation(test::unit_square(), 33), Error);
  Triangulation t(test::unit_square(), 2);
  EXPECT_THROW(t.insert_cut(Vec2(0.2, 0.2), Vec2(0.8, 0.8), 0, 1e-3), std::invalid_argument);
  EXPECT_THROW(t.insert_cut(Vec2(0.2, 0.2), Vec2(0.8, 0.8), 0b100, 1e-3), std::invalid_argument);
  RefineOptions opt;
  opt.max_edge = 0.0;
  EXPECT_THROW(t.refine(opt), std::invalid_argument);
  opt.max_edge = 0.1;
  opt.shape_bound_b = 0.5;
  EXPECT_THROW(t.refine(opt), std::invalid_argument);
  opt.shape_bound_b = 0.125;
  EXPECT_THROW(t.refine(opt, [](const Vec2&) { return -1.0; }), std::invalid_argument);
  // After the refused calls the triangulation is still the plain square.
  EXPECT_EQ(t.extract().num_vertices(), 4);
}

}  // namespace
}  // namespace lamina
