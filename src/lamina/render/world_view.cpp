#include "lamina/render/world_view.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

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

Points3 vertex_normals(const Points3& x, const Triangles& faces) {
  Points3 out = Points3::Zero(x.rows(), 3);
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    const std::array<int, 3> v = {faces(f, 0), faces(f, 1), faces(f, 2)};
    const Vec3 a = x.row(v[0]), b = x.row(v[1]), c = x.row(v[2]);
    Vec3 n = (b - a).cross(c - a);
    const double len = n.norm();
    if (!(len > 0)) continue;
    n /= len;
    // Each corner adds the face normal weighted by its angle there.
    const std::array<Vec3, 3> p = {a, b, c};
    for (int k = 0; k < 3; ++k) {
      const Vec3 e1 = p[static_cast<std::size_t>((k + 1) % 3)] - p[static_cast<std::size_t>(k)];
      const Vec3 e2 = p[static_cast<std::size_t>((k + 2) % 3)] - p[static_cast<std::size_t>(k)];
      const double angle = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
      out.row(v[static_cast<std::size_t>(k)]) += angle * n.transpose();
    }
  }
  for (Eigen::Index i = 0; i < out.rows(); ++i) {
    const double len = out.row(i).norm();
    if (len > 0) out.row(i) /= len;
  }
  return out;
}

float ShadowMap::at(const Vec3& p) const {
  if (nu <= 0 || nv <= 0) return 0.0f;
  const double h = (p - origin).dot(up);
  const Vec3 q = p - h / light.dot(up) * light - origin;
  // Texel centres sit at (i + ½)·cell.
  const double s = q.dot(u) / cell - 0.5, t = q.dot(v) / cell - 0.5;
  const double fs = std::floor(s), ft = std::floor(t);
  const int i0 = static_cast<int>(fs), j0 = static_cast<int>(ft);
  const double as = s - fs, at = t - ft;
  auto texel = [&](int i, int j) {
    return i < 0 || j < 0 || i >= nu || j >= nv
               ? 0.0
               : static_cast<double>(coverage[static_cast<std::size_t>(j) * nu + i]);
  };
  const double c = (1 - as) * (1 - at) * texel(i0, j0) + as * (1 - at) * texel(i0 + 1, j0) +
                   (1 - as) * at * texel(i0, j0 + 1) + as * at * texel(i0 + 1, j0 + 1);
  return static_cast<float>(c);
}

namespace {

/// The shadow map's plane frame (up, u, v) and its light direction, with no texels yet.
ShadowMap shadow_frame(const Ground& ground, const View& view) {
  ShadowMap m;
  m.up = ground.up.norm() > 0 ? Vec3(ground.up.normalized()) : Vec3(0, 0, 1);
  m.u = (std::abs(m.up.x()) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0)).cross(m.up).normalized();
  m.v = m.up.cross(m.u);
  // The light leans from straight above towards the key light's side (upper left, behind
  // the viewer), so the shadow falls to the lower right of what casts it.
  const Vec3 key = CameraLights(view).key;
  Vec3 side = key - key.dot(m.up) * m.up;
  side = side.norm() > 1e-9 ? Vec3(side.normalized()) : m.u;
  m.light = (std::cos(ground.tilt) * m.up + std::sin(ground.tilt) * side).normalized();
  return m;
}

/// A casting face projected into plane coordinates, with its mean height.
struct Flat {
  std::array<Vec2, 3> p;
  double height;
};

/// Every casting face above the ground, projected along the light into the plane of `m`;
/// `box` grows to hold their corners.
std::vector<Flat> flatten_casting_faces(const std::vector<Surface>& surfaces, const Ground& ground,
                                        const ShadowMap& m, Eigen::AlignedBox2d& box) {
  std::vector<Flat> flats;
  const double lift = m.light.dot(m.up);
  for (const Surface& s : surfaces) {
    if (!s.casts_shadow) continue;
    for (Eigen::Index f = 0; f < s.faces.rows(); ++f) {
      Flat fl{};
      bool above = false, finite = true;
      double hsum = 0;
      for (int k = 0; k < 3; ++k) {
        const Vec3 p = s.x.row(s.faces(f, k));
        finite = finite && p.allFinite();
        const double h = (p - ground.point).dot(m.up);
        above = above || h > 0;
        hsum += std::max(h, 0.0);
        const Vec3 q = p - std::max(h, 0.0) / lift * m.light - ground.point;
        fl.p[static_cast<std::size_t>(k)] = Vec2(q.dot(m.u), q.dot(m.v));
      }
      if (!above || !finite) continue;
      fl.height = hsum / 3.0;
      for (const Vec2& q : fl.p) box.extend(q);
      flats.push_back(fl);
    }
  }
  return flats;
}

