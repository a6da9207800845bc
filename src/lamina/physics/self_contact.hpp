#pragma once
/// Self-contact of the sheet, within a layer and between layers no longer held by springs
/// (docs/dynamics.md, *Self-contact*). At the end of a substep, with the sheet moved from x0
/// to x:
///  1. proximity: every vertex–face and edge–edge pair closer than its gap (the two surfaces'
///     radii) is pushed apart to the gap, its approaching normal velocity removed and Coulomb
///     friction applied to its sliding;
///  2. continuous collision detection along the straight paths from x0 to x: every pair that
///     meets on the way is stopped half a gap apart, inelastically, pass after pass;
///  3. the failsafe: pairs still meeting after those passes are merged into impact zones,
///     and each zone moves rigidly over the step (its linear and angular momentum kept), which
///     cannot make two of its primitives cross (a zone with pinned nodes follows the pins);
///     zones grow until nothing meets.
/// The proximity push moves positions only (a resting contact gains no velocity from it); a
/// stop and a zone change velocities by Δx/Δt with their positions, so the path the next
/// substep starts from is the one that was checked. Pairs are visited in one fixed order, so
/// the result does not depend on the thread count.
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/physics/box_tree.hpp"
#include "lamina/physics/contact_surface.hpp"

namespace lamina {

struct SelfContactOptions {
  double friction = 0.3;  ///< Coulomb coefficient between the sheet's surfaces
  int ccd_passes = 8;     ///< impulse passes before the failsafe
  int zone_passes = 64;   ///< failsafe passes at most
};

/// What one call did.
struct SelfContactReport {
  long candidates = 0;  ///< vertex–face and edge–edge pairs the broad phase kept
  int contacts = 0;     ///< pairs pushed apart by proximity
  int ccd_hits = 0;     ///< pairs stopped on their way
  int zones = 0;        ///< impact zones the failsafe made rigid
  int unresolved = 0;   ///< pairs still meeting when the failsafe gave up (0 unless pinned
                        ///< nodes force a crossing)
  SelfContactReport& operator+=(const SelfContactReport& o);
};

/// The broad phase's tree over the surface's faces, kept from call to call: refit while the
/// surface is the same, built again after `reset`.
struct SelfContactTrees {
  BoxTree faces;
  bool built = false;
  void reset() { built = false; }
};

/// Resolves the sheet's self-contact over a step of length dt from x0 to x (|N|×3); x and v
/// are corrected in place. `mass` and `pinned` are per node; pinned nodes do not move.
/// `on_bodies` (per node, or empty) marks nodes a body placed in this step: their path was
/// not the straight line from x0, and where they end is the body's answer, so a pair moves
/// them only when none of its other nodes can move, and impact zones hold them as pins
/// (unless a zone holds nothing else).
SelfContactReport resolve_self_contact(const ContactSurface& surface, SelfContactTrees& trees,
                                       const Points3& x0, Points3& x, Points3& v,
                                       const std::vector<double>& mass,
                                       const std::vector<char>& pinned,
                                       const std::vector<char>& on_bodies, double dt,
                                       const SelfContactOptions& options);

}  // namespace lamina
