#include "lamina/fracture/stress_relaxation.hpp"

#include <algorithm>
#include <array>
#include <utility>

#include "lamina/fracture/relax_solve.hpp"
#include "lamina/physics/membrane.hpp"

namespace lamina {
namespace {

/// The linear system of the relaxation over the free nodes: their local numbering, the
/// elements that touch them with their rest stiffness, and the matrix's pattern.
struct RelaxSystem {
  std::vector<int> local;                ///< |N|: the node's local number, −1 if held
  std::vector<int> nodes;                ///< the free nodes, ascending
  std::vector<std::size_t> elements;     ///< the elements with a free corner
  std::vector<RestStiffness> stiffness;  ///< per entry of `elements`
  BlockMatrix T;                         ///< Aᵀ of K̂ + M/Δt² over the free nodes
  /// Per entry of `elements`, the block of T that each (corner, corner) block of A goes to,
  /// −1 where one corner is held (relax_solve.hpp).
  std::vector<std::array<int, 9>> slots;
};

/// Local numbering of the free nodes and the elements that touch them.
void number_free_nodes(const SheetModel& model, const std::vector<char>& free, RelaxSystem& sys) {
  const int N = model.num_nodes();
  sys.local.assign(static_cast<std::size_t>(N), -1);
  for (int n = 0; n < N; ++n)
    if (free[static_cast<std::size_t>(n)]) {
      sys.local[static_cast<std::size_t>(n)] = static_cast<int>(sys.nodes.size());
      sys.nodes.push_back(n);
    }
  if (sys.nodes.empty()) return;
  for (std::size_t e = 0; e < model.elements.size(); ++e) {
    const auto& en = model.elements[e].nodes;
    if (sys.local[static_cast<std::size_t>(en[0])] >= 0 ||
        sys.local[static_cast<std::size_t>(en[1])] >= 0 ||
        sys.local[static_cast<std::size_t>(en[2])] >= 0)
      sys.elements.push_back(e);
  }
  sys.stiffness.resize(sys.elements.size());
  for (std::size_t k = 0; k < sys.elements.size(); ++k) {
    const MembraneElement& el = model.elements[sys.elements[k]];
    sys.stiffness[k] = membrane_rest_stiffness(
        el.rest, model.materials[static_cast<std::size_t>(el.layer)].elastic);
  }
}

/// The pattern, once (a block for every two free corners of an element; build_pattern adds
/// the diagonal), and the slots of every element's blocks.
void build_pattern(const SheetModel& model, RelaxSystem& sys) {
  const std::vector<int>& local = sys.local;
  std::vector<std::pair<int, int>> pairs;
  for (std::size_t e : sys.elements)
    for (int a : model.elements[e].nodes)
      for (int b : model.elements[e].nodes)
        if (a < b && local[static_cast<std::size_t>(a)] >= 0 &&
            local[static_cast<std::size_t>(b)] >= 0)
          pairs.emplace_back(local[static_cast<std::size_t>(a)],
                             local[static_cast<std::size_t>(b)]);
  sys.T.build_pattern(static_cast<int>(sys.nodes.size()), std::move(pairs));
  sys.slots.resize(sys.elements.size());
  for (std::size_t k = 0; k < sys.elements.size(); ++k) {
    const auto& en = model.elements[sys.elements[k]].nodes;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        const int la = local[static_cast<std::size_t>(en[static_cast<std::size_t>(a)])];
        const int lb = local[static_cast<std::size_t>(en[static_cast<std::size_t>(b)])];
        sys.slots[k][static_cast<std::size_t>(3 * a + b)] =
            la >= 0 && lb >= 0 ? sys.T.find(lb, la) : -1;
      }
  }
}

/// Assembles K̂ + M/Δt² over the free nodes into sys.T and adds the elastic forces on them to
/// `rhs` (zero, 3 per free node): every entry sums the elements in order, then the mass.
void assemble(const SheetModel& model, const Points3& x, double inertia, RelaxSystem& sys,
              Eigen::VectorXd& rhs) {
  sys.T.set_zero();
  for (std::size_t k = 0; k < sys.elements.size(); ++k) {
    const MembraneElement& el = model.elements[sys.elements[k]];
    const PlaneStress& mat = model.materials[static_cast<std::size_t>(el.layer)].elastic;
    MembraneKinematics kin;
    const Eigen::Matrix<double, 9, 1> f = membrane_force(x.row(el.nodes[0]), x.row(el.nodes[1]),
                                                         x.row(el.nodes[2]), el.rest, mat, &kin);
    const Eigen::Matrix<double, 9, 9> K = membrane_stiffness(kin.R, sys.stiffness[k]);
    for (int a = 0; a < 3; ++a) {
      const int la = sys.local[static_cast<std::size_t>(el.nodes[static_cast<std::size_t>(a)])];
      if (la < 0) continue;
      rhs.segment<3>(3 * la) += f.segment<3>(3 * a);
      for (int b = 0; b < 3; ++b) {
        const int block = sys.slots[k][static_cast<std::size_t>(3 * a + b)];
        if (block < 0) continue;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) sys.T.block(block)(j, i) += K(3 * a + i, 3 * b + j);
      }
    }
  }
  for (std::size_t i = 0; i < sys.nodes.size(); ++i) {
    const double m = model.mass[static_cast<std::size_t>(sys.nodes[i])] * inertia;
    for (int j = 0; j < 3; ++j) sys.T.block(sys.T.diagonal(static_cast<int>(i)))(j, j) += m;
  }
}

