#pragma once
/// The paper's Figure 5 (left): the material-space triangulation of one frame, constrained
/// edges drawn by the layers they cut (a stroke per cut layer, side by side), the sheet
/// boundary and the notches in their own styles, and optionally each triangle coloured by
/// how close it is to fracture.
#include <string>
#include <vector>

#include "lamina/mesh/material_mesh.hpp"
#include "lamina/render/color.hpp"
#include "lamina/render/drawing.hpp"

namespace lamina::render {

struct MaterialViewInput {
  const MaterialMesh* mesh = nullptr;
  std::vector<Color> layer_colors;  ///< one per layer, from the scene
  std::vector<double> separation;   ///< optional |F| values of λ_max/threshold
  std::string title;                ///< e.g. "frame 12"
};

/// The colours cut strokes use: the layers' own colours, unless two are too alike to tell
/// apart, then a fixed palette of distinct hues.
std::vector<Color> cut_stroke_colors(const std::vector<Color>& layer_colors);

/// Colour of a face whose separation ratio is `r` (0 → pale grey, 1 → red, beyond → dark red).
Color separation_color(double r);

/// Colours of the edge kinds that carry no layer colour.
Color boundary_color();
Color notch_color();

/// The view as a drawing (render it with .rasterize() or .svg()).
Drawing material_view(const MaterialViewInput& input, int width, int height);

}  // namespace lamina::render
