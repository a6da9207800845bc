#include "lamina/fracture/separation_tensor.hpp"

#include <cmath>

#include "lamina/core/parallel.hpp"
#include "lamina/physics/membrane.hpp"

namespace lamina {
namespace {

Mat2 m_of(const Vec2& a) {
  const double n = a.norm();
  return n > 0.0 ? Mat2(a * a.transpose() / n) : Mat2::Zero();
}

/// σ = σ⁺ + σ⁻ by the signs of its eigenvalues.
void split_stress(const Mat2& s, Mat2& tensile, Mat2& compressive) {
  const Principal p = largest_eigen(s);
  const double trace = s.trace();
  const double second = trace - p.value;
  const Vec2 e1 = p.direction, e2(-e1.y(), e1.x());
  tensile.setZero();
  compressive.setZero();
  (p.value > 0.0 ? tensile : compressive) += p.value * e1 * e1.transpose();
  (second > 0.0 ? tensile : compressive) += second * e2 * e2.transpose();
}

}  // namespace

Mat2 anisotropy_transform(double fibre_angle_rad, const Vec2& scales) {
  const double c = std::cos(fibre_angle_rad), s = std::sin(fibre_angle_rad);
  const Vec2 along(c, s), across(-s, c);
  return scales.x() * along * along.transpose() + scales.y() * across * across.transpose();
}

Principal largest_eigen(const Mat2& m) {
  // Closed form for a symmetric 2×2: λ = mean + √(half-difference² + off²); the eigenvector
  // is taken from the row that is better conditioned.
  const double a = m(0, 0), d = m(1, 1), b = 0.5 * (m(0, 1) + m(1, 0));
  const double mean = 0.5 * (a + d), half = 0.5 * (a - d);
  const double r = std::hypot(half, b);
  Principal p;
  p.value = mean + r;
  if (r == 0.0) return p;
  Vec2 v = half >= 0.0 ? Vec2(half + r, b) : Vec2(b, r - half);
  p.direction = v / v.norm();
  return p;
}

Vec3 face_stress(const SheetModel& model, const Points3& x, int layer, int face) {
  const PlaneStress& mat = model.materials[static_cast<std::size_t>(layer)].elastic;
  const std::size_t nf = model.elements.size() / static_cast<std::size_t>(model.num_layers());
  const MembraneElement& el =
      model.elements[static_cast<std::size_t>(layer) * nf + static_cast<std::size_t>(face)];
  const MembraneKinematics k =
      membrane_kinematics(x.row(el.nodes[0]), x.row(el.nodes[1]), x.row(el.nodes[2]), el.rest);
  return membrane_stress(k, mat);
}

Points3 layer_stress(const SheetModel& model, const Points3& x, int layer) {
  const int nf = static_cast<int>(model.elements.size()) / model.num_layers();
  Points3 stress(nf, 3);
  parallel_for(nf, [&](std::ptrdiff_t f) {
    stress.row(f) = face_stress(model, x, layer, static_cast<int>(f)).transpose();
  });
  return stress;
}

namespace {

/// Face f's nodal forces from the tensile and compressive parts of its scaled stress, per
/// corner; false for a face of no area, which contributes nothing.
bool face_split_forces(const MaterialMesh& mesh, int f, const Vec3& stress,
                       const std::vector<Mat2>& transform, double thickness, Vec2 (&fp)[3],
                       Vec2 (&fn)[3]) {
  const Vec2 p0 = mesh.X.row(mesh.F(f, 0)), p1 = mesh.X.row(mesh.F(f, 1)),
             p2 = mesh.X.row(mesh.F(f, 2));
  Mat2 Dm;
  Dm << p1 - p0, p2 - p0;
  const double area = 0.5 * Dm.determinant();
  if (!(area > 0.0)) return false;
  // Shape-function gradients: the rows of Dm⁻¹ for corners 1 and 2; corner 0 balances them.
  const Mat2 inv = Dm.inverse();
  const Vec2 g[3] = {-inv.row(0).transpose() - inv.row(1).transpose(), inv.row(0).transpose(),
                     inv.row(1).transpose()};
  Mat2 s = stress_matrix(stress);
  if (!transform.empty()) {
    const Mat2& a = transform[static_cast<std::size_t>(f)];
    s = a * s * a;
  }
  Mat2 tensile, compressive;
  split_stress(s, tensile, compressive);
  const double scale = thickness * area;
  for (int k = 0; k < 3; ++k) {
    fp[k] = -scale * tensile * g[k];
    fn[k] = -scale * compressive * g[k];
  }
  return true;
}

/// ς from the sums of one node's forces and of their m(·).
Mat2 combine(const Vec2& sum_pos, const Vec2& sum_neg, const Mat2& m_pos, const Mat2& m_neg) {
  return 0.5 * (-m_of(sum_pos) + m_pos + m_of(sum_neg) - m_neg);
}

}  // namespace

std::vector<Mat2> separation_tensors(const MaterialMesh& mesh, const LayerTopology& topo,
                                     const Points3& stress, const std::vector<Mat2>& transform,
                                     double thickness) {
  const int nn = topo.num_nodes();
  std::vector<Vec2> sum_pos(static_cast<std::size_t>(nn), Vec2::Zero());
  std::vector<Vec2> sum_neg(static_cast<std::size_t>(nn), Vec2::Zero());
  std::vector<Mat2> m_pos(static_cast<std::size_t>(nn), Mat2::Zero());
  std::vector<Mat2> m_neg(static_cast<std::size_t>(nn), Mat2::Zero());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    Vec2 fp[3], fn[3];
    if (!face_split_forces(mesh, f, stress.row(f).transpose(), transform, thickness, fp, fn))
      continue;
    for (int k = 0; k < 3; ++k) {
      const auto u = static_cast<std::size_t>(topo.corner_node(f, k));
      sum_pos[u] += fp[k];
      sum_neg[u] += fn[k];
      m_pos[u] += m_of(fp[k]);
      m_neg[u] += m_of(fn[k]);
    }
  }
  std::vector<Mat2> sep(static_cast<std::size_t>(nn));
  for (std::size_t u = 0; u < sep.size(); ++u)
    sep[u] = combine(sum_pos[u], sum_neg[u], m_pos[u], m_neg[u]);
  return sep;
}

