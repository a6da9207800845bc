#include "lamina/sim/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "lamina/core/error.hpp"
#include "lamina/core/hash.hpp"
#include "lamina/core/parallel.hpp"
#include "lamina/core/version.hpp"
#include "lamina/fracture/cut_loop.hpp"
#include "lamina/fracture/separation_tensor.hpp"
#include "lamina/io/image.hpp"
#include "lamina/mesh/mesh_edges.hpp"
#include "lamina/physics/coarse_level_schedule.hpp"
#include "lamina/physics/energy_ledger.hpp"
#include "lamina/physics/keyframes.hpp"
#include "lamina/physics/layer_order.hpp"
#include "lamina/physics/self_intersection.hpp"
#include "lamina/physics/spring.hpp"
#include "lamina/remesh/remesh_step.hpp"
#include "lamina/scene/scene_io.hpp"

namespace lamina {
namespace {

using Clock = std::chrono::steady_clock;

/// A solve that stops at the iteration cap with a relative residual above this fails the run.
constexpr double kUnconvergedFailure = 1e-2;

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

StepOptions step_options(const Scene& s, double dt) {
  StepOptions o;
  o.dt = dt;
  o.gravity = s.gravity;
  o.implicit_bending = s.solver.bending == SolverOptions::Bending::Implicit;
  o.stress_stiffness = s.solver.stress_stiffness;
  o.pcg_tolerance = s.solver.pcg_tolerance;
  o.pcg_max_iterations = s.solver.pcg_max_iterations;
  return o;
}

std::string node_where(int frame, int substep, const char* stage) {
  return "frame " + std::to_string(frame) + ", substep " + std::to_string(substep) + ", stage " +
         stage;
}

/// A texture as a field, its image read from its file.
TextureField load_texture(const Texture& texture, std::uint64_t seed) {
  if (texture.kind != Texture::Kind::Image) return TextureField(texture, seed);
  return TextureField(texture, seed, read_png(texture.image));
}

/// Each layer's fracture textures, with a noise stream of their own.
std::vector<LayerTextures> load_textures(const Scene& scene) {
  std::vector<LayerTextures> textures;
  for (int l = 0; l < static_cast<int>(scene.sheet.layers.size()); ++l) {
    const Material& m = scene.layer_material(l);
    std::uint64_t salt = scene.seed ^ (0x7f4a7c15ULL * static_cast<std::uint64_t>(2 * l + 1));
    const std::uint64_t s0 = Rng::splitmix64(salt), s1 = Rng::splitmix64(salt);
    const std::uint64_t s2 = Rng::splitmix64(salt);
    textures.push_back({load_texture(m.toughness_texture, s0),
                        load_texture(m.anisotropy.angle_texture, s1),
                        load_texture(m.fracture_energy_texture, s2)});
  }
  return textures;
}

/// The topology changes that build the sheet: a checkpoint's log, or the first mesh.
std::vector<TopologyOp> sheet_ops(const Scene& scene, const CheckpointData* from) {
  if (from) return from->topology;
  return {first_mesh_op(scene)};
}

/// Fails the run on a velocity solve that broke down or stopped far from converged; counts
/// one that stopped at the cap close to it.
void check_velocity_solve(const PcgResult& pcg, int frame, int substep, FrameStats& stats) {
  if (pcg.breakdown)
    throw Error(
        ErrorKind::Simulation, node_where(frame, substep, "dynamics"),
        "the velocity solve broke down (PCG met non-positive curvature; relative residual " +
            std::to_string(pcg.relative_residual) + ")");
  if (pcg.converged) return;
  // Stopping at the cap with a residual still of the order of the right-hand side means the
  // step is meaningless, not merely inexact.
  if (!(pcg.relative_residual < kUnconvergedFailure))
    throw Error(ErrorKind::Simulation, node_where(frame, substep, "dynamics"),
                "the velocity solve did not converge: relative residual " +
                    std::to_string(pcg.relative_residual) + " after " +
                    std::to_string(pcg.iterations) + " PCG iterations (solver.pcg_max_iterations)");
  ++stats.pcg_unconverged;
}

}  // namespace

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
      sheet_(scene_, load_textures(scene_), sheet_ops(scene_, from)),
      rng_(scene_.seed) {
  rebuild_solvers();
  // Contact keeps nodes a little off the surface so the rendered sheet does not z-fight.
  const SheetModel& model = sheet_.model;
  double thickness = 0.0;
  for (int l = 0; l < model.num_layers(); ++l)
    thickness += model.materials[static_cast<std::size_t>(l)].elastic.thickness;
  thickness += scene_.sheet.layer_gap * (model.num_layers() - 1);
  contact_margin_ = std::max(5e-4, 2.0 * thickness);
  obstacles_ = place_obstacles(scene_, contact_margin_);
  if (from) restore(*from);
}

void Simulation::restore(const CheckpointData& c) {
  auto mismatch = [](const std::string& what) {
    throw Error(ErrorKind::Io, "checkpoint", "does not fit this scene: " + what);
  };
  if (!same_arrays(sheet_.mesh, c.mesh))
    mismatch("replaying its topology changes gave a different material mesh");
  const int edge = first_different_edge(sheet_.mesh, c.mesh);
  if (edge >= 0) mismatch("constrained edge " + std::to_string(edge) + " differs");
  SheetState& state = sheet_.state;
  std::vector<Spring>& springs = sheet_.model.springs;
  if (c.x.rows() != state.x.rows() || c.v.rows() != state.v.rows()) mismatch("node count");
  if (c.springs_alive.size() != springs.size()) mismatch("spring count");
  if (c.obstacles.size() != obstacles_.size()) mismatch("obstacle count");
  state.x = c.x;
  state.v = c.v;
  for (std::size_t k = 0; k < springs.size(); ++k) springs[k].alive = c.springs_alive[k] != 0;
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    obstacles_[k].pose.rotation = c.obstacles[k].rotation;
    obstacles_[k].pose.translation = c.obstacles[k].translation;
    obstacles_[k].velocity = c.obstacles[k].velocity;
  }
  rng_.set_state(c.rng);
  frame_ = c.frame;
  time_ = c.time;
  substep_count_ = static_cast<int>(c.substeps_done);
  sheet_.crack_arrivals = c.crack_arrivals;
}

