#include "lamina/physics/self_intersection.hpp"

#include "lamina/core/parallel.hpp"
#include "lamina/physics/box_tree.hpp"
#include "lamina/physics/segment_triangle.hpp"

namespace lamina {

bool triangles_cross(const Vec3& a0, const Vec3& a1, const Vec3& a2, const Vec3& b0, const Vec3& b1,
                     const Vec3& b2) {
  double t = 0.0;
  const Vec3* a[3] = {&a0, &a1, &a2};
  const Vec3* b[3] = {&b0, &b1, &b2};
  for (int k = 0; k < 3; ++k) {
    if (segment_triangle_intersect(*a[k], *a[(k + 1) % 3], b0, b1, b2, &t)) return true;
    if (segment_triangle_intersect(*b[k], *b[(k + 1) % 3], a0, a1, a2, &t)) return true;
  }
  return false;
}

SelfIntersections count_self_intersections(const ContactSurface& surface, const Points3& x) {
  const int nf = static_cast<int>(surface.faces.size());
  std::vector<Eigen::AlignedBox3d> boxes(static_cast<std::size_t>(nf));
  auto corner = [&](int f, int k) -> Vec3 {
    return x.row(surface.faces[static_cast<std::size_t>(f)][static_cast<std::size_t>(k)])
        .transpose();
  };
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) boxes[static_cast<std::size_t>(f)].extend(corner(f, k));
  BoxTree tree;
  tree.build(boxes);
  const std::vector<std::pair<int, int>> near =
      tree.overlapping_pairs([&](int f, int g) { return face_face_pair(surface, f, g); });
  std::vector<char> kind(near.size(), 0);  // 1 within a layer, 2 across layers
  parallel_for(static_cast<std::ptrdiff_t>(near.size()), [&](std::ptrdiff_t i) {
    const auto [f, g] = near[static_cast<std::size_t>(i)];
    if (!triangles_cross(corner(f, 0), corner(f, 1), corner(f, 2), corner(g, 0), corner(g, 1),
                         corner(g, 2)))
      return;
    const auto layer = [&](int face) {
      return surface
          .node_layer[static_cast<std::size_t>(surface.faces[static_cast<std::size_t>(face)][0])];
    };
    kind[static_cast<std::size_t>(i)] = layer(f) == layer(g) ? 1 : 2;
  });
  SelfIntersections out;
  for (char k : kind) {
    out.within_layers += k == 1 ? 1 : 0;
    out.across_layers += k == 2 ? 1 : 0;
  }
  return out;
}

}  // namespace lamina
