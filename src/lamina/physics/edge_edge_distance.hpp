#pragma once
/// The closest points of two segments, for self-contact between edges of a sheet.
#include "lamina/core/types.hpp"

namespace lamina {

/// The squared distance between segments p0p1 and q0q1 and the parameters of its closest
/// points, p0 + s(p1 − p0) and q0 + u(q1 − q0), s, u ∈ [0, 1] (Ericson, Real-Time Collision
/// Detection §5.1.9). Parallel segments get one of their closest pairs; a degenerate segment
/// is handled as its point.
double edge_edge_distance_squared(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1,
                                  double* s, double* u);

}  // namespace lamina
