#include "lamina/remesh/coarsen.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

namespace lamina {
std::vector<double> affine_deviation(const MaterialMesh& mesh, const VertexFans& fans,
                                     const std::vector<LayerTopology>& layers, const Points3& x) {
  const int V = mesh.num_vertices();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> deviation(static_cast<std::size_t>(V), 0.0);

  std::vector<std::pair<int, int>> ring;  // (node, vertex), sorted and unique
  for (int v = 0; v < V; ++v) {
    double worst = 0.0;
    int offset = 0;  // the layer's first row of x
    for (const LayerTopology& topo : layers) {
      int own = -1;
      ring.clear();
      for (const int* fp = fans.faces_begin(v); fp != fans.faces_end(v); ++fp) {
        const int f = *fp;
        for (int k = 0; k < 3; ++k) {
          const int node = offset + topo.corner_node(f, k);
          if (mesh.F(f, k) == v) {
            if (own >= 0 && own != node) own = -2;  // split in this layer
            if (own != -2) own = node;
          } else {
            ring.emplace_back(node, mesh.F(f, k));
          }
        }
      }
      std::sort(ring.begin(), ring.end());
      ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
      if (own < 0 || ring.size() < 3) {
        worst = inf;
        break;
      }
      // Least squares x ≈ c + A (X − X_v) over the ring; the map at the vertex is c.
      Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
      Eigen::Matrix3d rhs = Eigen::Matrix3d::Zero();  // column per world coordinate
      const Vec2 Xv = mesh.X.row(v);
      for (const auto& [node, u] : ring) {
        const Vec2 d = Vec2(mesh.X.row(u)) - Xv;
        const Vec3 phi(1.0, d.x(), d.y());
        normal += phi * phi.transpose();
        rhs += phi * x.row(node);
      }
      const Eigen::LDLT<Eigen::Matrix3d> ldlt(normal);
      // A ring along one line (or a point) spans no plane.
      if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 1e-12 * normal.trace())) {
        worst = inf;
        break;
      }
      const Eigen::Matrix3d coef = ldlt.solve(rhs);
      const Vec3 c = coef.row(0).transpose();
      worst = std::max(worst, (Vec3(x.row(own)) - c).norm());
      offset += topo.num_nodes();
    }
    deviation[static_cast<std::size_t>(v)] = worst;
  }
  return deviation;
}

std::vector<std::int64_t> coarsening_vertices(const MaterialMesh& mesh, const VertexFans& fans,
                                              const SizingSpec& spec, const std::vector<char>& keep,
                                              const std::vector<double>& deviation,
                                              const CoarsenOptions& options) {
  const SizingLookup h(spec);
  const double h_max = spec.h_max;
  const int V = mesh.num_vertices();
  std::vector<char> on_constraint(static_cast<std::size_t>(V), 0);
  for (const ConstrainedEdge& e : mesh.edges)
    on_constraint[static_cast<std::size_t>(e.va)] = on_constraint[static_cast<std::size_t>(e.vb)] =
        1;

  // (how much finer than h, id, row) of every vertex that may go.
  std::vector<std::tuple<double, std::int64_t, int>> candidates;
  for (int v = 0; v < V; ++v) {
    const auto vu = static_cast<std::size_t>(v);
    if (on_constraint[vu] || (!keep.empty() && keep[vu])) continue;
    // Over the corners of its faces (each neighbour twice, which changes neither test).
    bool beside_constraint = false;
    double longest = 0.0;
    const Vec2 p = mesh.X.row(v);
    for (const int* f = fans.faces_begin(v); f != fans.faces_end(v); ++f) {
      for (int k = 0; k < 3; ++k) {
        const int u = mesh.F(*f, k);
        beside_constraint = beside_constraint || on_constraint[static_cast<std::size_t>(u)];
        longest = std::max(longest, (Vec2(mesh.X.row(u)) - p).norm());
      }
    }
    if (beside_constraint || fans.faces_begin(v) == fans.faces_end(v)) continue;
    // Cheap tests first: the field is never above h_max.
    if (!(longest < options.below * h_max)) continue;
    if (!(deviation[vu] <= options.flatness * longest)) continue;
    const double wanted = h(p);
    if (!(longest < options.below * wanted)) continue;
    candidates.emplace_back(longest / wanted, mesh.vertex_id[vu], v);
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<std::int64_t> ids;
  ids.reserve(candidates.size());
  for (const auto& c : candidates) ids.push_back(std::get<1>(c));
  return ids;
}

}  // namespace lamina
