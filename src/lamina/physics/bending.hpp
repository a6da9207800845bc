#pragma once
/// Quadratic bending (Bergou et al. 2006; paper §5, DESIGN §5.2). Each interior edge
/// (x0, x1) with opposite vertices x2 (face 0) and x3 (face 1) has a constant 4×4 matrix
/// Q = 3/(A0+A1)·K·Kᵀ; the energy is ½·k_b·Σ xᵀ(Q⊗I₃)x, so force and Hessian are linear.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "lamina/core/types.hpp"

namespace lamina {

/// Q = w·Kᵀ with w = 3/(A0+A1)·K: the two factors of a hinge's rank-one matrix.
struct HingeFactors {
  Eigen::Vector4d w = Eigen::Vector4d::Zero();
  Eigen::Vector4d k = Eigen::Vector4d::Zero();
};

/// A bending stencil: nodes {x0, x1, x2, x3} and its 4×4 matrix (k_b not included), kept as
/// its two factors (half the size of Q, and a cut copies every hinge of the sheet). Q(i, j)
/// is w_i·K_j, rounded exactly as the entry of Q formed whole (tests/physics/bending_test.cpp).
struct Hinge {
  std::array<int, 4> nodes{};
  HingeFactors q;
  double stiffness = 0.0;  ///< k_b of the layer, N·m
  double Q(int i, int j) const { return q.w[i] * q.k[j]; }
};

/// The factors of Q for the hinge with material positions X0..X3 (edge X0–X1, X2 in face 0,
/// X3 in face 1). Cotangents of near-degenerate angles are clamped so slivers cannot blow the
/// matrix up.
HingeFactors hinge_factors(const Vec2& X0, const Vec2& X1, const Vec2& X2, const Vec2& X3);

/// Q whole, w·Kᵀ.
Eigen::Matrix4d hinge_matrix(const Vec2& X0, const Vec2& X1, const Vec2& X2, const Vec2& X3);

/// Plate rigidity D = E d³ / (12 (1 − ν²)), N·m.
double plate_rigidity(double youngs_modulus, double poisson_ratio, double thickness);

/// k_b that makes the discrete energy match plate theory (a strip bent to radius R stores
/// D/(2R²) per unit area). Summed over edges, xᵀQx on a cylinder comes to c·area/R² with c
/// about 3 (each triangle's area is shared by three edge stencils): measured c = 2.95 on a
/// structured grid and 3.23–3.36 on CGAL Delaunay meshes, so k_b = D/3.2, which puts both
/// within 8 %. The cylinder tests in tests/physics and tests/sim check it.
double bending_stiffness_auto(double youngs_modulus, double poisson_ratio, double thickness);

/// ½·k_b·xᵀ(Q⊗I)x of one hinge, J.
double hinge_energy(const Hinge& h, const Points3& x);

/// Adds the hinge's forces −k_b(Q⊗I)x to f at its nodes (f is |N|×3).
void add_hinge_force(const Hinge& h, const Points3& x, Points3& f);

/// Dihedral (fold) angle of the hinge in radians: 0 when flat, π when folded shut.
double hinge_fold_angle(const Hinge& h, const Points3& x);

}  // namespace lamina
