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

Points3 spring_normals(const SheetModel& model, const Points3& x) {
  Points3 out = Points3::Zero(static_cast<Eigen::Index>(model.springs.size()), 3);
  if (model.springs.empty()) return out;
  const Points3 normals = node_normals(model, x);
  for (std::size_t k = 0; k < model.springs.size(); ++k) {
    const Spring& s = model.springs[k];
    const Vec3 sum = normals.row(s.a) + normals.row(s.b);
    const double len = sum.norm();
    if (len > 0.0) out.row(static_cast<Eigen::Index>(k)) = (sum / len).transpose();
  }
  return out;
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
    const bool pa = pinned[static_cast<std::size_t>(s.a)],
               pb = pinned[static_cast<std::size_t>(s.b)];
    if (!s.alive || (pa && pb) || !out_of_order(s, x, normals)) continue;
    if (pa || pb) {
      // The pinned node cannot move: the free one is mirrored to the right side of it.
      const int fixed = pa ? s.a : s.b, free = pa ? s.b : s.a;
      const Vec3 avg = normals.row(s.a) + normals.row(s.b);
      const double len = avg.norm();
      if (!(len > 0.0)) continue;
      const Vec3 n = avg / len;
      const Vec3 d = x.row(free) - x.row(fixed);
      x.row(free) -= (2.0 * d.dot(n) * n).transpose();
      const Vec3 dv = v.row(free) - v.row(fixed);
      v.row(free) -= (dv.dot(n) * n).transpose();
      ++swapped;
      continue;
    }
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
