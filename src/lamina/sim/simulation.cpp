#include "lamina/sim/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <set>

#include "lamina/core/error.hpp"
#include "lamina/core/hash.hpp"
#include "lamina/core/parallel.hpp"
#include "lamina/core/version.hpp"
#include "lamina/fracture/separation_tensor.hpp"
#include "lamina/fracture/state_transfer.hpp"
#include "lamina/fracture/stress_relaxation.hpp"
#include "lamina/geometry/obj_reader.hpp"
#include "lamina/mesh/mesh_edges.hpp"
#include "lamina/physics/layer_order.hpp"
#include "lamina/remesh/coarsen.hpp"
#include "lamina/remesh/sizing.hpp"
#include "lamina/scene/scene_io.hpp"
#include "lamina/sim/keyframes.hpp"

namespace lamina {
namespace {

using Clock = std::chrono::steady_clock;

/// A solve that stops at the iteration cap with a relative residual above this fails the run.
constexpr double kUnconvergedFailure = 1e-2;
/// A node within this many contact margins of a dynamic body (plus its chord allowance)
/// carries part of the body's mass in the next substep; contact leaves touching nodes at
/// one margin.
constexpr double kShareReach = 1.5;
/// Passes of the cyclic projection in Simulation::body_push.
constexpr int kPushPasses = 50;
/// A triangle touched by contact counts as a conflict when it ends the substep stretched
/// past the bound by more than this fraction.
constexpr double kConflictSlack = 1e-3;
/// RE_MESH leaves alone what is finer than this fraction of min_edge (RefineOptions::
/// keep_below): small angles between cracks keep triangles of about that size.
constexpr double kKeepBelow = 0.5;
/// RE_MESH refines ahead of a tip or a candidate node along its crack by this many max_edge.
constexpr double kAheadEdges = 1.0;
/// Coarsening keeps the detail of nodes down to this fraction of refine_fraction: a node whose
/// ratio wavers around refine_fraction from frame to frame does not have its refinement
/// removed and made again each time.
constexpr double kCoarsenHysteresis = 0.5;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

StrainLimitOptions limit_options(const Scene& s) {
  StrainLimitOptions o;
  o.stretch_lo = s.solver.strain_limit.x();
  o.stretch_hi = s.solver.strain_limit.y();
  o.max_fold_rad = s.solver.bend_limit_deg * M_PI / 180.0;
  o.spring_lo = s.sheet.spring_limit.x();
  o.spring_hi = s.sheet.spring_limit.y();
  o.max_iterations = s.solver.strain_limit_iterations;
  return o;
}

std::string node_where(int frame, int substep, const char* stage) {
  return "frame " + std::to_string(frame) + ", substep " + std::to_string(substep) + ", stage " +
         stage;
}

}  // namespace

Domain sheet_domain(const Scene& scene) {
  Domain d;
  d.outline = scene.sheet.outline;
  d.holes = scene.sheet.holes;
  d.notches = scene.sheet.notches;
  return d;
}

namespace {

/// The seeds of the scene's refine regions, for the sheet inside its outline's bounding box.
std::vector<Vec2> refine_region_seeds(const Scene& scene) {
  std::vector<Vec2> seeds;
  if (scene.mesh.refine.empty()) return seeds;
  const std::vector<Vec2>& outline = scene.sheet.outline;
  Vec2 lo = outline.front(), hi = outline.front();
  for (const Vec2& p : outline) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  add_refine_region_seeds(scene.mesh, lo, hi, seeds);
  return seeds;
}

}  // namespace

SizingSpec initial_sizing(const Scene& scene) {
  const MeshOptions m = scene.mesh;
  SizingSpec h;
  h.h_max = m.adaptive ? m.max_edge : m.min_edge;
  h.h_min = m.min_edge;
  h.gradation = m.gradation;
  if (m.adaptive) {
    for (const auto& n : scene.sheet.notches) h.seeds.insert(h.seeds.end(), {n[0], n[1]});
    const std::vector<Vec2> regions = refine_region_seeds(scene);
    h.seeds.insert(h.seeds.end(), regions.begin(), regions.end());
  }
  return h;
}

std::string scene_fingerprint(const Scene& scene) {
  nlohmann::json j = scene_to_json(scene);
  if (j.contains("time")) j["time"].erase("frames");
  return hex64(fnv1a64(j.dump()));
}

Simulation::Simulation(Scene scene) : Simulation(std::move(scene), nullptr) {}

Simulation::Simulation(Scene scene, const CheckpointData& checkpoint)
    : Simulation(std::move(scene), &checkpoint) {}

Simulation::Simulation(Scene scene, const CheckpointData* from)
    : scene_(std::move(scene)),
      triangulation_(sheet_domain(scene_), static_cast<int>(scene_.sheet.layers.size())),
      rng_(scene_.seed) {
  // Each layer's fracture textures, with a noise stream of their own.
  for (int l = 0; l < static_cast<int>(scene_.sheet.layers.size()); ++l) {
    const Material& m = scene_.layer_material(l);
    std::uint64_t salt = scene_.seed ^ (0x7f4a7c15ULL * static_cast<std::uint64_t>(2 * l + 1));
    const std::uint64_t s0 = Rng::splitmix64(salt), s1 = Rng::splitmix64(salt);
    toughness_texture_.emplace_back(m.toughness_texture, s0);
    angle_texture_.emplace_back(m.anisotropy.angle_texture, s1);
  }
  // Mesh the sheet in material space, or replay the checkpoint's topology changes.
  if (from) {
    for (const TopologyOp& op : from->topology) apply(op);
  } else {
    TopologyOp op;
    op.kind = TopologyOp::Kind::Refine;
    op.max_edge = scene_.mesh.adaptive ? scene_.mesh.max_edge : scene_.mesh.min_edge;
    const double sin_min = std::sin(scene_.mesh.min_angle_deg * M_PI / 180.0);
    op.shape_bound_b = sin_min * sin_min;
    op.sizing = initial_sizing(scene_);
    apply(op);
  }
  mesh_ = triangulation_.extract();
  rebuild_sheet();
  rebuild_solvers();

  // Place every layer: layer L sits L·Δ below the top one along the sheet normal.
  const int N = model_.num_nodes();
  state_.x.resize(N, 3);
  state_.v = Points3::Zero(N, 3);
  for (int n = 0; n < N; ++n) state_.x.row(n) = rest_position(n).transpose();
  resolve_handles();

  // Obstacles: shapes in their t = 0 frame, then posed at t = 0.
  double thickness = 0.0;
  for (int l = 0; l < model_.num_layers(); ++l)
    thickness += model_.materials[static_cast<std::size_t>(l)].elastic.thickness;
  thickness += scene_.sheet.layer_gap * (model_.num_layers() - 1);
  // Contact keeps nodes a little off the surface so the rendered sheet does not z-fight.
  contact_margin_ = std::max(5e-4, 2.0 * thickness);
  for (const Obstacle& o : scene_.obstacles) {
    std::shared_ptr<ObstacleShape> shape;
    if (o.type == Obstacle::Type::Mesh) {
      const TriangleSoup soup = read_obj(o.path);
      shape = std::make_shared<ObstacleShape>(o, &soup, contact_margin_);
    } else {
      shape = std::make_shared<ObstacleShape>(o);
    }
    ObstacleState st;
    st.shape = shape;
    st.velocity = o.dynamic ? o.velocity : Vec3::Zero();
    obstacles_.push_back(st);
    obstacle_reference_.push_back(shape->centroid());
  }
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    if (!scene_.obstacles[k].dynamic) obstacles_[k].pose = obstacle_pose(k, 0.0);
  }
  if (from) restore(*from);
}

