#pragma once
/// An estimate of how close each face is to fracturing, for colouring the material view:
/// the separation tensor (O'Brien & Hodgins 1999, DESIGN §5.5) rebuilt at every node from
/// the per-face stress the layer PLYs carry, its largest eigenvalue over the layer's
/// toughness. Textures that scale the toughness are not in the output, so they are ignored.
#include <vector>

#include "lamina/io/ply.hpp"
#include "lamina/mesh/material_mesh.hpp"

namespace lamina::render {

/// Per material face: the largest ratio λ_max(ς)/toughness over its corners' nodes and over
/// the layers. Layers with toughness or thickness ≤ 0, or whose faces do not match the
/// material mesh, are skipped. Empty if no layer could be used.
std::vector<double> face_separation_ratio(const std::vector<LayerFrame>& layers,
                                          const MaterialMesh& mesh,
                                          const std::vector<double>& toughness,
                                          const std::vector<double>& thickness);

}  // namespace lamina::render
