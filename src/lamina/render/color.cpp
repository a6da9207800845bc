#include "lamina/render/color.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace lamina::render {

float srgb_to_linear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

std::uint8_t linear_to_srgb8(float c) {
  c = std::clamp(c, 0.0f, 1.0f);
  const float s = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
  return static_cast<std::uint8_t>(std::lround(std::clamp(s, 0.0f, 1.0f) * 255.0f));
}

bool parse_hex_color(const std::string& text, Color& out) {
  if (text.size() != 7 || text[0] != '#') return false;
  Color c;
  for (int i = 0; i < 3; ++i) {
    const std::string part = text.substr(1 + 2 * static_cast<std::size_t>(i), 2);
    char* end = nullptr;
    const long v = std::strtol(part.c_str(), &end, 16);
    if (end != part.c_str() + 2) return false;
    c[i] = srgb_to_linear(static_cast<float>(v) / 255.0f);
  }
  out = c;
  return true;
}

Color srgb8(int r, int g, int b) {
  return {srgb_to_linear(static_cast<float>(r) / 255.0f),
          srgb_to_linear(static_cast<float>(g) / 255.0f),
          srgb_to_linear(static_cast<float>(b) / 255.0f)};
}

}  // namespace lamina::render