CheckpointData Simulation::checkpoint(const std::string& scene_hash) const {
  if (frame_open_)
    throw Error(ErrorKind::Usage, "checkpoint",
                "frame " + std::to_string(frame_ + 1) + " is under way (" +
                    std::to_string(frame_substep_) + " of " + std::to_string(scene_.time.substeps) +
                    " substeps); a checkpoint is taken between frames");
  CheckpointData c;
  c.lamina_version = version();
  c.scene_hash = scene_hash;
  c.frame = frame_;
  c.time = time_;
  c.substeps_done = substep_count_;
  c.rng = rng_.state();
  c.topology = sheet_.log;
  c.mesh = sheet_.mesh;
  c.x = sheet_.state.x;
  c.v = sheet_.state.v;
  for (const Spring& s : sheet_.model.springs) c.springs_alive.push_back(s.alive ? 1 : 0);
  for (const ObstacleState& o : obstacles_)
    c.obstacles.push_back({o.pose.rotation, o.pose.translation, o.velocity});
  c.crack_arrivals = sheet_.crack_arrivals;
  return c;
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
    for (const LayerTopology& layer : sheet_.layers)
      rotations = rotations || count_fragments(sheet_.mesh, layer) > 1;
  AmgOptions amg;
  amg.rotations = rotations;
  amg.smoothed = rotations;
  integrator_ = std::make_unique<Integrator>(sheet_.model, amg);
  limiter_ = std::make_unique<StrainLimiter>(sheet_.model, *integrator_);
  contact_surface_stale_ = true;
  contact_trees_.reset();
}

void Simulation::refresh_contact_surface() {
  if (!contact_surface_stale_) return;
  contact_surface_ = build_contact_surface();
  contact_surface_stale_ = false;
}

ContactSurface Simulation::build_contact_surface() const {
  const SheetModel& model = sheet_.model;
  std::vector<double> radius;
  for (int l = 0; l < model.num_layers(); ++l)
    radius.push_back(scene_.contact.thickness
                         ? *scene_.contact.thickness
                         : 0.5 * model.materials[static_cast<std::size_t>(l)].elastic.thickness);
  return contact_surface(model, sheet_.mesh, sheet_.element_corners, radius,
                         scene_.sheet.layer_gap);
}

