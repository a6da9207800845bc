#include "lamina/render/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "lamina/render/font.hpp"

namespace lamina::render {
namespace {

using P2 = Eigen::Vector2d;

bool finite(double v) { return std::isfinite(v); }

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target, double min_step) {
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  step = std::max(step, min_step);
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + 1e-9 * step; t += step)
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  return ticks;
}

std::string tick_label(double v) {
  char buf[32];
  const double a = std::abs(v);
  if (a != 0 && (a >= 1e5 || a < 1e-3))
    std::snprintf(buf, sizeof buf, "%.2g", v);
  else
    std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

Color series_color(int i) {
  static const Color palette[] = {srgb8(31, 119, 180),  srgb8(255, 127, 14),  srgb8(44, 160, 44),
                                  srgb8(214, 39, 40),   srgb8(148, 103, 189), srgb8(140, 86, 75),
                                  srgb8(227, 119, 194), srgb8(127, 127, 127)};
  return palette[static_cast<std::size_t>(i) % 8];
}

namespace {

/// The plot's data ranges and the ticks along them.
struct Axes {
  double xlo, xhi, ylo, yhi;
  bool empty;  ///< no finite data to draw
  std::vector<double> xt, yt;
};

/// The ranges of the data (stacked totals for areas, finite values for lines), widened so the
/// axes stay defined and the y range covers whole tick steps, with their ticks.
Axes plot_axes(const Plot& plot) {
  const std::size_t n = plot.x.size();

  // Data ranges: stacked totals for areas, finite values for lines.
  double xlo = std::numeric_limits<double>::infinity(), xhi = -xlo, ylo = xlo, yhi = -xlo;
  for (double v : plot.x)
    if (finite(v)) xlo = std::min(xlo, v), xhi = std::max(xhi, v);
  for (std::size_t i = 0; i < n; ++i) {
    double stack = 0;
    for (const Series& s : plot.areas)
      if (i < s.y.size() && finite(s.y[i])) stack += s.y[i];
    if (!plot.areas.empty()) ylo = std::min(ylo, 0.0), yhi = std::max(yhi, stack);
    for (const Series& s : plot.lines)
      if (i < s.y.size() && finite(s.y[i]))
        ylo = std::min(ylo, s.y[i]), yhi = std::max(yhi, s.y[i]);
  }
  const bool empty = !(yhi >= ylo) || !(xhi >= xlo);
  if (!(xhi >= xlo)) xlo = 0, xhi = 1;
  if (xhi == xlo) xlo -= 0.5, xhi += 0.5;
  if (!(yhi >= ylo)) ylo = 0, yhi = 1;
  if (plot.y_from_zero) ylo = std::min(ylo, 0.0), yhi = std::max(yhi, 0.0);
  if (yhi == ylo) yhi = ylo + 1;
  // Widen the y range to whole tick steps so the top and bottom lines are labelled.
  std::vector<double> yt = nice_ticks(ylo, yhi + 0.05 * (yhi - ylo));
  if (yt.size() >= 2) {
    const double step = yt[1] - yt[0];
    ylo = std::min(ylo, yt.front());
    while (yt.back() < yhi * (1 + 1e-9)) yt.push_back(yt.back() + step);
    yhi = yt.back();
  }
  const std::vector<double> xt = nice_ticks(xlo, xhi, 6, plot.x_integer ? 1.0 : 0.0);
  return {xlo, xhi, ylo, yhi, empty, xt, yt};
}

/// Maps data to pixels: [xlo, xhi]×[ylo, yhi] onto the plot area [px0, px1]×[py0, py1], y up.
struct PlotArea {
  double xlo, xhi, ylo, yhi;
  double px0, px1, py0, py1;
  double X(double v) const { return px0 + (v - xlo) / (xhi - xlo) * (px1 - px0); }
  double Y(double v) const { return py1 - (v - ylo) / (yhi - ylo) * (py1 - py0); }
};

/// Draws the grid lines and tick labels of the ticks inside the ranges.
void draw_grid(Drawing& d, const PlotArea& area, const Axes& axes, double ts, const Color& grid,
               const Color& ink) {
  for (double t : axes.yt) {
    if (t < area.ylo || t > area.yhi) continue;
    d.line(P2(area.px0, area.Y(t)), P2(area.px1, area.Y(t)), 1.0, grid);
    const std::string lab = tick_label(t);
    d.text(area.px0 - 4 * ts - text_width(lab, ts), area.Y(t) - 3.5 * ts, lab, ts, ink);
  }
  for (double t : axes.xt) {
    if (t < area.xlo || t > area.xhi) continue;
    d.line(P2(area.X(t), area.py0), P2(area.X(t), area.py1), 1.0, grid);
    const std::string lab = tick_label(t);
    d.text(area.X(t) - 0.5 * text_width(lab, ts), area.py1 + 4 * ts, lab, ts, ink);
  }
}

/// Draws the stacked areas, each a quad strip between the running lower and upper curves.
void draw_areas(Drawing& d, const Plot& plot, const PlotArea& area) {
  const std::size_t n = plot.x.size();
  std::vector<double> base(n, 0.0);
  for (const Series& s : plot.areas) {
    std::vector<double> top_y(n);
    for (std::size_t i = 0; i < n; ++i)
      top_y[i] = base[i] + (i < s.y.size() && finite(s.y[i]) ? s.y[i] : 0.0);
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const P2 a(area.X(plot.x[i]), area.Y(base[i])), b(area.X(plot.x[i + 1]), area.Y(base[i + 1])),
          c(area.X(plot.x[i + 1]), area.Y(top_y[i + 1])), e(area.X(plot.x[i]), area.Y(top_y[i]));
      d.triangle(a, b, c, s.color);
      d.triangle(a, c, e, s.color);
    }
    base = top_y;
  }
}

/// Draws the line series over the areas, leaving gaps at values that are not finite; a
/// single point shows as a small square.
void draw_lines(Drawing& d, const Plot& plot, const PlotArea& area, double ts) {
  const std::size_t n = plot.x.size();
  for (const Series& s : plot.lines) {
    const double lw = std::max(1.0, 1.5 * ts);
    for (std::size_t i = 0; i + 1 < n && i + 1 < s.y.size(); ++i)
      if (finite(s.y[i]) && finite(s.y[i + 1]))
        d.line(P2(area.X(plot.x[i]), area.Y(s.y[i])), P2(area.X(plot.x[i + 1]), area.Y(s.y[i + 1])),
               lw, s.color);
    if (n == 1 && !s.y.empty() && finite(s.y[0]))
      d.rect(area.X(plot.x[0]) - 2 * ts, area.Y(s.y[0]) - 2 * ts, area.X(plot.x[0]) + 2 * ts,
             area.Y(s.y[0]) + 2 * ts, s.color);
  }
}

/// Draws the legend right of the plot area: a colour swatch and the label of each entry.
void draw_legend(Drawing& d, const std::vector<const Series*>& entries, const PlotArea& area,
                 double ts, const Color& ink) {
  const double lx = area.px1 + 10 * ts, ly = area.py0;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const double y = ly + i * kLineHeight * ts;
    d.rect(lx, y + 1 * ts, lx + 8 * ts, y + 6 * ts, entries[i]->color);
    d.text(lx + 12 * ts, y, entries[i]->label, ts, ink);
  }
}

}  // namespace

