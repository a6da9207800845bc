#include "lamina/render/world_view.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "lamina/render/rasterizer.hpp"

namespace lamina::render {
namespace {

// Lines win against surfaces up to this relative depth behind them, so a crack drawn on
// its own sheet is not half hidden by rasterisation noise, while a sheet a layer gap in
// front still covers it.
constexpr double kLineBias = 1e-3;

/// Clips a camera-space polygon to z ≥ near (Sutherland–Hodgman, one plane).
int clip_near(const std::array<Vec3, 3>& in, double near, std::array<Vec3, 4>& out) {
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    const Vec3& a = in[static_cast<std::size_t>(i)];
    const Vec3& b = in[static_cast<std::size_t>((i + 1) % 3)];
    const bool ina = a.z() >= near, inb = b.z() >= near;
    if (ina) out[static_cast<std::size_t>(n++)] = a;
    if (ina != inb) {
      const double t = (near - a.z()) / (b.z() - a.z());
      out[static_cast<std::size_t>(n++)] = a + t * (b - a);
    }
  }
  return n;
}

}  // namespace

WorldStyle::WorldStyle()
    : background(srgb8(236, 239, 244)), background_bottom(srgb8(196, 202, 212)) {}

float face_light(const Vec3& n, const View& view) {
  // Key light from the upper left behind the viewer, fill from the right, both fixed to
  // the camera so any view is lit the same way.
  const Vec3 toward = -view.forward();
  const Vec3 key = (-0.45 * view.right() + 0.65 * view.up() + 0.6 * toward).normalized();
  const Vec3 fill = (0.7 * view.right() - 0.15 * view.up() + 0.7 * toward).normalized();
  const double k = std::max(0.0, n.dot(key)), f = std::max(0.0, n.dot(fill));
  return static_cast<float>(0.22 + 0.68 * k + 0.22 * f);
}

Color shade_face(const Color& base, const Vec3& n, const View& view) {
  return (base * face_light(n, view)).cwiseMin(1.0f);
}

