#pragma once
/// Plain 2D polygon predicates in material space (no CGAL): orientation, containment,
/// segment intersection and the simple-polygon test the scene validation needs.
/// A polygon is a closed ring of points; the last point connects back to the first.
#include <optional>
#include <utility>
#include <vector>

#include "lamina/core/types.hpp"

namespace lamina {

/// Twice the signed area of triangle (a, b, c): > 0 when counter-clockwise.
double orient2d(const Vec2& a, const Vec2& b, const Vec2& c);

/// Signed area of a polygon (shoelace): > 0 when counter-clockwise.
double signed_area(const std::vector<Vec2>& polygon);

/// Area centroid of a polygon with non-zero area.
Vec2 polygon_centroid(const std::vector<Vec2>& polygon);

/// Whether p lies inside the polygon (even–odd rule). Points on the boundary may go either
/// way; test them with distance_to_boundary first when that matters.
bool point_in_polygon(const Vec2& p, const std::vector<Vec2>& polygon);

/// Distance from p to the segment a–b.
double point_segment_distance(const Vec2& p, const Vec2& a, const Vec2& b);

/// Distance from p to the nearest edge of the polygon.
double distance_to_boundary(const Vec2& p, const std::vector<Vec2>& polygon);

/// Whether the closed segments a–b and c–d share a point (touching and collinear overlap
/// count).
bool segments_intersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d);

/// The first pair of edges (i, j), i < j, that makes the polygon non-simple: two edges that
/// are not neighbours and touch, or neighbours that fold back onto each other, or a repeated
/// vertex. Edge i runs from point i to point i+1. Empty when the polygon is simple. O(n²).
std::optional<std::pair<int, int>> find_self_intersection(const std::vector<Vec2>& polygon);

/// Whether any edge of polygon a touches any edge of polygon b.
bool boundaries_intersect(const std::vector<Vec2>& a, const std::vector<Vec2>& b);

}  // namespace lamina
