#pragma once
/// The implicit velocity step (paper Eq. 2 with Rayleigh damping, DESIGN §5.1):
///   (M + Δt(αM + βK̂) + Δt²(K̂ + k_b·Q + K_springs)) v⁺ = M v + Δt (f(p) + M g),
///   p⁺ = p + Δt v⁺,  v⁺ ← γ v⁺,
/// solved by PCG with pinned nodes eliminated. The block pattern and the multigrid hierarchy
/// are built once per model; values are refilled every step.
#include <chrono>
#include <vector>

#include "lamina/physics/amg.hpp"
#include "lamina/physics/block_matrix.hpp"
#include "lamina/physics/energy_ledger.hpp"
#include "lamina/physics/pcg.hpp"
#include "lamina/physics/sheet_model.hpp"

namespace lamina {

/// Per-node kinematic state of all layers.
struct SheetState {
  Points3 x;  ///< |N|×3 world positions
  Points3 v;  ///< |N|×3 velocities
};

/// The mass of a dynamic body lent, for one substep, to the sheet nodes that touch it (paper
/// §5.3's two-way coupling made implicit). Each contact node carries an equal share μ of the
/// body's mass M along its contact normal nᵢ (the body's outward normal at the node), moving
/// with the body's velocity along nᵢ; the solve and the strain limiter then see a node that is
/// as hard to push along nᵢ as the body behind it. What the sheet does to the shares is
/// handed back to the body as an impulse, compressive parts only (contact cannot pull):
///   J = Σᵢ μ · min(0, (vᵢ⁺ − V⁺)·nᵢ) nᵢ   (solve),   δX = Σᵢ (μ/M) · min(0, δxᵢ·nᵢ) nᵢ (limiter).
struct BodyShare {
  std::vector<int> nodes;        ///< unpinned contact nodes
  std::vector<Vec3> normals;     ///< unit outward normals of the body at them (world)
  double mass_each = 0.0;        ///< μ = M / |nodes| (kg)
  Vec3 velocity = Vec3::Zero();  ///< the body's velocity at the start of the substep
  /// Out: the impulse the sheet gave the body in the velocity solve (N·s), gravity excluded.
  Vec3 solve_impulse = Vec3::Zero();
};

/// Nodes resting on kinematic bodies, held against them inside the velocity solve: each node's
/// velocity along its body's outward normal n is prescribed, its motion across n is solved
/// for (the filtered PCG of Baraff & Witkin 1998). Contact that only moved nodes back out
/// after the solve let the sheet's tension pull them in again every substep, and the solve
/// released what the push-out had stored: a sheet draped over a rod gained energy until it
/// blew up. A hold that ends up pulling its node onto the body has its pull given back after
/// the step (finish_holds in physics/body_coupling), so contact does not stick.
struct SurfaceHolds {
  std::vector<int> nodes;            ///< unpinned nodes, each at most once
  std::vector<Vec3> normals;         ///< unit outward normals of the body at them (world)
  std::vector<double> normal_speed;  ///< the velocity along n each is given (m/s)
  /// Out: the force along n each took from its body (N); negative where the hold pulled the
  /// node onto the body instead of bearing it.
  std::vector<double> force;
};

/// Per-node 3×3 mass added by body shares: Σ μ n nᵀ over the shares holding node i. Nodes
/// in no share have no entry (slot −1).
struct AddedMass {
  std::vector<int> slot;  ///< |N|: index into `mass`, or −1
  std::vector<Mat3> mass;
  /// Builds the table for `shares` over n nodes.
  static AddedMass from(const std::vector<BodyShare>& shares, int n);
  const Mat3* at(int node) const {
    const int k = slot[static_cast<std::size_t>(node)];
    return k < 0 ? nullptr : &mass[static_cast<std::size_t>(k)];
  }
};

/// Preconditioner of the velocity solve.
enum class PreconditionerKind {
  BlockJacobi,  ///< 3×3 block-Jacobi: cheap per iteration, hundreds of iterations
  Amg,          ///< aggregation multigrid V-cycle (physics/amg.hpp)
};

struct StepOptions {
  double dt = 1.0 / 300.0;
  Vec3 gravity{0.0, 0.0, -9.81};
  bool implicit_bending = true;
  /// Add membrane_stress_stiffness to the Jacobian of the elastic forces.
  bool stress_stiffness = false;
  double pcg_tolerance = 1e-6;
  int pcg_max_iterations = 2000;
  PreconditionerKind preconditioner = PreconditionerKind::Amg;
  /// The caller allows this step to keep the coarse levels of an earlier step's multigrid
  /// hierarchy (refreshing only the fine level). Callers that must reproduce a run from a
  /// checkpoint allow it only where the schedule does not depend on where the run started
  /// (the simulation: not on a frame's first substep).
  bool reuse_preconditioner = false;
  /// A hierarchy serves at most this many steps (the one it was built for included).
  int preconditioner_max_age = 5;
};

/// What one step measured.
struct StepReport {
  PcgResult pcg;
  double solve_seconds = 0.0;          ///< wall time of preconditioner setup plus PCG
  double assembly_seconds = 0.0;       ///< wall time of forces and matrix
  double setup_seconds = 0.0;          ///< wall time of preconditioner setup
  bool preconditioner_reused = false;  ///< the coarse levels came from an earlier step
  /// What the step did to the sheet's energy: the handles' and the bodies' work in the solve,
  /// Rayleigh damping, air drag and backward Euler's own dissipation (the other terms zero).
  EnergyFlows energy;
};

/// Owns the system matrix and the colourings for one SheetModel; rebuild after every
/// topology change.
class Integrator {
 public:
  /// Builds the pattern, the colourings and the multigrid structure (aggregating the graph of
  /// membrane edges and springs) for `model`.
  explicit Integrator(const SheetModel& model, const AmgOptions& amg = {});