namespace {

/// The refinement options of a Refine, Remesh or Coarsen op. RE_MESH's own (Remesh, Coarsen)
/// leave alone what is finer than kKeepBelow · h_min.
RefineOptions refine_options(const TopologyOp& op) {
  RefineOptions ro;
  ro.max_edge = op.max_edge;
  ro.shape_bound_b = op.shape_bound_b;
  if (op.kind != TopologyOp::Kind::Refine) ro.keep_below = kKeepBelow * op.sizing.h_min;
  return ro;
}

}  // namespace

CoarsenResult Simulation::coarsen(const TopologyOp& op) {
  return triangulation_.coarsen(op.candidates, refine_options(op),
                                [h = SizingLookup(op.sizing)](const Vec2& p) { return h(p); });
}

std::vector<std::int64_t> Simulation::apply(const TopologyOp& op) {
  std::vector<std::int64_t> ids;
  if (op.kind == TopologyOp::Kind::Refine || op.kind == TopologyOp::Kind::Remesh) {
    triangulation_.refine(refine_options(op),
                          [h = SizingLookup(op.sizing)](const Vec2& p) { return h(p); });
  } else if (op.kind == TopologyOp::Kind::Coarsen) {
    ids = coarsen(op).removed;
  } else {
    ids = triangulation_.insert_cut(op.a, op.b, op.mask, op.snap);
  }
  topology_log_.push_back(op);
  return ids;
}

Vec3 Simulation::rest_position(int node) const {
  const Vec2 uv = mesh_.X.row(model_.node_vertex[static_cast<std::size_t>(node)]);
  const double offset = -scene_.sheet.layer_gap * model_.node_layer[static_cast<std::size_t>(node)];
  return place(scene_.sheet.placement, uv, offset);
}

void Simulation::restore(const CheckpointData& c) {
  auto mismatch = [](const std::string& what) {
    throw Error(ErrorKind::Io, "checkpoint", "does not fit this scene: " + what);
  };
  // Eigen compares only matrices of equal size, so the sizes are compared first.
  const bool same_size = mesh_.X.rows() == c.mesh.X.rows() && mesh_.F.rows() == c.mesh.F.rows();
  if (!same_size || mesh_.X != c.mesh.X || mesh_.F != c.mesh.F ||
      mesh_.vertex_id != c.mesh.vertex_id || mesh_.edges.size() != c.mesh.edges.size())
    mismatch("replaying its topology changes gave a different material mesh");
  for (std::size_t k = 0; k < mesh_.edges.size(); ++k) {
    const ConstrainedEdge &a = mesh_.edges[k], &b = c.mesh.edges[k];
    if (a.va != b.va || a.vb != b.vb || a.layer_mask != b.layer_mask || a.kind != b.kind)
      mismatch("constrained edge " + std::to_string(k) + " differs");
  }
  if (c.x.rows() != state_.x.rows() || c.v.rows() != state_.v.rows()) mismatch("node count");
  if (c.springs_alive.size() != model_.springs.size()) mismatch("spring count");
  if (c.obstacles.size() != obstacles_.size()) mismatch("obstacle count");
  state_.x = c.x;
  state_.v = c.v;
  for (std::size_t k = 0; k < model_.springs.size(); ++k)
    model_.springs[k].alive = c.springs_alive[k] != 0;
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    obstacles_[k].pose.rotation = c.obstacles[k].rotation;
    obstacles_[k].pose.translation = c.obstacles[k].translation;
    obstacles_[k].velocity = c.obstacles[k].velocity;
  }
  rng_.set_state(c.rng);
  frame_ = c.frame;
  time_ = c.time;
  substep_count_ = static_cast<int>(c.substeps_done);
}

CheckpointData Simulation::checkpoint(const std::string& scene_hash) const {
  CheckpointData c;
  c.lamina_version = version();
  c.scene_hash = scene_hash;
  c.frame = frame_;
  c.time = time_;
  c.substeps_done = substep_count_;
  c.rng = rng_.state();
  c.topology = topology_log_;
  c.mesh = mesh_;
  c.x = state_.x;
  c.v = state_.v;
  for (const Spring& s : model_.springs) c.springs_alive.push_back(s.alive ? 1 : 0);
  for (const ObstacleState& o : obstacles_)
    c.obstacles.push_back({o.pose.rotation, o.pose.translation, o.velocity});
  return c;
}

void Simulation::rebuild_sheet() {
  const int num_layers = static_cast<int>(scene_.sheet.layers.size());
  fans_ = std::make_unique<VertexFans>(mesh_, num_layers);
  layers_.clear();
  fracture_fields_.clear();
  for (int l = 0; l < num_layers; ++l) {
    layers_.push_back(build_layer_topology(mesh_, l));
    fracture_fields_.push_back(layer_fracture_fields(
        mesh_, scene_.layer_material(l), toughness_texture_[static_cast<std::size_t>(l)],
        angle_texture_[static_cast<std::size_t>(l)]));
  }
  model_ = build_sheet_model(scene_, mesh_, layers_);
  gather_element_corners();
}

void Simulation::gather_element_corners() {
  element_corners_.clear();
  for (const MembraneElement& el : model_.elements) element_corners_.push_back(el.nodes);
}

void Simulation::rebuild_solvers() {
  // solver.coarse_space "auto": once a layer is in pieces, large loose pieces turn and fold
  // almost freely, and the coarse levels need rotations (and smoothed prolongation) to
  // represent that: on refinement_comparison torn into 8 pieces, PCG then needs about 17
  // iterations per substep instead of 80-100, and the run takes half the time. On a whole
  // sheet, or one that sheds small pieces under tension (foil_tear), translations are cheaper
  // (docs/performance.md). The choice follows from the mesh alone, so a resumed run makes it
  // again.
  using C = SolverOptions::CoarseSpace;
  bool rotations = scene_.solver.coarse_space == C::Rotations;
  if (scene_.solver.coarse_space == C::Auto)
    for (const LayerTopology& layer : layers_)
      rotations = rotations || count_fragments(mesh_, layer) > 1;
  AmgOptions amg;
  amg.rotations = rotations;
  amg.smoothed = rotations;
  integrator_ = std::make_unique<Integrator>(model_, amg);
  limiter_ = std::make_unique<StrainLimiter>(model_, *integrator_);
}

