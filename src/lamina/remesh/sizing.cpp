#include "lamina/remesh/sizing.hpp"

#include <algorithm>
#include <cmath>

#include "lamina/fracture/energy_release.hpp"
#include "lamina/mesh/mesh_edges.hpp"

namespace lamina {

std::vector<char> crack_tips(const MaterialMesh& mesh, int layer) {
  std::vector<char> tip(static_cast<std::size_t>(mesh.num_vertices()), 0);
  for (const CrackTip& t : layer_crack_tips(mesh, layer))
    tip[static_cast<std::size_t>(t.vertex)] = 1;
  return tip;
}

void add_refinement_seeds(const MaterialMesh& mesh, const LayerTopology& topo,
                          const std::vector<NodeFracture>& nodes, const std::vector<char>& tips,
                          const MeshOptions& options, double ahead, std::vector<Vec2>& seeds) {
  const double step = options.min_edge;
  for (int n = 0; n < topo.num_nodes(); ++n) {
    const NodeFracture& nf = nodes[static_cast<std::size_t>(n)];
    const int v = topo.node_vertex[static_cast<std::size_t>(n)];
    const bool tip = tips[static_cast<std::size_t>(v)] != 0;
    if (!tip && !(nf.ratio >= options.refine_fraction)) continue;
    const Vec2 origin = mesh.X.row(v);
    seeds.push_back(origin);
    // Ahead along the crack the node would start: where it will need the detail next. A
    // tip under no load has no direction worth following.
    if (!(nf.ratio > 0.0)) continue;
    for (int r = 0; r < 2; ++r) {
      const CrackRay& ray = nf.path.ray[static_cast<std::size_t>(r)];
      if (!ray.used) continue;
      const Vec2 dir = (r == 0 ? 1.0 : -1.0) * nf.path.direction;
      for (double s = step; s <= ahead + 1e-12; s += step) seeds.push_back(origin + s * dir);
    }
  }
}

void add_region_seeds(const Region& region, double spacing, const Vec2& lo, const Vec2& hi,
                      double reach, std::vector<Vec2>& seeds) {
  const bool box = region.kind == Region::Kind::Box;
  const Vec2 r_lo = box ? region.box[0] : region.center - Vec2::Constant(region.radius);
  const Vec2 r_hi = box ? region.box[1] : region.center + Vec2::Constant(region.radius);
  // The grid spans the region's part of the box (grown by a spacing), in whole steps that end
  // on the far side, so that a box's corners and edges are seeds.
  const Vec2 g_lo = r_lo.cwiseMax(lo - Vec2::Constant(spacing));
  const Vec2 g_hi = r_hi.cwiseMin(hi + Vec2::Constant(spacing));
  if (g_lo.x() <= g_hi.x() && g_lo.y() <= g_hi.y()) {
    const int nx = std::max(1, static_cast<int>(std::ceil((g_hi.x() - g_lo.x()) / spacing)));
    const int ny = std::max(1, static_cast<int>(std::ceil((g_hi.y() - g_lo.y()) / spacing)));
    for (int i = 0; i <= nx; ++i)
      for (int j = 0; j <= ny; ++j) {
        const Vec2 p(g_lo.x() + (g_hi.x() - g_lo.x()) * i / nx,
                     g_lo.y() + (g_hi.y() - g_lo.y()) * j / ny);
        if (region.contains(p)) seeds.push_back(p);
      }
  }
  if (box) return;
  // The nearest point of a box region to a point of the box lies in the box, but a circle's
  // may lie outside it, on the rim: the rim's seeds reach further.
  const Vec2 c_lo = lo - Vec2::Constant(reach), c_hi = hi + Vec2::Constant(reach);
  const int n = std::max(8, static_cast<int>(std::ceil(2.0 * M_PI * region.radius / spacing)));
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * M_PI * k / n;
    const Vec2 p = region.center + region.radius * Vec2(std::cos(a), std::sin(a));
    if (p.x() >= c_lo.x() && p.x() <= c_hi.x() && p.y() >= c_lo.y() && p.y() <= c_hi.y())
      seeds.push_back(p);
  }
}

void add_refine_region_seeds(const MeshOptions& options, const Vec2& lo, const Vec2& hi,
                             std::vector<Vec2>& seeds) {
  const double past = (options.max_edge - options.min_edge) / options.gradation;
  const double reach = std::min(past, (hi - lo).norm());
  for (const Region& r : options.refine)
    add_region_seeds(r, 0.5 * options.min_edge, lo, hi, reach, seeds);
}

SizingSpec remesh_sizing(const MeshOptions& options, std::vector<Vec2> seeds) {
  SizingSpec h;
  h.h_max = options.max_edge;
  h.h_min = options.min_edge;
  h.gradation = options.gradation;
  // One seed per point, in a fixed order: the field and the checkpoint do not depend on how
  // often a point was added.
  std::sort(seeds.begin(), seeds.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  seeds.erase(std::unique(seeds.begin(), seeds.end()), seeds.end());
  h.seeds = std::move(seeds);
  return h;
}

int oversized_faces(const MaterialMesh& mesh, const SizingSpec& spec, double slack) {
  const SizingLookup h(spec);
  int count = 0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Vec2 a = mesh.X.row(mesh.F(f, 0)), b = mesh.X.row(mesh.F(f, 1)),
               c = mesh.X.row(mesh.F(f, 2));
    const double longest = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    if (longest > h((a + b + c) / 3.0) * (1.0 + slack)) ++count;
  }
  return count;
}

}  // namespace lamina
