#pragma once
/// Co-rotational linear membrane triangle (Etzmuss et al. 2003; paper §5, Eq. 1).
/// Deformation gradient F = Ds·Dm⁻¹ (3×2), polar F = R·S with R 3×2 orthonormal columns,
/// Biot strain ε = S − I, plane-stress σ = C ε. The force is the exact gradient of the
/// energy A·d·½ εᵀCε (C is isotropic, so σ commutes with S); the stiffness used by the
/// implicit solver is the warped K̂ = R K Rᵀ, which drops ∂R/∂x and stays positive semidefinite.
#include <Eigen/Core>

#include "lamina/core/types.hpp"

namespace lamina {

/// Per-triangle rest data, computed from material coordinates (never interpolated).
struct MembraneRest {
  Mat2 Dm_inv = Mat2::Identity();  ///< inverse of [X1−X0, X2−X0]
  double area = 0.0;               ///< rest area, m²
};

/// 2D element stiffness d·A·BᵀCB of a triangle in the material frame (node-major: u0, v0,
/// u1, …). It is derived from the rest data and the material, and kept by whoever needs it
/// every substep (the integrator) rather than in every element: it is over four times the
/// size of the rest of an element, and a cut copies the sheet's elements.
using RestStiffness = Eigen::Matrix<double, 6, 6>;

/// Plane-stress constants of a material.
struct PlaneStress {
  double youngs_modulus = 1.0;
  double poisson_ratio = 0.0;
  double thickness = 1.0;
  /// C in Voigt form (σ_uu, σ_vv, σ_uv) = C (ε_uu, ε_vv, 2ε_uv).
  Mat3 C() const;
};

/// Rest data of the triangle with material corners X0, X1, X2 (counter-clockwise).
MembraneRest membrane_rest(const Vec2& X0, const Vec2& X1, const Vec2& X2);

/// K of the triangle with rest data `rest` made of material m.
RestStiffness membrane_rest_stiffness(const MembraneRest& rest, const PlaneStress& m);

/// Kinematics of a deformed triangle: F, its rotation R and stretch S (2×2 symmetric).
struct MembraneKinematics {
  Mat32 F;
  Mat32 R;
  Mat2 S;
  Mat2 V;                ///< right singular vectors of F (columns), S = V·diag(σ)·Vᵀ
  Vec2 singular_values;  ///< of F, descending
};
MembraneKinematics membrane_kinematics(const Vec3& x0, const Vec3& x1, const Vec3& x2,
                                       const MembraneRest& rest);

/// Material-frame stress (σ_uu, σ_vv, σ_uv) of the deformed triangle, Pa.
Vec3 membrane_stress(const MembraneKinematics& k, const PlaneStress& m);

/// Elastic energy A·d·½ εᵀCε, J.
double membrane_energy(const Vec3& x0, const Vec3& x1, const Vec3& x2, const MembraneRest& rest,
                       const PlaneStress& m);

/// Nodal forces −∂E/∂x as a 9-vector (node 0, 1, 2 × xyz); also returns the kinematics.
Eigen::Matrix<double, 9, 1> membrane_force(const Vec3& x0, const Vec3& x1, const Vec3& x2,
                                           const MembraneRest& rest, const PlaneStress& m,
                                           MembraneKinematics* kin = nullptr);

/// Warped stiffness K̂ = R K Rᵀ (9×9, symmetric positive semidefinite) of a triangle whose
/// rest stiffness is K.
Eigen::Matrix<double, 9, 9> membrane_stiffness(const Mat32& R, const RestStiffness& K);

/// Stress stiffness of the stretched triangle: block (a, b) is A·d·(g_aᵀ σ⁺ g_b)·I₃, with g
/// the corners' shape-function gradients in the material frame and σ⁺ the tensile part of
/// the material-frame stress (9×9, symmetric positive semidefinite). It is the part of the
/// force's derivative that K̂ leaves out: the turning of R. Under tension it is what makes a
/// sheet resist bending out of its plane like a string. Without it that resistance is
/// integrated explicitly, and a stretched thin sheet goes unstable once Δt passes about h/c,
/// with h the edge length and c = √(T/(ρd)) its transverse wave speed. Compression is
/// dropped so that the matrix stays semidefinite.
Eigen::Matrix<double, 9, 9> membrane_stress_stiffness(const MembraneKinematics& k,
                                                      const MembraneRest& rest,
                                                      const PlaneStress& m);

/// The stress stiffness's coefficients c (3×3, symmetric): block (a, b) of
/// membrane_stress_stiffness is c(a, b)·I₃. It reads k.S only.
Mat3 membrane_stress_coefficients(const MembraneKinematics& k, const MembraneRest& rest,
                                  const PlaneStress& m);

}  // namespace lamina