std::vector<std::int64_t> Simulation::change_topology(const std::vector<TopologyOp>& ops) {
  std::vector<std::int64_t> ids;
  for (const TopologyOp& op : ops) {
    const std::vector<std::int64_t> got = apply(op);
    ids.insert(ids.end(), got.begin(), got.end());
  }
  carry_state_over();
  return ids;
}

void Simulation::carry_state_over() {
  // The sheet before the change, then the new one, then the state carried across.
  const MaterialMesh old_mesh = std::move(mesh_);
  const std::vector<LayerTopology> old_layers = std::move(layers_);
  const std::vector<LayerFractureFields> old_fields = std::move(fracture_fields_);
  SheetModel old_model = std::move(model_);
  const std::unique_ptr<const VertexFans> old_fans = std::move(fans_);
  const Points3 old_x = std::move(state_.x), old_v = std::move(state_.v);
  const SheetView before{old_mesh, old_layers, old_model, old_x, old_v};
  mesh_ = triangulation_.extract_after(old_mesh);
  // A change that keeps every old vertex (a cut, a refinement) is carried over locally: what
  // lies only at untouched vertices is copied, the rest built again, with the same result
  // as building it all. Removing vertices (coarsening) renumbers them: all is built again.
  const std::optional<MeshChange> change = mesh_change(old_mesh, mesh_);
  TransferredState moved;
  kept_.clear();
  if (!change) {
    rebuild_sheet();
    moved = transfer_state(before, mesh_, layers_, model_);
  } else {
    const int num_layers = static_cast<int>(old_layers.size());
    fans_ = std::make_unique<VertexFans>(mesh_, num_layers);
    std::vector<std::vector<int>> kept(static_cast<std::size_t>(num_layers));
    for (int l = 0; l < num_layers; ++l) {
      const auto lu = static_cast<std::size_t>(l);
      layers_.push_back(update_layer_topology(old_layers[lu], mesh_, *change, *fans_, l, kept[lu]));
      fracture_fields_.push_back(
          update_fracture_fields(old_fields[lu], mesh_, *change, scene_.layer_material(l),
                                 toughness_texture_[lu], angle_texture_[lu]));
    }
    std::vector<int> spring_source;
    update_sheet_model(old_model, scene_, mesh_, layers_, *change, kept, *fans_, spring_source,
                       spare_model_);
    model_ = std::move(spare_model_);
    gather_element_corners();
    moved = transfer_state(before, mesh_, layers_, model_,
                           ChangeMap{*change, kept, spring_source, *old_fans, *fans_});
    kept_ = std::move(kept);
  }
  state_.x = std::move(moved.x);
  state_.v = std::move(moved.v);
  for (std::size_t k = 0; k < model_.springs.size(); ++k)
    model_.springs[k].alive = moved.spring_alive[k] != 0;
  if (kept_.empty()) {
    resolve_handles();
  } else {
    std::vector<int> old_global(static_cast<std::size_t>(model_.num_nodes()), -1);
    for (std::size_t l = 0; l < kept_.size(); ++l)
      for (std::size_t n = 0; n < kept_[l].size(); ++n)
        if (kept_[l][n] >= 0)
          old_global[static_cast<std::size_t>(model_.node_offset[l]) + n] =
              old_model.node_offset[l] + kept_[l][n];
    resolve_handles(&old_global);
  }
  spare_model_ = std::move(old_model);  // its storage, for the next change
}

std::vector<Mat2> Simulation::separations(int layer) const {
  const auto lu = static_cast<std::size_t>(layer);
  return separation_tensors(mesh_, layers_[lu], *fans_, layer_stress(model_, state_.x, layer),
                            fracture_fields_[lu].transform, model_.materials[lu].elastic.thickness);
}

Mat2 Simulation::node_separation(int layer, int node) const {
  const auto lu = static_cast<std::size_t>(layer);
  return node_separation_tensor(mesh_, layers_[lu], *fans_, model_, state_.x, layer,
                                fracture_fields_[lu].transform,
                                model_.materials[lu].elastic.thickness, node);
}

std::vector<NodeFracture> Simulation::fracture_tests(int layer) const {
  const auto lu = static_cast<std::size_t>(layer);
  return evaluate_nodes(mesh_, layers_[lu], *fans_, layer, separations(layer),
                        fracture_fields_[lu].toughness, scene_.fracture.criterion);
}

NodeFracture Simulation::node_test(int layer, int node) const {
  const auto lu = static_cast<std::size_t>(layer);
  return evaluate_node(mesh_, layers_[lu], *fans_, layer, node_separation(layer, node),
                       fracture_fields_[lu].toughness, scene_.fracture.criterion, node);
}

std::vector<double> Simulation::cut_ratios(int layer) const {
  const auto lu = static_cast<std::size_t>(layer);
  return screened_ratios(mesh_, layers_[lu], *fans_, layer, separations(layer),
                         fracture_fields_[lu].toughness, scene_.fracture.criterion, 1.0);
}

void Simulation::retest_nodes(int layer, std::vector<char>& stale,
                              std::vector<double>& ratios) const {
  const auto lu = static_cast<std::size_t>(layer);
  for (int n = 0; n < layers_[lu].num_nodes(); ++n) {
    if (!stale[static_cast<std::size_t>(n)]) continue;
    ratios[static_cast<std::size_t>(n)] =
        screened_ratio(mesh_, layers_[lu], *fans_, layer, node_separation(layer, n),
                       fracture_fields_[lu].toughness, scene_.fracture.criterion, n, 1.0);
    stale[static_cast<std::size_t>(n)] = 0;
  }
}

void Simulation::carry_tests_over(std::vector<std::vector<double>>& ratios,
                                  std::vector<std::vector<char>>& stale) const {
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    const auto nn = static_cast<std::size_t>(layers_[l].num_nodes());
    if (kept_.empty()) {  // the sheet was built again: every node is tested again
      ratios[l].assign(nn, 0.0);
      stale[l].assign(nn, 1);
      continue;
    }
    std::vector<double> carried(nn, 0.0);
    std::vector<char> again(nn, 1);
    for (std::size_t n = 0; n < nn; ++n) {
      const int o = kept_[l][n];
      if (o < 0 || stale[l][static_cast<std::size_t>(o)]) continue;
      carried[n] = ratios[l][static_cast<std::size_t>(o)];
      again[n] = 0;
    }
    ratios[l] = std::move(carried);
    stale[l] = std::move(again);
  }
}

