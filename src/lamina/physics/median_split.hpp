#pragma once
/// The split both bounding-box trees use (TriangleBvh, BoxTree): the median of a range of
/// primitives along the widest axis of their centres, ties broken by index, so a tree's
/// shape depends only on its primitives and is the same on every platform.
#include <Eigen/Geometry>
#include <algorithm>
#include <vector>

#include "lamina/core/types.hpp"

namespace lamina {

/// Reorders order[begin, end) about its median along the widest axis of `centres` (the box
/// of their centres) and returns the median's position; `centre` is per primitive.
inline int median_split(std::vector<int>& order, int begin, int end,
                        const std::vector<Vec3>& centre, const Eigen::AlignedBox3d& centres) {
  int axis = 0;
  const Vec3 extent = centres.sizes();
  for (int i = 1; i < 3; ++i)
    if (extent[i] > extent[axis]) axis = i;
  const int mid = begin + (end - begin) / 2;
  std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                   [&](int l, int r) {
                     const double cl = centre[static_cast<std::size_t>(l)][axis];
                     const double cr = centre[static_cast<std::size_t>(r)][axis];
                     return cl < cr || (cl == cr && l < r);
                   });
  return mid;
}

}  // namespace lamina
