#pragma once
/// The energy a crack tip would release by growing (docs/fracture.md, *Energy release by a
/// domain integral*): G = Σ_faces A·(tᵀ·S·σ·∇q − W·t·∇q), the rate at which the sheet's elastic
/// energy falls as the material around the tip slides forward along the crack t with the
/// deformation held, a weight q being 1 near the tip and 0 beyond the domain. It is the
/// J-integral of the co-rotated membrane in its domain form (Eshelby's tensor W·I − Fᵀ·P with
/// Fᵀ·P = S·σ), and since it is taken over a ring of faces away from the tip, neither the
/// tip's singular stress nor the strain limiter's hold on the tip's own faces enters it.
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/fracture/crack_path.hpp"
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

/// The domain's outer radius in element lengths at the tip: the domain spans the rings of
/// faces from half this radius out to it.
inline constexpr double kDomainElements = 4.0;

/// What the domain integral measured at one tip.
struct TipRelease {
  double energy_release = 0.0;  ///< G, J/m² (0 when the crack would close rather than open)
  double ahead = 0.0;           ///< Δa, the length the crack would grow into the tip's wedge, m
  double inner_radius = 0.0;    ///< q = 1 within it, m
  double outer_radius = 0.0;    ///< q = 0 beyond it: kDomainElements edges, at most half the
                                ///< distance to the outline or to another tip of the layer, m
  int faces = 0;                ///< faces with ∇q ≠ 0
};

/// G at `tip` of layer `layer` for a crack growing along `path` (its used ray ahead, from
/// evaluate_node; 0 when no used ray leads ahead). `x` holds every layer's nodes (SheetModel
/// numbering). `domain_elements` sets the outer radius in element lengths at the tip.
TipRelease tip_energy_release(const MaterialMesh& mesh, const VertexFans& fans,
                              const SheetModel& model, const Points3& x, int layer,
                              const CrackTip& tip, const CrackPath& path,
                              double domain_elements = kDomainElements);

}  // namespace lamina
