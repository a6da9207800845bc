#include "lamina/render/drawing.hpp"

#include <cstdio>

#include "lamina/render/font.hpp"
#include "lamina/render/rasterizer.hpp"

namespace lamina::render {
namespace {

std::string hex(const Color& c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", linear_to_srgb8(c[0]), linear_to_srgb8(c[1]),
                linear_to_srgb8(c[2]));
  return buf;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else
      out += c;
  }
  return out;
}

}  // namespace

Drawing::Drawing(int width, int height, const Color& background)
    : width_(width), height_(height), background_(background) {}

void Drawing::triangle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                       const Color& color) {
  items_.push_back({Kind::Triangle, a, b, c, 0.0, color, {}, false});
}

void Drawing::line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double width_px,
                   const Color& color) {
  items_.push_back({Kind::Line, a, b, Eigen::Vector2d::Zero(), width_px, color, {}, false});
}

void Drawing::rect(double x0, double y0, double x1, double y1, const Color& color) {
  items_.push_back(
      {Kind::Rect, {x0, y0}, {x1, y1}, Eigen::Vector2d::Zero(), 0.0, color, {}, false});
}

void Drawing::text(double x, double y, const std::string& text, double scale, const Color& color,
                   bool vertical) {
  items_.push_back({Kind::Text,
                    {x, y},
                    Eigen::Vector2d::Zero(),
                    Eigen::Vector2d::Zero(),
                    scale,
                    color,
                    text,
                    vertical});
}

Image Drawing::rasterize(int supersample) const {
  Rasterizer r(width_, height_, supersample, background_);
  for (const Item& it : items_) {
    switch (it.kind) {
      case Kind::Triangle:
        r.fill_triangle({it.a.x(), it.a.y(), 0}, {it.b.x(), it.b.y(), 0}, {it.c.x(), it.c.y(), 0},
                        it.color);
        break;
      case Kind::Line:
        r.draw_line({it.a.x(), it.a.y(), 0}, {it.b.x(), it.b.y(), 0}, it.size, it.color);
        break;
      case Kind::Rect:
        r.fill_rect(it.a.x(), it.a.y(), it.b.x(), it.b.y(), it.color);
        break;
      case Kind::Text:
        if (it.vertical)
          draw_text_vertical(r, it.a.x(), it.a.y(), it.text, it.size, it.color);
        else
          draw_text(r, it.a.x(), it.a.y(), it.text, it.size, it.color);
        break;
    }
  }
  return r.resolve();
}

std::string Drawing::svg() const {
  std::string s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(width_) +
       "\" height=\"" + std::to_string(height_) + "\" viewBox=\"0 0 " + std::to_string(width_) +
       " " + std::to_string(height_) + "\">\n";
  s += "<rect width=\"100%\" height=\"100%\" fill=\"" + hex(background_) + "\"/>\n";
  for (const Item& it : items_) {
    switch (it.kind) {
      case Kind::Triangle:
        // A hairline stroke in the fill colour hides the seams SVG viewers leave between
        // anti-aliased neighbours.
        s += "<polygon points=\"" + num(it.a.x()) + "," + num(it.a.y()) + " " + num(it.b.x()) +
             "," + num(it.b.y()) + " " + num(it.c.x()) + "," + num(it.c.y()) + "\" fill=\"" +
             hex(it.color) + "\" stroke=\"" + hex(it.color) + "\" stroke-width=\"0.3\"/>\n";
        break;
      case Kind::Line:
        s += "<line x1=\"" + num(it.a.x()) + "\" y1=\"" + num(it.a.y()) + "\" x2=\"" +
             num(it.b.x()) + "\" y2=\"" + num(it.b.y()) + "\" stroke=\"" + hex(it.color) +
             "\" stroke-width=\"" + num(it.size) + "\" stroke-linecap=\"square\"/>\n";
        break;
      case Kind::Rect:
        s += "<rect x=\"" + num(it.a.x()) + "\" y=\"" + num(it.a.y()) + "\" width=\"" +
             num(it.b.x() - it.a.x()) + "\" height=\"" + num(it.b.y() - it.a.y()) + "\" fill=\"" +
             hex(it.color) + "\"/>\n";
        break;
      case Kind::Text: {
        // The bitmap font's cell is 7 font pixels high; SVG places text by its baseline.
        const double size = 8.5 * it.size;
        if (it.vertical)
          s += "<text transform=\"translate(" + num(it.a.x() + 7 * it.size) + "," + num(it.a.y()) +
               ") rotate(-90)\"";
        else
          s += "<text x=\"" + num(it.a.x()) + "\" y=\"" + num(it.a.y() + 7 * it.size) + "\"";
        s += " font-family=\"monospace\" font-size=\"" + num(size) + "\" fill=\"" + hex(it.color) +
             "\">" + escape(it.text) + "</text>\n";
        break;
      }
    }
  }
  s += "</svg>\n";
  return s;
}

}  // namespace lamina::render