/// Membrane energy of the system's elements at x, J.
double system_energy(const SheetModel& model, const Points3& x, const RelaxSystem& sys) {
  double energy = 0.0;
  for (std::size_t e : sys.elements) {
    const MembraneElement& el = model.elements[e];
    energy += membrane_energy(x.row(el.nodes[0]), x.row(el.nodes[1]), x.row(el.nodes[2]), el.rest,
                              model.materials[static_cast<std::size_t>(el.layer)].elastic);
  }
  return energy;
}

}  // namespace

RelaxReport relax_stress(const SheetModel& model, const std::vector<char>& free, Points3& x,
                         const RelaxOptions& options) {
  RelaxReport report;
  RelaxSystem sys;
  number_free_nodes(model, free, sys);
  if (sys.nodes.empty()) return report;
  const Eigen::Index dim = 3 * static_cast<Eigen::Index>(sys.nodes.size());
  const double inertia = 1.0 / (options.dt * options.dt);
  build_pattern(model, sys);
  report.energy_before = report.energy_after = system_energy(model, x, sys);

  for (int step = 0; step < options.max_steps; ++step) {
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(dim);
    assemble(model, x, inertia, sys, rhs);
    // K̂ Δx = f: the step that would cancel the forces if R stayed as it is.
    Eigen::VectorXd dx;
    const int max_iterations = static_cast<int>(std::max<Eigen::Index>(200, dim));
    report.pcg_iterations += relax_cg(sys.T, rhs, options.pcg_tolerance, max_iterations, dx);
    ++report.steps;
    double moved = 0.0;
    for (std::size_t i = 0; i < sys.nodes.size(); ++i) {
      const Vec3 d = dx.segment<3>(3 * static_cast<Eigen::Index>(i));
      if (!d.allFinite()) {
        report.energy_after = system_energy(model, x, sys);
        return report;
      }
      x.row(sys.nodes[i]) += d.transpose();
      moved = std::max(moved, d.norm());
    }
    report.max_move = std::max(report.max_move, moved);
    if (!(moved > options.step_tolerance)) break;
  }
  report.energy_after = system_energy(model, x, sys);
  return report;
}

std::vector<char> relaxation_nodes(const MaterialMesh& mesh, const SheetModel& model,
                                   const std::vector<char>& pinned, int layer,
                                   const std::vector<std::int64_t>& crack_ids, double radius) {
  // The crack's vertices: flagged, and their material points for the radius.
  std::vector<Vec2> crack_points;
  std::vector<char> on_crack(static_cast<std::size_t>(mesh.num_vertices()), 0);
  for (std::int64_t id : crack_ids) {
    const auto it = std::lower_bound(mesh.vertex_id.begin(), mesh.vertex_id.end(), id);
    if (it == mesh.vertex_id.end() || *it != id) continue;
    const auto v = static_cast<std::size_t>(it - mesh.vertex_id.begin());
    on_crack[v] = 1;
    crack_points.push_back(mesh.X.row(static_cast<Eigen::Index>(v)));
  }
  std::vector<char> free(static_cast<std::size_t>(model.num_nodes()), 0);
  for (int n = 0; n < model.num_nodes(); ++n) {
    const auto nu = static_cast<std::size_t>(n);
    if (model.node_layer[nu] != layer || pinned[nu]) continue;
    const int v = model.node_vertex[nu];
    bool near = on_crack[static_cast<std::size_t>(v)] != 0;
    for (std::size_t i = 0; i < crack_points.size() && !near && radius > 0.0; ++i)
      near = (Vec2(mesh.X.row(v)) - crack_points[i]).norm() <= radius;
    free[nu] = near ? 1 : 0;
  }
  return free;
}

}  // namespace lamina