void Simulation::remesh(FrameStats& stats) {
  const MeshOptions& mo = scene_.mesh;
  const int num_layers = static_cast<int>(layers_.size());
  // Seeds: every layer's crack tips and the nodes nearing their threshold, with the segments
  // ahead of them along their cracks.
  std::vector<Vec2> seeds, keep_seeds;
  MeshOptions keep_options = mo;  // what coarsening must leave fine
  keep_options.refine_fraction = kCoarsenHysteresis * mo.refine_fraction;
  const VertexFans& fans = *fans_;
  for (int l = 0; l < num_layers; ++l) {
    const auto lu = static_cast<std::size_t>(l);
    const std::vector<NodeFracture> tests = fracture_tests(l);
    const std::vector<char> tips = crack_tips(mesh_, l);
    add_refinement_seeds(mesh_, layers_[lu], tests, tips, mo, kAheadEdges * mo.max_edge, seeds);
    if (mo.coarsen)
      add_refinement_seeds(mesh_, layers_[lu], tests, tips, keep_options, kAheadEdges * mo.max_edge,
                           keep_seeds);
  }
  // The scene's refine regions stay at min_edge: neither refined further nor coarsened.
  const std::vector<Vec2> regions = refine_region_seeds(scene_);
  seeds.insert(seeds.end(), regions.begin(), regions.end());
  if (mo.coarsen) keep_seeds.insert(keep_seeds.end(), regions.begin(), regions.end());
  // Without seeds the field is max_edge everywhere: nothing to refine, perhaps some to coarsen.
  const SizingSpec h = remesh_sizing(mo, std::move(seeds));
  const double sin_min = std::sin(mo.min_angle_deg * M_PI / 180.0);
  bool changed = false;
  const int before = mesh_.num_vertices();
  if (mo.coarsen) {
    // Vertices held by a handle stay, so that a grip keeps its nodes.
    std::vector<char> held(static_cast<std::size_t>(mesh_.num_vertices()), 0);
    for (int n = 0; n < model_.num_nodes(); ++n)
      if (node_handle_[static_cast<std::size_t>(n)] >= 0)
        held[static_cast<std::size_t>(model_.node_vertex[static_cast<std::size_t>(n)])] = 1;
    TopologyOp op;
    op.kind = TopologyOp::Kind::Coarsen;
    op.max_edge = mo.max_edge;
    op.shape_bound_b = sin_min * sin_min;
    op.sizing = remesh_sizing(mo, std::move(keep_seeds));
    op.candidates =
        coarsening_vertices(mesh_, fans, op.sizing, held,
                            affine_deviation(mesh_, fans, layers_, state_.x), CoarsenOptions{});
    if (!op.candidates.empty()) {
      // Logged even when it removed nothing and every vertex came back with its neighbours:
      // the removals and reinsertions still reorder CGAL's faces, and a later refinement
      // splits faces of equal quality in that order, so a replay without the try would mesh
      // differently.
      const CoarsenResult r = coarsen(op);
      stats.coarsened = static_cast<int>(r.removed.size());
      topology_log_.push_back(std::move(op));
      changed = r.changed;
    }
  }
  // Refinement where the field asks for smaller triangles than the mesh has. mesh_ is still
  // the mesh before any coarsening, which is enough: coarsening's seeds include refinement's,
  // so its field is nowhere larger than h, and every hole it left already meets h.
  if (oversized_faces(mesh_, h, 0.0) > 0) {
    TopologyOp op;
    op.kind = TopologyOp::Kind::Remesh;
    op.max_edge = mo.max_edge;
    op.shape_bound_b = sin_min * sin_min;
    op.sizing = h;
    apply(op);
    changed = true;
  }
  if (!changed) return;
  carry_state_over();
  rebuild_solvers();
  stats.refined = mesh_.num_vertices() - (before - stats.coarsened);
  check_finite("remesh");
}

