#pragma once
/// A scene Texture sampled over material space (DESIGN §5.5): a greyscale PNG repeated every
/// `size` metres, or seeded value noise. Both give 1 on average: image grey g gives 2g, noise
/// gives 1 + amplitude·n with n in [−1, 1]. A texture of kind None samples to 1 everywhere.
#include <cstdint>
#include <vector>

#include "lamina/core/image.hpp"
#include "lamina/core/types.hpp"
#include "lamina/scene/scene.hpp"

namespace lamina {

class TextureField {
 public:
  TextureField() = default;
  /// `seed` picks the noise lattice; two fields with different seeds are independent. An
  /// image texture samples `pixels`, the caller's copy of texture.image (the field keeps its
  /// grey values); other kinds ignore them. Throws std::invalid_argument for an image
  /// texture without pixels.
  TextureField(const Texture& texture, std::uint64_t seed, const Image& pixels = Image());

  /// The field at material point p.
  double operator()(const Vec2& p) const;
  bool constant() const { return kind_ == Texture::Kind::None; }

 private:
  double noise(const Vec2& p) const;
  double image(const Vec2& p) const;

  Texture::Kind kind_ = Texture::Kind::None;
  Vec2 size_{1.0, 1.0};
  double cell_ = 1.0;
  double amplitude_ = 0.0;
  std::uint64_t seed_ = 0;
  int width_ = 0, height_ = 0;
  std::vector<float> grey_;  ///< |height·width| in [0, 1], row 0 at v = size.y (image top)
};

/// A layer's fracture textures, sampled as fields: toughness, fibre angle, fracture energy.
struct LayerTextures {
  TextureField toughness;
  TextureField angle;
  TextureField fracture_energy;
};

}  // namespace lamina