void Simulation::self_contact(double t1, const Points3& x_start, const std::vector<char>& on_bodies,
                              double dt, FrameStats& stats) {
  // The sheet moved from x_start to where the substep left it; that path is checked. Where a
  // dynamic body carried the sheet along, the body decided where it ends and its path was
  // not a straight line: the other side of a pair makes room (resolve_self_contact).
  refresh_contact_surface();
  mark_held_nodes(sheet_.model, contact_surface_);
  SelfContactOptions options;
  options.friction = scene_.contact.friction;
  options.ccd_passes = scene_.contact.ccd_passes;
  SelfContactReport report;
  stats.energy_flows.self_contact -= energy_change_of([&] {
    report = resolve_self_contact(contact_surface_, contact_trees_, x_start, sheet_.state.x,
                                  sheet_.state.v, sheet_.model.mass, sheet_.held.pinned, on_bodies,
                                  dt, options);
  });
  stats.self_contact += report;
  // The response may have moved nodes into a body that moved in the substep.
  if (report.contacts + report.ccd_hits + report.zones > 0 && !scene_.obstacles.empty())
    stats.energy_flows.contact += energy_change_of([&] {
      stats.contacts +=
          push_out_of_moving_bodies(scene_.obstacles, t1, dt, obstacles_, contact_sheet());
    });
  check_finite("self-contact");
}

ContactSheet Simulation::contact_sheet() {
  return ContactSheet{sheet_.state.x,     sheet_.state.v,         sheet_.model.mass,
                      sheet_.held.pinned, sheet_.element_corners, contact_margin_};
}

void Simulation::check_finite(const char* stage) const {
  const SheetModel& model = sheet_.model;
  const SheetState& state = sheet_.state;
  for (int n = 0; n < model.num_nodes(); ++n) {
    if (!state.x.row(n).allFinite() || !state.v.row(n).allFinite()) {
      const Vec2 uv = sheet_.mesh.X.row(model.node_vertex[static_cast<std::size_t>(n)]);
      throw Error(ErrorKind::Simulation, node_where(frame_ + 1, substep_count_, stage),
                  "non-finite state at node " + std::to_string(n) + " (layer " +
                      std::to_string(model.node_layer[static_cast<std::size_t>(n)]) +
                      ", material point (" + std::to_string(uv.x()) + ", " +
                      std::to_string(uv.y()) + "))");
    }
  }
}

FrameStats Simulation::advance_frame() {
  // A frame begun substep by substep (advance_substep) is finished.
  std::optional<FrameStats> stats;
  while (!stats) stats = advance_substep();
  return std::move(*stats);
}

std::optional<FrameStats> Simulation::advance_substep() {
  if (!frame_open_) start_frame();
  // One of the frame's substeps of dynamics, followed by Algorithm 1's cut loop under
  // fracture.cut_every "substep", so the frame rate is only an output rate.
  const double dt = scene_.time.dt();
  const double t0 = (frame_ * scene_.time.substeps + frame_substep_) * dt;
  auto t_stage = Clock::now();
  // Where the substep starts: the bodies and self-contact follow the sheet's path from it.
  const Points3 x_start = sheet_.state.x;
  const std::vector<char> on_bodies = substep(t0, dt, x_start, frame_stats_);
  frame_stats_.dynamics_ms += ms_since(t_stage);
  t_stage = Clock::now();
  if (scene_.contact.self) self_contact(t0 + dt, x_start, on_bodies, dt, frame_stats_);
  frame_stats_.self_contact_ms += ms_since(t_stage);
  t_stage = Clock::now();
  if (scene_.fracture.enabled && scene_.fracture.cut_every == FractureOptions::CutEvery::Substep)
    fracture_step(t0 + dt, frame_stats_);
  frame_stats_.fracture_ms += ms_since(t_stage);
  ++frame_substep_;
  if (frame_substep_ < scene_.time.substeps) return std::nullopt;
  return finish_frame();
}

template <class Stage>
double Simulation::energy_change_of(const Stage& stage) {
  const Points3 x0 = sheet_.state.x, v0 = sheet_.state.v;
  stage();
  return local_energy_change(sheet_.model, x0, v0, sheet_.state.x, sheet_.state.v, scene_.gravity);
}