/// Marks the texels of `cov` (m.nu×m.nv, plane coordinates from `lo`) whose centres the
/// faces cover, by the signs of the three edge functions.
void cover_texels(const std::vector<Flat>& flats, const Vec2& lo, const ShadowMap& m,
                  std::vector<float>& cov) {
  for (const Flat& fl : flats) {
    std::array<Vec2, 3> t;
    for (int k = 0; k < 3; ++k)
      t[static_cast<std::size_t>(k)] = (fl.p[static_cast<std::size_t>(k)] - lo) / m.cell;
    const double area =
        (t[1] - t[0]).x() * (t[2] - t[0]).y() - (t[1] - t[0]).y() * (t[2] - t[0]).x();
    if (area == 0) continue;
    const double sign = area > 0 ? 1.0 : -1.0;
    const int i0 =
        std::max(0, static_cast<int>(std::floor(std::min({t[0].x(), t[1].x(), t[2].x()}))));
    const int i1 =
        std::min(m.nu - 1, static_cast<int>(std::ceil(std::max({t[0].x(), t[1].x(), t[2].x()}))));
    const int j0 =
        std::max(0, static_cast<int>(std::floor(std::min({t[0].y(), t[1].y(), t[2].y()}))));
    const int j1 =
        std::min(m.nv - 1, static_cast<int>(std::ceil(std::max({t[0].y(), t[1].y(), t[2].y()}))));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const Vec2 c(i + 0.5, j + 0.5);
        bool inside = true;
        for (int k = 0; k < 3 && inside; ++k) {
          const Vec2& a = t[static_cast<std::size_t>(k)];
          const Vec2& b = t[static_cast<std::size_t>((k + 1) % 3)];
          inside = sign * ((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x()) >= 0;
        }
        if (inside) cov[static_cast<std::size_t>(j) * m.nu + i] = 1.0f;
      }
  }
}

/// Softens the coverage `cov` (m.nu×m.nv) by the penumbra: two box blurs of half-width
/// `radius` along each axis, a tent of half-width 2·radius.
void blur_coverage(const ShadowMap& m, int radius, std::vector<float>& cov) {
  std::vector<float> tmp(cov.size());
  auto blur = [&](bool along_u) {
    const int n = along_u ? m.nu : m.nv, lines = along_u ? m.nv : m.nu;
    for (int l = 0; l < lines; ++l) {
      auto idx = [&](int k) {
        return along_u ? static_cast<std::size_t>(l) * m.nu + k
                       : static_cast<std::size_t>(k) * m.nu + l;
      };
      double sum = 0;
      for (int k = -radius; k <= radius; ++k)
        if (k >= 0 && k < n) sum += cov[idx(k)];
      for (int k = 0; k < n; ++k) {
        tmp[idx(k)] = static_cast<float>(sum / (2 * radius + 1));
        const int out = k - radius, in = k + radius + 1;
        if (out >= 0) sum -= cov[idx(out)];
        if (in < n) sum += cov[idx(in)];
      }
    }
    cov.swap(tmp);
  };
  for (int pass = 0; pass < 2; ++pass) {
    blur(true);
    blur(false);
  }
}

}  // namespace

ShadowMap ground_shadow(const std::vector<Surface>& surfaces, const Ground& ground,
                        const View& view, int texels) {
  ShadowMap m = shadow_frame(ground, view);

  Eigen::AlignedBox2d box;
  const std::vector<Flat> flats = flatten_casting_faces(surfaces, ground, m, box);
  if (flats.empty()) return m;

  double mean_height = 0;
  for (const Flat& fl : flats) mean_height += fl.height;
  mean_height /= static_cast<double>(flats.size());
  const double extent = std::max(box.sizes().maxCoeff(), 1e-6);
  m.cell = extent / std::max(texels, 8);
  const double penumbra = std::tan(ground.softness) * mean_height;  // half-width, m
  const int radius = std::clamp(static_cast<int>(std::lround(0.5 * penumbra / m.cell)), 1, 48);
  const int margin = 2 * radius + 2;
  const Vec2 lo = box.min() - Vec2::Constant(margin * m.cell);
  m.origin = ground.point + lo.x() * m.u + lo.y() * m.v;
  m.nu = static_cast<int>(std::ceil(box.sizes().x() / m.cell)) + 2 * margin;
  m.nv = static_cast<int>(std::ceil(box.sizes().y() / m.cell)) + 2 * margin;
  std::vector<float> cov(static_cast<std::size_t>(m.nu) * static_cast<std::size_t>(m.nv), 0.0f);

  cover_texels(flats, lo, m, cov);
  blur_coverage(m, radius, cov);
  m.coverage = std::move(cov);
  return m;
}

