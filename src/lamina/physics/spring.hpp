#pragma once
/// Inter-layer adhesive springs (Choi & Ko 2002; paper §8).
#include <vector>

#include "lamina/core/types.hpp"

namespace lamina {

struct Spring {
  int a = -1, b = -1;        ///< nodes (global indices), a in the upper layer
  double rest_length = 0.0;  ///< Δ, m
  double stiffness = 0.0;    ///< k, N/m
  bool alive = true;
};

/// Force on node a (node b gets the opposite): −k(|d| − L)·d̂ with d = x_a − x_b.
Vec3 spring_force(const Vec3& xa, const Vec3& xb, double rest_length, double stiffness);

/// −∂f_a/∂x_a = k[d̂d̂ᵀ + (1 − L/|d|)(I − d̂d̂ᵀ)], the transverse term dropped under
/// compression so the matrix stays positive semidefinite (3×3).
Mat3 spring_stiffness(const Vec3& xa, const Vec3& xb, double rest_length, double stiffness);

/// Springs stretched past `break_ratio` times their rest length break for good (x is |N|×3).
void break_stretched_springs(std::vector<Spring>& springs, const Points3& x, double break_ratio);

/// ½k(|d| − L)², J.
double spring_energy(const Vec3& xa, const Vec3& xb, double rest_length, double stiffness);

/// The adhesive as the solver uses it: node a rests L above node b along the sheet's unit
/// normal n there (the mean of the two nodes' normals, held fixed over a substep), with
/// energy ½k|d − L n|². Unlike the length spring above it resists shear as well as
/// separation, so a layer lying on a held or supported one cannot roll off it sideways: a
/// length-only spring of rest length L is an inverted pendulum under gravity, toppling in
/// about √(L/g) (4 ms at L = 0.15 mm). Force on a −k(d − L n), stiffness k I₃ (exact for the
/// fixed n, always positive definite). A zero n falls back to the length spring.
Vec3 adhesive_force(const Vec3& xa, const Vec3& xb, const Vec3& n, double rest_length,
                    double stiffness);
/// ½k|d − L n|² (the length spring's energy when n is zero), J.
double adhesive_energy(const Vec3& xa, const Vec3& xb, const Vec3& n, double rest_length,
                       double stiffness);
/// −∂f_a/∂x_a of adhesive_force: k I₃ (spring_stiffness when n is zero).
Mat3 adhesive_stiffness(const Vec3& xa, const Vec3& xb, const Vec3& n, double rest_length,
                        double stiffness);

}  // namespace lamina
