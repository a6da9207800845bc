#pragma once
/// A bounding-box tree over boxes that move: built once for a set of primitives, then refit
/// (its boxes recomputed bottom-up, its shape kept) as long as the primitives stay the same,
/// which is how self-contact's broad phase follows a sheet from substep to substep. Its shape
/// depends only on the boxes it was built from, and queries answer in ascending primitive
/// order, so no answer depends on the tree or on the thread count.
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <utility>
#include <vector>

#include "lamina/core/types.hpp"

namespace lamina {

class BoxTree {
 public:
  /// Builds the tree over `boxes` (one per primitive), splitting at the median of their
  /// centres along the widest axis, ties by index.
  void build(const std::vector<Eigen::AlignedBox3d>& boxes);
  /// Recomputes every node's box from `boxes`, which must hold as many boxes as the build.
  void refit(const std::vector<Eigen::AlignedBox3d>& boxes);
  int size() const { return static_cast<int>(order_.size()); }
  /// Every pair (i, j), i < j, of primitives whose boxes overlap and for which keep(i, j)
  /// holds, in an order that depends only on the boxes the tree was built from: the tree is
  /// descended against itself, so a region is visited once for all the primitives in it;
  /// the descent is shared between threads.
  template <class Keep>
  std::vector<std::pair<int, int>> overlapping_pairs(const Keep& keep) const;

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    int left = -1;  ///< children; -1 for a leaf (a node's children follow it)
    int right = -1;
    int begin = 0;  ///< the node's range [begin, end) of order_
    int end = 0;
  };
  template <class Keep>
  void descend(int a, int b, const Keep& keep, std::vector<std::pair<int, int>>* out) const;
  /// The node pairs the descent starts from, one task each.
  std::vector<std::pair<int, int>> node_pairs_to_descend() const;
  /// Whether the descent of (a, b) opens a (else b).
  bool opens_first(int a, int b) const;
  int build_node(int begin, int end, const std::vector<Eigen::AlignedBox3d>& boxes,
                 const std::vector<Vec3>& centre);

  std::vector<Node> nodes_;
  std::vector<Eigen::AlignedBox3d> boxes_;  ///< the primitives' boxes of the last build or refit
  std::vector<int> order_;                  ///< primitive indices, grouped by leaf
};

template <class Keep>
std::vector<std::pair<int, int>> BoxTree::overlapping_pairs(const Keep& keep) const {
  const std::vector<std::pair<int, int>> tasks = node_pairs_to_descend();
  std::vector<std::vector<std::pair<int, int>>> found(tasks.size());
  tbb::parallel_for(std::size_t(0), tasks.size(), [&](std::size_t t) {
    descend(tasks[t].first, tasks[t].second, keep, &found[t]);
  });
  std::vector<std::pair<int, int>> out;
  for (const auto& f : found) out.insert(out.end(), f.begin(), f.end());
  return out;
}

template <class Keep>
void BoxTree::descend(int a, int b, const Keep& keep, std::vector<std::pair<int, int>>* out) const {
  const Node& na = nodes_[static_cast<std::size_t>(a)];
  const Node& nb = nodes_[static_cast<std::size_t>(b)];
  if (a != b && !na.box.intersects(nb.box)) return;
  if (na.left < 0 && nb.left < 0) {
    for (int i = na.begin; i < na.end; ++i) {
      const int p = order_[static_cast<std::size_t>(i)];
      // A leaf against itself: each pair once.
      for (int j = a == b ? i + 1 : nb.begin; j < nb.end; ++j) {
        const int q = order_[static_cast<std::size_t>(j)];
        const int lo = p < q ? p : q, hi = p < q ? q : p;
        if (boxes_[static_cast<std::size_t>(p)].intersects(boxes_[static_cast<std::size_t>(q)]) &&
            keep(lo, hi))
          out->emplace_back(lo, hi);
      }
    }
    return;
  }
  if (a == b) {
    descend(na.left, na.left, keep, out);
    descend(na.right, na.right, keep, out);
    descend(na.left, na.right, keep, out);
  } else if (opens_first(a, b)) {
    descend(na.left, b, keep, out);
    descend(na.right, b, keep, out);
  } else {
    descend(a, nb.left, keep, out);
    descend(a, nb.right, keep, out);
  }
}

}  // namespace lamina
