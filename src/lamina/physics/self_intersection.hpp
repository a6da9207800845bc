#pragma once
/// How many pairs of the sheet's triangles pass through each other: the check that
/// self-contact works (stats.jsonl "self_intersections"). Neighbours and the faces on either
/// side of a cut are not counted (face_face_pair).
#include "lamina/core/types.hpp"
#include "lamina/physics/contact_surface.hpp"

namespace lamina {

struct SelfIntersections {
  int within_layers = 0;  ///< crossing pairs of triangles of one layer
  int across_layers = 0;  ///< crossing pairs of triangles of two layers
  int total() const { return within_layers + across_layers; }
};

/// Whether triangles (a0, a1, a2) and (b0, b1, b2) cross: an edge of one pierces the other.
bool triangles_cross(const Vec3& a0, const Vec3& a1, const Vec3& a2, const Vec3& b0, const Vec3& b1,
                     const Vec3& b2);

/// The crossing pairs of the surface's triangles at positions x (|N|×3).
SelfIntersections count_self_intersections(const ContactSurface& surface, const Points3& x);

}  // namespace lamina
