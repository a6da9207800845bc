#include "lamina/physics/layer_order.hpp"

namespace lamina {

Points3 node_normals(const SheetModel& model, const Points3& x) {
  Points3 n = Points3::Zero(model.num_nodes(), 3);
  for (const MembraneElement& el : model.elements) {
    const Vec3 a = x.row(el.nodes[0]), b = x.row(el.nodes[1]), c = x.row(el.nodes[2]);
    // |(b − a) × (c − a)| is twice the area: the sum weights each face by its area.
    const Vec3 w = (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k) n.row(el.nodes[static_cast<std::size_t>(k)]) += w.transpose();
  }
  for (Eigen::Index i = 0; i < n.rows(); ++i) {
    const double len = n.row(i).norm();
    if (len > 0.0) n.row(i) /= len;
  }
  return n;
}

namespace {
bool out_of_order(const Spring& s, const Points3& x, const Points3& normals) {
  const Vec3 d = x.row(s.a) - x.row(s.b);
  const Vec3 avg = normals.row(s.a) + normals.row(s.b);
  return d.dot(avg) < 0.0;
}
}  // namespace

int order_layers(const SheetModel& model, const std::vector<char>& pinned, Points3& x, Points3& v) {
  if (model.springs.empty()) return 0;
  const Points3 normals = node_normals(model, x);
  int swapped = 0;
  for (const Spring& s : model.springs) {
    if (!s.alive || pinned[static_cast<std::size_t>(s.a)] || pinned[static_cast<std::size_t>(s.b)])
      continue;
    if (!out_of_order(s, x, normals)) continue;
    const Eigen::RowVector3d xa = x.row(s.a);
    x.row(s.a) = x.row(s.b);
    x.row(s.b) = xa;
    const double ma = model.mass[static_cast<std::size_t>(s.a)];
    const double mb = model.mass[static_cast<std::size_t>(s.b)];
    const Eigen::RowVector3d common = (ma * v.row(s.a) + mb * v.row(s.b)) / (ma + mb);
    v.row(s.a) = common;
    v.row(s.b) = common;
    ++swapped;
  }
  return swapped;
}

int springs_out_of_order(const SheetModel& model, const Points3& x) {
  if (model.springs.empty()) return 0;
  const Points3 normals = node_normals(model, x);
  int count = 0;
  for (const Spring& s : model.springs)
    if (s.alive && out_of_order(s, x, normals)) ++count;
  return count;
}

}  // namespace lamina
