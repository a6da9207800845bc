#pragma once
/// Where a segment first pierces a triangle (Möller–Trumbore), for tunnelling tests.
#include "lamina/core/types.hpp"

namespace lamina {

/// If the segment a + t(b − a), t ∈ [0, 1], meets triangle (p0, p1, p2), writes the
/// parameter t and returns true. Barycentric coordinates may undershoot by a relative 1e-12
/// so that a segment through a shared edge hits at least one of the two triangles. A segment
/// parallel to the triangle's plane never hits it.
bool segment_triangle_intersect(const Vec3& a, const Vec3& b, const Vec3& p0, const Vec3& p1,
                                const Vec3& p2, double* t);

}  // namespace lamina