void Simulation::fracture(FrameStats& stats) {
  const auto t_loop = Clock::now();
  const FractureOptions& fo = scene_.fracture;
  const double min_angle = fo.min_crack_angle_deg * M_PI / 180.0;
  // Nodes refused this frame (a cut too close to a constraint), by layer and material vertex.
  std::set<std::pair<int, std::int64_t>> refused;
  const int num_layers = static_cast<int>(layers_.size());
  bool changed = false;  // the sheet was rebuilt (also by a cut that separated nothing)
  // Every node's ratio, kept from one cut to the next: after a cut only the nodes at the
  // vertices it touched and those beside the nodes relaxation moved are tested again
  // (`stale`); the others would give the same test bit for bit. Only the ratios are kept
  // (a whole test is 21 times the size, and a cut carries them all over to the new
  // numbering), exact where they reach 1 and otherwise perhaps a bound below 1
  // (screened_ratio); the node that cuts is tested again whole.
  std::vector<std::vector<double>> ratios(static_cast<std::size_t>(num_layers));
  std::vector<std::vector<char>> stale(static_cast<std::size_t>(num_layers));
  auto t_step = Clock::now();
  for (int l = 0; l < num_layers; ++l) {
    const auto lu = static_cast<std::size_t>(l);
    ratios[lu] = cut_ratios(l);
    stale[lu].assign(ratios[lu].size(), 0);
  }
  stats.tests_ms += ms_since(t_step);
  while (stats.new_cuts < fo.max_cuts_per_frame) {
    // The strongest node over threshold, over all layers.
    int best_layer = -1, best_node = -1;
    double best_ratio = 0.0;
    t_step = Clock::now();
    for (int l = 0; l < num_layers; ++l)
      retest_nodes(l, stale[static_cast<std::size_t>(l)], ratios[static_cast<std::size_t>(l)]);
    for (int l = 0; l < num_layers; ++l) {
      const auto lu = static_cast<std::size_t>(l);
      for (int n = 0; n < layers_[lu].num_nodes(); ++n) {
        const double r = ratios[lu][static_cast<std::size_t>(n)];
        if (!(r > 1.0) || !(r > best_ratio)) continue;
        const int v = layers_[lu].node_vertex[static_cast<std::size_t>(n)];
        if (refused.count({l, mesh_.vertex_id[static_cast<std::size_t>(v)]})) continue;
        best_ratio = r;
        best_layer = l;
        best_node = n;
      }
    }
    if (best_layer < 0) {
      stats.tests_ms += ms_since(t_step);
      break;
    }
    const NodeFracture best = node_test(best_layer, best_node);
    stats.tests_ms += ms_since(t_step);

    // Its crack: the used halves of the line through it, each long enough not to snap back
    // onto the node and far enough from every constraint at the vertex (no back-cracking).
    const Vec2 origin = best.path.origin;
    const int vertex = layers_[static_cast<std::size_t>(best_layer)]
                           .node_vertex[static_cast<std::size_t>(best_node)];
    std::vector<TopologyOp> ops;
    bool ok = true;
    for (const CrackRay& ray : best.path.ray) {
      if (!ray.used) continue;
      if (ray.constraint_angle < min_angle || !(ray.reach > fo.min_vertex_distance)) ok = false;
      TopologyOp op;
      op.kind = TopologyOp::Kind::Cut;
      op.a = origin;
      op.b = ray.end;
      op.mask = 1u << best_layer;
      op.snap = std::max(fo.min_vertex_distance, fo.snap_fraction * ray.reach);
      ops.push_back(op);
    }
    if (!ok || ops.empty()) {
      refused.insert({best_layer, mesh_.vertex_id[static_cast<std::size_t>(vertex)]});
      continue;
    }
    // A cut whose path snapped onto cuts already there (its end within the snap distance of
    // a vertex the crack has passed) separates nothing: the node's wedge is not split. It is
    // not counted, and the node is skipped for the rest of the frame as a refused one.
    const std::size_t layer_index = static_cast<std::size_t>(best_layer);
    const int nodes_before = layers_[layer_index].num_nodes();
    const std::int64_t vertex_id = mesh_.vertex_id[static_cast<std::size_t>(vertex)];
    t_step = Clock::now();
    const std::vector<std::int64_t> ids = change_topology(ops);
    changed = true;
    carry_tests_over(ratios, stale);
    stats.topology_ms += ms_since(t_step);
    if (layers_[layer_index].num_nodes() == nodes_before) {
      refused.insert({best_layer, vertex_id});
      continue;
    }
    ++stats.new_cuts;
    stats.cut_log.push_back({best_layer, origin, best.path.direction, best.ratio});

    // Relaxation (paper Eq. 3): the nodes of the new crack in its layer, and with
    // relaxation_radius those within that material distance of it, find equilibrium.
    if (!fo.relaxation) continue;
    t_step = Clock::now();
    std::vector<Vec2> crack_points;
    std::vector<char> on_crack(static_cast<std::size_t>(mesh_.num_vertices()), 0);
    for (std::int64_t id : ids) {
      const auto it = std::lower_bound(mesh_.vertex_id.begin(), mesh_.vertex_id.end(), id);
      if (it == mesh_.vertex_id.end() || *it != id) continue;
      const auto v = static_cast<std::size_t>(it - mesh_.vertex_id.begin());
      on_crack[v] = 1;
      crack_points.push_back(mesh_.X.row(static_cast<Eigen::Index>(v)));
    }
    std::vector<char> free(static_cast<std::size_t>(model_.num_nodes()), 0);
    for (int n = 0; n < model_.num_nodes(); ++n) {
      const auto nu = static_cast<std::size_t>(n);
      if (model_.node_layer[nu] != best_layer || pinned_[nu]) continue;
      const int v = model_.node_vertex[nu];
      bool near = on_crack[static_cast<std::size_t>(v)] != 0;
      for (std::size_t i = 0; i < crack_points.size() && !near && fo.relaxation_radius > 0.0; ++i)
        near = (Vec2(mesh_.X.row(v)) - crack_points[i]).norm() <= fo.relaxation_radius;
      free[nu] = near ? 1 : 0;
    }
    RelaxOptions ro;
    ro.dt = scene_.time.dt();
    const RelaxReport rr = relax_stress(model_, free, state_.x, ro);
    stats.relax_iterations += rr.pcg_iterations;
    // The faces at a node that moved have other stresses: their nodes are tested again.
    const int off = model_.node_offset[layer_index];
    const std::size_t nf = static_cast<std::size_t>(mesh_.num_faces());
    for (std::size_t f = 0; f < nf; ++f) {
      const auto& en = model_.elements[layer_index * nf + f].nodes;
      if (!free[static_cast<std::size_t>(en[0])] && !free[static_cast<std::size_t>(en[1])] &&
          !free[static_cast<std::size_t>(en[2])])
        continue;
      for (int n : en) stale[layer_index][static_cast<std::size_t>(n - off)] = 1;
    }
    stats.relax_ms += ms_since(t_step);
  }
  stats.cut_loop_ms = ms_since(t_loop);
  if (!changed) return;

  // The solvers are rebuilt once for the frame's cuts, and the sheet strain-limited once more.
  // (Refining back to quality here, with cracks meeting at small angles, made Delaunay
  // refinement pack triangles of 1e-9 m² into those corners and the velocity solve 2–3×
  // slower; that is left to RE_MESH and its sizing field.)
  rebuild_solvers();
  limiter_->apply(model_, state_.x, state_.v, pinned_, limit_options(scene_), scene_.time.dt());
  // Relaxation and the limiter move nodes without seeing the bodies, and a vertex inserted on
  // a cut is interpolated on a face that may have wrapped one: every body pushes the sheet out
  // once more where it stands (a dynamic one takes the reaction), so no frame is written with
  // nodes inside.
  std::vector<char> touched(static_cast<std::size_t>(model_.num_nodes()), 0);
  FrameStats scratch;
  const Points3 x_now = state_.x;
  const double dt = scene_.time.dt();
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    Vec3 vel = obstacles_[k].velocity;
    if (!scene_.obstacles[k].dynamic) {
      const Vec3 c = obstacle_reference_[k];
      vel = (obstacle_pose(k, time_).apply(c) - obstacle_pose(k, time_ - dt).apply(c)) / dt;
    }
    collide(k, obstacles_[k].pose, vel, dt, x_now, touched, scratch);
  }
  check_finite("fracture");
}

void Simulation::resolve_handles(const std::vector<int>* old_global) {
  const int N = model_.num_nodes();
  // A node that continues a node of the sheet before a local change (old_global) has that
  // node's material point and layer, so the same handle and rest position: they are copied.
  const std::vector<int> old_handle = std::move(node_handle_);
  std::vector<int> old_row;  // each old held node's row in its handle (a node has one)
  std::vector<Points3> old_rest;
  if (old_global != nullptr) {
    old_row.assign(old_handle.size(), -1);
    for (HandleState& hs : handles_) {
      for (std::size_t i = 0; i < hs.nodes.size(); ++i)
        old_row[static_cast<std::size_t>(hs.nodes[i])] = static_cast<int>(i);
      old_rest.push_back(std::move(hs.rest));
    }
  }
  pinned_.assign(static_cast<std::size_t>(N), 0);
  node_handle_.assign(static_cast<std::size_t>(N), -1);
  handles_.clear();
  for (std::size_t h = 0; h < scene_.handles.size(); ++h) {
    const Handle& spec = scene_.handles[h];
    HandleState hs;
    std::vector<int> copied_from;  // per node held, its row in the old handle or −1
    for (int n = 0; n < N; ++n) {
      // A node held by an earlier handle stays with it.
      if (node_handle_[static_cast<std::size_t>(n)] >= 0) continue;
      const int o = old_global != nullptr ? (*old_global)[static_cast<std::size_t>(n)] : -1;
      if (o >= 0) {
        if (old_handle[static_cast<std::size_t>(o)] != static_cast<int>(h)) continue;
      } else {
        const int layer = model_.node_layer[static_cast<std::size_t>(n)];
        if (!spec.layers.empty() &&
            std::find(spec.layers.begin(), spec.layers.end(), layer) == spec.layers.end())
          continue;
        if (!spec.region.contains(mesh_.X.row(model_.node_vertex[static_cast<std::size_t>(n)])))
          continue;
      }
      hs.nodes.push_back(n);
      copied_from.push_back(o >= 0 ? old_row[static_cast<std::size_t>(o)] : -1);
      node_handle_[static_cast<std::size_t>(n)] = static_cast<int>(h);
      pinned_[static_cast<std::size_t>(n)] = 1;
    }
    hs.rest.resize(static_cast<Eigen::Index>(hs.nodes.size()), 3);
    for (std::size_t i = 0; i < hs.nodes.size(); ++i)
      hs.rest.row(static_cast<Eigen::Index>(i)) = copied_from[i] >= 0
                                                      ? Vec3(old_rest[h].row(copied_from[i]))
                                                      : rest_position(hs.nodes[i]).transpose();
    // The default pivot: the region's centre on the top layer at t = 0.
    const Vec2 c = spec.region.kind == Region::Kind::Box
                       ? Vec2(0.5 * (spec.region.box[0] + spec.region.box[1]))
                       : spec.region.center;
    hs.pivot = place(scene_.sheet.placement, c);
    handles_.push_back(std::move(hs));
  }
}

