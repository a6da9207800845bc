#pragma once
/// The strength half of the coupled criterion under "energy" (docs/fracture.md): where no crack
/// tip governs, a node cracks only when the stress averaged over a disc of radius ½·ℓ_ch
/// around it, ℓ_ch = E·G_c/σ_c² the material's characteristic length, reaches the strength
/// σ_c = toughness / thickness. A uniform stress averages to itself, so a plain strip cracks
/// at its strength; a stress concentration (the corner of a grip, a small hole) is averaged
/// over a length of the material, not of the mesh, so it cracks at the same load on any mesh
/// fine enough to resolve ℓ_ch, and at a load that falls to the strength as it widens. A crack
/// that the average would not start is one whose energy would not pay for its length.
#include <vector>

#include "lamina/fracture/sheet.hpp"

namespace lamina {

/// Per node of `layer`: the largest principal value of the averaged stress (the Eq. 4 factor
/// applied face by face) over the node's strength, 0 where it is compressive. The disc holds
/// the faces whose centroid lies within its radius and always the node's own faces; the
/// average weighs them by area and sums them in face order. With `wanted` (one flag per node)
/// only the flagged nodes are averaged and the others are 0; none flagged costs nothing.
std::vector<double> averaged_strength_ratios(const SheetData& sheet, int layer,
                                             const std::vector<char>* wanted = nullptr);

/// averaged_strength_ratios' entry of node `node` of `layer` alone, bit for bit.
double averaged_strength_ratio(const SheetData& sheet, int layer, int node);

/// The radius of the disc at node `node` of `layer`: ½·E·G_c/σ_c² with the node's fracture
/// energy and strength, m.
double averaging_radius(const SheetData& sheet, int layer, int node);

}  // namespace lamina