  /// Advances x, v by one step. `pinned[i]` nodes move to `target.row(i)` exactly (their
  /// velocity becomes (target − x)/Δt). Fills `reaction` (|N|×3) with the force each pinned
  /// node receives from its handle (zero elsewhere).
  /// With `shares`, each share's nodes carry their part of a body's mass (BodyShare) and its
  /// solve_impulse is filled in. With `holds`, those nodes move along their normals as told
  /// while the sheet presses them onto their bodies (SurfaceHolds), and their forces are
  /// filled in; the holds' work is the step's EnergyFlows::contact.
  StepReport step(const SheetModel& model, SheetState& s, const std::vector<char>& pinned,
                  const Points3& target, const StepOptions& opt, Points3& reaction,
                  std::vector<BodyShare>* shares = nullptr, SurfaceHolds* holds = nullptr);

  /// The paper's explicit bending stage: v += Δt M⁻¹ f_b(x), x += Δt² M⁻¹ f_b(x) (free nodes).
  void explicit_bending(const SheetModel& model, SheetState& s, const std::vector<char>& pinned,
                        double dt) const;

  /// Per-element material stress (σ_uu, σ_vv, σ_uv) and largest singular value of F from the
  /// last step's positions, |E|×3 and |E|.
  const Points3& element_stress() const { return stress_; }
  const std::vector<double>& element_stretch() const { return stretch_; }

  /// Elastic energy of membranes, hinges and live springs at positions x, J.
  double elastic_energy(const SheetModel& model, const Points3& x) const;
  /// Bending forces −k_b(Q⊗I)x (|N|×3).
  void bending_force(const Points3& x, Points3& f) const;

  /// Colourings (no two members of a colour share a node), for other per-element passes.
  const std::vector<std::vector<int>>& element_colors() const { return elem_colors_; }
  const std::vector<std::vector<int>>& spring_colors() const { return spring_colors_; }

