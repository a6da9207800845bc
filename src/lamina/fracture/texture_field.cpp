#include "lamina/fracture/texture_field.hpp"

#include <cmath>
#include <stdexcept>

#include "lamina/core/rng.hpp"

namespace lamina {
namespace {

/// Smooth interpolation weight with zero slope at both lattice points.
double fade(double t) { return t * t * (3.0 - 2.0 * t); }

}  // namespace

TextureField::TextureField(const Texture& texture, std::uint64_t seed, const Image& pixels)
    : kind_(texture.kind),
      size_(texture.size),
      cell_(texture.noise_scale),
      amplitude_(texture.noise_amplitude),
      seed_(seed) {
  if (kind_ != Texture::Kind::Image) return;
  if (pixels.width <= 0 || pixels.height <= 0)
    throw std::invalid_argument("TextureField: an image texture needs its pixels");
  width_ = pixels.width;
  height_ = pixels.height;
  grey_.resize(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_));
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) {
      const std::uint8_t* px = pixels.at(x, y);
      grey_[static_cast<std::size_t>(y) * width_ + x] =
          static_cast<float>((px[0] + px[1] + px[2]) / (3.0 * 255.0));
    }
}

double TextureField::operator()(const Vec2& p) const {
  switch (kind_) {
    case Texture::Kind::Image:
      return image(p);
    case Texture::Kind::Noise:
      return 1.0 + amplitude_ * noise(p);
    case Texture::Kind::None:
      break;
  }
  return 1.0;
}

double TextureField::noise(const Vec2& p) const {
  // Value noise: a hashed value in [−1, 1] at every lattice point, blended smoothly.
  const double gx = p.x() / cell_, gy = p.y() / cell_;
  const double fx = std::floor(gx), fy = std::floor(gy);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  auto lattice = [this](std::int64_t i, std::int64_t j) {
    std::uint64_t h = seed_ ^ (static_cast<std::uint64_t>(i) * 0x9e3779b97f4a7c15ULL);
    Rng::splitmix64(h);
    h ^= static_cast<std::uint64_t>(j) * 0xc2b2ae3d27d4eb4fULL;
    const std::uint64_t r = Rng::splitmix64(h);
    return static_cast<double>(r >> 11) * 0x1.0p-52 - 1.0;
  };
  const double tx = fade(gx - fx), ty = fade(gy - fy);
  const double a = lattice(ix, iy) + tx * (lattice(ix + 1, iy) - lattice(ix, iy));
  const double b = lattice(ix, iy + 1) + tx * (lattice(ix + 1, iy + 1) - lattice(ix, iy + 1));
  return a + ty * (b - a);
}

double TextureField::image(const Vec2& p) const {
  // The image repeats; pixel centres sit at half-integer texel coordinates, and u runs along
  // the image's width, v up its height.
  const double u = p.x() / size_.x(), v = p.y() / size_.y();
  const double tx = (u - std::floor(u)) * width_ - 0.5;
  const double ty = (1.0 - (v - std::floor(v))) * height_ - 0.5;
  const double fx = std::floor(tx), fy = std::floor(ty);
  const double wx = tx - fx, wy = ty - fy;
  auto texel = [this](double x, double y) {
    const int i = ((static_cast<int>(x) % width_) + width_) % width_;
    const int j = ((static_cast<int>(y) % height_) + height_) % height_;
    return static_cast<double>(grey_[static_cast<std::size_t>(j) * width_ + i]);
  };
  const double a = texel(fx, fy) + wx * (texel(fx + 1, fy) - texel(fx, fy));
  const double b = texel(fx, fy + 1) + wx * (texel(fx + 1, fy + 1) - texel(fx, fy + 1));
  return 2.0 * (a + wy * (b - a));
}

}  // namespace lamina
