#include "lamina/physics/energy_ledger.hpp"

#include "lamina/core/parallel.hpp"
#include "lamina/physics/layer_order.hpp"
#include "lamina/physics/spring.hpp"

namespace lamina {

namespace {

double membrane_element_energy(const SheetModel& model, const MembraneElement& el,
                               const Points3& x) {
  return membrane_energy(x.row(el.nodes[0]), x.row(el.nodes[1]), x.row(el.nodes[2]), el.rest,
                         model.materials[static_cast<std::size_t>(el.layer)].elastic);
}

// The live springs' energies at x whose index k has flag[k] set (all of them without flags).
double spring_energy_where(const SheetModel& model, const Points3& x,
                           const std::vector<char>* flag) {
  if (model.springs.empty()) return 0.0;
  const Points3 normals = spring_normals(model, x);
  double energy = 0.0;
  for (std::size_t k = 0; k < model.springs.size(); ++k) {
    const Spring& s = model.springs[k];
    if (!s.alive || (flag && !(*flag)[k])) continue;
    energy += adhesive_energy(x.row(s.a), x.row(s.b),
                              normals.row(static_cast<Eigen::Index>(k)).transpose(), s.rest_length,
                              s.stiffness);
  }
  return energy;
}

}  // namespace

double gravity_energy(const SheetModel& model, const Points3& x, const Vec3& gravity) {
  return -parallel_sum(model.num_nodes(), [&](std::ptrdiff_t n) {
    return model.mass[static_cast<std::size_t>(n)] * gravity.dot(x.row(n).transpose());
  });
}

EnergyState energy_state(const SheetModel& model, const Points3& x, const Points3& v,
                         const Vec3& gravity) {
  const SheetEnergy e = sheet_energy(model, x, v);
  EnergyState s;
  s.kinetic = e.kinetic;
  s.membrane = e.membrane;
  s.bending = e.bending;
  s.springs = e.springs;
  s.gravity = gravity_energy(model, x, gravity);
  return s;
}

EnergyFlows& EnergyFlows::operator+=(const EnergyFlows& o) {
  handles += o.handles;
  bodies += o.bodies;
  contact += o.contact;
  fracture += o.fracture;
  damping += o.damping;
  drag += o.drag;
  integrator += o.integrator;
  linearisation += o.linearisation;
  strain_limit += o.strain_limit;
  layer_order += o.layer_order;
  self_contact += o.self_contact;
  springs_broken += o.springs_broken;
  remesh += o.remesh;
  return *this;
}

double local_energy_change(const SheetModel& model, const Points3& x0, const Points3& v0,
                           const Points3& x1, const Points3& v1, const Vec3& gravity) {
  const int N = model.num_nodes();
  std::vector<char> moved(static_cast<std::size_t>(N), 0);
  // Nodes: kinetic and gravitational energy where anything changed.
  const double nodes = parallel_sum(N, [&](std::ptrdiff_t n) {
    const bool dx = x0.row(n) != x1.row(n), dv = v0.row(n) != v1.row(n);
    if (!dx && !dv) return 0.0;
    moved[static_cast<std::size_t>(n)] = dx ? 1 : 0;
    const double m = model.mass[static_cast<std::size_t>(n)];
    return 0.5 * m * (v1.row(n).squaredNorm() - v0.row(n).squaredNorm()) -
           m * gravity.dot((x1.row(n) - x0.row(n)).transpose());
  });
  auto touches = [&](const auto& nodes_of) {
    for (int i : nodes_of)
      if (moved[static_cast<std::size_t>(i)]) return true;
    return false;
  };
  const double membranes =
      parallel_sum(static_cast<std::ptrdiff_t>(model.elements.size()), [&](std::ptrdiff_t k) {
        const MembraneElement& el = model.elements[static_cast<std::size_t>(k)];
        if (!touches(el.nodes)) return 0.0;
        return membrane_element_energy(model, el, x1) - membrane_element_energy(model, el, x0);
      });
  const double hinges =
      parallel_sum(static_cast<std::ptrdiff_t>(model.hinges.size()), [&](std::ptrdiff_t h) {
        const Hinge& hg = model.hinges[static_cast<std::size_t>(h)];
        if (!touches(hg.nodes)) return 0.0;
        return hinge_energy(hg, x1) - hinge_energy(hg, x0);
      });
  // A spring's normal is the mean of its nodes' normals, which follow every node of their
  // elements: a spring counts where a node of an element around either end moved.
  double springs = 0.0;
  if (!model.springs.empty()) {
    std::vector<char> turned(static_cast<std::size_t>(N), 0);
    for (const MembraneElement& el : model.elements)
      if (touches(el.nodes))
        for (int i : el.nodes) turned[static_cast<std::size_t>(i)] = 1;
    std::vector<char> flag(model.springs.size(), 0);
    bool any = false;
    for (std::size_t k = 0; k < model.springs.size(); ++k) {
      const Spring& s = model.springs[k];
      flag[k] = (turned[static_cast<std::size_t>(s.a)] || turned[static_cast<std::size_t>(s.b)] ||
                 moved[static_cast<std::size_t>(s.a)] || moved[static_cast<std::size_t>(s.b)])
                    ? 1
                    : 0;
      any = any || flag[k];
    }
    if (any)
      springs = spring_energy_where(model, x1, &flag) - spring_energy_where(model, x0, &flag);
  }
  return nodes + membranes + hinges + springs;
}

double broken_spring_energy(const SheetModel& model, const std::vector<char>& before,
                            const Points3& x) {
  std::vector<char> flag(model.springs.size(), 0);
  bool any = false;
  for (std::size_t k = 0; k < model.springs.size(); ++k) {
    flag[k] = (before[k] && !model.springs[k].alive) ? 1 : 0;
    any = any || flag[k];
  }
  if (!any) return 0.0;
  const Points3 normals = spring_normals(model, x);
  double energy = 0.0;
  for (std::size_t k = 0; k < model.springs.size(); ++k) {
    if (!flag[k]) continue;
    const Spring& s = model.springs[k];
    energy += adhesive_energy(x.row(s.a), x.row(s.b),
                              normals.row(static_cast<Eigen::Index>(k)).transpose(), s.rest_length,
                              s.stiffness);
  }
  return energy;
}

}  // namespace lamina
