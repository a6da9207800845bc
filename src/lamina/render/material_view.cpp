#include "lamina/render/material_view.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "lamina/render/font.hpp"

namespace lamina::render {
namespace {

using P2 = Eigen::Vector2d;

}  // namespace

std::vector<Color> cut_stroke_colors(const std::vector<Color>& layer_colors) {
  static const Color palette[] = {srgb8(230, 90, 20), srgb8(30, 110, 220), srgb8(40, 160, 60),
                                  srgb8(160, 50, 170)};
  bool alike = false;
  for (std::size_t i = 0; i < layer_colors.size(); ++i)
    for (std::size_t j = i + 1; j < layer_colors.size(); ++j)
      alike = alike || (layer_colors[i] - layer_colors[j]).norm() < 0.12f;
  if (!alike) return layer_colors;
  std::vector<Color> out;
  for (std::size_t i = 0; i < layer_colors.size(); ++i) out.push_back(palette[i % 4]);
  return out;
}

Color separation_color(double r) {
  const Color pale = srgb8(246, 246, 246), yellow = srgb8(252, 214, 90), red = srgb8(214, 40, 28),
              dark = srgb8(110, 10, 10);
  if (!(r > 0)) return pale;
  if (r < 0.5) return mix(pale, yellow, static_cast<float>(r / 0.5));
  if (r < 1.0) return mix(yellow, red, static_cast<float>((r - 0.5) / 0.5));
  return mix(red, dark, static_cast<float>(std::min(1.0, r - 1.0)));
}

Color boundary_color() { return srgb8(20, 20, 24); }
Color notch_color() { return srgb8(150, 40, 170); }

namespace {

/// A legend entry: a stroke sample and its label.
struct Entry {
  Color outer;
  int layer;  // -1: a plain line in `outer`
  std::string label;
};

/// The legend's entries: the boundary, the notches, then a cut per layer.
std::vector<Entry> legend_entries(std::size_t layers) {
  std::vector<Entry> legend = {{boundary_color(), -1, "boundary"}, {notch_color(), -1, "notch"}};
  for (std::size_t l = 0; l < layers; ++l)
    legend.push_back({boundary_color(), static_cast<int>(l), "cut in layer " + std::to_string(l)});
  return legend;
}

/// The width an entry takes in the legend, its stroke sample `sample_width` long.
double entry_width(const Entry& e, double sample_width, double text_scale) {
  return sample_width + 3 * text_scale + text_width(e.label, text_scale) + 8 * text_scale;
}

/// Wraps the legend into as many rows as `width` needs: fills each entry's row into `row_of`
/// and returns the number of rows.
int wrap_legend(const std::vector<Entry>& legend, double pad, double sample_width,
                double text_scale, int width, std::vector<int>& row_of) {
  row_of.assign(legend.size(), 0);
  int rows = 1;
  for (std::size_t i = 0, x = 0; i < legend.size(); ++i) {
    const double ew = entry_width(legend[i], sample_width, text_scale);
    if (x > 0 && pad + x + ew > width) ++rows, x = 0;
    row_of[i] = rows - 1;
    x += static_cast<std::size_t>(std::ceil(ew));
  }
  return rows;
}

/// Where the material points land in the picture: the mesh's bounding box [lo, hi] scaled by
/// `k` and placed at `offset`, v up.
struct MaterialToPicture {
  const MaterialMesh& mesh;
  Eigen::Vector2d lo, hi;
  double k;
  P2 offset;

