#include "lamina/fracture/stress_relaxation.hpp"

#include <algorithm>
#include <array>
#include <utility>

#include "lamina/fracture/relax_solve.hpp"
#include "lamina/physics/membrane.hpp"

namespace lamina {

RelaxReport relax_stress(const SheetModel& model, const std::vector<char>& free, Points3& x,
                         const RelaxOptions& options) {
  RelaxReport report;
  const int N = model.num_nodes();
  // Local numbering of the free nodes and the elements that touch them.
  std::vector<int> local(static_cast<std::size_t>(N), -1);
  std::vector<int> nodes;
  for (int n = 0; n < N; ++n)
    if (free[static_cast<std::size_t>(n)]) {
      local[static_cast<std::size_t>(n)] = static_cast<int>(nodes.size());
      nodes.push_back(n);
    }
  if (nodes.empty()) return report;
  std::vector<std::size_t> elements;
  for (std::size_t e = 0; e < model.elements.size(); ++e) {
    const auto& en = model.elements[e].nodes;
    if (local[static_cast<std::size_t>(en[0])] >= 0 ||
        local[static_cast<std::size_t>(en[1])] >= 0 || local[static_cast<std::size_t>(en[2])] >= 0)
      elements.push_back(e);
  }
  std::vector<RestStiffness> stiffness(elements.size());
  for (std::size_t k = 0; k < elements.size(); ++k) {
    const MembraneElement& el = model.elements[elements[k]];
    stiffness[k] = membrane_rest_stiffness(
        el.rest, model.materials[static_cast<std::size_t>(el.layer)].elastic);
  }
  const Eigen::Index dim = 3 * static_cast<Eigen::Index>(nodes.size());
  const double inertia = 1.0 / (options.dt * options.dt);
  // The pattern, once (a block for every two free corners of an element; build_pattern adds
  // the diagonal), and per element the block of T = Aᵀ that each (corner, corner) block of A
  // goes to, −1 where one corner is held (relax_solve.hpp).
  std::vector<std::pair<int, int>> pairs;
  for (std::size_t e : elements)
    for (int a : model.elements[e].nodes)
      for (int b : model.elements[e].nodes)
        if (a < b && local[static_cast<std::size_t>(a)] >= 0 &&
            local[static_cast<std::size_t>(b)] >= 0)
          pairs.emplace_back(local[static_cast<std::size_t>(a)],
                             local[static_cast<std::size_t>(b)]);
  BlockMatrix T;
  T.build_pattern(static_cast<int>(nodes.size()), std::move(pairs));
  std::vector<std::array<int, 9>> slots(elements.size());
  for (std::size_t k = 0; k < elements.size(); ++k) {
    const auto& en = model.elements[elements[k]].nodes;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        const int la = local[static_cast<std::size_t>(en[static_cast<std::size_t>(a)])];
        const int lb = local[static_cast<std::size_t>(en[static_cast<std::size_t>(b)])];
        slots[k][static_cast<std::size_t>(3 * a + b)] = la >= 0 && lb >= 0 ? T.find(lb, la) : -1;
      }
  }

  for (int step = 0; step < options.max_steps; ++step) {
    // Assemble K̂ + M/Δt² over the free nodes and the elastic forces on them: every entry sums
    // the elements in order, then the mass.
    T.set_zero();
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(dim);
    for (std::size_t k = 0; k < elements.size(); ++k) {
      const MembraneElement& el = model.elements[elements[k]];
      const PlaneStress& mat = model.materials[static_cast<std::size_t>(el.layer)].elastic;
      MembraneKinematics kin;
      const Eigen::Matrix<double, 9, 1> f = membrane_force(x.row(el.nodes[0]), x.row(el.nodes[1]),
                                                           x.row(el.nodes[2]), el.rest, mat, &kin);
      const Eigen::Matrix<double, 9, 9> K = membrane_stiffness(kin.R, stiffness[k]);
      for (int a = 0; a < 3; ++a) {
        const int la = local[static_cast<std::size_t>(el.nodes[static_cast<std::size_t>(a)])];
        if (la < 0) continue;
        rhs.segment<3>(3 * la) += f.segment<3>(3 * a);
        for (int b = 0; b < 3; ++b) {
          const int block = slots[k][static_cast<std::size_t>(3 * a + b)];
          if (block < 0) continue;
          for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) T.block(block)(j, i) += K(3 * a + i, 3 * b + j);
        }
      }
    }
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const double m = model.mass[static_cast<std::size_t>(nodes[i])] * inertia;
      for (int j = 0; j < 3; ++j) T.block(T.diagonal(static_cast<int>(i)))(j, j) += m;
    }

    // K̂ Δx = f: the step that would cancel the forces if R stayed as it is.
    Eigen::VectorXd dx;
    const int max_iterations = static_cast<int>(std::max<Eigen::Index>(200, dim));
    report.pcg_iterations += relax_cg(T, rhs, options.pcg_tolerance, max_iterations, dx);
    ++report.steps;
    double moved = 0.0;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const Vec3 d = dx.segment<3>(3 * static_cast<Eigen::Index>(i));
      if (!d.allFinite()) return report;
      x.row(nodes[i]) += d.transpose();
      moved = std::max(moved, d.norm());
    }
    report.max_move = std::max(report.max_move, moved);
    if (!(moved > options.step_tolerance)) break;
  }
  return report;
}

}  // namespace lamina
