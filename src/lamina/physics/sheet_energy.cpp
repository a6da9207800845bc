#include "lamina/physics/sheet_energy.hpp"

#include "lamina/core/parallel.hpp"
#include "lamina/physics/layer_order.hpp"

namespace lamina {

double bending_energy(const SheetModel& model, const Points3& x) {
  return parallel_sum(static_cast<std::ptrdiff_t>(model.hinges.size()), [&](std::ptrdiff_t h) {
    return hinge_energy(model.hinges[static_cast<std::size_t>(h)], x);
  });
}

double spring_energy_total(const SheetModel& model, const Points3& x) {
  if (model.springs.empty()) return 0.0;
  const Points3 normals = spring_normals(model, x);
  double energy = 0.0;
  for (std::size_t k = 0; k < model.springs.size(); ++k) {
    const Spring& s = model.springs[k];
    if (!s.alive) continue;
    energy += adhesive_energy(x.row(s.a), x.row(s.b),
                              normals.row(static_cast<Eigen::Index>(k)).transpose(), s.rest_length,
                              s.stiffness);
  }
  return energy;
}

SheetEnergy sheet_energy(const SheetModel& model, const Points3& x, const Points3& v) {
  SheetEnergy e;
  e.kinetic = 0.5 * parallel_sum(model.num_nodes(), [&](std::ptrdiff_t n) {
                return model.mass[static_cast<std::size_t>(n)] * v.row(n).squaredNorm();
              });
  e.membrane =
      parallel_sum(static_cast<std::ptrdiff_t>(model.elements.size()), [&](std::ptrdiff_t k) {
        const MembraneElement& el = model.elements[static_cast<std::size_t>(k)];
        return membrane_energy(x.row(el.nodes[0]), x.row(el.nodes[1]), x.row(el.nodes[2]), el.rest,
                               model.materials[static_cast<std::size_t>(el.layer)].elastic);
      });
  e.bending = bending_energy(model, x);
  e.springs = spring_energy_total(model, x);
  return e;
}

}  // namespace lamina
