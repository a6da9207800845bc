#pragma once
/// A small chart: line series and stacked areas over a shared x axis, with ticks, axis
/// titles and a legend, drawn into a Drawing (so it can be a PNG or an SVG).
#include <string>
#include <vector>

#include "lamina/render/color.hpp"
#include "lamina/render/drawing.hpp"

namespace lamina::render {

struct Series {
  std::string label;
  std::vector<double> y;  ///< one per x; NaN leaves a gap (a line) or counts as 0 (an area)
  Color color;
};

struct Plot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<double> x;      ///< ascending
  std::vector<Series> areas;  ///< stacked from 0 upwards, in order
  std::vector<Series> lines;  ///< drawn over the areas
  bool y_from_zero = true;    ///< include 0 in the y range
  bool x_integer = true;      ///< x values are frame numbers: ticks at whole numbers
};

/// "Nice" tick positions (steps of 1, 2 or 5 × 10^k, at least `min_step`) inside [lo, hi],
/// about `target` of them.
std::vector<double> nice_ticks(double lo, double hi, int target = 5, double min_step = 0);
/// A short label for a tick value: up to 4 significant digits, exponent when needed.
std::string tick_label(double v);
/// The i-th of a set of distinct series colours.
Color series_color(int i);

/// The chart as a width×height drawing. An x range of one point is widened so the axes
/// stay defined; with no data at all the axes are drawn with a "no data" note.
Drawing draw_plot(const Plot& plot, int width, int height);

}  // namespace lamina::render
