#pragma once
/// The energy ledger (stats.jsonl "energy", docs/dynamics.md): what the sheet holds, what was
/// done to it and where the rest went, each flow taken from the mechanism that caused it and
/// never as the remainder of the others, so the balance that closes it is a real check.
///
/// Stages that move nodes by projection (strain limiting, contact, layer order) are booked
/// as the change they made to the sheet's energy, summed over the elements, hinges and
/// springs they touched (local_energy_change): exact, and cheap when few nodes move.
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/physics/sheet_energy.hpp"
#include "lamina/physics/sheet_model.hpp"

namespace lamina {

/// The sheet's mechanical energy, J: kinetic, elastic term by term, and gravitational
/// (−Σ m g·x, zero at the world's origin).
struct EnergyState {
  double kinetic = 0.0, membrane = 0.0, bending = 0.0, springs = 0.0, gravity = 0.0;
  double total() const { return kinetic + membrane + bending + springs + gravity; }
};

/// The energy state at positions x and velocities v (|N|×3 each) under gravity g.
EnergyState energy_state(const SheetModel& model, const Points3& x, const Points3& v,
                         const Vec3& gravity);

/// −Σ m g·x, J.
double gravity_energy(const SheetModel& model, const Points3& x, const Vec3& gravity);

/// Energy flows over a substep, a frame or a run, J. Work is what was done on the sheet;
/// dissipated is what a mechanism took out of it (negative where it put energy in).
struct EnergyFlows {
  // Work on the sheet.
  double handles = 0.0;  ///< by pinned nodes on the sheet in the velocity solve
  double bodies = 0.0;   ///< by dynamic bodies' mass shares in the velocity solve
  double contact = 0.0;  ///< net change the contact projections made (inelastic)
  // Dissipated.
  double fracture = 0.0;    ///< kinetic + elastic + gravitational energy the cut loop removed
  double damping = 0.0;     ///< Rayleigh: Δt·v⁺ᵀ(αM + βK̂)v⁺
  double drag = 0.0;        ///< air drag: ½(1 − γ²)·m|v⁺|²
  double integrator = 0.0;  ///< backward Euler's own: ½|Δv|²_M + ½ΔxᵀK̂Δx
  /// What the solve's quadratic model of the elastic energy missed over its step, negated:
  /// −Σ [U(x⁺) − U(x) + f·Δx − ½ΔxᵀK̂Δx] over membranes and springs (hinges and gravity are
  /// exactly quadratic). Small on slow motion; large where K̂, which drops the turning of R,
  /// and the springs' frozen normals are far from the energy (fast flaps, crushed slivers).
  double linearisation = 0.0;
  double strain_limit = 0.0;    ///< change the limiter's projections made, negated
  double layer_order = 0.0;     ///< change the layer-order swaps made, negated
  double self_contact = 0.0;    ///< change self-contact's projections and impulses made, negated
  double springs_broken = 0.0;  ///< elastic energy of springs at the moment they broke
  double remesh = 0.0;          ///< change RE_MESH's state transfer made, negated
  double work() const { return handles + bodies + contact; }
  double dissipated() const {
    return fracture + damping + drag + integrator + linearisation + strain_limit + layer_order +
           self_contact + springs_broken + remesh;
  }
  EnergyFlows& operator+=(const EnergyFlows& o);
};

/// The change of the sheet's energy from (x0, v0) to (x1, v1) — kinetic, membrane, bending,
/// spring and gravitational — summed over the nodes whose position or velocity differs and
/// the elements, hinges and live springs that touch a node that moved, J. The model is the
/// same at both states.
double local_energy_change(const SheetModel& model, const Points3& x0, const Points3& v0,
                           const Points3& x1, const Points3& v1, const Vec3& gravity);

/// The elastic energy at x of the springs alive in `before` but dead in `model` now, J.
double broken_spring_energy(const SheetModel& model, const std::vector<char>& before,
                            const Points3& x);

}  // namespace lamina