RigidPose Simulation::obstacle_pose(std::size_t k, double t) const {
  return pose_at(scene_.obstacles[k].keyframes, t, obstacle_reference_[k]);
}

void Simulation::collide(std::size_t k, const RigidPose& end, const Vec3& velocity, double dt,
                         const Points3& x_start, std::vector<char>& touched, FrameStats& stats) {
  const Obstacle& spec = scene_.obstacles[k];
  ObstacleState& ob = obstacles_[k];
  const int N = model_.num_nodes();
  // A curved body keeps nodes farther off by how deep the flat triangles between them could
  // sag into it (ObstacleShape::chord_allowance), so the surface stays outside too. It is
  // measured where the nodes would end without contact, with the body where it ends.
  std::vector<double> margin =
      ob.shape->chord_allowance(end, state_.x, element_corners_, contact_margin_);
  if (margin.empty()) margin.assign(static_cast<std::size_t>(N), 0.0);
  for (double& m : margin) m += contact_margin_;
  const ContactResult c = resolve_contacts(*ob.shape, ob.pose, end, velocity, spec.friction, margin,
                                           dt, x_start, state_.x, state_.v, model_.mass, pinned_);
  const ContactResult faces =
      resolve_face_contacts(*ob.shape, ob.pose, end, velocity, contact_margin_, x_start, state_.x,
                            state_.v, model_.mass, pinned_, element_corners_);
  // A face pushed off an edge may tip one of its corners into a face of the body: the nodes
  // are checked once more, so that no node ends inside.
  ContactResult again;
  if (faces.contacts > 0)
    again = resolve_contacts(*ob.shape, end, end, velocity, spec.friction, margin, dt, state_.x,
                             state_.x, state_.v, model_.mass, pinned_);
  stats.contacts += c.contacts + faces.contacts;
  for (int n : c.nodes) touched[static_cast<std::size_t>(n)] = 1;
  for (int n : faces.nodes) touched[static_cast<std::size_t>(n)] = 1;
  ob.pose = end;
  if (spec.dynamic) {
    ob.velocity = velocity - (c.impulse + faces.impulse + again.impulse) / spec.mass;
  } else {
    ob.velocity = velocity;
  }
}

Vec3 Simulation::body_push(const BodyShare& share, const Points3& x_before) const {
  // Node i went δᵢ = xᵢ − x_beforeᵢ; into the body by pᵢ = max(0, −δᵢ·nᵢ). The push s is
  // the smallest with s·(−nᵢ) ≥ pᵢ for every i (each node back outside): Dykstra's cyclic
  // projections onto those half-spaces, which converge to the least-norm point, so an
  // uneven mesh does not tilt the push the way plain cyclic projection would.
  const std::size_t n = share.nodes.size();
  std::vector<double> depth(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 d = (state_.x.row(share.nodes[i]) - x_before.row(share.nodes[i])).transpose();
    depth[i] = std::max(0.0, -d.dot(share.normals[i]));
  }
  Vec3 s = Vec3::Zero();
  std::vector<Vec3> carry(n, Vec3::Zero());
  for (int pass = 0; pass < kPushPasses; ++pass) {
    double moved = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 z = s + carry[i];
      const double excess = z.dot(share.normals[i]) + depth[i];
      const Vec3 next = excess > 0.0 ? Vec3(z - excess * share.normals[i]) : z;
      carry[i] = z - next;
      moved = std::max(moved, (next - s).norm());
      s = next;
    }
    if (!(moved > 1e-12)) break;
  }
  return s;
}

BodyShare Simulation::body_share(std::size_t k) const {
  const ObstacleState& ob = obstacles_[k];
  // Nodes within half a margin of where contact left them: the contact margin plus, on a
  // sphere, the chord allowance.
  std::vector<double> allowance =
      ob.shape->chord_allowance(ob.pose, state_.x, element_corners_, contact_margin_);
  BodyShare b;
  b.velocity = ob.velocity;
  for (int n = 0; n < model_.num_nodes(); ++n) {
    if (pinned_[static_cast<std::size_t>(n)]) continue;
    const double reach = kShareReach * contact_margin_ +
                         (allowance.empty() ? 0.0 : allowance[static_cast<std::size_t>(n)]);
    Vec3 normal;
    const double d = ob.shape->signed_distance(ob.pose, state_.x.row(n).transpose(), &normal);
    if (d < reach) {
      b.nodes.push_back(n);
      b.normals.push_back(normal);
    }
  }
  // And the corners of triangles that an edge or a tip of the body rests on.
  face_contact_nodes(*ob.shape, ob.pose, state_.x, pinned_, element_corners_,
                     kShareReach * contact_margin_, &b.nodes, &b.normals);
  if (!b.nodes.empty())
    b.mass_each = scene_.obstacles[k].mass / static_cast<double>(b.nodes.size());
  return b;
}

int Simulation::count_conflicts(const std::vector<char>& touched) const {
  const double hi = scene_.solver.strain_limit.y() * (1.0 + kConflictSlack);
  int conflicts = 0;
  for (const MembraneElement& el : model_.elements) {
    if (!touched[static_cast<std::size_t>(el.nodes[0])] &&
        !touched[static_cast<std::size_t>(el.nodes[1])] &&
        !touched[static_cast<std::size_t>(el.nodes[2])])
      continue;
    const double s1 = membrane_kinematics(state_.x.row(el.nodes[0]), state_.x.row(el.nodes[1]),
                                          state_.x.row(el.nodes[2]), el.rest)
                          .singular_values.x();
    conflicts += s1 > hi ? 1 : 0;
  }
  return conflicts;
}

void Simulation::check_finite(const char* stage) const {
  const int N = model_.num_nodes();
  for (int n = 0; n < N; ++n) {
    if (!state_.x.row(n).allFinite() || !state_.v.row(n).allFinite()) {
      const Vec2 uv = mesh_.X.row(model_.node_vertex[static_cast<std::size_t>(n)]);
      throw Error(ErrorKind::Simulation, node_where(frame_ + 1, substep_count_, stage),
                  "non-finite state at node " + std::to_string(n) + " (layer " +
                      std::to_string(model_.node_layer[static_cast<std::size_t>(n)]) +
                      ", material point (" + std::to_string(uv.x()) + ", " +
                      std::to_string(uv.y()) + "))");
    }
  }
}

