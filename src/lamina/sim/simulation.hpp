#pragma once
/// The simulation of one scene: Algorithm 1 of the paper, one frame at a time
/// (docs/architecture.md). It owns the sheet (fracture/sheet.hpp), the solvers built for it
/// and the obstacles, and composes the steps that live in their modules: RE_MESH
/// (remesh/remesh_step.hpp), the substeps' dynamics (physics/), the cut loop
/// (fracture/cut_loop.hpp). Every option comes from the resolved Scene it was built with.
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lamina/core/rng.hpp"
#include "lamina/fracture/sheet.hpp"
#include "lamina/io/checkpoint.hpp"
#include "lamina/mesh/layer_frame.hpp"
#include "lamina/mesh/layer_topology.hpp"
#include "lamina/mesh/material_mesh.hpp"
#include "lamina/physics/body_coupling.hpp"
#include "lamina/physics/contact_surface.hpp"
#include "lamina/physics/handles.hpp"
#include "lamina/physics/integrator.hpp"
#include "lamina/physics/self_contact.hpp"
#include "lamina/physics/sheet_model.hpp"
#include "lamina/physics/strain_limit.hpp"
#include "lamina/scene/scene.hpp"
#include "lamina/sim/frame_stats.hpp"

namespace lamina {

class Simulation {
 public:
  /// Meshes the sheet, builds every layer and places it (t = 0, frame 0). Throws
  /// Error(InvalidScene/MissingInput) for inputs that cannot be built (e.g. an OBJ file).
  explicit Simulation(Scene scene);

  /// Continues a run from a checkpoint of the same scene: the triangulation is rebuilt by
  /// replaying its topology changes and checked against the saved mesh, and every state
  /// array is restored bit for bit. Throws Error(Io) if the checkpoint does not fit.
  Simulation(Scene scene, const CheckpointData& checkpoint);

  /// The complete state at the end of the current frame.
  CheckpointData checkpoint(const std::string& scene_hash) const;

  /// Simulates one frame: RE_MESH, `substeps` dynamic steps (implicit membrane + springs +
  /// bending, strain limiting, obstacle contact, spring breaking), then the cut loop. Throws
  /// Error(Simulation) naming the frame, stage and worst node when the state stops being
  /// finite or the solver breaks down.
  FrameStats advance_frame();

  /// Simulates one substep of Δt (and the cut loop after it under fracture.cut_every
  /// "substep"): the first of a frame starts it (RE_MESH), the last finishes it (the cut loop
  /// under "frame", the frame's stats), which it then returns; advance_frame is the same steps
  /// in a row, so a frame simulated substep by substep gives the same bits. Throws as
  /// advance_frame does.
  std::optional<FrameStats> advance_substep();
  /// Substeps of the current frame simulated so far: 0 between frames.
  int substeps_into_frame() const { return frame_open_ ? frame_substep_ : 0; }

  /// Replaces the keyframes of handle `handle` (interactive control between frames; the next
  /// substep's targets follow them). The scene keeps them, so checkpoints and the resolved
  /// scene record the motion. Throws Error(Usage) for an index out of range or keyframe times
  /// that do not increase.
  void set_handle_keyframes(int handle, std::vector<Keyframe> keyframes);
  /// The same for a kinematic obstacle; a dynamic one (moved by the sheet and gravity) is
  /// refused with Error(Usage).
  void set_obstacle_keyframes(int obstacle, std::vector<Keyframe> keyframes);
  /// How many times the scene's keyframes were set since the simulation was built.
  int scene_revision() const { return scene_revision_; }

  /// Stats of the current state (without timings), as advance_frame reports them.
  FrameStats measure() const;

  const Scene& scene() const { return scene_; }
  const SheetData& sheet() const { return sheet_; }
  const MaterialMesh& mesh() const { return sheet_.mesh; }
  const std::vector<LayerTopology>& layers() const { return sheet_.layers; }
  const SheetModel& model() const { return sheet_.model; }
  const SheetState& state() const { return sheet_.state; }
  const std::vector<ObstacleState>& obstacles() const { return obstacles_; }
  /// Per handle of the scene, the nodes it holds and their rest positions.
  const std::vector<HandleState>& handles() const { return sheet_.held.handles; }
  int frame() const { return frame_; }
  double time() const { return time_; }

