#include "lamina/physics/bvh.hpp"

#include <gtest/gtest.h>

#include "lamina/core/rng.hpp"
#include "lamina/physics/closest_point_triangle.hpp"
#include "lamina/physics/segment_triangle.hpp"

namespace lamina {
namespace {

Vec3 random_point(Rng& rng, double lo, double hi) {
  const double x = rng.uniform(lo, hi), y = rng.uniform(lo, hi), z = rng.uniform(lo, hi);
  return Vec3(x, y, z);
}

/// Small random triangles scattered through the unit cube (|F| = n, no shared vertices).
void random_soup(Rng& rng, int n, Points3* V, Triangles* F) {
  V->resize(3 * n, 3);
  F->resize(n, 3);
  for (int f = 0; f < n; ++f) {
    const Vec3 c = random_point(rng, 0.0, 1.0);
    for (int k = 0; k < 3; ++k) {
      V->row(3 * f + k) = (c + random_point(rng, -0.1, 0.1)).transpose();
      (*F)(f, k) = 3 * f + k;
    }
  }
}

/// An n×n grid of unit squares in the plane z = 0, two triangles each, sharing vertices:
/// queries over a vertex or an edge are exact ties between several triangles.
void grid_mesh(int n, Points3* V, Triangles* F) {
  V->resize((n + 1) * (n + 1), 3);
  F->resize(2 * n * n, 3);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) V->row(j * (n + 1) + i) = Eigen::RowVector3d(i, j, 0.0);
  int f = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      F->row(f++) = Eigen::RowVector3i(a, b, c);
      F->row(f++) = Eigen::RowVector3i(a, c, d);
    }
}

/// The answer the BVH must reproduce: every triangle tried, lowest index wins ties.
BvhClosestHit brute_closest(const Points3& V, const Triangles& F, const Vec3& p) {
  BvhClosestHit best;
  for (int f = 0; f < F.rows(); ++f) {
    TriangleFeature feature;
    const Vec3 q = closest_point_triangle(p, V.row(F(f, 0)).transpose(), V.row(F(f, 1)).transpose(),
                                          V.row(F(f, 2)).transpose(), &feature);
    const double d2 = (p - q).squaredNorm();
    if (d2 < best.squared_distance) best = {f, q, d2, feature};
  }
  return best;
}

BvhSegmentHit brute_first_hit(const Points3& V, const Triangles& F, const Vec3& a, const Vec3& b) {
  BvhSegmentHit best;
  for (int f = 0; f < F.rows(); ++f) {
    double t = 0.0;
    if (segment_triangle_intersect(a, b, V.row(F(f, 0)).transpose(), V.row(F(f, 1)).transpose(),
                                   V.row(F(f, 2)).transpose(), &t) &&
        (best.triangle < 0 || t < best.t)) {
      best.triangle = f;
      best.t = t;
    }
  }
  return best;
}

TEST(ClosestPointTriangle, EachVoronoiRegion) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  using Kind = TriangleFeature::Kind;
  struct Case {
    Vec3 p, expected;
    Kind kind;
    int index;
  };
  const Case cases[] = {
      {Vec3(-1, -1, 1), a, Kind::Vertex, 0},
      {Vec3(2, -0.5, 0), b, Kind::Vertex, 1},
      {Vec3(-0.5, 2, -1), c, Kind::Vertex, 2},
      {Vec3(0.5, -1, 2), Vec3(0.5, 0, 0), Kind::Edge, 0},
      {Vec3(1, 1, 0.3), Vec3(0.5, 0.5, 0), Kind::Edge, 1},
      {Vec3(-1, 0.25, 0), Vec3(0, 0.25, 0), Kind::Edge, 2},
      {Vec3(0.2, 0.3, -5), Vec3(0.2, 0.3, 0), Kind::Face, 0},
  };
  for (const Case& k : cases) {
    TriangleFeature feature;
    const Vec3 q = closest_point_triangle(k.p, a, b, c, &feature);
    EXPECT_LT((q - k.expected).norm(), 1e-15) << k.p.transpose();
    EXPECT_EQ(feature.kind, k.kind) << k.p.transpose();
    EXPECT_EQ(feature.index, k.index) << k.p.transpose();
  }
}

TEST(ClosestPointTriangle, CollinearCornersUseTheNearestEdge) {
  const Vec3 q =
      closest_point_triangle(Vec3(1.5, 1, 0), Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), nullptr);
  EXPECT_LT((q - Vec3(1.5, 0, 0)).norm(), 1e-15);
  const Vec3 r =
      closest_point_triangle(Vec3(3, 2, 0), Vec3(1, 1, 1), Vec3(1, 1, 1), Vec3(1, 1, 1), nullptr);
  EXPECT_EQ(r, Vec3(1, 1, 1));
}

