#pragma once
/// Stress relaxation after a cut (paper §6, Eq. 3): the nodes on the new crack move to where
/// the co-rotated membrane, the bending hinges and the adhesive springs are in static
/// equilibrium, every other node held fixed, so the
/// stress the cut released does not stay concentrated at the new tip and snap the sheet into
/// pieces. Solved by Newton-like steps on the warped stiffness K̂ = R K Rᵀ, each a PCG solve,
/// repeated while the rotations change. K̂ has no stiffness out of the sheet's plane, so each
/// step adds M/Δt² (one substep of inertia), which keeps the system positive definite and is
/// a damping of the step, not of the answer: the fixed point is f(x) = 0. Each step is cut back
/// (½, ¼, …) until it does not raise the elastic energy of membrane, bending and springs, so a
/// relaxation only ever releases energy.
#include <cstdint>
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/mesh/material_mesh.hpp"
#include "lamina/physics/sheet_model.hpp"

namespace lamina {

struct RelaxOptions {
  double dt = 1.0 / 300.0;       ///< Δt of the inertia term, s
  int max_steps = 6;             ///< Newton-like steps at most
  double step_tolerance = 1e-6;  ///< stop when no free node moves more than this, m
  double pcg_tolerance = 1e-8;   ///< relative residual of each linear solve
};

struct RelaxReport {
  int steps = 0;
  int pcg_iterations = 0;
  double max_move = 0.0;  ///< largest displacement of a free node over all steps, m
  /// Elastic energy the free nodes can change (membrane of the elements with a free node, the
  /// hinges with one, the springs near them) before and after, J: what the relaxation released
  /// is their difference (nothing else moved). Every step is taken only as far as it does not
  /// raise it, so energy_after ≤ energy_before.
  double energy_before = 0.0, energy_after = 0.0;
};

/// Moves the nodes flagged in `free` (|N|) to elastic equilibrium with the others fixed.
/// x is |N|×3.
RelaxReport relax_stress(const SheetModel& model, const std::vector<char>& free, Points3& x,
                         const RelaxOptions& options);

/// The nodes a cut's relaxation frees (|N| flags): the unpinned nodes of `layer` at the
/// crack's vertices (`crack_ids`, stable ids in mesh.vertex_id; ids no longer in the mesh are
/// skipped) and, with `radius` > 0, those within that material distance of one of them.
std::vector<char> relaxation_nodes(const MaterialMesh& mesh, const SheetModel& model,
                                   const std::vector<char>& pinned, int layer,
                                   const std::vector<std::int64_t>& crack_ids, double radius);

}  // namespace lamina
