#include "lamina/geometry/polygon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lamina {
namespace {

std::size_t next(std::size_t i, std::size_t n) { return i + 1 == n ? 0 : i + 1; }

// Whether c, known to be collinear with a–b, lies within the segment's bounding box.
bool on_collinear_segment(const Vec2& a, const Vec2& b, const Vec2& c) {
  return std::min(a.x(), b.x()) <= c.x() && c.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= c.y() && c.y() <= std::max(a.y(), b.y());
}

int sign(double v) { return (v > 0) - (v < 0); }

}  // namespace

double orient2d(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

double signed_area(const std::vector<Vec2>& polygon) {
  double twice = 0.0;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& p = polygon[i];
    const Vec2& q = polygon[next(i, n)];
    twice += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * twice;
}

Vec2 polygon_centroid(const std::vector<Vec2>& polygon) {
  // Shoelace weights about the first point keep the sums small for far-away polygons.
  const std::size_t n = polygon.size();
  const Vec2 o = polygon.empty() ? Vec2(0, 0) : polygon[0];
  Vec2 sum(0.0, 0.0);
  double twice_area = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 p = polygon[i] - o;
    const Vec2 q = polygon[next(i, n)] - o;
    const double w = p.x() * q.y() - q.x() * p.y();
    twice_area += w;
    sum += w * (p + q);
  }
  return o + sum / (3.0 * twice_area);
}

bool point_in_polygon(const Vec2& p, const std::vector<Vec2>& polygon) {
  bool inside = false;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[next(i, n)];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

double point_segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

double distance_to_boundary(const Vec2& p, const std::vector<Vec2>& polygon) {
  double best = std::numeric_limits<double>::infinity();
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i)
    best = std::min(best, point_segment_distance(p, polygon[i], polygon[next(i, n)]));
  return best;
}

bool segments_intersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const int o1 = sign(orient2d(a, b, c));
  const int o2 = sign(orient2d(a, b, d));
  const int o3 = sign(orient2d(c, d, a));
  const int o4 = sign(orient2d(c, d, b));
  // Proper crossing: each segment's ends lie strictly on opposite sides of the other.
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  // Otherwise they meet only if an endpoint lies on the other segment.
  if (o1 == 0 && on_collinear_segment(a, b, c)) return true;
  if (o2 == 0 && on_collinear_segment(a, b, d)) return true;
  if (o3 == 0 && on_collinear_segment(c, d, a)) return true;
  if (o4 == 0 && on_collinear_segment(c, d, b)) return true;
  return false;
}

std::optional<std::pair<int, int>> find_self_intersection(const std::vector<Vec2>& polygon) {
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[next(i, n)];
    if (a == b) return std::make_pair(static_cast<int>(i), static_cast<int>(next(i, n)));
    for (std::size_t j = i + 1; j < n; ++j) {
      const Vec2& c = polygon[j];
      const Vec2& d = polygon[next(j, n)];
      const bool follows = j == i + 1;
      const bool precedes = i == 0 && j == n - 1;
      if (follows || precedes) {
        // Neighbours share one endpoint; they are bad only if they fold back along a line.
        if (n == 3) continue;
        const Vec2& shared = follows ? b : a;
        const Vec2& p = follows ? a : b;
        const Vec2& q = follows ? d : c;
        if (orient2d(p, shared, q) == 0.0 && (p - shared).dot(q - shared) > 0.0)
          return std::make_pair(static_cast<int>(i), static_cast<int>(j));
        continue;
      }
      if (segments_intersect(a, b, c, d))
        return std::make_pair(static_cast<int>(i), static_cast<int>(j));
    }
  }
  return std::nullopt;
}

bool boundaries_intersect(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j)
      if (segments_intersect(a[i], a[next(i, a.size())], b[j], b[next(j, b.size())])) return true;
  return false;
}

}  // namespace lamina
