#include "lamina/scene/scene_checks.hpp"

#include <algorithm>
#include <cmath>

#include "lamina/geometry/polygon.hpp"

namespace lamina::scene_detail {
namespace {

std::string point_text(const Vec2& p) {
  return "[" + format_number(p.x()) + ", " + format_number(p.y()) + "]";
}

// Points closer than this to a boundary count as on it: a billionth of the sheet's size.
double boundary_tolerance(const std::vector<Vec2>& outline) {
  Vec2 lo = outline.front(), hi = outline.front();
  for (const Vec2& p : outline) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return 1e-9 * std::max((hi - lo).norm(), 1e-300);
}

// A simple polygon with non-zero area, made counter-clockwise.
void check_ring(std::vector<Vec2>& ring, const std::string& p, const std::string& what, double tol,
                const Context& ctx) {
  if (auto bad = find_self_intersection(ring)) {
    const std::size_t i = static_cast<std::size_t>(bad->first);
    const std::size_t j = static_cast<std::size_t>(bad->second);
    const std::size_t n = ring.size();
    ctx.fail(p, "edges " + point_text(ring[i]) + "–" + point_text(ring[(i + 1) % n]) + " and " +
                    point_text(ring[j]) + "–" + point_text(ring[(j + 1) % n]) + " of the " + what +
                    " touch or cross, expected a simple polygon");
  }
  const double area = signed_area(ring);
  if (std::abs(area) <= tol * tol)
    ctx.fail(p, "got " + what + " points enclosing zero area, expected a polygon with area");
  if (area < 0) std::reverse(ring.begin(), ring.end());
}

bool inside_strictly(const Vec2& p, const std::vector<Vec2>& ring, double tol) {
  return point_in_polygon(p, ring) && distance_to_boundary(p, ring) > tol;
}

// Inside or on the sheet: within the outline and not inside a hole.
bool on_sheet(const Vec2& p, const Sheet& sheet, double tol) {
  if (!point_in_polygon(p, sheet.outline) && distance_to_boundary(p, sheet.outline) > tol)
    return false;
  for (const auto& hole : sheet.holes)
    if (inside_strictly(p, hole, tol)) return false;
  return true;
}

void check_sheet(Sheet& sheet, const Context& ctx) {
  check_ring(sheet.outline, "/sheet/outline", "outline", boundary_tolerance(sheet.outline), ctx);
  const double tol = boundary_tolerance(sheet.outline);

  for (std::size_t h = 0; h < sheet.holes.size(); ++h) {
    auto& hole = sheet.holes[h];
    const std::string p = child_pointer("/sheet/holes", h);
    check_ring(hole, p, "hole", tol, ctx);
    for (std::size_t k = 0; k < hole.size(); ++k)
      if (!inside_strictly(hole[k], sheet.outline, tol))
        ctx.fail(child_pointer(p, k), "got hole point " + point_text(hole[k]) +
                                          ", expected a point strictly inside the outline");
    if (boundaries_intersect(hole, sheet.outline))
      ctx.fail(p, "got a hole that crosses the outline, expected it strictly inside");
    for (std::size_t g = 0; g < h; ++g) {
      const auto& other = sheet.holes[g];
      if (boundaries_intersect(hole, other) || point_in_polygon(hole[0], other) ||
          point_in_polygon(other[0], hole))
        ctx.fail(p, "got a hole that overlaps hole " + std::to_string(g) +
                        ", expected holes apart from each other");
    }
  }

  for (std::size_t n = 0; n < sheet.notches.size(); ++n) {
    const auto& notch = sheet.notches[n];
    const std::string p = child_pointer("/sheet/notches", n);
    if ((notch[1] - notch[0]).norm() <= tol)
      ctx.fail(p, "got a notch of zero length at " + point_text(notch[0]) +
                      ", expected two different ends");
    for (std::size_t k = 0; k < 2; ++k)
      if (!on_sheet(notch[k], sheet, tol))
        ctx.fail(child_pointer(p, k), "got notch end " + point_text(notch[k]) +
                                          ", expected a point inside or on the sheet");
  }
}

void check_layers(const Scene& scene, const Context& ctx) {
  const auto& layers = scene.sheet.layers;
  // Layer marks of constrained edges are 32-bit masks.
  if (layers.size() > 32)
    ctx.fail("/sheet/layers",
             "got " + std::to_string(layers.size()) + " layers, expected at most 32");
  for (std::size_t i = 0; i < layers.size(); ++i) {
    if (scene.materials.count(layers[i].material)) continue;
    std::string names;
    for (const auto& [name, m] : scene.materials) names += (names.empty() ? "" : ", ") + name;
    ctx.fail(child_pointer(child_pointer("/sheet/layers", i), "material"),
             "got \"" + layers[i].material + "\", expected one of the materials: " + names);
  }
}

void check_keyframes(const std::vector<Keyframe>& keys, const std::string& p, const Context& ctx) {
  for (std::size_t k = 1; k < keys.size(); ++k)
    if (!(keys[k].t > keys[k - 1].t))
      ctx.fail(child_pointer(child_pointer(p, k), "t"),
               "got t = " + format_number(keys[k].t) + " after t = " +
                   format_number(keys[k - 1].t) + ", expected keyframe times strictly increasing");
}

bool region_touches_sheet(const Region& r, const std::vector<Vec2>& outline) {
  if (r.kind == Region::Kind::Circle)
    return point_in_polygon(r.center, outline) ||
           distance_to_boundary(r.center, outline) <= r.radius;
  const Vec2 lo = r.box[0], hi = r.box[1];
  const std::vector<Vec2> box{lo, Vec2(hi.x(), lo.y()), hi, Vec2(lo.x(), hi.y())};
  return boundaries_intersect(box, outline) || point_in_polygon(lo, outline) ||
         r.contains(outline.front());
}

std::string region_miss(const Region& r) {
  return r.kind == Region::Kind::Box
             ? "got a box that misses the sheet, expected a region that holds part of it"
             : "got a circle that misses the sheet, expected a region that holds part of it";
}

void check_box(const Region& r, const std::string& p, const Context& ctx) {
  if (r.kind == Region::Kind::Box && !(r.box[0].x() < r.box[1].x() && r.box[0].y() < r.box[1].y()))
    ctx.fail(p + "/box", "got corners " + point_text(r.box[0]) + ", " + point_text(r.box[1]) +
                             ", expected [[x0, y0], [x1, y1]] with x0 < x1 and y0 < y1");
}

void check_refine_regions(const Scene& scene, const Context& ctx) {
  for (std::size_t i = 0; i < scene.mesh.refine.size(); ++i) {
    const std::string p = child_pointer("/mesh/refine", i);
    const Region& r = scene.mesh.refine[i];
    check_box(r, p, ctx);
    if (!region_touches_sheet(r, scene.sheet.outline)) ctx.fail(p, region_miss(r));
  }
}

void check_handles(const Scene& scene, const Context& ctx) {
  const int num_layers = static_cast<int>(scene.sheet.layers.size());
  for (std::size_t h = 0; h < scene.handles.size(); ++h) {
    const Handle& handle = scene.handles[h];
    const std::string p = child_pointer("/handles", h);
    const Region& r = handle.region;
    check_box(r, p + "/region", ctx);
    if (!region_touches_sheet(r, scene.sheet.outline)) ctx.fail(p + "/region", region_miss(r));
    for (std::size_t k = 0; k < handle.layers.size(); ++k)
      if (handle.layers[k] >= num_layers)
        ctx.fail(child_pointer(p + "/layers", k),
                 "got layer " + std::to_string(handle.layers[k]) + ", expected an index below " +
                     std::to_string(num_layers) + " (the number of sheet layers)");
    check_keyframes(handle.keyframes, p + "/keyframes", ctx);
  }
}

void check_obstacles(Scene& scene, const Context& ctx) {
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    Obstacle& o = scene.obstacles[i];
    const std::string p = child_pointer("/obstacles", i);
    if (o.type == Obstacle::Type::Mesh && o.path.empty())
      ctx.fail(p, "missing key \"path\" (a mesh obstacle needs an OBJ file)");
    if (o.type == Obstacle::Type::Plane) {
      double n = o.normal.norm();
      if (!std::isfinite(n)) {
        // Components so large that their squares overflow: scale them down first.
        o.normal /= o.normal.cwiseAbs().maxCoeff();
        n = o.normal.norm();
      }
      if (!(n > 1e-12)) ctx.fail(p + "/normal", "got a zero normal, expected a non-zero vector");
      // A normal that is unit up to rounding is kept as given: normalising it again could
      // move it by an ulp, and the written scene would not read back to the same bits.
      if (std::abs(n - 1.0) > 1e-12) o.normal /= n;
    }
    check_keyframes(o.keyframes, p + "/keyframes", ctx);
  }
}

void check_camera(const Camera& c, const Context& ctx) {
  if (!c.set) return;
  const Vec3 view = c.target - c.eye;
  if (!(view.norm() > 1e-12))
    ctx.fail("/camera/target", "got target equal to eye, expected a point away from the eye");
  if (!(c.up.cross(view).norm() > 1e-9 * view.norm() * c.up.norm()))
    ctx.fail("/camera/up", "got an up vector along the view direction, expected one across it");
}

/// The triangles the refine regions add to the first mesh: their part of the sheet (at most
/// all of it) at min_edge instead of max_edge.
double refine_triangles(const Scene& scene, double sheet_area) {
  const MeshOptions& m = scene.mesh;
  if (!m.adaptive) return 0.0;
  const double fine = 2.3 / (m.min_edge * m.min_edge) - 2.3 / (m.max_edge * m.max_edge);
  double triangles = 0.0;
  for (const Region& r : m.refine) {
    const double a = r.kind == Region::Kind::Box
                         ? (r.box[1].x() - r.box[0].x()) * (r.box[1].y() - r.box[0].y())
                         : M_PI * r.radius * r.radius;
    triangles += fine * std::min(std::max(a, 0.0), sheet_area);
  }
  return triangles;
}

double sheet_area(const Scene& scene) {
  double area = std::abs(signed_area(scene.sheet.outline));
  for (const auto& hole : scene.sheet.holes) area -= std::abs(signed_area(hole));
  return std::max(area, 0.0);
}

double plain_triangles(const Scene& scene) {
  const double h = scene.mesh.adaptive ? scene.mesh.max_edge : scene.mesh.min_edge;
  return 2.3 * sheet_area(scene) / (h * h);
}

}  // namespace