 private:
  // Steps of step(): A_ and the forces f (|N|×3) term by term, then the solve.
  /// A_ = M(1 + Δtα) (+ Δt²·k_b·Q with implicit bending); f = M g (+ the bending forces).
  void assemble_constant(const SheetModel& model, const SheetState& s, const StepOptions& opt,
                         Points3& f);
  /// Adds the membranes' forces and stiffness; records stress_ and stretch_.
  void assemble_membranes(const SheetModel& model, const SheetState& s, const StepOptions& opt,
                          Points3& f);
  /// Adds the live springs' forces and stiffness.
  void assemble_springs(const SheetModel& model, const SheetState& s, double dt, Points3& f);
  /// Adds the body shares' mass to A_'s diagonal; returns their momentum (3|N|, or empty
  /// without shares).
  Eigen::VectorXd add_body_shares(const std::vector<BodyShare>* shares, int N,
                                  const StepOptions& opt);
  /// Sets up the preconditioner (reusing the multigrid hierarchy where allowed) and solves
  /// A_ vel = rhs from vel by PCG, nodes with a `slide` normal (|N|, or null) across it only;
  /// fills report's pcg, setup time and reuse flag.
  void solve_velocity(const std::vector<char>& pinned, const Points3& x, const StepOptions& opt,
                      const Eigen::VectorXd& rhs, std::chrono::steady_clock::time_point solve_start,
                      const std::vector<Vec3>* slide, Eigen::VectorXd& vel, StepReport& report);
  /// Solves with `holds` held along their normals as told; fills the holds' forces and returns
  /// their work v⁺·(A v⁺ − b) over the step.
  double solve_with_holds(const std::vector<char>& pinned, const Points3& x, const StepOptions& opt,
                          const Eigen::VectorXd& rhs, SurfaceHolds& holds, Eigen::VectorXd& vel,
                          StepReport& report);
  /// The step's energy flows (StepReport::energy) from the state before it (s) and the
  /// solved velocities (vel), with `rhs` the solve's right-hand side. Backward Euler's identity
  /// v⁺ᵀ(A v⁺ − b) = W_handles splits, with M, K̂ and the shares' mass, into
  ///   ΔE = W_handles + W_bodies − Δt·v⁺ᵀDv⁺ − ½|v⁺ − v|²_M − ½ΔxᵀK̂Δx + O(|Δx|³),
  /// Δx = Δt·v⁺; the last term is what K̂ leaves out of the energy's change, booked as
  /// EnergyFlows::linearisation from each membrane's and spring's energy at x + Δx.
  EnergyFlows solve_energy(const SheetModel& model, const SheetState& s,
                           const std::vector<char>& pinned, const StepOptions& opt,
                           const Eigen::VectorXd& vel, const Eigen::VectorXd& rhs,
                           const std::vector<BodyShare>* shares) const;
  /// solve_energy's quadratic forms v⁺ᵀKv⁺ and the model's misses, J/s² and J.
  struct QuadraticTerms {
    double membranes = 0.0, stiff_damping = 0.0, geometric = 0.0, springs = 0.0;
    double membrane_miss = 0.0, spring_miss = 0.0;
  };
  /// The membranes' part: v⁺ᵀK̂v⁺, its β-weighted sum, the stress stiffness's v⁺ᵀK_gv⁺ and
  /// the miss U(x + Δx) − U(x) + f·Δx − ½ΔxᵀK̂Δx.
  QuadraticTerms membrane_terms(const SheetModel& model, const SheetState& s,
                                const StepOptions& opt, const Eigen::VectorXd& vel) const;
  /// Adds the live springs' part to t.
  void spring_terms(const SheetModel& model, const SheetState& s, double dt,
                    const Eigen::VectorXd& vel, QuadraticTerms& t) const;
  /// reaction (|N|×3): (A_ vel − rhs)/Δt on pinned nodes, zero elsewhere.
  void pinned_reaction(const std::vector<char>& pinned, const Eigen::VectorXd& vel,
                       const Eigen::VectorXd& rhs, double dt, Points3& reaction) const;

  BlockMatrix A_;
  SweepMatrix A_rows_;  ///< A_'s rows in order, for PCG's products (same bits, faster)
  std::vector<int> all_rows_;
  BlockMatrix bend_;  ///< k_b·(Q⊗I), constant
  std::vector<std::array<int, 9>> elem_blocks_;
  // Each element's rest stiffness, from the model at construction, stored colour after colour
  // in elem_colors_' order (colour c from color_start_[c]): the assembly reads it front to
  // back.
  std::vector<RestStiffness> rest_stiffness_;
  std::vector<int> color_start_;
  std::vector<int> visit_;  ///< the elements in that order
  /// Each element's rotation and stretch at the step's start, in visit_ order, and each
  /// spring's stiffness block and normal, as the assembly used them (for solve_energy).
  struct ElementFrame {
    Mat32 R;
    Mat2 S;
    Mat3 stress_coefficients;  ///< membrane_stress_coefficients, when the solve used them
  };
  std::vector<ElementFrame> frames_;
  std::vector<Mat3> spring_stiffness_;
  Points3 spring_normals_;
  std::vector<std::array<int, 4>> spring_blocks_;  ///< aa, ab, ba, bb
  std::vector<std::vector<int>> elem_colors_;
  std::vector<std::vector<int>> spring_colors_;
  Amg amg_;
  BlockJacobi jacobi_;
  // Reuse of the multigrid hierarchy: steps it has served, its fixed mask, and the
  // iterations of the step it was built for.
  int amg_age_ = -1;  ///< −1: no hierarchy yet
  std::vector<char> amg_fixed_;
  int amg_fresh_iterations_ = 0;
  int amg_last_iterations_ = 0;
  Points3 stress_;
  std::vector<double> stretch_;
};

}  // namespace lamina