Image draw_world(const WorldScene& scene, const Camera& camera, int width, int height,
                 const WorldStyle& style) {
  const View view(camera, width, height);
  Rasterizer r(width, height, style.supersample, style.background);

  // Background: a vertical gradient, one band per output row.
  for (int y = 0; y < height; ++y) {
    const float t = height > 1 ? static_cast<float>(y) / static_cast<float>(height - 1) : 0.0f;
    r.fill_rect(0, y, width, y + 1, mix(style.background, style.background_bottom, t));
  }

  const double near = view.near_plane();
  // A camera-space corner and what interpolates with it (its weights on the face's corners).
  struct Corner {
    Vec3 p;
    Vec3 w;
  };
  auto draw_clipped = [&](const std::array<Vec3, 3>& cam, const Rasterizer::Shader* shade,
                          const Color& color) {
    std::array<Vec3, 4> poly;
    const int n = clip_near(cam, near, poly);
    if (n < 3) return;
    if (!shade) {
      const ScreenPoint p0 = view.project_camera(poly[0]);
      for (int k = 1; k + 1 < n; ++k)
        r.fill_triangle(p0, view.project_camera(poly[static_cast<std::size_t>(k)]),
                        view.project_camera(poly[static_cast<std::size_t>(k + 1)]), color,
                        Depth::Test);
      return;
    }
    // Clipped corners are affine combinations of the face's corners: recover their weights
    // so the shader still receives weights on the original corners.
    Eigen::Matrix3d m;
    for (int k = 0; k < 3; ++k) m.col(k) = cam[static_cast<std::size_t>(k)];
    const Eigen::Matrix3d inv = m.inverse();
    std::array<Corner, 4> c;
    for (int k = 0; k < n; ++k) {
      const Vec3& p = poly[static_cast<std::size_t>(k)];
      const bool original = n == 3 && p == cam[static_cast<std::size_t>(k)];
      c[static_cast<std::size_t>(k)] = {p, original ? Vec3::Unit(k) : Vec3(inv * p)};
    }
    for (int k = 1; k + 1 < n; ++k) {
      const Corner &c0 = c[0], &c1 = c[static_cast<std::size_t>(k)],
                   &c2 = c[static_cast<std::size_t>(k + 1)];
      r.fill_triangle(view.project_camera(c0.p), view.project_camera(c1.p),
                      view.project_camera(c2.p),
                      Rasterizer::Shader([&](double a, double b, double g) {
                        const Vec3 w = a * c0.w + b * c1.w + g * c2.w;
                        return (*shade)(w.x(), w.y(), w.z());
                      }),
                      Depth::Test);
    }
  };
  const double scale = height / 540.0;
  auto draw_segment = [&](const Vec3& a, const Vec3& b, double width_px, const Color& color,
                          double bias) {
    Vec3 ca = view.to_camera(a), cb = view.to_camera(b);
    if (ca.z() < near && cb.z() < near) return;
    if (ca.z() < near) ca = ca + (near - ca.z()) / (cb.z() - ca.z()) * (cb - ca);
    if (cb.z() < near) cb = cb + (near - cb.z()) / (ca.z() - cb.z()) * (ca - cb);
    r.draw_line(view.project_camera(ca), view.project_camera(cb), width_px, color, Depth::Test,
                bias);
  };

  // Surfaces, each face flat-shaded; the side facing the eye picks the colour.
  for (const Surface& s : scene.surfaces) {
    const bool textured = s.texture && !s.texture->empty() && s.uv.rows() == s.x.rows();
    for (Eigen::Index f = 0; f < s.faces.rows(); ++f) {
      const Vec3 a = s.x.row(s.faces(f, 0)), b = s.x.row(s.faces(f, 1)), c = s.x.row(s.faces(f, 2));
      Vec3 n = (b - a).cross(c - a);
      const double len = n.norm();
      if (!(len > 0)) continue;
      n /= len;
      const bool front = n.dot(view.eye() - (a + b + c) / 3.0) >= 0;
      const std::array<Vec3, 3> cam = {view.to_camera(a), view.to_camera(b), view.to_camera(c)};
      const Vec3 facing = front ? n : Vec3(-n);
      if (textured) {
        const float light = face_light(facing, view);
        const Vec2 ua = s.uv.row(s.faces(f, 0)), ub = s.uv.row(s.faces(f, 1)),
                   uc = s.uv.row(s.faces(f, 2));
        const Rasterizer::Shader shade = [&](double wa, double wb, double wc) {
          Color t = s.texture->at(wa * ua + wb * ub + wc * uc);
          if (!front) t = mix(t, s.back, s.back_tint);
          return Color((t * light).cwiseMin(1.0f));
        };
        draw_clipped(cam, &shade, Color::Zero());
        continue;
      }
      const Color base =
          front ? (s.face_colors.empty() ? s.front : s.face_colors[static_cast<std::size_t>(f)])
                : s.back;
      draw_clipped(cam, nullptr, shade_face(base, facing, view));
    }
  }

  // Wireframe overlay: every edge once per face, darker than the surface.
  if (style.wireframe) {
    for (const Surface& s : scene.surfaces) {
      if (!s.wireframe) continue;
      const Color wire = s.front * 0.35f;
      for (Eigen::Index f = 0; f < s.faces.rows(); ++f)
        for (int k = 0; k < 3; ++k)
          draw_segment(s.x.row(s.faces(f, k)), s.x.row(s.faces(f, (k + 1) % 3)),
                       std::max(0.5, 0.8 * scale), wire, kLineBias);
    }
  }

  for (const Segments& l : scene.lines)
    for (const auto& [a, b] : l.segments)
      draw_segment(a, b, std::max(1.5, l.width_px * scale), l.color, kLineBias);

  return r.resolve();
}

}  // namespace lamina::render
