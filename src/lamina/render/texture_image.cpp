#include "lamina/render/texture_image.hpp"

#include <cmath>

namespace lamina::render {

TextureImage::TextureImage(const Image& srgb, const Vec2& size)
    : width_(srgb.width), height_(srgb.height), size_(size) {
  linear_.resize(static_cast<std::size_t>(width_) * height_);
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      const std::uint8_t* p = srgb.at(x, y);
      linear_[static_cast<std::size_t>(y) * width_ + x] = srgb8(p[0], p[1], p[2]);
    }
}

Color TextureImage::at(const Vec2& p) const {
  if (empty()) return Color::Zero();
  // Pixel centres sit at half-integer image coordinates; the image repeats.
  const double fx = p.x() / size_.x() * width_ - 0.5;
  const double fy = (1.0 - p.y() / size_.y()) * height_ - 0.5;
  if (!(std::abs(fx) < 1e15) || !(std::abs(fy) < 1e15)) return Color::Zero();  // NaN too
  const double x0 = std::floor(fx), y0 = std::floor(fy);
  const float tx = static_cast<float>(fx - x0), ty = static_cast<float>(fy - y0);
  auto wrap = [](double i, int n) {
    const long long k = static_cast<long long>(i) % n;
    return static_cast<int>(k < 0 ? k + n : k);
  };
  const int xa = wrap(x0, width_), xb = wrap(x0 + 1, width_);
  const int ya = wrap(y0, height_), yb = wrap(y0 + 1, height_);
  auto px = [&](int x, int y) { return linear_[static_cast<std::size_t>(y) * width_ + x]; };
  return mix(mix(px(xa, ya), px(xb, ya), tx), mix(px(xa, yb), px(xb, yb), tx), ty);
}

}  // namespace lamina::render
