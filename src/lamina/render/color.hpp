#pragma once
/// Colours of the renderer: linear RGB in [0, 1] while drawing (so supersampling and
/// shading average light, not gamma-encoded values), sRGB only when pixels are stored.
#include <Eigen/Core>
#include <cstdint>
#include <string>

namespace lamina::render {

/// Linear RGB, each channel in [0, 1].
using Color = Eigen::Vector3f;

/// sRGB-encoded channel in [0, 1] → linear.
float srgb_to_linear(float c);
/// Linear channel → sRGB-encoded 8-bit value (clamped, rounded to nearest).
std::uint8_t linear_to_srgb8(float c);
/// Parses "#rrggbb" (sRGB, as colour pickers give it) into linear RGB. Returns false on a
/// malformed string and leaves `out` untouched.
bool parse_hex_color(const std::string& text, Color& out);
/// A colour given in sRGB 0..255 components, converted to linear (for palettes).
Color srgb8(int r, int g, int b);
/// Linear interpolation a + t (b − a).
inline Color mix(const Color& a, const Color& b, float t) { return a + t * (b - a); }

}  // namespace lamina::render