EnergyState Simulation::energy_now() const {
  return energy_state(sheet_.model, sheet_.state.x, sheet_.state.v, scene_.gravity);
}

void Simulation::start_frame() {
  frame_clock_ = Clock::now();
  frame_stats_ = FrameStats();
  frame_stats_.handle_forces.assign(handles().size(), Vec3::Zero());
  frame_stats_.energy_start = energy_now();
  frame_open_ = true;
  frame_substep_ = 0;
  // RE_MESH (Algorithm 1): refine where cracks may start or grow.
  const auto t_stage = Clock::now();
  if (scene_.mesh.adaptive && scene_.mesh.remesh && scene_.fracture.enabled)
    remesh_step(frame_stats_);
  frame_stats_.remesh_ms = ms_since(t_stage);
}

FrameStats Simulation::finish_frame() {
  FrameStats stats = std::move(frame_stats_);
  frame_open_ = false;
  frame_substep_ = 0;
  ++frame_;
  time_ = frame_ / scene_.time.fps;
  // Or the cut loop once after the frame (the paper), with stress relaxation after every cut.
  const auto t_stage = Clock::now();
  if (scene_.fracture.enabled && scene_.fracture.cut_every == FractureOptions::CutEvery::Frame)
    fracture_step(time_, stats);
  stats.fracture_ms += ms_since(t_stage);
  stats.after_cuts_ms = std::max(0.0, stats.fracture_ms - stats.cut_loop_ms);
  // The frame's self-intersection count reads the contact surface, built once per topology.
  refresh_contact_surface();
  measure_into(stats);
  stats.wall_ms = ms_since(frame_clock_);
  return stats;
}

void Simulation::remesh_step(FrameStats& stats) {
  const RemeshReport report = remesh(sheet_, scene_);
  stats.refined = report.refined;
  stats.coarsened = report.coarsened;
  if (!report.changed) return;
  rebuild_solvers();
  check_finite("remesh");
  // RE_MESH runs first in the frame: what its state transfer changed is measured from the
  // frame's start.
  stats.energy_flows.remesh += stats.energy_start.total() - energy_now().total();
}

std::vector<char> Simulation::substep(double t0, double dt, const Points3& x_start,
                                      FrameStats& stats) {
  const double t1 = t0 + dt;
  SheetData& sheet = sheet_;
  ContactSheet contact = contact_sheet();
  // Handle targets at the end of the step.
  const Points3 target = handle_targets(scene_, sheet.held.handles, sheet.model.num_nodes(), t1);
  // Dynamic bodies lend their mass to the nodes that touch them (BodyShare), so the solve and
  // the strain limiter push back on the whole body, not on a few grams of sheet.
  BodyShares shares = body_shares(scene_.obstacles, obstacles_, contact);
  // Nodes resting on kinematic bodies are held against them inside the solve.
  KinematicHolds holds = kinematic_holds(scene_.obstacles, obstacles_, contact, t1, dt);
  // Implicit membrane, springs, damping, gravity (and bending unless explicit).
  Points3 reaction;
  solve_dynamics(dt, target, shares, holds.holds, reaction, stats);
  stats.energy_flows.contact +=
      energy_change_of([&] { finish_holds(scene_.obstacles, holds, dt, contact); });
  // Dynamic bodies move first and push the sheet out where they end, so that the limiter
  // below sees the sheet they stretched and can push back on them (their nodes carry their
  // mass); kinematic bodies, which the sheet cannot move, are met after it.
  std::vector<char> touched(static_cast<std::size_t>(sheet.model.num_nodes()), 0);
  EnergyFlows& flows = stats.energy_flows;
  const bool bodies = !scene_.obstacles.empty();
  auto t_step = Clock::now();
  if (bodies)
    flows.contact += energy_change_of([&] {
      stats.contacts +=
          advance_dynamic_bodies(scene_.obstacles, dt, x_start, obstacles_, contact, touched);
    });
  stats.contact_ms += ms_since(t_step);
  // The nodes a moving body carried along this substep, for self-contact.
  std::vector<char> on_moving_bodies = touched;
  shares = body_shares(scene_.obstacles, obstacles_, contact);
  // Strain limiting of stretch, folds and springs.
  const Points3 x_unlimited = sheet.state.x;
  std::vector<Vec3> limiter_shift;
  flows.strain_limit -= energy_change_of(
      [&] { limiter_shift = limit_strain(dt, x_unlimited, reaction, shares, stats); });
  // Every body where it ends the substep pushes the sheet out once more (the limiter may
  // have pulled nodes in); contact has the last word.
  t_step = Clock::now();
  if (bodies)
    flows.contact += energy_change_of([&] {
      stats.contacts += settle_bodies(scene_.obstacles, limiter_shift, t1, dt, x_unlimited,
                                      obstacles_, contact, touched);
    });
  stats.contact_ms += ms_since(t_step);
  stats.contacts += count_held(holds, touched);
  check_finite("collisions");
  stats.contact_limit_conflicts +=
      count_conflicts(sheet.model, sheet.state.x, touched, scene_.solver.strain_limit.y());
  if (!sheet.model.springs.empty()) {
    // Layers in order (paper §8): a spring pointing against its nodes' normal swaps them back.
    flows.layer_order -= energy_change_of([&] {
      stats.layer_swaps +=
          order_layers(sheet.model, sheet.held.pinned, sheet.state.x, sheet.state.v);
    });
    // Springs stretched past the break ratio break for good, with the energy they held.
    std::vector<char> alive(sheet.model.springs.size());
    for (std::size_t k = 0; k < alive.size(); ++k) alive[k] = sheet.model.springs[k].alive;
    break_stretched_springs(sheet.model.springs, sheet.state.x, scene_.sheet.spring_break);
    flows.springs_broken += broken_spring_energy(sheet.model, alive, sheet.state.x);
  }
  ++substep_count_;
  return on_moving_bodies;
}

