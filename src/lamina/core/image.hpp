#pragma once
/// An 8-bit sRGB image in memory: what renders draw and what textures sample. io/image.hpp
/// reads and writes it as PNG.
#include <cstdint>
#include <vector>

namespace lamina {

/// width×height pixels, row-major from the top-left, 3 bytes (R, G, B) per pixel.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< 3·width·height bytes

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgb(3 * static_cast<std::size_t>(w) * h, 0) {}
  std::uint8_t* at(int x, int y) { return &rgb[3 * (static_cast<std::size_t>(y) * width + x)]; }
  const std::uint8_t* at(int x, int y) const {
    return &rgb[3 * (static_cast<std::size_t>(y) * width + x)];
  }
};

}  // namespace lamina
