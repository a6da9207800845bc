#pragma once
/// One line of stats.jsonl (DESIGN §6.3).
#include <nlohmann/json.hpp>
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/fracture/cut_loop.hpp"
#include "lamina/physics/energy_ledger.hpp"
#include "lamina/physics/self_contact.hpp"
#include "lamina/physics/self_intersection.hpp"

namespace lamina {

struct ObstacleStats {
  Vec3 position = Vec3::Zero();  ///< world position of the obstacle's t = 0 reference point
  Vec3 velocity = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
};

struct FrameStats {
  int frame = 0;
  double time = 0.0;
  double wall_ms = 0.0;
  double remesh_ms = 0.0, dynamics_ms = 0.0, fracture_ms = 0.0, output_ms = 0.0;
  /// Self-contact after each substep's dynamics (its own stage, not part of dynamics_ms).
  double self_contact_ms = 0.0;
  /// The fracture stage in two: the cut loop (cuts, local updates, tests, relaxation) and
  /// what follows it once per frame that cut (solver rebuild, strain limiting, contact).
  double cut_loop_ms = 0.0, after_cuts_ms = 0.0;
  /// The cut loop by step: the nodes' fracture tests (every node once, then the stale ones),
  /// the topology changes (insertion, the sheet's local update, state transfer) and the
  /// stress relaxations; what they leave of the loop is choosing the node and its crack.
  double tests_ms = 0.0, topology_ms = 0.0, relax_ms = 0.0;
  /// The dynamics stage by step, summed over the frame's substeps: the system's assembly,
  /// the preconditioner's setup, PCG, strain limiting and contact (every body's push-out).
  double assembly_ms = 0.0, setup_ms = 0.0, pcg_ms = 0.0, limit_ms = 0.0, contact_ms = 0.0;
  int triangles = 0;
  int vertices = 0;
  std::vector<int> nodes;    ///< per layer
  std::vector<int> cuts;     ///< cut edges per layer (cracks and notches)
  int new_cuts = 0;          ///< cracks inserted this frame (all layers)
  int refined = 0;           ///< vertices RE_MESH added this frame
  int coarsened = 0;         ///< vertices RE_MESH removed this frame
  int relax_iterations = 0;  ///< PCG iterations of the stress relaxations this frame
  /// This frame's cracks: the elastic energy their relaxations released and what their new
  /// faces cost at the fracture energy (G_c·d·length), J (CutRecord).
  double fracture_released = 0.0, fracture_dissipated = 0.0;
  std::vector<CutRecord> cut_log;  ///< this frame's cracks (not in stats.jsonl: log.txt)
  std::vector<int> fragments;      ///< connected pieces per layer
  int springs_alive = 0;
  /// Alive springs between layers l and l + 1, for each l (one fewer than the layers).
  std::vector<int> springs_alive_by_pair;
  long pcg_iterations = 0;  ///< summed over the frame's substeps
  int pcg_unconverged = 0;  ///< substeps whose solve stopped at the iteration cap
  /// Substeps whose solve built the multigrid's coarse levels afresh (all of them unless
  /// solver.reuse_coarse_levels).
  int coarse_levels_built = 0;
  double kinetic_energy = 0.0;
  double elastic_energy = 0.0;
  /// The energy ledger (physics/energy_ledger.hpp): the sheet's energy at the frame's start
  /// and end, and the frame's flows, each from its own mechanism.
  EnergyState energy_start, energy_end;
  EnergyFlows energy_flows;
  /// (end − start) − work + dissipated: what the ledger leaves unexplained, J.
  double energy_balance() const {
    return energy_end.total() - energy_start.total() - energy_flows.work() +
           energy_flows.dissipated();
  }
  double min_angle_deg = 0.0;
  double max_stretch = 1.0;
  double min_stretch = 1.0;         ///< smallest singular value of any triangle at the frame's end
  std::vector<Vec3> handle_forces;  ///< force each handle applies to the sheet, N
  std::vector<ObstacleStats> obstacles;
  int contacts = 0;  ///< node–obstacle contacts over the frame
  /// Triangles that contact left past the stretch bound (summed over the frame's substeps):
  /// where contact and strain limiting cannot both hold, contact wins, no body passes.
  int contact_limit_conflicts = 0;
  /// Springs whose nodes the ordering rule swapped back, summed over the frame's substeps.
  int layer_swaps = 0;
  /// What self-contact did, summed over the frame's substeps.
  SelfContactReport self_contact;
  /// Pairs of the sheet's triangles through each other at the frame's end.
  SelfIntersections self_intersections;
};

/// The stats line as JSON (keys in the contract's order, numbers as computed).
nlohmann::ordered_json to_json(const FrameStats& s);

}  // namespace lamina
