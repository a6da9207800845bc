#include "lamina/mesh/mesh_edges.hpp"

#include <algorithm>
#include <tuple>

namespace lamina {
namespace {

std::uint64_t edge_key(int u, int v) {
  const auto lo = static_cast<std::uint32_t>(std::min(u, v));
  const auto hi = static_cast<std::uint32_t>(std::max(u, v));
  return (static_cast<std::uint64_t>(lo) << 32) | hi;
}

}  // namespace

std::vector<EdgeSide> sorted_edge_sides(const Triangles& F, int num_vertices) {
  std::vector<EdgeSide> sides;
  sides.reserve(static_cast<std::size_t>(F.rows()) * 3);
  for (int f = 0; f < F.rows(); ++f) {
    bool valid = true;
    for (int k = 0; k < 3; ++k)
      valid = valid && F(f, k) >= 0 && F(f, k) < num_vertices && F(f, k) != F(f, (k + 1) % 3);
    if (!valid) continue;
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      sides.push_back({std::min(a, b), std::max(a, b), f, k});
    }
  }
  std::sort(sides.begin(), sides.end(), [](const EdgeSide& x, const EdgeSide& y) {
    return std::tie(x.lo, x.hi, x.face, x.corner) < std::tie(y.lo, y.hi, y.face, y.corner);
  });
  return sides;
}

ConstrainedEdgeLookup::ConstrainedEdgeLookup(const std::vector<ConstrainedEdge>& edges) {
  keys_.reserve(edges.size());
  for (std::size_t i = 0; i < edges.size(); ++i)
    keys_.push_back({edge_key(edges[i].va, edges[i].vb), static_cast<int>(i)});
  std::sort(keys_.begin(), keys_.end(), [](const Key& a, const Key& b) {
    return std::tie(a.key, a.index) < std::tie(b.key, b.index);
  });
}

int ConstrainedEdgeLookup::find(int u, int v) const {
  const std::uint64_t k = edge_key(u, v);
  const auto it = std::lower_bound(keys_.begin(), keys_.end(), k,
                                   [](const Key& a, std::uint64_t key) { return a.key < key; });
  return (it != keys_.end() && it->key == k) ? it->index : -1;
}

}  // namespace lamina
