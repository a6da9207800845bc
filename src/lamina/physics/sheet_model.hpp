#pragma once
/// The discretised sheet: every layer's membrane triangles, bending hinges, inter-layer
/// springs and lumped masses over one global node numbering (layer L's nodes are the range
/// [node_offset[L], node_offset[L+1])). Rebuilt from the material mesh after every topology
/// change; rest quantities are recomputed from X, never interpolated.
#include <array>
#include <vector>

#include "lamina/mesh/layer_topology.hpp"
#include "lamina/mesh/material_mesh.hpp"
#include "lamina/mesh/mesh_change.hpp"
#include "lamina/mesh/vertex_fans.hpp"
#include "lamina/physics/bending.hpp"
#include "lamina/physics/membrane.hpp"
#include "lamina/physics/spring.hpp"
#include "lamina/scene/scene.hpp"

namespace lamina {

/// Material constants of one layer as the dynamics use them.
struct LayerMaterial {
  PlaneStress elastic;
  double density = 0.0;
  double alpha = 0.0;    ///< Rayleigh mass damping, 1/s
  double beta = 0.0;     ///< Rayleigh stiffness damping, s
  double gamma = 1.0;    ///< air drag: velocity factor per substep
  double bending = 0.0;  ///< k_b, N·m
};

struct MembraneElement {
  std::array<int, 3> nodes{};  ///< global node indices
  int layer = 0;
  int face = 0;  ///< material face
  MembraneRest rest;
};

/// Where a hinge lies in the material mesh: its two faces and, in each, the corner opposite
/// the hinge's edge. The first face is the smaller; the hinge's edge runs along it.
struct HingeSides {
  int layer = 0;
  int face0 = 0, corner0 = 0;
  int face1 = 0, corner1 = 0;
};

struct SheetModel {
  std::vector<int> node_offset;           ///< |layers|+1
  std::vector<int> node_vertex;           ///< |N| material vertex of each global node
  std::vector<int> node_layer;            ///< |N|
  std::vector<LayerMaterial> materials;   ///< per layer
  std::vector<MembraneElement> elements;  ///< layer-major: layer L, face f at L·|F| + f
  std::vector<Hinge> hinges;              ///< per layer, ordered by (face1, corner1)
  std::vector<HingeSides> hinge_sides;    ///< |hinges|
  std::vector<Spring> springs;
  std::vector<double> mass;  ///< |N| lumped ρ·d·A/3 per corner, kg

  int num_nodes() const { return static_cast<int>(node_vertex.size()); }
  int num_layers() const { return static_cast<int>(materials.size()); }
};

/// Material constants of layer L from the scene (k_b "auto" ⇒ bending_stiffness_auto).
LayerMaterial layer_material(const Scene& scene, int layer);

/// Builds the model's elements, hinges and masses. Springs join, for each pair of adjacent
/// layers, the two nodes of one material vertex that share a face (one spring per pair);
/// they all start alive, and the caller carries broken ones over a topology change.
SheetModel build_sheet_model(const Scene& scene, const MaterialMesh& mesh,
                             const std::vector<LayerTopology>& layers);

/// The model after a topology change, from the model before it: elements, hinges and springs
/// that lie only on untouched vertices are copied (their rest quantities too) and renumbered,
/// the rest is built; the result equals build_sheet_model(scene, mesh, layers). `kept` holds
/// per layer what update_layer_topology gave; `fans` is of `mesh`. `spring_source` gets, per
/// spring, the spring of `before` it continues, or −1 for one at a touched vertex. The model
/// is written into `model` (which must not be `before`), reusing its storage: a sheet of 10 K
/// triangles holds megabytes of elements and hinges, and memory fresh from the system costs
/// more to touch than the copy itself.
void update_sheet_model(const SheetModel& before, const Scene& scene, const MaterialMesh& mesh,
                        const std::vector<LayerTopology>& layers, const MeshChange& change,
                        const std::vector<std::vector<int>>& kept, const VertexFans& fans,
                        std::vector<int>& spring_source, SheetModel& model);

}  // namespace lamina
