#pragma once
/// The mechanical energy a sheet holds, term by term: kinetic, membrane, bending and adhesive
/// springs, each summed from its own elements. The cut loop checks with it that a cut never
/// adds energy, and the frame's energy ledger starts from it.
#include "lamina/core/types.hpp"
#include "lamina/physics/sheet_model.hpp"

namespace lamina {

struct SheetEnergy {
  double kinetic = 0.0;   ///< ½·Σ m|v|², J
  double membrane = 0.0;  ///< co-rotated linear membrane, J
  double bending = 0.0;   ///< quadratic hinges, J
  double springs = 0.0;   ///< live adhesive springs, J
  double elastic() const { return membrane + bending + springs; }
  double total() const { return kinetic + elastic(); }
};

/// The energy of the sheet at positions x and velocities v (|N|×3 each).
SheetEnergy sheet_energy(const SheetModel& model, const Points3& x, const Points3& v);

/// ½·Σ k_b·xᵀQx over the hinges, J.
double bending_energy(const SheetModel& model, const Points3& x);

/// The live adhesive springs' energy at x, their normals from x (spring_normals), J.
double spring_energy_total(const SheetModel& model, const Points3& x);

}  // namespace lamina
