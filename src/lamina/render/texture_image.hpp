#pragma once
/// A layer's colour texture as the renderer samples it: the image in linear RGB, repeated
/// over material space every `size` metres, its bottom-left corner at material (0, 0), read
/// with bilinear filtering (scene `layers[].texture`).
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/io/image.hpp"
#include "lamina/render/color.hpp"

namespace lamina::render {

class TextureImage {
 public:
  TextureImage() = default;
  /// `srgb` as stored in the PNG; `size` > 0 in both components.
  TextureImage(const Image& srgb, const Vec2& size);

  bool empty() const { return width_ == 0 || height_ == 0; }
  /// The colour at material point p.
  Color at(const Vec2& p) const;

 private:
  int width_ = 0, height_ = 0;
  Vec2 size_{1.0, 1.0};
  std::vector<Color> linear_;  ///< row 0 is the image's top row (v = size.y)
};

}  // namespace lamina::render