// Key light from the upper left behind the viewer, fill from the right, both fixed to the
// camera so any view is lit the same way.
CameraLights::CameraLights(const View& view)
    : key((-0.45 * view.right() + 0.65 * view.up() - 0.6 * view.forward()).normalized()),
      fill((0.7 * view.right() - 0.15 * view.up() - 0.7 * view.forward()).normalized()) {}

float CameraLights::at(const Vec3& n) const {
  const double k = std::max(0.0, n.dot(key)), f = std::max(0.0, n.dot(fill));
  return static_cast<float>(0.22 + 0.68 * k + 0.22 * f);
}

Color shade_face(const Color& base, const Vec3& n, const CameraLights& lights) {
  return (base * lights.at(n)).cwiseMin(1.0f);
}

namespace {

/// Fills the image with the background: a vertical gradient, one band per output row.
void draw_background(Rasterizer& r, int width, int height, const WorldStyle& style) {
  for (int y = 0; y < height; ++y) {
    const float t = height > 1 ? static_cast<float>(y) / static_cast<float>(height - 1) : 0.0f;
    r.fill_rect(0, y, width, y + 1, mix(style.background, style.background_bottom, t));
  }
}

/// A camera-space corner and what interpolates with it (its weights on the face's corners).
struct Corner {
  Vec3 p;
  Vec3 w;
};

/// What every part of the picture is drawn with: the rasterizer, the view and its lights,
/// and the ground with its shadow (when the scene has a ground).
struct Canvas {
  Rasterizer& r;
  const View& view;
  const CameraLights& lights;
  double near;
  const std::optional<ShadowMap>& shadow;
  const std::optional<Ground>& ground;

  /// Draws a camera-space triangle clipped to the near plane, in `color` when `shade` is
  /// null, else with `shade` taking weights on the triangle's corners.
  void triangle(const std::array<Vec3, 3>& cam, const Rasterizer::Shader* shade,
                const Color& color) const {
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
  }

  /// Draws the world-space segment from `a` to `b`, clipped to the near plane.
  void segment(const Vec3& a, const Vec3& b, double width_px, const Color& color,
               double bias) const {
    Vec3 ca = view.to_camera(a), cb = view.to_camera(b);
    if (ca.z() < near && cb.z() < near) return;
    if (ca.z() < near) ca = ca + (near - ca.z()) / (cb.z() - ca.z()) * (cb - ca);
    if (cb.z() < near) cb = cb + (near - cb.z()) / (ca.z() - cb.z()) * (ca - cb);
    r.draw_line(view.project_camera(ca), view.project_camera(cb), width_px, color, Depth::Test,
                bias);
  }

