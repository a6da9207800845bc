// Polygon predicates used by scene validation, against cases worked out by hand.
#include <gtest/gtest.h>

#include "lamina/geometry/polygon.hpp"

namespace lamina {
namespace {

const std::vector<Vec2> kSquare{Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)};

TEST(Polygon, SignedAreaAndCentroid) {
  EXPECT_DOUBLE_EQ(signed_area(kSquare), 1.0);
  const std::vector<Vec2> cw(kSquare.rbegin(), kSquare.rend());
  EXPECT_DOUBLE_EQ(signed_area(cw), -1.0);
  EXPECT_TRUE(polygon_centroid(kSquare).isApprox(Vec2(0.5, 0.5)));
  const std::vector<Vec2> tri{Vec2(10, 10), Vec2(13, 10), Vec2(10, 13)};
  EXPECT_DOUBLE_EQ(signed_area(tri), 4.5);
  EXPECT_TRUE(polygon_centroid(tri).isApprox(Vec2(11, 11)));
}

TEST(Polygon, PointInPolygonAndDistance) {
  EXPECT_TRUE(point_in_polygon(Vec2(0.5, 0.5), kSquare));
  EXPECT_FALSE(point_in_polygon(Vec2(1.5, 0.5), kSquare));
  EXPECT_FALSE(point_in_polygon(Vec2(-0.1, 0.5), kSquare));
  // An L shape: the notch at the top right is outside.
  const std::vector<Vec2> ell{Vec2(0, 0), Vec2(2, 0), Vec2(2, 1),
                              Vec2(1, 1), Vec2(1, 2), Vec2(0, 2)};
  EXPECT_TRUE(point_in_polygon(Vec2(0.5, 1.5), ell));
  EXPECT_FALSE(point_in_polygon(Vec2(1.5, 1.5), ell));
  EXPECT_DOUBLE_EQ(distance_to_boundary(Vec2(0.5, 0.25), kSquare), 0.25);
  EXPECT_DOUBLE_EQ(distance_to_boundary(Vec2(2, 2), kSquare), std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(point_segment_distance(Vec2(0, 1), Vec2(-1, 0), Vec2(1, 0)), 1.0);
}

TEST(Polygon, SegmentIntersection) {
  EXPECT_TRUE(segments_intersect(Vec2(0, 0), Vec2(1, 1), Vec2(0, 1), Vec2(1, 0)));  // cross
  EXPECT_TRUE(
      segments_intersect(Vec2(0, 0), Vec2(1, 0), Vec2(1, 0), Vec2(2, 5)));  // touch at an end
  EXPECT_TRUE(segments_intersect(Vec2(0, 0), Vec2(2, 0), Vec2(1, 0), Vec2(3, 0)));  // overlap
  EXPECT_TRUE(segments_intersect(Vec2(0, 0), Vec2(2, 0), Vec2(1, 0), Vec2(1, 1)));  // T
  EXPECT_FALSE(
      segments_intersect(Vec2(0, 0), Vec2(1, 0), Vec2(2, 0), Vec2(3, 0)));  // collinear apart
  EXPECT_FALSE(segments_intersect(Vec2(0, 0), Vec2(1, 0), Vec2(0, 1), Vec2(1, 1)));  // parallel
  EXPECT_FALSE(segments_intersect(Vec2(0, 0), Vec2(1, 1), Vec2(2, 0), Vec2(1.6, 0.5)));
}

TEST(Polygon, SelfIntersection) {
  EXPECT_FALSE(find_self_intersection(kSquare));
  const std::vector<Vec2> bowtie{Vec2(0, 0), Vec2(1, 1), Vec2(1, 0), Vec2(0, 1)};
  const auto bad = find_self_intersection(bowtie);
  ASSERT_TRUE(bad);
  EXPECT_EQ(*bad, std::make_pair(0, 2));
  const std::vector<Vec2> repeated{Vec2(0, 0), Vec2(1, 0), Vec2(1, 0), Vec2(0, 1)};
  EXPECT_TRUE(find_self_intersection(repeated));
  // A spike that doubles back along its own edge.
  const std::vector<Vec2> spike{Vec2(0, 0), Vec2(2, 0), Vec2(1, 0), Vec2(1, 1)};
  EXPECT_TRUE(find_self_intersection(spike));
  // A vertex touching a non-adjacent edge.
  const std::vector<Vec2> pinch{Vec2(0, 0), Vec2(2, 0), Vec2(2, 2), Vec2(1, 0), Vec2(0, 2)};
  EXPECT_TRUE(find_self_intersection(pinch));
}

TEST(Polygon, BoundariesIntersect) {
  const std::vector<Vec2> inner{Vec2(0.2, 0.2), Vec2(0.8, 0.2), Vec2(0.5, 0.8)};
  const std::vector<Vec2> across{Vec2(0.5, 0.5), Vec2(1.5, 0.5), Vec2(1.5, 0.8)};
  EXPECT_FALSE(boundaries_intersect(kSquare, inner));
  EXPECT_TRUE(boundaries_intersect(kSquare, across));
}

}  // namespace
}  // namespace lamina
