#include "lamina/render/rasterizer.hpp"

#include <algorithm>
#include <cmath>

namespace lamina::render {

Rasterizer::Rasterizer(int width, int height, int supersample, const Color& background)
    : width_(width),
      height_(height),
      ss_(std::max(1, supersample)),
      sw_(width * ss_),
      sh_(height * ss_),
      color_(static_cast<std::size_t>(sw_) * sh_, background),
      depth_(static_cast<std::size_t>(sw_) * sh_, 0.0) {}

void Rasterizer::fill_triangle(const ScreenPoint& a, const ScreenPoint& b, const ScreenPoint& c,
                               const Color& color, Depth depth, double bias) {
  const auto flat = [&](double, double, double) { return color; };
  fill(a, b, c, flat, depth, bias);
}

void Rasterizer::fill_triangle(const ScreenPoint& a, const ScreenPoint& b, const ScreenPoint& c,
                               const Shader& shade, Depth depth, double bias) {
  // Screen-space weights λ become perspective-correct ones λ_i w_i / Σ λ_j w_j.
  const bool perspective = a.z() > 0 && b.z() > 0 && c.z() > 0;
  const auto shaded = [&](double l0, double l1, double l2) {
    if (perspective) {
      l0 *= a.z(), l1 *= b.z(), l2 *= c.z();
      const double sum = l0 + l1 + l2;
      l0 /= sum, l1 /= sum, l2 /= sum;
    }
    return shade(l0, l1, l2);
  };
  fill(a, b, c, shaded, depth, bias);
}

template <class ColorAt>
void Rasterizer::fill(const ScreenPoint& a, const ScreenPoint& b, const ScreenPoint& c,
                      ColorAt&& color_at, Depth depth, double bias) {
  // Work in sample units: sample (i, j) sits at ((i + ½)/ss, (j + ½)/ss) output pixels.
  const double s = ss_;
  const Eigen::Vector2d p0(a.x() * s, a.y() * s), p1(b.x() * s, b.y() * s),
      p2(c.x() * s, c.y() * s);
  const double area = (p1 - p0).x() * (p2 - p0).y() - (p1 - p0).y() * (p2 - p0).x();
  if (!(std::abs(area) > 1e-12)) return;  // degenerate or NaN
  const double sign = area > 0 ? 1.0 : -1.0;

  const int x0 = std::max(0, static_cast<int>(std::floor(std::min({p0.x(), p1.x(), p2.x()}))));
  const int x1 = std::min(sw_ - 1, static_cast<int>(std::ceil(std::max({p0.x(), p1.x(), p2.x()}))));
  const int y0 = std::max(0, static_cast<int>(std::floor(std::min({p0.y(), p1.y(), p2.y()}))));
  const int y1 = std::min(sh_ - 1, static_cast<int>(std::ceil(std::max({p0.y(), p1.y(), p2.y()}))));
  if (x0 > x1 || y0 > y1) return;

  auto edge = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v, double px, double py) {
    return (v.x() - u.x()) * (py - u.y()) - (v.y() - u.y()) * (px - u.x());
  };
  const double inv_area = 1.0 / area;
  const double scale = 1.0 + bias;
  for (int j = y0; j <= y1; ++j) {
    const double py = j + 0.5;
    for (int i = x0; i <= x1; ++i) {
      const double px = i + 0.5;
      const double e0 = edge(p1, p2, px, py), e1 = edge(p2, p0, px, py), e2 = edge(p0, p1, px, py);
      if (sign * e0 < 0 || sign * e1 < 0 || sign * e2 < 0) continue;
      const std::size_t k = static_cast<std::size_t>(j) * sw_ + i;
      if (depth == Depth::Test) {
        // Barycentric interpolation of w, which is affine in screen space.
        const double w = (e0 * a.z() + e1 * b.z() + e2 * c.z()) * inv_area;
        if (w * scale <= depth_[k]) continue;
        depth_[k] = std::max(depth_[k], w);
      }
      color_[k] = color_at(e0 * inv_area, e1 * inv_area, e2 * inv_area);
    }
  }
}

void Rasterizer::draw_line(const ScreenPoint& a, const ScreenPoint& b, double width_px,
                           const Color& color, Depth depth, double bias) {
  Eigen::Vector2d d(b.x() - a.x(), b.y() - a.y());
  const double len = d.norm();
  if (!(len > 1e-12))
    d = Eigen::Vector2d(1.0, 0.0);
  else
    d /= len;
  const double h = 0.5 * width_px;
  const Eigen::Vector2d n(-d.y() * h, d.x() * h), t = d * h;
  const ScreenPoint a0(a.x() - t.x() + n.x(), a.y() - t.y() + n.y(), a.z());
  const ScreenPoint a1(a.x() - t.x() - n.x(), a.y() - t.y() - n.y(), a.z());
  const ScreenPoint b0(b.x() + t.x() + n.x(), b.y() + t.y() + n.y(), b.z());
  const ScreenPoint b1(b.x() + t.x() - n.x(), b.y() + t.y() - n.y(), b.z());
  fill_triangle(a0, a1, b1, color, depth, bias);
  fill_triangle(a0, b1, b0, color, depth, bias);
}

void Rasterizer::fill_rect(double x0, double y0, double x1, double y1, const Color& color) {
  const int i0 = std::max(0, static_cast<int>(std::lround(x0 * ss_)));
  const int i1 = std::min(sw_, static_cast<int>(std::lround(x1 * ss_)));
  const int j0 = std::max(0, static_cast<int>(std::lround(y0 * ss_)));
  const int j1 = std::min(sh_, static_cast<int>(std::lround(y1 * ss_)));
  for (int j = j0; j < j1; ++j)
    for (int i = i0; i < i1; ++i) color_[static_cast<std::size_t>(j) * sw_ + i] = color;
}

Image Rasterizer::resolve() const {
  Image img(width_, height_);
  const float inv = 1.0f / static_cast<float>(ss_ * ss_);
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      Color sum = Color::Zero();
      for (int j = 0; j < ss_; ++j)
        for (int i = 0; i < ss_; ++i)
          sum += color_[static_cast<std::size_t>(y * ss_ + j) * sw_ + (x * ss_ + i)];
      sum *= inv;
      std::uint8_t* p = img.at(x, y);
      for (int c = 0; c < 3; ++c) p[c] = linear_to_srgb8(sum[c]);
    }
  }
  return img;
}

}  // namespace lamina::render