  /// The factor the ground's shadow puts on the light at `p` (1 without a ground).
  float shade_factor(const Vec3& p) const {
    return shadow ? 1.0f - ground->strength * shadow->at(p) : 1.0f;
  }
};

/// Draws the ground: a square whose colour fades into the horizon with distance.
void draw_ground(const Canvas& canvas) {
  const View& view = canvas.view;
  const Ground& g = *canvas.ground;
  const Vec3 &up = canvas.shadow->up, &u = canvas.shadow->u, &v = canvas.shadow->v;
  const std::array<Vec3, 4> q = {g.point + g.half_size * (-u - v), g.point + g.half_size * (u - v),
                                 g.point + g.half_size * (u + v), g.point + g.half_size * (-u + v)};
  const Vec3 facing = up.dot(view.eye() - g.point) >= 0 ? up : Vec3(-up);
  const float light = canvas.lights.at(facing);
  for (const auto& [i, j, k] : {std::array<int, 3>{0, 1, 2}, std::array<int, 3>{0, 2, 3}}) {
    const Vec3 a = q[static_cast<std::size_t>(i)], b = q[static_cast<std::size_t>(j)],
               c = q[static_cast<std::size_t>(k)];
    const Rasterizer::Shader shade = [&](double wa, double wb, double wc) {
      const Vec3 p = wa * a + wb * b + wc * c;
      const double d = (p - g.point).norm();
      const double t = std::clamp((d - g.fade_start) / (g.half_size - g.fade_start), 0.0, 1.0);
      const float fade = static_cast<float>(t * t * (3.0 - 2.0 * t));
      const Color lit = (g.color * (light * canvas.shade_factor(p))).cwiseMin(1.0f);
      return mix(lit, g.horizon, fade);
    };
    canvas.triangle({view.to_camera(a), view.to_camera(b), view.to_camera(c)}, &shade,
                    Color::Zero());
  }
}

/// Draws a surface: the side facing the eye picks the colour; flat faces need no shader.
/// A corner whose node normal is further than `crease` (a cosine) from the face normal shades
/// flat.
void draw_surface(const Canvas& canvas, const Surface& s, double crease) {
  const View& view = canvas.view;
  const CameraLights& lights = canvas.lights;
  const bool textured = s.texture && !s.texture->empty() && s.uv.rows() == s.x.rows();
  const bool shadowed = canvas.shadow && s.receives_shadow;
  const Points3 normals = s.smooth ? vertex_normals(s.x, s.faces) : Points3();
  for (Eigen::Index f = 0; f < s.faces.rows(); ++f) {
    const Vec3 a = s.x.row(s.faces(f, 0)), b = s.x.row(s.faces(f, 1)), c = s.x.row(s.faces(f, 2));
    Vec3 n = (b - a).cross(c - a);
    const double len = n.norm();
    if (!(len > 0)) continue;
    n /= len;
    const bool front = n.dot(view.eye() - (a + b + c) / 3.0) >= 0;
    const std::array<Vec3, 3> cam = {view.to_camera(a), view.to_camera(b), view.to_camera(c)};
    const Vec3 facing = front ? n : Vec3(-n);
    const Color base =
        front ? (s.face_colors.empty() ? s.front : s.face_colors[static_cast<std::size_t>(f)])
              : s.back;
    if (!textured && !s.smooth && !shadowed) {
      canvas.triangle(cam, nullptr, shade_face(base, facing, lights));
      continue;
    }
    // Corner normals, turned to the side the eye sees.
    std::array<Vec3, 3> cn;
    for (int k = 0; k < 3; ++k) {
      Vec3 nk = s.smooth ? Vec3(normals.row(s.faces(f, k))) : n;
      if (!(nk.dot(n) >= crease)) nk = n;
      cn[static_cast<std::size_t>(k)] = front ? nk : Vec3(-nk);
    }
    const float flat_light = lights.at(facing);
    const Vec2 ua = textured ? Vec2(s.uv.row(s.faces(f, 0))) : Vec2::Zero(),
               ub = textured ? Vec2(s.uv.row(s.faces(f, 1))) : Vec2::Zero(),
               uc = textured ? Vec2(s.uv.row(s.faces(f, 2))) : Vec2::Zero();
    const Rasterizer::Shader shade = [&](double wa, double wb, double wc) {
      Color col = base;
      if (textured) {
        col = s.texture->at(wa * ua + wb * ub + wc * uc);
        if (!front) col = mix(col, s.back, s.back_tint);
      }
      float light = flat_light;
      if (s.smooth) {
        Vec3 ns = wa * cn[0] + wb * cn[1] + wc * cn[2];
        const double l = ns.norm();
        ns = l > 0 && ns.dot(facing) > 0 ? Vec3(ns / l) : facing;
        light = lights.at(ns);
      }
      if (shadowed) light *= canvas.shade_factor(wa * a + wb * b + wc * c);
      return Color((col * light).cwiseMin(1.0f));
    };
    canvas.triangle(cam, &shade, Color::Zero());
  }
}

/// Draws the wireframe overlay: every edge once per face, darker than the surface.
void draw_wireframes(const Canvas& canvas, const std::vector<Surface>& surfaces, double scale) {
  for (const Surface& s : surfaces) {
    if (!s.wireframe) continue;
    const Color wire = s.front * 0.35f;
    for (Eigen::Index f = 0; f < s.faces.rows(); ++f)
      for (int k = 0; k < 3; ++k)
        canvas.segment(s.x.row(s.faces(f, k)), s.x.row(s.faces(f, (k + 1) % 3)),
                       std::max(0.5, 0.8 * scale), wire, kLineBias);
  }
}

}  // namespace

Image draw_world(const WorldScene& scene, const Camera& camera, int width, int height,
                 const WorldStyle& style) {
  const View view(camera, width, height);
  const CameraLights lights(view);
  Rasterizer r(width, height, style.supersample, style.background);
  draw_background(r, width, height, style);

  const double near = view.near_plane();
  const double scale = height / 540.0;
  std::optional<ShadowMap> shadow;
  if (scene.ground) shadow = ground_shadow(scene.surfaces, *scene.ground, view);
  const Canvas canvas{r, view, lights, near, shadow, scene.ground};

  // The ground first, then the surfaces, the wireframe and the lines over them.
  if (scene.ground && scene.ground->draw) draw_ground(canvas);
  const double crease = std::cos(kCreaseDeg * M_PI / 180.0);
  for (const Surface& s : scene.surfaces) draw_surface(canvas, s, crease);
  if (style.wireframe) draw_wireframes(canvas, scene.surfaces, scale);

  for (const Segments& l : scene.lines)
    for (const auto& [a, b] : l.segments)
      canvas.segment(a, b, std::max(1.5, l.width_px * scale), l.color, kLineBias);

  return r.resolve();
}

}  // namespace lamina::render
