#pragma once
/// The simulation of one scene: Algorithm 1 of the paper, one frame at a time. It owns the
/// material triangulation, each layer's topology and state, handles and obstacles; every
/// option comes from the resolved Scene it was built with.
#include <array>
#include <memory>
#include <vector>

#include "lamina/core/rng.hpp"
#include "lamina/fracture/fracture_criterion.hpp"
#include "lamina/fracture/texture_field.hpp"
#include "lamina/geometry/triangle_soup.hpp"
#include "lamina/geometry/triangulation.hpp"
#include "lamina/io/checkpoint.hpp"
#include "lamina/io/ply.hpp"
#include "lamina/mesh/layer_topology.hpp"
#include "lamina/mesh/material_mesh.hpp"
#include "lamina/physics/integrator.hpp"
#include "lamina/physics/obstacle.hpp"
#include "lamina/physics/sheet_model.hpp"
#include "lamina/physics/strain_limit.hpp"
#include "lamina/scene/scene.hpp"
#include "lamina/sim/frame_stats.hpp"

namespace lamina {

/// A handle resolved against the current nodes.
struct HandleState {
  std::vector<int> nodes;  ///< global node indices it holds
  Points3 rest;            ///< |nodes|×3 world positions at t = 0
  Vec3 pivot = Vec3::Zero();
};

/// An obstacle's shape and motion.
struct ObstacleState {
  std::shared_ptr<const ObstacleShape> shape;
  RigidPose pose;                ///< now
  Vec3 velocity = Vec3::Zero();  ///< linear velocity of the reference point now
};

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

  /// Simulates one frame: `substeps` dynamic steps (implicit membrane + springs + bending,
  /// strain limiting, obstacle contact, spring breaking). Throws Error(Simulation) naming the
  /// frame, stage and worst node when the state stops being finite or the solver breaks down.
  FrameStats advance_frame();

  /// Stats of the current state (without timings), as advance_frame reports them.
  FrameStats measure() const;

  const Scene& scene() const { return scene_; }
  const MaterialMesh& mesh() const { return mesh_; }
  const std::vector<LayerTopology>& layers() const { return layers_; }
  const SheetModel& model() const { return model_; }
  const SheetState& state() const { return state_; }
  const std::vector<ObstacleState>& obstacles() const { return obstacles_; }
  /// Per handle of the scene, the nodes it holds and their rest positions.
  const std::vector<HandleState>& handles() const { return handles_; }
  int frame() const { return frame_; }
  double time() const { return time_; }

  /// Layer L's world mesh with per-face stress, ready for a PLY file.
  LayerFrame layer_frame(int layer) const;