void Simulation::solve_dynamics(double dt, const Points3& target, BodyShares& shares,
                                SurfaceHolds& holds, Points3& reaction, FrameStats& stats) {
  SheetData& sheet = sheet_;
  StepOptions options = step_options(scene_, dt);
  options.reuse_preconditioner =
      scene_.solver.reuse_coarse_levels &&
      may_reuse_coarse_levels(frame_, scene_.time.substeps, frame_substep_);
  options.preconditioner_max_age = kCoarseLevelPeriod;
  // Explicit bending leaves the hinges out of the solve: what the solve's motion does to
  // their energy, and what the explicit stage does to the sheet's, is the splitting's own.
  const double hinges_before =
      options.implicit_bending ? 0.0 : bending_energy(sheet.model, sheet.state.x);
  const StepReport rep =
      integrator_->step(sheet.model, sheet.state, sheet.held.pinned, target, options, reaction,
                        shares.shares.empty() ? nullptr : &shares.shares, &holds);
  stats.pcg_iterations += rep.pcg.iterations;
  stats.coarse_levels_built += rep.preconditioner_reused ? 0 : 1;
  stats.energy_flows += rep.energy;
  stats.assembly_ms += 1e3 * rep.assembly_seconds;
  stats.setup_ms += 1e3 * rep.setup_seconds;
  stats.pcg_ms += 1e3 * (rep.solve_seconds - rep.setup_seconds);
  check_velocity_solve(rep.pcg, frame_ + 1, substep_count_, stats);
  check_finite("dynamics");
  // Dynamic bodies: gravity, and what the sheet did to their shares in the solve.
  apply_solve_impulses(scene_.obstacles, shares, scene_.gravity, dt, obstacles_);
  if (!options.implicit_bending) {
    const double solve_change = bending_energy(sheet.model, sheet.state.x) - hinges_before;
    const double stage_change = energy_change_of(
        [&] { integrator_->explicit_bending(sheet.model, sheet.state, sheet.held.pinned, dt); });
    stats.energy_flows.integrator -= solve_change + stage_change;
    check_finite("bending");
  }
}