TEST(SegmentTriangle, HitsMissesAndParallel) {
  const Vec3 p0(0, 0, 0), p1(1, 0, 0), p2(0, 1, 0);
  double t = -1.0;
  ASSERT_TRUE(
      segment_triangle_intersect(Vec3(0.25, 0.25, 1), Vec3(0.25, 0.25, -3), p0, p1, p2, &t));
  EXPECT_DOUBLE_EQ(t, 0.25);
  EXPECT_FALSE(
      segment_triangle_intersect(Vec3(0.25, 0.25, 1), Vec3(0.25, 0.25, 0.5), p0, p1, p2, &t));
  EXPECT_FALSE(segment_triangle_intersect(Vec3(0.8, 0.8, 1), Vec3(0.8, 0.8, -1), p0, p1, p2, &t));
  EXPECT_FALSE(segment_triangle_intersect(Vec3(-1, 0.1, 0), Vec3(2, 0.1, 0), p0, p1, p2, &t));
  // Through the shared edge of two triangles: at least one of them reports it.
  const Vec3 q(0.5, 0.5, 0);
  ASSERT_TRUE(segment_triangle_intersect(q + Vec3::UnitZ(), q - Vec3::UnitZ(), p0, p1, p2, &t));
  EXPECT_DOUBLE_EQ(t, 0.5);
}

TEST(TriangleBvh, ClosestPointMatchesBruteForceOnRandomQueries) {
  Rng rng(20240611);
  Points3 V;
  Triangles F;
  random_soup(rng, 300, &V, &F);
  const TriangleBvh bvh(V, F);
  ASSERT_EQ(bvh.num_triangles(), 300);
  for (int q = 0; q < 2000; ++q) {
    const Vec3 p = random_point(rng, -0.5, 1.5);
    const BvhClosestHit fast = bvh.closest_point(p), slow = brute_closest(V, F, p);
    ASSERT_EQ(fast.triangle, slow.triangle) << "query " << q;
    EXPECT_EQ(fast.squared_distance, slow.squared_distance);
    EXPECT_EQ(fast.point, slow.point);
    EXPECT_EQ(fast.feature.kind, slow.feature.kind);
  }
}

TEST(TriangleBvh, TiesGoToTheLowestTriangleIndex) {
  Points3 V;
  Triangles F;
  grid_mesh(8, &V, &F);
  const TriangleBvh bvh(V, F);
  Rng rng(7);
  int ties = 0;
  for (int j = 0; j <= 8; ++j)
    for (int i = 0; i <= 8; ++i) {
      // Above a grid vertex (up to six triangles tie) and above an edge midpoint.
      for (const Vec3& p : {Vec3(i, j, 0.3), Vec3(i + 0.5, j, 0.7)}) {
        const BvhClosestHit fast = bvh.closest_point(p), slow = brute_closest(V, F, p);
        ASSERT_EQ(fast.triangle, slow.triangle) << p.transpose();
        EXPECT_EQ(fast.squared_distance, slow.squared_distance);
        ties += fast.feature.kind != TriangleFeature::Kind::Face;
      }
    }
  EXPECT_GT(ties, 100);
  for (int q = 0; q < 500; ++q) {
    const Vec3 p(rng.uniform(-1, 9), rng.uniform(-1, 9), rng.uniform(-1, 1));
    EXPECT_EQ(bvh.closest_point(p).triangle, brute_closest(V, F, p).triangle);
  }
}

TEST(TriangleBvh, FirstHitMatchesBruteForceOnRandomSegments) {
  Rng rng(99);
  Points3 V;
  Triangles F;
  random_soup(rng, 300, &V, &F);
  const TriangleBvh bvh(V, F);
  int hits = 0;
  for (int q = 0; q < 2000; ++q) {
    const Vec3 a = random_point(rng, -0.5, 1.5), b = random_point(rng, -0.5, 1.5);
    const BvhSegmentHit fast = bvh.first_hit(a, b), slow = brute_first_hit(V, F, a, b);
    ASSERT_EQ(fast.triangle, slow.triangle) << "segment " << q;
    if (fast.triangle < 0) continue;
    ++hits;
    EXPECT_EQ(fast.t, slow.t);
    EXPECT_LT((fast.point - (a + fast.t * (b - a))).norm(), 1e-15);
  }
  EXPECT_GT(hits, 200);
}

TEST(TriangleBvh, EmptyTreeFindsNothing) {
  const TriangleBvh bvh;
  EXPECT_EQ(bvh.closest_point(Vec3::Zero()).triangle, -1);
  EXPECT_EQ(bvh.first_hit(Vec3::Zero(), Vec3::Ones()).triangle, -1);
}

}  // namespace
}  // namespace lamina
