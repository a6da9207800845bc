#pragma once
/// The separation tensor (O'Brien & Hodgins 1999; paper §6, DESIGN §5.5) of every node of one
/// layer, 2×2 in material space. Each face's co-rotated stress, scaled by paper Eq. 4, is
/// split into its tensile part σ⁺ (positive eigenvalues) and compressive part σ⁻; each part
/// gives the face's nodal forces f = −A·d·σ·∇Nₖ, and at each node
///   ς = ½(−m(Σf⁺) + Σm(f⁺) + m(Σf⁻) − Σm(f⁻)),  m(a) = a aᵀ/|a|.
/// Σ runs over the faces of the node's wedge, so a node split by a cut sees its side only.
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/mesh/layer_topology.hpp"
#include "lamina/mesh/material_mesh.hpp"
#include "lamina/mesh/vertex_fans.hpp"
#include "lamina/physics/sheet_model.hpp"

namespace lamina {

/// Paper Eq. 4's per-face factor RᵀSR: scales stress by scales.x() along the fibre at
/// `fibre_angle_rad` (from +u towards +v) and by scales.y() across it; σ' = A σ A.
Mat2 anisotropy_transform(double fibre_angle_rad, const Vec2& scales);

/// The material-frame stress (σ_uu, σ_vv, σ_uv) of face `face` of layer `layer` at x, Pa.
Vec3 face_stress(const SheetModel& model, const Points3& x, int layer, int face);

/// |F|×3 material-frame stress (σ_uu, σ_vv, σ_uv) of layer `layer`'s faces at positions x
/// (|N|×3, global nodes), Pa.
Points3 layer_stress(const SheetModel& model, const Points3& x, int layer);

/// The stress (σ_uu, σ_vv, σ_uv) as a symmetric 2×2 matrix.
inline Mat2 stress_matrix(const Vec3& voigt) {
  Mat2 s;
  s << voigt.x(), voigt.z(), voigt.z(), voigt.y();
  return s;
}

/// Separation tensor of every node of `topo` (|nodes| matrices, N). `stress` is |F|×3 as
/// from layer_stress; `transform` is empty (no anisotropy) or one Eq. 4 factor per face;
/// `thickness` is the layer's d. Faces of zero area contribute nothing.
std::vector<Mat2> separation_tensors(const MaterialMesh& mesh, const LayerTopology& topo,
                                     const Points3& stress, const std::vector<Mat2>& transform,
                                     double thickness);

/// The same tensors, found node by node from the wedges (`fans` is of `mesh`) and in
/// parallel; equal to the above bit for bit.
std::vector<Mat2> separation_tensors(const MaterialMesh& mesh, const LayerTopology& topo,
                                     const VertexFans& fans, const Points3& stress,
                                     const std::vector<Mat2>& transform, double thickness);

/// The separation tensor of one node, from its wedge's faces' stresses at x: the same matrix,
/// bit for bit, as separation_tensors(mesh, topo, layer_stress(model, x, layer), transform,
/// thickness)[node], at the cost of its own faces. `fans` is of `mesh`.
Mat2 node_separation_tensor(const MaterialMesh& mesh, const LayerTopology& topo,
                            const VertexFans& fans, const SheetModel& model, const Points3& x,
                            int layer, const std::vector<Mat2>& transform, double thickness,
                            int node);

/// Largest eigenvalue of a symmetric 2×2 matrix and its unit eigenvector.
struct Principal {
  double value = 0.0;
  Vec2 direction = Vec2::UnitX();
};
Principal largest_eigen(const Mat2& m);

}  // namespace lamina
