#pragma once
/// The point of a triangle closest to a query point, and which feature (vertex, edge or
/// face) it lies on — the feature picks the pseudo-normal that signs mesh distances.
#include "lamina/core/types.hpp"

namespace lamina {

/// Where on a triangle (a, b, c) a closest point lies. Edge k joins corner k to corner
/// (k + 1) mod 3: edge 0 = ab, edge 1 = bc, edge 2 = ca.
struct TriangleFeature {
  enum class Kind { Vertex, Edge, Face };
  Kind kind = Kind::Face;
  int index = 0;  ///< corner (Vertex) or edge (Edge) number; 0 for Face
};

/// The point of triangle (a, b, c) closest to p, found by the Voronoi regions of its
/// vertices, edges and face (Ericson, Real-Time Collision Detection §5.1.5). A degenerate
/// triangle (collinear corners) is handled as its closest edge. `feature` may be null.
Vec3 closest_point_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                            TriangleFeature* feature);

}  // namespace lamina
