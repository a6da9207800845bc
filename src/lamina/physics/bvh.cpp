#include "lamina/physics/bvh.hpp"

#include <algorithm>
#include <array>
#include <numeric>

#include "lamina/physics/median_split.hpp"
#include "lamina/physics/segment_triangle.hpp"

namespace lamina {
namespace {

constexpr int kLeafSize = 4;
/// Deep enough for any tree: a median split halves the range, so depth ≤ log2(|F|) + 1.
constexpr int kStackSize = 128;

/// Whether segment a + t·d meets the box for some t in [0, t_max].
bool segment_hits_box(const Eigen::AlignedBox3d& box, const Vec3& a, const Vec3& d, double t_max) {
  double t0 = 0.0, t1 = t_max;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0) {
      if (a[i] < box.min()[i] || a[i] > box.max()[i]) return false;
      continue;
    }
    double ta = (box.min()[i] - a[i]) / d[i];
    double tb = (box.max()[i] - a[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

TriangleBvh::TriangleBvh(const Points3& V, const Triangles& F) : V_(V), F_(F) {
  const int n = static_cast<int>(F_.rows());
  if (n == 0) return;
  std::vector<Vec3> centroid(static_cast<std::size_t>(n));
  Eigen::AlignedBox3d all;
  for (int f = 0; f < n; ++f) {
    Vec3 c = Vec3::Zero();
    for (int k = 0; k < 3; ++k) {
      const Vec3 p = V_.row(F_(f, k)).transpose();
      all.extend(p);
      c += p;
    }
    centroid[static_cast<std::size_t>(f)] = c / 3.0;
  }
  // Padding keeps flat boxes (axis-aligned triangles) from being missed by rounding in
  // the slab test; it only makes pruning slightly more conservative.
  const double pad = 1e-9 * all.diagonal().norm() + 1e-300;
  order_.resize(static_cast<std::size_t>(n));
  std::iota(order_.begin(), order_.end(), 0);
  nodes_.reserve(static_cast<std::size_t>(2 * (n / kLeafSize + 1)));
  build(0, n, centroid, pad);
}

int TriangleBvh::build(int begin, int end, const std::vector<Vec3>& centroid, double pad) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Eigen::AlignedBox3d box, centres;
  for (int i = begin; i < end; ++i) {
    const int f = order_[static_cast<std::size_t>(i)];
    for (int k = 0; k < 3; ++k) box.extend(Vec3(V_.row(F_(f, k)).transpose()));
    centres.extend(centroid[static_cast<std::size_t>(f)]);
  }
  box.min().array() -= pad;
  box.max().array() += pad;
  nodes_[static_cast<std::size_t>(id)].box = box;
  if (end - begin <= kLeafSize) {
    nodes_[static_cast<std::size_t>(id)].begin = begin;
    nodes_[static_cast<std::size_t>(id)].end = end;
    return id;
  }

  const int mid = median_split(order_, begin, end, centroid, centres);
  const int left = build(begin, mid, centroid, pad);
  const int right = build(mid, end, centroid, pad);
  nodes_[static_cast<std::size_t>(id)].left = left;
  nodes_[static_cast<std::size_t>(id)].right = right;
  return id;
}

BvhClosestHit TriangleBvh::closest_point(const Vec3& p) const {
  BvhClosestHit best;
  if (nodes_.empty()) return best;
  std::array<int, kStackSize> stack;
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[static_cast<std::size_t>(stack[--top])];
    // Equal distances are still visited so a lower-index tie can win.
    if (node.box.squaredExteriorDistance(p) > best.squared_distance) continue;
    if (node.left < 0) {
      for (int i = node.begin; i < node.end; ++i) {
        const int f = order_[static_cast<std::size_t>(i)];
        TriangleFeature feature;
        const Vec3 q =
            closest_point_triangle(p, V_.row(F_(f, 0)).transpose(), V_.row(F_(f, 1)).transpose(),
                                   V_.row(F_(f, 2)).transpose(), &feature);
        const double d2 = (p - q).squaredNorm();
        if (d2 < best.squared_distance || (d2 == best.squared_distance && f < best.triangle)) {
          best.triangle = f;
          best.point = q;
          best.squared_distance = d2;
          best.feature = feature;
        }
      }
      continue;
    }
    // Visit the nearer child first: it usually shrinks the bound for the other.
    const Node& l = nodes_[static_cast<std::size_t>(node.left)];
    const Node& r = nodes_[static_cast<std::size_t>(node.right)];
    const bool left_first = l.box.squaredExteriorDistance(p) <= r.box.squaredExteriorDistance(p);
    stack[top++] = left_first ? node.right : node.left;
    stack[top++] = left_first ? node.left : node.right;
  }
  return best;
}

BvhSegmentHit TriangleBvh::first_hit(const Vec3& a, const Vec3& b) const {
  BvhSegmentHit best;
  if (nodes_.empty()) return best;
  const Vec3 d = b - a;
  std::array<int, kStackSize> stack;
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[static_cast<std::size_t>(stack[--top])];
    if (!segment_hits_box(node.box, a, d, best.t)) continue;
    if (node.left < 0) {
      for (int i = node.begin; i < node.end; ++i) {
        const int f = order_[static_cast<std::size_t>(i)];
        double t = 0.0;
        if (!segment_triangle_intersect(a, b, V_.row(F_(f, 0)).transpose(),
                                        V_.row(F_(f, 1)).transpose(), V_.row(F_(f, 2)).transpose(),
                                        &t))
          continue;
        if (best.triangle < 0 || t < best.t || (t == best.t && f < best.triangle)) {
          best.triangle = f;
          best.t = t;
        }
      }
      continue;
    }
    stack[top++] = node.right;
    stack[top++] = node.left;
  }
  if (best.triangle >= 0) best.point = a + best.t * d;
  return best;
}

void TriangleBvh::triangles_in_box(const Eigen::AlignedBox3d& box, std::vector<int>* out) const {
  if (nodes_.empty()) return;
  const std::size_t first = out->size();
  std::array<int, kStackSize> stack;
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[static_cast<std::size_t>(stack[--top])];
    if (!node.box.intersects(box)) continue;
    if (node.left < 0) {
      for (int i = node.begin; i < node.end; ++i) {
        const int f = order_[static_cast<std::size_t>(i)];
        Eigen::AlignedBox3d tb(V_.row(F_(f, 0)).transpose());
        tb.extend(V_.row(F_(f, 1)).transpose());
        tb.extend(V_.row(F_(f, 2)).transpose());
        if (tb.intersects(box)) out->push_back(f);
      }
      continue;
    }
    stack[top++] = node.right;
    stack[top++] = node.left;
  }
  std::sort(out->begin() + static_cast<std::ptrdiff_t>(first), out->end());
}

}  // namespace lamina
