#pragma once
/// When a node cracks (DESIGN §5.5, docs/fracture.md). The separation tensor's largest
/// eigenvalue λ is a force, so it shrinks with the elements. Under "traction" it is divided by
/// the node's crack length scale ℓ (crack_length_scale), which turns a uniform stress σ
/// pulling across the crack into λ/ℓ = d·σ on any mesh, and compared with the toughness as a
/// line traction (N/m); under "force" λ is compared with the toughness in newtons, as in the
/// paper.
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/fracture/crack_path.hpp"
#include "lamina/fracture/texture_field.hpp"
#include "lamina/mesh/layer_topology.hpp"
#include "lamina/mesh/material_mesh.hpp"
#include "lamina/mesh/mesh_change.hpp"
#include "lamina/scene/scene.hpp"

namespace lamina {

/// Per face of one layer: the Eq. 4 factor, the toughness and the fracture energy, all sampled
/// at the centroid.
struct LayerFractureFields {
  std::vector<Mat2> transform;          ///< |F|; empty when the material is isotropic
  std::vector<double> toughness;        ///< |F|, the material's toughness × its texture
  std::vector<double> fracture_energy;  ///< |F|, G_c × its texture, J/m²
};

/// The fields of `material` over the mesh; `textures` are the material's textures loaded as
/// fields.
LayerFractureFields layer_fracture_fields(const MaterialMesh& mesh, const Material& material,
                                          const LayerTextures& textures);

/// The fields after a topology change: copied for the faces that stayed, sampled for the new
/// ones; equal to layer_fracture_fields on `mesh`.
LayerFractureFields update_fracture_fields(const LayerFractureFields& before,
                                           const MaterialMesh& mesh, const MeshChange& change,
                                           const Material& material, const LayerTextures& textures);

/// The fracture test of one node.
struct NodeFracture {
  double eigenvalue = 0.0;       ///< largest eigenvalue of ς, N
  Vec2 opening = Vec2::UnitX();  ///< its eigenvector: the crack opens along it
  double threshold = 0.0;        ///< what the eigenvalue is compared with, N
  double ratio = 0.0;            ///< eigenvalue / threshold (0 when nothing pulls apart)
  CrackPath path;                ///< the crack ⊥ opening, clipped to the wedge
};

/// The node's toughness: its wedge faces' toughness weighted by their areas.
double node_toughness(const MaterialMesh& mesh, const LayerTopology& topo, const VertexFans& fans,
                      const std::vector<double>& face_toughness, int node);

/// ℓ of a node for a crack along `direction`: a quarter of the summed lengths of its wedge
/// faces' outer sides projected on that direction. For an interior node with a convex ring
/// that is half the crack's length through the wedge; for a node on a free edge, half its
/// length into the material. Under a uniform uniaxial stress σ across the crack every face
/// pushes along the load with ½·d·σ·|side·t̂|, so λ = ¼·d·σ·Σ|side·t̂| = d·σ·ℓ exactly, whatever
/// the shape of the ring.
double crack_length_scale(const MaterialMesh& mesh, const LayerTopology& topo,
                          const VertexFans& fans, int node, const Vec2& direction);

/// The test of one node of layer `layer` whose separation tensor is `separation` (what
/// evaluate_nodes does for each).
NodeFracture evaluate_node(const MaterialMesh& mesh, const LayerTopology& topo,
                           const VertexFans& fans, int layer, const Mat2& separation,
                           const std::vector<double>& face_toughness,
                           FractureOptions::Criterion criterion, int node);

/// Tests every node of layer `layer`. Under "traction" the threshold is toughness·ℓ, with ℓ
/// scaled by the share of the crack line's length in the wedge that the node would cut: all
/// of it for a free interior node or a node on an edge, about half for a crack tip, whose
/// crack continues only forward. `separation` is from separation_tensors.
std::vector<NodeFracture> evaluate_nodes(const MaterialMesh& mesh, const LayerTopology& topo,
                                         const VertexFans& fans, int layer,
                                         const std::vector<Mat2>& separation,
                                         const std::vector<double>& face_toughness,
                                         FractureOptions::Criterion criterion);

/// Node `node`'s ratio where it may reach `floor`: evaluate_node's ratio, bit for bit, when
/// that is at least `floor`. Below, it may instead return an upper bound of the ratio that
/// is itself below `floor`, found without the crack path: for a vertex with no constraint in
/// the layer, λ over the toughness times the least distance from the vertex to its ring. The
/// cut loop, which needs exact ratios only above 1, skips most crack paths so.
double screened_ratio(const MaterialMesh& mesh, const LayerTopology& topo, const VertexFans& fans,
                      int layer, const Mat2& separation, const std::vector<double>& face_toughness,
                      FractureOptions::Criterion criterion, int node, double floor);

/// screened_ratio of every node of the layer, in parallel.
std::vector<double> screened_ratios(const MaterialMesh& mesh, const LayerTopology& topo,
                                    const VertexFans& fans, int layer,
                                    const std::vector<Mat2>& separation,
                                    const std::vector<double>& face_toughness,
                                    FractureOptions::Criterion criterion, double floor);

}  // namespace lamina
