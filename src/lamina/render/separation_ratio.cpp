#include "lamina/render/separation_ratio.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace lamina::render {
namespace {

Eigen::Matrix2d m_of(const Eigen::Vector2d& a) {
  const double n = a.norm();
  return n > 0 ? Eigen::Matrix2d(a * a.transpose() / n) : Eigen::Matrix2d::Zero();
}

}  // namespace

std::vector<double> face_separation_ratio(const std::vector<LayerFrame>& layers,
                                          const MaterialMesh& mesh,
                                          const std::vector<double>& toughness,
                                          const std::vector<double>& thickness) {
  std::vector<double> ratio;
  const Eigen::Index nf = mesh.F.rows();
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const LayerFrame& lf = layers[l];
    if (l >= toughness.size() || l >= thickness.size() || toughness[l] <= 0 || thickness[l] <= 0 ||
        lf.faces.rows() != nf || lf.stress.rows() != nf)
      continue;
    if (ratio.empty()) ratio.assign(static_cast<std::size_t>(nf), 0.0);
    const Eigen::Index nn = lf.x.rows();
    std::vector<Eigen::Vector2d> sum_pos(static_cast<std::size_t>(nn), Eigen::Vector2d::Zero()),
        sum_neg(static_cast<std::size_t>(nn), Eigen::Vector2d::Zero());
    std::vector<Eigen::Matrix2d> m_pos(static_cast<std::size_t>(nn), Eigen::Matrix2d::Zero()),
        m_neg(static_cast<std::size_t>(nn), Eigen::Matrix2d::Zero());

    // Each face's nodal forces from the tensile and compressive parts of its stress.
    for (Eigen::Index f = 0; f < nf; ++f) {
      const Eigen::Vector2d p0 = mesh.X.row(mesh.F(f, 0)), p1 = mesh.X.row(mesh.F(f, 1)),
                            p2 = mesh.X.row(mesh.F(f, 2));
      Eigen::Matrix2d Dm;
      Dm << p1 - p0, p2 - p0;
      const double area = 0.5 * Dm.determinant();
      if (!(std::abs(area) > 0)) continue;
      // Shape-function gradients: rows of Dm⁻¹ for corners 1, 2; corner 0 balances them.
      const Eigen::Matrix2d inv = Dm.inverse();
      const Eigen::Vector2d g1 = inv.row(0), g2 = inv.row(1), g0 = -g1 - g2;
      Eigen::Matrix2d s;
      s << lf.stress(f, 0), lf.stress(f, 2), lf.stress(f, 2), lf.stress(f, 1);
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(s);
      Eigen::Matrix2d sp = Eigen::Matrix2d::Zero(), sn = Eigen::Matrix2d::Zero();
      for (int k = 0; k < 2; ++k) {
        const Eigen::Vector2d e = es.eigenvectors().col(k);
        const double lam = es.eigenvalues()[k];
        (lam > 0 ? sp : sn) += lam * e * e.transpose();
      }
      const double scale = thickness[l] * std::abs(area);
      const Eigen::Vector2d g[3] = {g0, g1, g2};
      for (int k = 0; k < 3; ++k) {
        const int node = lf.faces(f, k);
        if (node < 0 || node >= nn) continue;
        const Eigen::Vector2d fp = -scale * sp * g[k], fn = -scale * sn * g[k];
        const auto u = static_cast<std::size_t>(node);
        sum_pos[u] += fp;
        sum_neg[u] += fn;
        m_pos[u] += m_of(fp);
        m_neg[u] += m_of(fn);
      }
    }

    // ς = ½(−m(Σf⁺) + m(Σf⁻) + Σm(f⁺) − Σm(f⁻)); its largest eigenvalue per node.
    std::vector<double> node_ratio(static_cast<std::size_t>(nn), 0.0);
    for (std::size_t u = 0; u < node_ratio.size(); ++u) {
      const Eigen::Matrix2d sep =
          0.5 * (-m_of(sum_pos[u]) + m_of(sum_neg[u]) + m_pos[u] - m_neg[u]);
      const double lam = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(sep).eigenvalues()[1];
      node_ratio[u] = std::max(0.0, lam) / toughness[l];
    }
    for (Eigen::Index f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) {
        const int node = lf.faces(f, k);
        if (node >= 0 && node < nn)
          ratio[static_cast<std::size_t>(f)] = std::max(ratio[static_cast<std::size_t>(f)],
                                                        node_ratio[static_cast<std::size_t>(node)]);
      }
  }
  return ratio;
}

}  // namespace lamina::render
