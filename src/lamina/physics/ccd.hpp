#pragma once
/// Continuous collision detection between a vertex and a triangle, or two edges, whose
/// corners move on straight lines over a step: the first time the four points are coplanar
/// with the primitives within a tolerance of each other (the roots of a cubic), so a flap
/// that crosses the sheet within one substep is caught however fast it moves.
#include <array>

#include "lamina/core/types.hpp"

namespace lamina {

/// Where two primitives meet within a step. The contact's relative position is
/// r = Σ weights[k]·x_k over the four points (vertex–face: p, a, b, c with weights
/// (1, −b_a, −b_b, −b_c); edge–edge: p0, p1, q0, q1 with (1 − s, s, −(1 − u), −u)), and
/// r·normal is the primitives' separation, positive on the side they started on.
struct Impact {
  double t = 1.0;  ///< fraction of the step, in [0, 1]
  Vec3 normal = Vec3::UnitZ();
  std::array<double, 4> weights{};
};

/// The first time in [0, 1] that vertex p comes within `tolerance` of triangle (a, b, c),
/// the four moving from x0 = {p, a, b, c} to x1 on straight lines; false if it never does.
bool vertex_face_impact(const std::array<Vec3, 4>& x0, const std::array<Vec3, 4>& x1,
                        double tolerance, Impact* impact);

/// The first time in [0, 1] that edge p0p1 comes within `tolerance` of edge q0q1, the four
/// moving from x0 = {p0, p1, q0, q1} to x1 on straight lines; false if they never do.
bool edge_edge_impact(const std::array<Vec3, 4>& x0, const std::array<Vec3, 4>& x1,
                      double tolerance, Impact* impact);

}  // namespace lamina