Drawing draw_plot(const Plot& plot, int width, int height) {
  Drawing d(width, height, srgb8(255, 255, 255));
  const double ts = std::max(1.0, std::round(height / 240.0));  // font pixel size
  const Color ink = srgb8(30, 30, 30), grid = srgb8(225, 225, 225), axis = srgb8(90, 90, 90);
  const Axes axes = plot_axes(plot);

  // Layout: room for the title above, tick labels and the x title below, the y title and
  // the widest tick label on the left.
  std::size_t widest = 0;
  for (double t : axes.yt) widest = std::max(widest, tick_label(t).size());
  const double left = (kLineHeight + 4) * ts + (widest * kGlyphAdvance + 4) * ts;
  const double top = (kLineHeight + 6) * ts, bottom = (2 * kLineHeight + 6) * ts;
  std::vector<const Series*> entries;
  for (const Series& s : plot.areas) entries.push_back(&s);
  for (const Series& s : plot.lines) entries.push_back(&s);
  std::size_t longest = 0;
  for (const Series* s : entries) longest = std::max(longest, s->label.size());
  // The legend sits right of the plot area so it never hides data.
  const double legend_w = longest > 0 ? (longest * kGlyphAdvance + 14) * ts : 0.0;
  const double right = 12 * ts + legend_w;
  const PlotArea area{axes.xlo, axes.xhi,      axes.ylo, axes.yhi,
                      left,     width - right, top,      height - bottom};
  const double px0 = area.px0, px1 = area.px1, py0 = area.py0, py1 = area.py1;

  draw_grid(d, area, axes, ts, grid, ink);
  draw_areas(d, plot, area);
  draw_lines(d, plot, area, ts);

  // Axes, titles, legend.
  d.line(P2(px0, py1), P2(px1, py1), 1.0, axis);
  d.line(P2(px0, py0), P2(px0, py1), 1.0, axis);
  d.text(px0, 0.5 * (top - kGlyphHeight * ts), plot.title, ts, ink);
  d.text(0.5 * (px0 + px1 - text_width(plot.x_label, ts)), height - (kLineHeight + 1) * ts,
         plot.x_label, ts, ink);
  d.text(3 * ts, 0.5 * (py0 + py1 + text_width(plot.y_label, ts)), plot.y_label, ts, ink, true);
  if (axes.empty)
    d.text(0.5 * (px0 + px1) - text_width("no data", ts) / 2, 0.5 * (py0 + py1), "no data", ts,
           ink);

  if (legend_w > 0) draw_legend(d, entries, area, ts, ink);
  return d;
}

}  // namespace lamina::render
