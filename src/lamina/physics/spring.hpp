#pragma once
/// Inter-layer adhesive springs (Choi & Ko 2002; paper §8).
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

/// ½k(|d| − L)², J.
double spring_energy(const Vec3& xa, const Vec3& xb, double rest_length, double stiffness);

}  // namespace lamina
