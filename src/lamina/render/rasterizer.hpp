#pragma once
/// A deterministic CPU rasterizer: a supersampled colour buffer with an optional depth
/// buffer, filled triangles and thick lines, resolved to an 8-bit image by a box filter.
/// Everything runs on one thread in a fixed order, so a picture depends only on its inputs.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "lamina/io/image.hpp"
#include "lamina/render/color.hpp"

namespace lamina::render {

/// A point on screen: x, y in output pixels (origin top-left, y down) and, for depth-tested
/// drawing, w = 1 / view depth (larger is nearer; affine in screen space, so it
/// interpolates linearly across a triangle).
using ScreenPoint = Eigen::Vector3d;

/// How a primitive interacts with the depth buffer.
enum class Depth {
  Ignore,  ///< painter's order: draw over whatever is there, leave depth as it is
  Test,    ///< draw where nearer than the stored depth, and store it
};

class Rasterizer {
 public:
  /// A width×height output with supersample² samples per pixel, cleared to `background`.
  Rasterizer(int width, int height, int supersample, const Color& background);

  int width() const { return width_; }
  int height() const { return height_; }

  /// Fills a triangle with one colour. With Depth::Test, `bias` > 0 lets the primitive win
  /// against surfaces up to that relative depth behind it (lines drawn on faces).
  void fill_triangle(const ScreenPoint& a, const ScreenPoint& b, const ScreenPoint& c,
                     const Color& color, Depth depth = Depth::Ignore, double bias = 0.0);
  /// The colour of a sample from its weights on the triangle's corners a, b, c (summing to
  /// 1, perspective-correct when the corners carry w > 0).
  using Shader = std::function<Color(double wa, double wb, double wc)>;
  /// Fills a triangle with a colour per sample (textures).
  void fill_triangle(const ScreenPoint& a, const ScreenPoint& b, const ScreenPoint& c,
                     const Shader& shade, Depth depth = Depth::Ignore, double bias = 0.0);
  /// A line of `width_px` output pixels with square caps (so polylines join without gaps).
  void draw_line(const ScreenPoint& a, const ScreenPoint& b, double width_px, const Color& color,
                 Depth depth = Depth::Ignore, double bias = 0.0);
  /// An axis-aligned rectangle [x0, x1]×[y0, y1] in output pixels, painter's order.
  void fill_rect(double x0, double y0, double x1, double y1, const Color& color);
  /// The image: each pixel the mean of its samples, encoded as sRGB.
  Image resolve() const;

 private:
  template <class ColorAt>
  void fill(const ScreenPoint& a, const ScreenPoint& b, const ScreenPoint& c, ColorAt&& color_at,
            Depth depth, double bias);

  int width_, height_, ss_;
  int sw_, sh_;                // sample grid size
  std::vector<Color> color_;   // sw_·sh_ linear colours
  std::vector<double> depth_;  // sw_·sh_ values of w; 0 = infinitely far
};

}  // namespace lamina::render
