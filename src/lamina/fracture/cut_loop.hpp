#pragma once
/// Algorithm 1's cut loop (paper §6, docs/fracture.md): the node whose fracture test exceeds
/// its threshold by the most cracks, its crack is cut into the material triangulation in its
/// layer, the sheet is carried over to the new mesh, and the stress the cut released is
/// relaxed (stress_relaxation.hpp); then the next strongest node, until none is over or the
/// frame's cap is reached. A node whose crack would run too close to a constraint at its
/// vertex (back-cracking), or whose cut separates nothing, is refused for the rest of the
/// loop. Between cuts only the nodes the last cut and its relaxation touched are tested again.
/// A crack may not outrun the sheet's waves: within one run a crack's tip advances at most
/// fracture.max_crack_speed (by default the layer's Rayleigh wave speed) times the time the
/// run stands for; a tip that would go further waits for the next run. A single step longer
/// than that is taken once its crack has stood at its vertex for the time the step takes at
/// that speed (SheetData::crack_arrivals keeps when each crack got where it is).
#include <cstdint>
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/fracture/sheet.hpp"
#include "lamina/scene/scene.hpp"

namespace lamina {

/// One crack inserted by the cut loop, for log.txt.
struct CutRecord {
  int layer = 0;
  Vec2 point = Vec2::Zero();       ///< the cracked node's material point, m
  Vec2 direction = Vec2::UnitX();  ///< crack direction in material space
  double ratio = 0.0;              ///< eigenvalue over threshold when it cracked
  int nodes_added = 0;             ///< nodes its layer gained (at least 1: it split a wedge)
  /// Elastic energy its relaxation released (0 without relaxation), J: the cut itself keeps
  /// every element's deformation, so this is all the energy the crack released.
  double released_energy = 0.0;
  /// G_c·d·(the crack's length): what the new crack faces cost, J.
  double dissipated_energy = 0.0;
};

/// A node the loop refused, by layer and the stable id of its material vertex.
struct RefusedNode {
  enum class Reason {
    NearConstraint,    ///< its crack would leave the vertex too close to a constraint there
    SeparatesNothing,  ///< its cut snapped onto cuts already there and split no wedge
    /// Its crack would run faster than fracture.max_crack_speed allows: it waits for the
    /// next run of the loop, and is not refused for the rest of this one.
    OutrunsWaves
  };
  int layer = 0;
  std::int64_t vertex_id = -1;
  Reason reason = Reason::NearConstraint;
  int after_cuts = 0;  ///< the cracks inserted before it was refused
};

/// What one run of the cut loop did.
struct CutLoopReport {
  std::vector<CutRecord> cuts;       ///< the cracks inserted, in order
  std::vector<RefusedNode> refused;  ///< in the order they were refused
  /// The sheet's topology changed (also when a cut separated nothing and was not counted).
  bool changed = false;
  int relax_iterations = 0;  ///< PCG iterations of the relaxations
  /// The sheet's kinetic plus elastic energy (sheet_energy.hpp) before the loop and after
  /// each cut and its relaxation, J: |cuts| + 1 entries, never rising (a cut keeps every
  /// element's deformation and removes hinges; a relaxation only releases energy).
  std::vector<double> energy;
  /// Time in the nodes' fracture tests, the topology changes (insertion, the sheet's update,
  /// state transfer) and the relaxations, ms.
  double tests_ms = 0.0, topology_ms = 0.0, relax_ms = 0.0;
};

/// What one run of the cut loop may do.
struct CutBudget {
  int max_cuts = 200;     ///< cracks inserted at most
  double interval = 0.0;  ///< the time the run stands for, s (the crack-speed limit); 0: none
  double time = 0.0;      ///< the simulation time the run is at, s
};

/// The budget of one run under scene.fracture at simulation time `time`: what is left of
/// max_cuts_per_frame after `cuts_so_far` this frame, over a substep or a frame as
/// fracture.cut_every says.
CutBudget cut_budget(const Scene& scene, int cuts_so_far, double time);

/// How fast a crack in `layer` may run, m/s: fracture.max_crack_speed, or when it is 0 the
/// Rayleigh wave speed c_R ≈ c_s·(0.862 + 1.14ν)/(1 + ν), c_s = √(E / 2(1+ν)ρ).
double max_crack_speed(const Scene& scene, int layer);

/// Runs the cut loop on `sheet` under scene.fracture until no node is over its threshold or
/// the budget's cracks were inserted. Relaxation (fracture.relaxation) frees the new crack's
/// nodes in its layer, and with fracture.relaxation_radius those within that material
/// distance of it; its inertia term uses the scene's Δt.
CutLoopReport run_cut_loop(SheetData& sheet, const Scene& scene, const CutBudget& budget);

/// The same with cut_budget(scene, 0, 0.0).
CutLoopReport run_cut_loop(SheetData& sheet, const Scene& scene);

}  // namespace lamina