  /// Layer L's world mesh with per-face stress, ready for a PLY file.
  LayerFrame layer_frame(int layer) const;

 private:
  Simulation(Scene scene, const CheckpointData* from);
  void restore(const CheckpointData& c);
  /// A frame's start: its stats opened, RE_MESH.
  void start_frame();
  /// A frame's end after its substeps: the clock, the cut loop, the measured stats.
  FrameStats finish_frame();
  /// The solve structures (integrator, limiter) for the current model.
  void rebuild_solvers();
  /// The sheet as contact with the bodies sees it.
  ContactSheet contact_sheet();
  /// RE_MESH at the start of a frame (remesh/remesh_step.hpp), solvers rebuilt if it changed.
  void remesh_step(FrameStats& stats);
  /// One substep of Δt from t0, the sheet at x_start: dynamics, bodies, strain limiting,
  /// contact, layers, springs. Returns the nodes dynamic bodies carried along (per node).
  std::vector<char> substep(double t0, double dt, const Points3& x_start, FrameStats& stats);
  /// The velocity solve of a substep towards the handles' targets, with `holds` held against
  /// their bodies; fills `reaction` and the holds' forces.
  void solve_dynamics(double dt, const Points3& target, BodyShares& shares, SurfaceHolds& holds,
                      Points3& reaction, FrameStats& stats);
  /// Strain limiting, the handles' share of it and the dynamic bodies it pushes back; returns
  /// per obstacle how far the limiter moved it.
  std::vector<Vec3> limit_strain(double dt, const Points3& x_unlimited, const Points3& reaction,
                                 const BodyShares& shares, FrameStats& stats);
  /// Self-contact over the substep from x_start (physics/self_contact.hpp).
  void self_contact(double t1, const Points3& x_start, const std::vector<char>& on_bodies,
                    double dt, FrameStats& stats);
  /// The contact surface of the sheet as it is now.
  ContactSurface build_contact_surface() const;
  /// contact_surface_ built again if a topology change made it stale.
  void refresh_contact_surface();
  /// The cut loop (fracture/cut_loop.hpp) at time t, after a substep or a frame, with what is
  /// left of the frame's cuts, and if it cut, what follows.
  void fracture_step(double t, FrameStats& stats);
  /// After a run of cuts: solvers rebuilt, the sheet strain-limited once more and pushed out
  /// of every body where they stand at time t.
  void settle_after_cuts(double t, FrameStats& stats);
  /// The sheet's energy state now (energy ledger).
  EnergyState energy_now() const;
  /// Runs `stage` and returns the change it made to the sheet's energy (local_energy_change
  /// over what it moved), J.
  template <class Stage>
  double energy_change_of(const Stage& stage);
  /// Measured state of the frame's end into `s` (counts, energies, stretch, obstacles).
  void measure_into(FrameStats& s) const;
  void check_finite(const char* stage) const;

  Scene scene_;
  SheetData sheet_;
  Rng rng_;  ///< lamina's own random stream (seeded by the scene)
  std::unique_ptr<Integrator> integrator_;
  std::unique_ptr<StrainLimiter> limiter_;
  std::vector<ObstacleState> obstacles_;
  double contact_margin_ = 1e-3;
  // Self-contact's view of the sheet, built again after a topology change, and its trees.
  ContactSurface contact_surface_;
  bool contact_surface_stale_ = true;
  SelfContactTrees contact_trees_;
  int frame_ = 0;
  double time_ = 0.0;
  int substep_count_ = 0;
  int scene_revision_ = 0;
  // The frame under way between start_frame and finish_frame.
  bool frame_open_ = false;
  int frame_substep_ = 0;
  FrameStats frame_stats_;
  std::chrono::steady_clock::time_point frame_clock_;
};

/// Fingerprint of a resolved scene for checkpoints and manifests: its JSON without
/// time.frames (so a run can be resumed to more frames), hashed.
std::string scene_fingerprint(const Scene& scene);

}  // namespace lamina