std::vector<Mat2> separation_tensors(const MaterialMesh& mesh, const LayerTopology& topo,
                                     const VertexFans& fans, const Points3& stress,
                                     const std::vector<Mat2>& transform, double thickness) {
  // Each face's forces, then each node's sums over its wedge in face order (the order the
  // scatter above adds them in), both in parallel.
  struct FaceForces {
    Vec2 fp[3], fn[3];
    bool counts = false;
  };
  std::vector<FaceForces> forces(static_cast<std::size_t>(mesh.num_faces()));
  parallel_for(mesh.num_faces(), [&](std::ptrdiff_t f) {
    FaceForces& ff = forces[static_cast<std::size_t>(f)];
    ff.counts = face_split_forces(mesh, static_cast<int>(f), stress.row(f).transpose(), transform,
                                  thickness, ff.fp, ff.fn);
  });
  std::vector<Mat2> sep(static_cast<std::size_t>(topo.num_nodes()));
  parallel_for(topo.num_nodes(), [&](std::ptrdiff_t n) {
    Vec2 sum_pos = Vec2::Zero(), sum_neg = Vec2::Zero();
    Mat2 m_pos = Mat2::Zero(), m_neg = Mat2::Zero();
    const int v = topo.node_vertex[static_cast<std::size_t>(n)];
    for (const int* f = fans.faces_begin(v); f != fans.faces_end(v); ++f) {
      const int k = mesh.corner_of(*f, v);
      const FaceForces& ff = forces[static_cast<std::size_t>(*f)];
      if (topo.corner_node(*f, k) != n || !ff.counts) continue;
      sum_pos += ff.fp[k];
      sum_neg += ff.fn[k];
      m_pos += m_of(ff.fp[k]);
      m_neg += m_of(ff.fn[k]);
    }
    sep[static_cast<std::size_t>(n)] = combine(sum_pos, sum_neg, m_pos, m_neg);
  });
  return sep;
}

Mat2 node_separation_tensor(const MaterialMesh& mesh, const LayerTopology& topo,
                            const VertexFans& fans, const SheetModel& model, const Points3& x,
                            int layer, const std::vector<Mat2>& transform, double thickness,
                            int node) {
  Vec2 sum_pos = Vec2::Zero(), sum_neg = Vec2::Zero();
  Mat2 m_pos = Mat2::Zero(), m_neg = Mat2::Zero();
  const int v = topo.node_vertex[static_cast<std::size_t>(node)];
  // The fan is in face order: the sums run in the order separation_tensors adds them.
  for (const int* f = fans.faces_begin(v); f != fans.faces_end(v); ++f) {
    const int k = mesh.corner_of(*f, v);
    if (topo.corner_node(*f, k) != node) continue;
    Vec2 fp[3], fn[3];
    if (!face_split_forces(mesh, *f, face_stress(model, x, layer, *f), transform, thickness, fp,
                           fn))
      continue;
    sum_pos += fp[k];
    sum_neg += fn[k];
    m_pos += m_of(fp[k]);
    m_neg += m_of(fn[k]);
  }
  return combine(sum_pos, sum_neg, m_pos, m_neg);
}

}  // namespace lamina