  /// The picture point of vertex `v`.
  P2 operator()(int v) const {
    const P2 x = mesh.X.row(v).transpose();
    return P2(offset.x() + k * (x.x() - lo.x()), offset.y() + k * (hi.y() - x.y()));
  }
};

/// Fits the material bounding box into the area between header and footer, v up.
MaterialToPicture fit_material(const MaterialMesh& mesh, int width, int height, double pad,
                               double header, double footer) {
  Eigen::Vector2d lo(0, 0), hi(1, 1);
  if (mesh.X.rows() > 0) {
    lo = mesh.X.colwise().minCoeff().transpose();
    hi = mesh.X.colwise().maxCoeff().transpose();
  }
  const Eigen::Vector2d ext = (hi - lo).cwiseMax(1e-9);
  const double aw = width - 2 * pad, ah = height - header - footer - 2 * pad;
  const double k = std::max(1e-9, std::min(aw / ext.x(), ah / ext.y()));
  const P2 offset(0.5 * (width - k * ext.x()), header + pad + 0.5 * (ah - k * ext.y()));
  return {mesh, lo, hi, k, offset};
}

/// Draws the triangles (coloured by `separation` when given, one value per face), then every
/// triangulation edge once as a hairline.
void draw_triangles(Drawing& d, const MaterialMesh& mesh, const MaterialToPicture& map,
                    const std::vector<double>* separation, double s) {
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    d.triangle(map(mesh.F(f, 0)), map(mesh.F(f, 1)), map(mesh.F(f, 2)),
               separation ? separation_color((*separation)[static_cast<std::size_t>(f)])
                          : srgb8(240, 240, 236));
  std::set<std::pair<int, int>> edges;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = mesh.F(f, c), b = mesh.F(f, (c + 1) % 3);
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  const Color wire = srgb8(150, 150, 150);
  for (const auto& [a, b] : edges) d.line(map(a), map(b), std::max(0.5, 0.7 * s), wire);
}

/// Draws the constrained edges: boundary first, then a dark casing under each cut so pale
/// layer colours still read, then one stroke per cut layer, side by side across the edge.
void draw_constrained_edges(Drawing& d, const MaterialMesh& mesh, const MaterialToPicture& map,
                            const std::vector<Color>& stroke, double w, double casing) {
  for (const ConstrainedEdge& e : mesh.edges)
    if (e.kind == EdgeKind::Boundary) d.line(map(e.va), map(e.vb), w, boundary_color());
  for (int pass = 0; pass < 2; ++pass) {
    for (const ConstrainedEdge& e : mesh.edges) {
      if (e.kind == EdgeKind::Boundary) continue;
      std::vector<int> cut_layers;
      for (int l = 0; l < static_cast<int>(stroke.size()) && l < 32; ++l)
        if (e.layer_mask & (1u << l)) cut_layers.push_back(l);
      const P2 a = map(e.va), b = map(e.vb);
      const int n = std::max<int>(1, static_cast<int>(cut_layers.size()));
      if (pass == 0) {
        // Notches are cased in their own colour, cracks made during the run in black.
        d.line(a, b, casing + (n - 1) * w,
               e.kind == EdgeKind::PreCut ? notch_color() : boundary_color());
        continue;
      }
      if (cut_layers.empty()) continue;
      P2 t = b - a;
      t = t.norm() > 0 ? P2(t / t.norm()) : P2(1, 0);
      const P2 nrm(-t.y(), t.x());
      for (int i = 0; i < n; ++i) {
        const P2 o = nrm * ((i - 0.5 * (n - 1)) * w);
        d.line(a + o, b + o, w,
               stroke[static_cast<std::size_t>(cut_layers[static_cast<std::size_t>(i)])]);
      }
    }
  }
}

/// Draws a colour bar for the separation ratio from 0 to 1 at (x, y), where there is room
/// before `width`.
void draw_separation_bar(Drawing& d, double x, double y, double text_scale, int width,
                         const Color& ink) {
  const double bw = 40 * text_scale;
  const std::string label = "sep/threshold 0..1";
  if (x + bw + 3 * text_scale + text_width(label, text_scale) < width) {
    for (int i = 0; i < 20; ++i)
      d.rect(x + bw * i / 20, y, x + bw * (i + 1) / 20 + 0.5, y + kGlyphHeight * text_scale,
             separation_color(i / 19.0));
    d.text(x + bw + 3 * text_scale, y, label, text_scale, ink);
  }
}

}  // namespace

Drawing material_view(const MaterialViewInput& in, int width, int height) {
  Drawing d(width, height, srgb8(255, 255, 255));
  const MaterialMesh& mesh = *in.mesh;
  const double s = height / 540.0;  // line widths and text scale with the image
  const double text_scale = std::max(1.0, std::round(2 * s));
  const std::vector<Color> stroke = cut_stroke_colors(in.layer_colors);
  const bool coloured = in.separation.size() == static_cast<std::size_t>(mesh.F.rows());
  const double w = std::max(2.0, 4.0 * s);
  const double casing = w + 2 * std::max(1.0, s);

  // Legend entries, wrapped into as many rows as the width needs.
  const std::vector<Entry> legend = legend_entries(stroke.size());
  const double pad = 0.05 * std::min(width, height), sw = 7 * text_scale;
  std::vector<int> row_of;
  const int rows = wrap_legend(legend, pad, sw, text_scale, width, row_of);
  const double row_h = (kLineHeight + 2) * text_scale;
  const double header = (kLineHeight + 4) * text_scale, footer = rows * row_h + 6 * text_scale;

  const MaterialToPicture map = fit_material(mesh, width, height, pad, header, footer);
  draw_triangles(d, mesh, map, coloured ? &in.separation : nullptr, s);
  draw_constrained_edges(d, mesh, map, stroke, w, casing);

  // Title and legend.
  const Color ink = srgb8(30, 30, 30);
  d.text(pad, 0.5 * (header - kGlyphHeight * text_scale), in.title, text_scale, ink);
  double x = pad;
  int row = -1;
  for (std::size_t i = 0; i < legend.size(); ++i) {
    if (row_of[i] != row) row = row_of[i], x = pad;
    const double y = height - footer + 3 * text_scale + row * row_h;
    const double ym = y + 0.5 * kGlyphHeight * text_scale;
    const Entry& e = legend[i];
    d.line(P2(x, ym), P2(x + sw, ym), e.layer < 0 ? w : casing, e.outer);
    if (e.layer >= 0)
      d.line(P2(x, ym), P2(x + sw, ym), w, stroke[static_cast<std::size_t>(e.layer)]);
    d.text(x + sw + 3 * text_scale, y, e.label, text_scale, ink);
    x += entry_width(e, sw, text_scale);
  }
  if (coloured)
    draw_separation_bar(d, x, height - footer + 3 * text_scale + row * row_h, text_scale, width,
                        ink);
  return d;
}

}  // namespace lamina::render