void Simulation::substep(double t0, double dt, FrameStats& stats) {
  const double t1 = t0 + dt;
  const int N = model_.num_nodes();

  // Handle targets at the end of the step.
  Points3 target = Points3::Zero(N, 3);
  for (std::size_t h = 0; h < handles_.size(); ++h) {
    const HandleState& hs = handles_[h];
    const RigidPose pose = pose_at(scene_.handles[h].keyframes, t1, hs.pivot);
    for (std::size_t i = 0; i < hs.nodes.size(); ++i)
      target.row(hs.nodes[i]) =
          pose.apply(hs.rest.row(static_cast<Eigen::Index>(i)).transpose()).transpose();
  }

  // Dynamic bodies lend their mass to the nodes that touch them (BodyShare), so the solve and
  // the strain limiter push back on the whole body, not on a few grams of sheet.
  std::vector<BodyShare> shares;
  std::vector<std::size_t> share_body;
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    if (!scene_.obstacles[k].dynamic) continue;
    BodyShare b = body_share(k);
    if (b.nodes.empty()) continue;
    shares.push_back(std::move(b));
    share_body.push_back(k);
  }

  // Implicit membrane, springs, damping, gravity (and bending unless explicit).
  const Points3 x_start = state_.x;
  StepOptions so;
  so.dt = dt;
  so.gravity = scene_.gravity;
  so.implicit_bending = scene_.solver.bending == SolverOptions::Bending::Implicit;
  so.stress_stiffness = scene_.solver.stress_stiffness;
  so.pcg_tolerance = scene_.solver.pcg_tolerance;
  so.pcg_max_iterations = scene_.solver.pcg_max_iterations;
  Points3 reaction;
  const StepReport rep = integrator_->step(model_, state_, pinned_, target, so, reaction,
                                           shares.empty() ? nullptr : &shares);
  stats.pcg_iterations += rep.pcg.iterations;
  stats.assembly_ms += 1e3 * rep.assembly_seconds;
  stats.setup_ms += 1e3 * rep.setup_seconds;
  stats.pcg_ms += 1e3 * (rep.solve_seconds - rep.setup_seconds);
  if (rep.pcg.breakdown)
    throw Error(
        ErrorKind::Simulation, node_where(frame_ + 1, substep_count_, "dynamics"),
        "the velocity solve broke down (PCG met non-positive curvature; relative residual " +
            std::to_string(rep.pcg.relative_residual) + ")");
  if (!rep.pcg.converged) {
    // Stopping at the cap with a residual still of the order of the right-hand side means
    // the step is meaningless, not merely inexact.
    if (!(rep.pcg.relative_residual < kUnconvergedFailure))
      throw Error(ErrorKind::Simulation, node_where(frame_ + 1, substep_count_, "dynamics"),
                  "the velocity solve did not converge: relative residual " +
                      std::to_string(rep.pcg.relative_residual) + " after " +
                      std::to_string(rep.pcg.iterations) +
                      " PCG iterations (solver.pcg_max_iterations)");
    ++stats.pcg_unconverged;
  }
  check_finite("dynamics");
  // Dynamic bodies: gravity, and what the sheet did to their shares in the solve.
  for (std::size_t k = 0; k < obstacles_.size(); ++k)
    if (scene_.obstacles[k].dynamic) obstacles_[k].velocity += dt * scene_.gravity;
  for (std::size_t j = 0; j < shares.size(); ++j) {
    obstacles_[share_body[j]].velocity +=
        shares[j].solve_impulse / scene_.obstacles[share_body[j]].mass;
  }

  if (!so.implicit_bending) {
    integrator_->explicit_bending(model_, state_, pinned_, dt);
    check_finite("bending");
  }

  // Dynamic bodies move first and push the sheet out where they end, so that the limiter
  // below sees the sheet they stretched and can push back on them (their nodes carry their
  // mass); kinematic bodies, which the sheet cannot move, are met after it.
  std::vector<char> touched(static_cast<std::size_t>(N), 0);
  auto t_step = Clock::now();
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    if (!scene_.obstacles[k].dynamic) continue;
    RigidPose end = obstacles_[k].pose;
    end.translation += dt * obstacles_[k].velocity;
    collide(k, end, obstacles_[k].velocity, dt, x_start, touched, stats);
  }
  stats.contact_ms += ms_since(t_step);
  shares.clear();
  share_body.clear();
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    if (!scene_.obstacles[k].dynamic) continue;
    BodyShare b = body_share(k);
    if (b.nodes.empty()) continue;
    shares.push_back(std::move(b));
    share_body.push_back(k);
  }

  // Strain limiting of stretch, folds and springs; handles take up what the projections push
  // into pinned nodes.
  const Points3 x_unlimited = state_.x;
  Points3 limiter_impulse;
  t_step = Clock::now();
  const StrainLimitReport lim = limiter_->apply(
      model_, state_.x, state_.v, pinned_, limit_options(scene_), dt, nullptr, &limiter_impulse);
  stats.limit_ms += ms_since(t_step);
  stats.max_stretch = lim.max_stretch;
  std::vector<Vec3> handle_limiter(handles_.size(), Vec3::Zero());  // impulse on the sheet
  for (std::size_t h = 0; h < handles_.size(); ++h) {
    Vec3 f = Vec3::Zero();
    for (int n : handles_[h].nodes) {
      f += reaction.row(n).transpose();
      handle_limiter[h] -= limiter_impulse.row(n).transpose();
    }
    stats.handle_forces[h] += (f + handle_limiter[h] / dt) / scene_.time.substeps;
  }
  // A bounded sheet held by its handles holds a body too: where the limiter pulled contact
  // nodes into a dynamic body, the body is pushed back out with them (body_push), as far as
  // it approached the sheet in this substep; the handles take the momentum it loses.
  std::vector<Vec3> limiter_shift(obstacles_.size(), Vec3::Zero());
  for (std::size_t j = 0; j < shares.size(); ++j) {
    const std::size_t k = share_body[j];
    ObstacleState& ob = obstacles_[k];
    const Vec3 shift = body_push(shares[j], x_unlimited);
    const double len = shift.norm();
    if (!(len > 0.0)) continue;
    // The limiter may at most stop the body's approach within this substep: a projection
    // that also undoes earlier over-stretch must not throw the body back (strain limiting
    // is inelastic; without this cap a paper hammock acts as a trampoline). What is left
    // stays as stretch past the bound, for the sheet's elasticity and later substeps.
    const Vec3 dir = shift / len;
    const double taken = std::min(len, dt * std::max(0.0, -ob.velocity.dot(dir)));
    const Vec3 dv = (taken / dt) * dir;
    ob.velocity += dv;
    limiter_shift[k] = taken * dir;
    // The handles that held the sheet take the impulse, in proportion to what each took
    // from the projections (equally if none did).
    const Vec3 impulse = scene_.obstacles[k].mass * dv;
    double total = 0.0;
    for (const Vec3& h : handle_limiter) total += h.norm();
    for (std::size_t h = 0; h < handles_.size(); ++h) {
      const double part = total > 0.0 ? handle_limiter[h].norm() / total
                                      : 1.0 / static_cast<double>(handles_.size());
      stats.handle_forces[h] += part * impulse / dt / scene_.time.substeps;
    }
  }

  // Every body where it ends the substep pushes the sheet out once more (the limiter may
  // have pulled nodes in); contact has the last word.
  t_step = Clock::now();
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    const ObstacleState& ob = obstacles_[k];
    RigidPose end;
    Vec3 vel;
    if (scene_.obstacles[k].dynamic) {
      end = ob.pose;
      end.translation += limiter_shift[k];
      vel = ob.velocity;
    } else {
      end = obstacle_pose(k, t1);
      vel = (end.apply(obstacle_reference_[k]) - ob.pose.apply(obstacle_reference_[k])) / dt;
    }
    collide(k, end, vel, dt, x_unlimited, touched, stats);
  }
  stats.contact_ms += ms_since(t_step);
  check_finite("collisions");
  stats.contact_limit_conflicts += count_conflicts(touched);

  // Layers in order (paper §8): a spring pointing against its nodes' normal swaps them back.
  stats.layer_swaps += order_layers(model_, pinned_, state_.x, state_.v);

  // Springs stretched past the break ratio break for good.
  for (Spring& s : model_.springs) {
    if (s.alive &&
        (state_.x.row(s.a) - state_.x.row(s.b)).norm() > scene_.sheet.spring_break * s.rest_length)
      s.alive = false;
  }
  ++substep_count_;
}