std::vector<Vec3> Simulation::limit_strain(double dt, const Points3& x_unlimited,
                                           const Points3& reaction, const BodyShares& shares,
                                           FrameStats& stats) {
  SheetData& sheet = sheet_;
  // Handles take up what the projections push into pinned nodes.
  Points3 limiter_impulse;
  const auto t_step = Clock::now();
  const StrainLimitReport lim =
      limiter_->apply(sheet.model, sheet.state.x, sheet.state.v, sheet.held.pinned,
                      limit_options(scene_), dt, nullptr, &limiter_impulse);
  stats.limit_ms += ms_since(t_step);
  stats.max_stretch = lim.max_stretch;
  std::vector<Vec3> limiter_taken;
  add_handle_forces(sheet.held.handles, reaction, limiter_impulse, dt, scene_.time.substeps,
                    limiter_taken, stats.handle_forces);
  // A bounded sheet held by its handles holds a body too: where the limiter pulled contact
  // nodes into a dynamic body, the body is pushed back out with them, as far as it approached
  // the sheet in this substep; the handles take the momentum it loses.
  return stop_bodies_by_limiter(scene_.obstacles, shares, sheet.state.x, x_unlimited, dt,
                                limiter_taken, scene_.time.substeps, obstacles_,
                                stats.handle_forces);
}

void Simulation::fracture_step(double t, FrameStats& stats) {
  const auto t_loop = Clock::now();
  const double gravity_before = gravity_energy(sheet_.model, sheet_.state.x, scene_.gravity);
  CutLoopReport report = run_cut_loop(sheet_, scene_, cut_budget(scene_, stats.new_cuts, t));
  stats.cut_loop_ms += ms_since(t_loop);
  // The loop measured the sheet's kinetic + elastic energy before its first cut; with the
  // gravitational part, what it holds after the loop says what the cuts took.
  if (!report.energy.empty())
    stats.energy_flows.fracture += report.energy.front() + gravity_before - energy_now().total();
  stats.new_cuts += static_cast<int>(report.cuts.size());
  for (const CutRecord& cut : report.cuts) {
    stats.fracture_released += cut.released_energy;
    stats.fracture_dissipated += cut.dissipated_energy;
  }
  stats.cut_log.insert(stats.cut_log.end(), report.cuts.begin(), report.cuts.end());
  stats.relax_iterations += report.relax_iterations;
  stats.tests_ms += report.tests_ms;
  stats.topology_ms += report.topology_ms;
  stats.relax_ms += report.relax_ms;
  if (report.changed) settle_after_cuts(t, stats);
}

void Simulation::settle_after_cuts(double t, FrameStats& stats) {
  // The solvers are rebuilt once for the run's cuts. (Refining back to quality here, with
  // cracks meeting at small angles, made Delaunay refinement pack triangles of 1e-9 m² into
  // those corners and the velocity solve 2–3× slower; that is left to RE_MESH and its sizing
  // field.)
  rebuild_solvers();
  const double dt = scene_.time.dt();
  // After a frame's cuts (fracture.cut_every "frame") the sheet is strain-limited once more
  // before the frame is written. After a substep's it is not: the next substep limits it
  // within the dynamics, and a limiter pass here would turn its corrections into velocity
  // (Δx/Δt) and add kinetic energy nothing had stored, on every substep that cuts.
  if (scene_.fracture.cut_every == FractureOptions::CutEvery::Frame)
    stats.energy_flows.strain_limit -= energy_change_of([&] {
      limiter_->apply(sheet_.model, sheet_.state.x, sheet_.state.v, sheet_.held.pinned,
                      limit_options(scene_), dt);
    });
  // Relaxation and the limiter move nodes without seeing the bodies, and a vertex inserted on
  // a cut is interpolated on a face that may have wrapped one: every body pushes the sheet out
  // once more where it stands (a dynamic one takes the reaction), so no frame is written with
  // nodes inside.
  ContactSheet contact = contact_sheet();
  if (!scene_.obstacles.empty())
    stats.energy_flows.contact +=
        energy_change_of([&] { push_sheet_out(scene_.obstacles, t, dt, obstacles_, contact); });
  check_finite("fracture");
}

FrameStats Simulation::measure() const {
  FrameStats s;
  s.handle_forces.assign(handles().size(), Vec3::Zero());
  measure_into(s);
  s.energy_start = s.energy_end;  // a state, not a frame: nothing flowed
  return s;
}