 private:
  Simulation(Scene scene, const CheckpointData* from);
  /// Applies a topology change to the triangulation and logs it; returns a cut's vertex ids
  /// or a coarsening's removed ones.
  std::vector<std::int64_t> apply(const TopologyOp& op);
  /// A Coarsen op on the triangulation, without logging it.
  CoarsenResult coarsen(const TopologyOp& op);
  /// Fans, wedges, model and per-face fracture fields of mesh_, all built from scratch.
  void rebuild_sheet();
  /// element_corners_ from model_.
  void gather_element_corners();
  /// The solve structures (integrator, limiter) for the current model.
  void rebuild_solvers();
  /// Applies `ops` and carries the state over to the new sheet (fracture/state_transfer).
  /// Returns the vertex ids of the cuts among them.
  std::vector<std::int64_t> change_topology(const std::vector<TopologyOp>& ops);
  /// Rebuilds the sheet from the triangulation and carries the state over from the sheet
  /// before (fracture/state_transfer).
  void carry_state_over();
  /// Algorithm 1's cut loop: the strongest node over threshold cracks, its cut is relaxed,
  /// until none is left or the frame's cap is reached; then the mesh is refined back to
  /// quality and strain-limited once more.
  void fracture(FrameStats& stats);
  /// RE_MESH at the start of a frame: refines the triangulation where the sizing field of
  /// the crack tips and the nodes nearing their threshold asks for smaller triangles, with
  /// mesh.coarsen removes refinement the field no longer asks for (remesh/coarsen.hpp), and
  /// carries the state over. Frames with nothing to change cost one evaluation of the
  /// fracture tests and one pass over the vertices.
  void remesh(FrameStats& stats);
  /// The separation tensor of every node of `layer` in the current state, from its stress.
  std::vector<Mat2> separations(int layer) const;
  /// The same for node `node` alone, bit for bit its entry in separations.
  Mat2 node_separation(int layer, int node) const;
  /// The fracture test of every node of `layer` in the current state (separation tensors,
  /// its fields and its criterion).
  std::vector<NodeFracture> fracture_tests(int layer) const;
  /// The fracture test of node `node` of `layer` alone: bit for bit its entry in
  /// fracture_tests.
  NodeFracture node_test(int layer, int node) const;
  /// What the cut loop keeps of every node's test of `layer`: its ratio where it reaches 1,
  /// a bound below 1 where that shows it does not (screened_ratio).
  std::vector<double> cut_ratios(int layer) const;
  /// Tests again the nodes of `layer` flagged in `stale` (clearing the flags) and keeps their
  /// ratios as cut_ratios does.
  void retest_nodes(int layer, std::vector<char>& stale, std::vector<double>& ratios) const;
  /// After a topology change: the ratios of the nodes that continue (kept_) move to their new
  /// numbers; the others, and the ones still stale, are flagged to be tested again.
  void carry_tests_over(std::vector<std::vector<double>>& ratios,
                        std::vector<std::vector<char>>& stale) const;
  void restore(const CheckpointData& c);
  /// Node n's world position at t = 0 (its layer offset along the sheet normal included).
  Vec3 rest_position(int node) const;
  /// Which nodes each handle holds, and their rest positions. After a local change,
  /// `old_global` gives per node the node of the sheet before it continues (−1 for a new
  /// one): those keep their handle and rest position, and only the others are looked up.
  void resolve_handles(const std::vector<int>* old_global = nullptr);
  void substep(double t0, double dt, FrameStats& stats);
  RigidPose obstacle_pose(std::size_t k, double t) const;
  void check_finite(const char* stage) const;
  /// Obstacle k moves from its pose to `end` with `velocity`: nodes (paths from x_start) and
  /// faces are pushed out, the body takes the reaction if dynamic, `touched` marks the nodes.
  void collide(std::size_t k, const RigidPose& end, const Vec3& velocity, double dt,
               const Points3& x_start, std::vector<char>& touched, FrameStats& stats);
  /// The nodes touching dynamic obstacle k and its mass split among them (BodyShare).
  BodyShare body_share(std::size_t k) const;
  /// How far a dynamic body must move for the share's nodes, which the strain limiter moved
  /// from x_before, to be outside it again (the smallest such translation).
  Vec3 body_push(const BodyShare& share, const Points3& x_before) const;
  /// Triangles with a node in `touched` (|N| flags) stretched past the bound.
  int count_conflicts(const std::vector<char>& touched) const;

  Scene scene_;
  Triangulation triangulation_;
  std::vector<TopologyOp> topology_log_;  ///< every change, in order, for checkpoints
  Rng rng_;                               ///< lamina's own random stream (seeded by the scene)
  MaterialMesh mesh_;
  std::vector<LayerTopology> layers_;
  SheetModel model_;
  SheetModel spare_model_;
  /// Per layer and node, the node it continues from before the last change (−1 at a touched
  /// vertex); empty when that change built the sheet again.
  std::vector<std::vector<int>>
      kept_;  ///< the model before the last change: storage for the next one
  std::unique_ptr<VertexFans> fans_;                 ///< of mesh_
  std::vector<std::array<int, 3>> element_corners_;  ///< model_'s element nodes, for contact
  std::unique_ptr<Integrator> integrator_;
  std::unique_ptr<StrainLimiter> limiter_;
  SheetState state_;
  std::vector<TextureField> toughness_texture_;       ///< per layer
  std::vector<TextureField> angle_texture_;           ///< per layer
  std::vector<LayerFractureFields> fracture_fields_;  ///< per layer, for mesh_
  std::vector<char> pinned_;
  std::vector<int> node_handle_;  ///< |N| handle holding the node, −1 if none
  std::vector<HandleState> handles_;
  std::vector<ObstacleState> obstacles_;
  std::vector<Vec3> obstacle_reference_;  ///< local reference point of each obstacle
  double contact_margin_ = 1e-3;
  int frame_ = 0;
  double time_ = 0.0;
  int substep_count_ = 0;
};

/// Sizing field for the first mesh: h_min at notch ends growing by `gradation` per metre of
/// distance up to max_edge (adaptive), or min_edge everywhere (not adaptive).
SizingSpec initial_sizing(const Scene& scene);

/// The Domain of the scene's sheet.
Domain sheet_domain(const Scene& scene);

/// Fingerprint of a resolved scene for checkpoints and manifests: its JSON without
/// time.frames (so a run can be resumed to more frames), hashed.
std::string scene_fingerprint(const Scene& scene);

}  // namespace lamina