FrameStats Simulation::advance_frame() {
  const auto t_frame = Clock::now();
  FrameStats stats;
  stats.handle_forces.assign(handles_.size(), Vec3::Zero());
  const double dt = scene_.time.dt();
  // RE_MESH (Algorithm 1): refine where cracks may start or grow.
  const auto t_remesh = Clock::now();
  if (scene_.mesh.adaptive && scene_.mesh.remesh && scene_.fracture.enabled) remesh(stats);
  stats.remesh_ms = ms_since(t_remesh);
  const auto t_dyn = Clock::now();
  for (int k = 0; k < scene_.time.substeps; ++k) {
    const double t0 = (frame_ * scene_.time.substeps + k) * dt;
    substep(t0, dt, stats);
  }
  stats.dynamics_ms = ms_since(t_dyn);
  ++frame_;
  time_ = frame_ / scene_.time.fps;
  // Algorithm 1's cut loop, with stress relaxation after every cut.
  const auto t_fracture = Clock::now();
  if (scene_.fracture.enabled) fracture(stats);
  stats.fracture_ms = ms_since(t_fracture);
  stats.after_cuts_ms = std::max(0.0, stats.fracture_ms - stats.cut_loop_ms);
  FrameStats m = measure();
  m.new_cuts = stats.new_cuts;
  m.refined = stats.refined;
  m.coarsened = stats.coarsened;
  m.remesh_ms = stats.remesh_ms;
  m.relax_iterations = stats.relax_iterations;
  m.cut_log = std::move(stats.cut_log);
  m.fracture_ms = stats.fracture_ms;
  m.cut_loop_ms = stats.cut_loop_ms;
  m.after_cuts_ms = stats.after_cuts_ms;
  m.tests_ms = stats.tests_ms;
  m.topology_ms = stats.topology_ms;
  m.relax_ms = stats.relax_ms;
  m.pcg_iterations = stats.pcg_iterations;
  m.pcg_unconverged = stats.pcg_unconverged;
  m.handle_forces = stats.handle_forces;
  m.contacts = stats.contacts;
  m.contact_limit_conflicts = stats.contact_limit_conflicts;
  m.layer_swaps = stats.layer_swaps;
  m.dynamics_ms = stats.dynamics_ms;
  m.assembly_ms = stats.assembly_ms;
  m.setup_ms = stats.setup_ms;
  m.pcg_ms = stats.pcg_ms;
  m.limit_ms = stats.limit_ms;
  m.contact_ms = stats.contact_ms;
  m.wall_ms = ms_since(t_frame);
  return m;
}

FrameStats Simulation::measure() const {
  FrameStats s;
  s.frame = frame_;
  s.time = time_;
  s.triangles = mesh_.num_faces();
  s.vertices = mesh_.num_vertices();
  for (int l = 0; l < static_cast<int>(layers_.size()); ++l) {
    s.nodes.push_back(layers_[static_cast<std::size_t>(l)].num_nodes());
    int cuts = 0;
    for (const ConstrainedEdge& e : mesh_.edges) cuts += is_cut_in_layer(e, l) ? 1 : 0;
    s.cuts.push_back(cuts);
    s.fragments.push_back(count_fragments(mesh_, layers_[static_cast<std::size_t>(l)]));
  }
  s.springs_alive_by_pair.assign(static_cast<std::size_t>(std::max(0, model_.num_layers() - 1)), 0);
  for (const Spring& sp : model_.springs) {
    if (!sp.alive) continue;
    ++s.springs_alive;
    const int upper = std::min(model_.node_layer[static_cast<std::size_t>(sp.a)],
                               model_.node_layer[static_cast<std::size_t>(sp.b)]);
    ++s.springs_alive_by_pair[static_cast<std::size_t>(upper)];
  }
  s.kinetic_energy =
      0.5 * parallel_sum(model_.num_nodes(), [&](std::ptrdiff_t n) {
        return model_.mass[static_cast<std::size_t>(n)] * state_.v.row(n).squaredNorm();
      });
  s.elastic_energy = integrator_->elastic_energy(model_, state_.x);
  s.min_angle_deg = mesh_.min_angle_deg();
  const Vec2 stretch = StrainLimiter::stretch_range(model_, state_.x);
  s.min_stretch = stretch.x();
  s.max_stretch = stretch.y();
  s.handle_forces.assign(handles_.size(), Vec3::Zero());
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    ObstacleStats o;
    o.position = obstacles_[k].pose.apply(obstacle_reference_[k]);
    o.velocity = obstacles_[k].velocity;
    o.rotation = obstacles_[k].pose.rotation;
    s.obstacles.push_back(o);
  }
  return s;
}

LayerFrame Simulation::layer_frame(int layer) const {
  const int off = model_.node_offset[static_cast<std::size_t>(layer)];
  const int n = model_.node_offset[static_cast<std::size_t>(layer) + 1] - off;
  LayerFrame fr;
  fr.x = state_.x.middleRows(off, n);
  fr.v = state_.v.middleRows(off, n);
  fr.uv.resize(n, 2);
  for (int i = 0; i < n; ++i)
    fr.uv.row(i) = mesh_.X.row(model_.node_vertex[static_cast<std::size_t>(off + i)]);
  fr.faces = layers_[static_cast<std::size_t>(layer)].corner_node;
  fr.stress = layer_stress(model_, state_.x, layer);
  return fr;
}

}  // namespace lamina