void Simulation::measure_into(FrameStats& s) const {
  const MaterialMesh& mesh = sheet_.mesh;
  const SheetModel& model = sheet_.model;
  const SheetState& state = sheet_.state;
  s.frame = frame_;
  s.time = time_;
  s.triangles = mesh.num_faces();
  s.vertices = mesh.num_vertices();
  for (int l = 0; l < static_cast<int>(sheet_.layers.size()); ++l) {
    s.nodes.push_back(sheet_.layers[static_cast<std::size_t>(l)].num_nodes());
    int cuts = 0;
    for (const ConstrainedEdge& e : mesh.edges) cuts += is_cut_in_layer(e, l) ? 1 : 0;
    s.cuts.push_back(cuts);
    s.fragments.push_back(count_fragments(mesh, sheet_.layers[static_cast<std::size_t>(l)]));
  }
  s.springs_alive_by_pair.assign(static_cast<std::size_t>(std::max(0, model.num_layers() - 1)), 0);
  for (const Spring& sp : model.springs) {
    if (!sp.alive) continue;
    ++s.springs_alive;
    const int upper = std::min(model.node_layer[static_cast<std::size_t>(sp.a)],
                               model.node_layer[static_cast<std::size_t>(sp.b)]);
    ++s.springs_alive_by_pair[static_cast<std::size_t>(upper)];
  }
  s.kinetic_energy =
      0.5 * parallel_sum(model.num_nodes(), [&](std::ptrdiff_t n) {
        return model.mass[static_cast<std::size_t>(n)] * state.v.row(n).squaredNorm();
      });
  s.elastic_energy = integrator_->elastic_energy(model, state.x);
  s.energy_end = energy_now();
  // The check that self-contact held: triangles through each other now.
  if (contact_surface_stale_)
    s.self_intersections = count_self_intersections(build_contact_surface(), state.x);
  else
    s.self_intersections = count_self_intersections(contact_surface_, state.x);
  s.min_angle_deg = mesh.min_angle_deg();
  const Vec2 stretch = StrainLimiter::stretch_range(model, state.x);
  s.min_stretch = stretch.x();
  s.max_stretch = stretch.y();
  for (const ObstacleState& o : obstacles_) {
    ObstacleStats stat;
    stat.position = o.pose.apply(o.reference);
    stat.velocity = o.velocity;
    stat.rotation = o.pose.rotation;
    s.obstacles.push_back(stat);
  }
}

LayerFrame Simulation::layer_frame(int layer) const {
  const SheetModel& model = sheet_.model;
  const int off = model.node_offset[static_cast<std::size_t>(layer)];
  const int n = model.node_offset[static_cast<std::size_t>(layer) + 1] - off;
  LayerFrame fr;
  fr.x = sheet_.state.x.middleRows(off, n);
  fr.v = sheet_.state.v.middleRows(off, n);
  fr.uv.resize(n, 2);
  for (int i = 0; i < n; ++i)
    fr.uv.row(i) = sheet_.mesh.X.row(model.node_vertex[static_cast<std::size_t>(off + i)]);
  fr.faces = sheet_.layers[static_cast<std::size_t>(layer)].corner_node;
  fr.stress = layer_stress(model, sheet_.state.x, layer);
  return fr;
}

void Simulation::set_handle_keyframes(int handle, std::vector<Keyframe> keyframes) {
  const std::string where = "handle " + std::to_string(handle);
  if (handle < 0 || handle >= static_cast<int>(scene_.handles.size()))
    throw Error(ErrorKind::Usage, where,
                "no such handle; the scene has " + std::to_string(scene_.handles.size()));
  check_keyframes(keyframes, where);
  scene_.handles[static_cast<std::size_t>(handle)].keyframes = std::move(keyframes);
  ++scene_revision_;
}

void Simulation::set_obstacle_keyframes(int obstacle, std::vector<Keyframe> keyframes) {
  const std::string where = "obstacle " + std::to_string(obstacle);
  if (obstacle < 0 || obstacle >= static_cast<int>(scene_.obstacles.size()))
    throw Error(ErrorKind::Usage, where,
                "no such obstacle; the scene has " + std::to_string(scene_.obstacles.size()));
  Obstacle& spec = scene_.obstacles[static_cast<std::size_t>(obstacle)];
  if (spec.dynamic)
    throw Error(ErrorKind::Usage, where,
                "is dynamic (gravity and the sheet move it), expected a kinematic obstacle");
  check_keyframes(keyframes, where);
  spec.keyframes = std::move(keyframes);
  ++scene_revision_;
}

}  // namespace lamina
