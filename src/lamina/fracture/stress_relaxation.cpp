#include "lamina/fracture/stress_relaxation.hpp"

#include <algorithm>
#include <array>
#include <utility>

#include "lamina/fracture/relax_solve.hpp"
#include "lamina/physics/layer_order.hpp"
#include "lamina/physics/membrane.hpp"
#include "lamina/physics/sheet_energy.hpp"

namespace lamina {
namespace {

/// The linear system of the relaxation over the free nodes: their local numbering, the
/// elements that touch them with their rest stiffness, and the matrix's pattern.
struct RelaxSystem {
  std::vector<int> local;                ///< |N|: the node's local number, −1 if held
  std::vector<int> nodes;                ///< the free nodes, ascending
  std::vector<std::size_t> elements;     ///< the elements with a free corner
  std::vector<RestStiffness> stiffness;  ///< per entry of `elements`
  std::vector<std::size_t> hinges;       ///< the hinges with a free node
  /// Whether a live spring's normal or ends may move with the free nodes: its ends lie on the
  /// elements of `elements`.
  bool springs = false;
  BlockMatrix T;  ///< Aᵀ of K̂ + K_bend + K_springs + M/Δt² over the free nodes
  /// Per entry of `elements`, the block of T that each (corner, corner) block of A goes to,
  /// −1 where one corner is held (relax_solve.hpp).
  std::vector<std::array<int, 9>> slots;
  std::vector<std::array<int, 16>> hinge_slots;  ///< the same per entry of `hinges`
  std::vector<std::size_t> free_springs;         ///< the live springs with a free end
  std::vector<std::array<int, 4>> spring_slots;  ///< per free spring: aa, ab, ba, bb blocks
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
  for (std::size_t h = 0; h < model.hinges.size(); ++h)
    for (int n : model.hinges[h].nodes)
      if (sys.local[static_cast<std::size_t>(n)] >= 0) {
        sys.hinges.push_back(h);
        break;
      }
  for (std::size_t k = 0; k < model.springs.size(); ++k) {
    const Spring& s = model.springs[k];
    if (s.alive && (sys.local[static_cast<std::size_t>(s.a)] >= 0 ||
                    sys.local[static_cast<std::size_t>(s.b)] >= 0))
      sys.free_springs.push_back(k);
  }
  std::vector<char> near(static_cast<std::size_t>(N), 0);
  for (std::size_t e : sys.elements)
    for (int n : model.elements[e].nodes) near[static_cast<std::size_t>(n)] = 1;
  for (const Spring& s : model.springs)
    sys.springs =
        sys.springs ||
        (s.alive && (near[static_cast<std::size_t>(s.a)] || near[static_cast<std::size_t>(s.b)]));
  sys.stiffness.resize(sys.elements.size());
  for (std::size_t k = 0; k < sys.elements.size(); ++k) {
    const MembraneElement& el = model.elements[sys.elements[k]];
    sys.stiffness[k] = membrane_rest_stiffness(
        el.rest, model.materials[static_cast<std::size_t>(el.layer)].elastic);
  }
}

/// The pattern, once (a block for every two free nodes of an element, a hinge or a spring;
/// build_pattern adds the diagonal), and the slots of every stencil's blocks.
void build_pattern(const SheetModel& model, RelaxSystem& sys) {
  const std::vector<int>& local = sys.local;
  auto at = [&](int node) { return local[static_cast<std::size_t>(node)]; };
  std::vector<std::pair<int, int>> pairs;
  auto add_pairs = [&](const auto& nodes) {
    for (int a : nodes)
      for (int b : nodes)
        if (a < b && at(a) >= 0 && at(b) >= 0) pairs.emplace_back(at(a), at(b));
  };
  for (std::size_t e : sys.elements) add_pairs(model.elements[e].nodes);
  for (std::size_t h : sys.hinges) add_pairs(model.hinges[h].nodes);
  for (std::size_t k : sys.free_springs)
    add_pairs(std::array<int, 2>{model.springs[k].a, model.springs[k].b});
  sys.T.build_pattern(static_cast<int>(sys.nodes.size()), std::move(pairs));
  // The block that (a, b) of A goes to, −1 where a node is held.
  auto slot = [&](int a, int b) {
    return at(a) >= 0 && at(b) >= 0 ? sys.T.find(at(b), at(a)) : -1;
  };
  sys.slots.resize(sys.elements.size());
  for (std::size_t k = 0; k < sys.elements.size(); ++k) {
    const auto& en = model.elements[sys.elements[k]].nodes;
    for (std::size_t a = 0; a < 3; ++a)
      for (std::size_t b = 0; b < 3; ++b) sys.slots[k][3 * a + b] = slot(en[a], en[b]);
  }
  sys.hinge_slots.resize(sys.hinges.size());
  for (std::size_t k = 0; k < sys.hinges.size(); ++k) {
    const auto& hn = model.hinges[sys.hinges[k]].nodes;
    for (std::size_t a = 0; a < 4; ++a)
      for (std::size_t b = 0; b < 4; ++b) sys.hinge_slots[k][4 * a + b] = slot(hn[a], hn[b]);
  }
  for (std::size_t k : sys.free_springs) {
    const Spring& sp = model.springs[k];
    sys.spring_slots.push_back(
        {slot(sp.a, sp.a), slot(sp.a, sp.b), slot(sp.b, sp.a), slot(sp.b, sp.b)});
  }
}

/// Adds the hinges' bending, linear in x, to the system: k_b·Q(a, b)·I₃ per free pair, and the
/// forces −k_b·Σ_b Q(a, b)·x_b on free nodes.
void assemble_bending(const SheetModel& model, const Points3& x, RelaxSystem& sys,
                      Eigen::VectorXd& rhs) {
  for (std::size_t k = 0; k < sys.hinges.size(); ++k) {
    const Hinge& h = model.hinges[sys.hinges[k]];
    for (int a = 0; a < 4; ++a) {
      const int la = sys.local[static_cast<std::size_t>(h.nodes[static_cast<std::size_t>(a)])];
      if (la < 0) continue;
      Vec3 force = Vec3::Zero();
      for (int b = 0; b < 4; ++b) {
        force -= h.stiffness * h.Q(a, b) * x.row(h.nodes[static_cast<std::size_t>(b)]).transpose();
        const int block = sys.hinge_slots[k][static_cast<std::size_t>(4 * a + b)];
        if (block < 0) continue;
        for (int i = 0; i < 3; ++i) sys.T.block(block)(i, i) += h.stiffness * h.Q(a, b);
      }
      rhs.segment<3>(3 * la) += force;
    }
  }
}

/// Adds the adhesive springs with a free end, their normals held where they are at x.
void assemble_springs(const SheetModel& model, const Points3& x, RelaxSystem& sys,
                      Eigen::VectorXd& rhs) {
  if (sys.free_springs.empty()) return;
  const Points3 normals = spring_normals(model, x);
  for (std::size_t i = 0; i < sys.free_springs.size(); ++i) {
    const Spring& sp = model.springs[sys.free_springs[i]];
    const Vec3 xa = x.row(sp.a), xb = x.row(sp.b);
    const Vec3 n = normals.row(static_cast<Eigen::Index>(sys.free_springs[i])).transpose();
    const Vec3 fa = adhesive_force(xa, xb, n, sp.rest_length, sp.stiffness);
    const Mat3 K = adhesive_stiffness(xa, xb, n, sp.rest_length, sp.stiffness);
    const int la = sys.local[static_cast<std::size_t>(sp.a)];
    const int lb = sys.local[static_cast<std::size_t>(sp.b)];
    if (la >= 0) rhs.segment<3>(3 * la) += fa;
    if (lb >= 0) rhs.segment<3>(3 * lb) -= fa;
    const std::array<double, 4> sign{1.0, -1.0, -1.0, 1.0};
    for (std::size_t s = 0; s < 4; ++s) {
      const int block = sys.spring_slots[i][s];
      if (block >= 0) sys.T.block(block) += sign[s] * K.transpose();
    }
  }
}

/// Assembles K̂ + K_bend + K_springs + M/Δt² over the free nodes into sys.T and adds the
/// elastic forces on them to `rhs` (zero, 3 per free node): every entry sums the elements in
/// order, then the hinges, the springs and the mass.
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
  assemble_bending(model, x, sys, rhs);
  assemble_springs(model, x, sys, rhs);
  for (std::size_t i = 0; i < sys.nodes.size(); ++i) {
    const double m = model.mass[static_cast<std::size_t>(sys.nodes[i])] * inertia;
    for (int j = 0; j < 3; ++j) sys.T.block(sys.T.diagonal(static_cast<int>(i)))(j, j) += m;
  }
}

/// The elastic energy that moving the free nodes can change, J: the membrane of the
/// system's elements, the hinges with a free node and, where a spring is near, every live
/// spring (a spring's normal follows the faces around its ends).
double system_energy(const SheetModel& model, const Points3& x, const RelaxSystem& sys) {
  double energy = 0.0;
  for (std::size_t e : sys.elements) {
    const MembraneElement& el = model.elements[e];
    energy += membrane_energy(x.row(el.nodes[0]), x.row(el.nodes[1]), x.row(el.nodes[2]), el.rest,
                              model.materials[static_cast<std::size_t>(el.layer)].elastic);
  }
  for (std::size_t h : sys.hinges) energy += hinge_energy(model.hinges[h], x);
  if (sys.springs) energy += spring_energy_total(model, x);
  return energy;
}

/// Moves the free nodes along dx (3 per free node) by the largest step 1, ½, ¼, … that does
/// not raise the system's energy from `energy`, which it then holds; returns the longest
/// move of a node, 0 when no step was taken. The co-rotated step can overshoot where the
/// rotations change much (a flap swinging free), and bending and springs are not in its
/// matrix: without this a relaxation could put into the sheet energy nothing had stored.
double descend(const SheetModel& model, const RelaxSystem& sys, const Eigen::VectorXd& dx,
               Points3& x, double& energy) {
  constexpr int kHalvings = 12;
  Points3 start(static_cast<Eigen::Index>(sys.nodes.size()), 3);
  for (std::size_t i = 0; i < sys.nodes.size(); ++i)
    start.row(static_cast<Eigen::Index>(i)) = x.row(sys.nodes[i]);
  double step = 1.0;
  for (int attempt = 0; attempt <= kHalvings; ++attempt, step *= 0.5) {
    double moved = 0.0;
    for (std::size_t i = 0; i < sys.nodes.size(); ++i) {
      const Vec3 d = step * dx.segment<3>(3 * static_cast<Eigen::Index>(i));
      x.row(sys.nodes[i]) = start.row(static_cast<Eigen::Index>(i)) + d.transpose();
      moved = std::max(moved, d.norm());
    }
    const double trial = system_energy(model, x, sys);
    if (trial <= energy) {
      energy = trial;
      return moved;
    }
  }
  for (std::size_t i = 0; i < sys.nodes.size(); ++i)
    x.row(sys.nodes[i]) = start.row(static_cast<Eigen::Index>(i));
  return 0.0;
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

  double energy = report.energy_before;
  for (int step = 0; step < options.max_steps; ++step) {
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(dim);
    assemble(model, x, inertia, sys, rhs);
    // K̂ Δx = f: the step that would cancel the forces if R stayed as it is.
    Eigen::VectorXd dx;
    const int max_iterations = static_cast<int>(std::max<Eigen::Index>(200, dim));
    report.pcg_iterations += relax_cg(sys.T, rhs, options.pcg_tolerance, max_iterations, dx);
    ++report.steps;
    if (!dx.allFinite()) break;
    const double moved = descend(model, sys, dx, x, energy);
    report.max_move = std::max(report.max_move, moved);
    if (!(moved > options.step_tolerance)) break;
  }
  report.energy_after = energy;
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