double estimated_triangles(const Scene& scene) {
  return plain_triangles(scene) + refine_triangles(scene, sheet_area(scene));
}

void check_scene(Scene& scene, const Context& ctx) {
  if (!(scene.mesh.min_edge <= scene.mesh.max_edge))
    ctx.fail("/mesh/min_edge", "got " + format_number(scene.mesh.min_edge) +
                                   ", expected min_edge ≤ max_edge (" +
                                   format_number(scene.mesh.max_edge) + ")");
  check_sheet(scene.sheet, ctx);
  check_layers(scene, ctx);
  check_refine_regions(scene, ctx);
  check_handles(scene, ctx);
  check_obstacles(scene, ctx);
  check_camera(scene.camera, ctx);

  // Refuse a resource bomb before anything is allocated for it.
  const double plain = plain_triangles(scene), refined = refine_triangles(scene, sheet_area(scene));
  const double triangles = plain + refined;  // estimated_triangles
  if (triangles > kMaxTriangles && refined > plain) {
    ctx.fail("/mesh/refine", "got regions that mesh about " + format_number(std::round(refined)) +
                                 " triangles at min_edge " + format_number(scene.mesh.min_edge) +
                                 " m; expected at most " + format_number(kMaxTriangles) +
                                 " in all (smaller regions or a larger min_edge)");
  } else if (triangles > kMaxTriangles) {
    const bool adaptive = scene.mesh.adaptive;
    const double h = adaptive ? scene.mesh.max_edge : scene.mesh.min_edge;
    const double h_ok = h * std::sqrt(triangles / kMaxTriangles);
    ctx.fail(adaptive ? "/mesh/max_edge" : "/mesh/min_edge",
             "got " + format_number(h) + " m, which meshes the sheet with about " +
                 format_number(std::round(triangles)) + " triangles; expected at most " +
                 format_number(kMaxTriangles) + " (an edge of at least " +
                 format_number(std::ceil(h_ok * 1e6) / 1e6) + " m)");
  }
}

}  // namespace lamina::scene_detail
