#pragma once
/// A tiny built-in 5×7 bitmap font for labels in plots and material views, so no font
/// library or font file is needed and text renders the same everywhere.
#include <string>

#include "lamina/render/color.hpp"
#include "lamina/render/rasterizer.hpp"

namespace lamina::render {

/// Glyph cell size in font pixels: 5×7 glyphs with one column and two rows of spacing.
constexpr int kGlyphAdvance = 6;
constexpr int kGlyphHeight = 7;
constexpr int kLineHeight = 9;

/// Width in output pixels of `text` at `scale` output pixels per font pixel.
double text_width(const std::string& text, double scale);
/// Draws printable ASCII (others show as '?') with its top-left corner at (x, y).
void draw_text(Rasterizer& r, double x, double y, const std::string& text, double scale,
               const Color& color);
/// Draws text rotated 90° counter-clockwise (reading bottom to top), starting at (x, y)
/// (the baseline's bottom-left), for vertical axis titles.
void draw_text_vertical(Rasterizer& r, double x, double y, const std::string& text, double scale,
                        const Color& color);

}  // namespace lamina::render
