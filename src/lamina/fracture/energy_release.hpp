#pragma once
/// The energy a crack tip would release by growing, by virtual crack closure (VCCT; docs/
/// fracture.md): G = F·δ / (2·d·√(Δa·Δb)), with F the force the material ahead of the tip
/// transmits to the tip node across the crack's line (the force that would hold a cut there
/// closed), δ the opening of the node pair one crack edge behind the tip, Δb that edge's
/// length and Δa the length the crack would grow into the tip's wedge. On a uniform mesh
/// (Δa = Δb) it is the classic one-step VCCT. The tip's singular stress makes F grow and δ
/// shrink like √h as the elements shrink, so G converges where a stress does not: the
/// energy criterion (fracture.criterion "energy") compares it with G_c.
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/fracture/crack_path.hpp"
#include "lamina/mesh/layer_topology.hpp"
#include "lamina/mesh/material_mesh.hpp"
#include "lamina/mesh/vertex_fans.hpp"
#include "lamina/physics/sheet_model.hpp"

namespace lamina {

/// A crack tip of one layer: a material vertex where exactly one cut or notch of the layer
/// ends and no boundary passes, and the other end of that edge.
struct CrackTip {
  int vertex = -1;
  int behind = -1;
};

/// Every crack tip of `layer`, by vertex.
std::vector<CrackTip> layer_crack_tips(const MaterialMesh& mesh, int layer);

/// What virtual crack closure measured at one tip node.
struct TipRelease {
  double energy_release = 0.0;  ///< G, J/m² (0 when the crack closes rather than opens)
  double force = 0.0;           ///< |F|, N
  double opening = 0.0;         ///< |δ|, m
  double ahead = 0.0;           ///< Δa, m
  double behind = 0.0;          ///< Δb, m
};

/// G at node `node` of layer `layer`, the node of `tip`, for a crack growing along `path`
/// (its used ray ahead, evaluate_node's path). `x` holds every layer's nodes (SheetModel
/// numbering); `thickness` is the layer's, m.
TipRelease tip_energy_release(const MaterialMesh& mesh, const LayerTopology& topo,
                              const VertexFans& fans, const SheetModel& model, const Points3& x,
                              int layer, int node, const CrackTip& tip, const CrackPath& path,
                              double thickness);

}  // namespace lamina
