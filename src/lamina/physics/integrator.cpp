#include "lamina/physics/integrator.hpp"

#include <algorithm>
#include <chrono>

#include "lamina/core/parallel.hpp"
#include "lamina/physics/coloring.hpp"
#include "lamina/physics/layer_order.hpp"

namespace lamina {

namespace {

// The blocks of A in the rows and columns of some nodes, with their values when taken: what
// holding those nodes changes, and puts back.
struct HeldBlocks {
  std::vector<int> block, row, col;
  std::vector<Mat3> saved;
};

HeldBlocks held_blocks(const BlockMatrix& A, const std::vector<int>& nodes) {
  const std::vector<int>& start = A.row_start();
  const std::vector<int>& cols = A.cols();
  std::vector<std::array<int, 3>> found;  // block, row, column
  for (int i : nodes)
    for (int k = start[static_cast<std::size_t>(i)]; k < start[static_cast<std::size_t>(i) + 1];
         ++k) {
      const int j = cols[static_cast<std::size_t>(k)];
      found.push_back({k, i, j});
      if (j != i) found.push_back({A.find(j, i), j, i});
    }
  std::sort(found.begin(), found.end());
  found.erase(std::unique(found.begin(), found.end()), found.end());
  HeldBlocks h;
  for (const auto& f : found) {
    h.block.push_back(f[0]);
    h.row.push_back(f[1]);
    h.col.push_back(f[2]);
    h.saved.push_back(A.block(f[0]));
  }
  return h;
}

// The taken blocks become S A S + D: S = I − nnᵀ on the rows and columns of nodes with a
// slide normal n (I elsewhere), D = d·nnᵀ on their diagonal blocks, d a third of the block's
// trace, so that the normal rows stay regular and of the matrix's scale.
void project_on_slides(const HeldBlocks& h, const std::vector<Vec3>& slide, BlockMatrix& A) {
  auto S = [&](int i) -> Mat3 {
    const Vec3& n = slide[static_cast<std::size_t>(i)];
    return Mat3::Identity() - n * n.transpose();
  };
  for (std::size_t k = 0; k < h.block.size(); ++k) {
    const int i = h.row[k], j = h.col[k];
    Mat3 B = S(i) * h.saved[k] * S(j);
    if (i == j) {
      const Vec3& n = slide[static_cast<std::size_t>(i)];
      B += (h.saved[k].trace() / 3.0) * n * n.transpose();
    }
    A.block(h.block[k]) = B;
  }
}

void restore(const HeldBlocks& h, BlockMatrix& A) {
  for (std::size_t k = 0; k < h.block.size(); ++k) A.block(h.block[k]) = h.saved[k];
}

// The nodes the springs join into chains (one vertex's nodes through the layers), each
// chain of 2 to Amg::kMaxGroup nodes once, by union–find, ordered by their smallest node.
std::vector<std::vector<int>> spring_groups(const SheetModel& model) {
  const int N = model.num_nodes();
  std::vector<int> parent(static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i) parent[static_cast<std::size_t>(i)] = i;
  auto root = [&](int i) {
    while (parent[static_cast<std::size_t>(i)] != i)
      i = parent[static_cast<std::size_t>(i)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    return i;
  };
  for (const Spring& s : model.springs) {
    const int a = root(s.a), b = root(s.b);
    if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
  std::vector<std::vector<int>> by_root(static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i) by_root[static_cast<std::size_t>(root(i))].push_back(i);
  std::vector<std::vector<int>> groups;
  for (auto& g : by_root)
    if (g.size() >= 2 && static_cast<int>(g.size()) <= Amg::kMaxGroup)
      groups.push_back(std::move(g));
  return groups;
}

// The right-hand side M v + Δt f (+ the body shares' momentum share_rhs, if given) and the
// starting velocities (|N|·3 each), pinned nodes at their prescribed velocity.
void right_hand_side(const SheetModel& model, const SheetState& s, const std::vector<char>& pinned,
                     const Points3& target, double dt, const Points3& f,
                     const Eigen::VectorXd* share_rhs, Eigen::VectorXd& rhs, Eigen::VectorXd& vel) {
  parallel_for(model.num_nodes(), [&](std::ptrdiff_t i) {
    rhs.segment<3>(3 * i) = model.mass[static_cast<std::size_t>(i)] * s.v.row(i).transpose() +
                            dt * f.row(i).transpose();
    if (share_rhs) rhs.segment<3>(3 * i) += share_rhs->segment<3>(3 * i);
    if (pinned[static_cast<std::size_t>(i)]) {
      vel.segment<3>(3 * i) = (target.row(i) - s.x.row(i)).transpose() / dt;
    } else {
      vel.segment<3>(3 * i) = s.v.row(i).transpose();
    }
  });
}

// Fills each share's solve_impulse from the solved velocities vel (3|N|).
void share_impulses(const Eigen::VectorXd& vel, const StepOptions& opt,
                    std::vector<BodyShare>& shares) {
  const double dt = opt.dt;
  // What the sheet did to each share goes back to its body, pushes only.
  for (BodyShare& b : shares) {
    b.solve_impulse.setZero();
    const Vec3 v_body = b.velocity + dt * opt.gravity;
    for (std::size_t k = 0; k < b.nodes.size(); ++k) {
      const Vec3& n = b.normals[k];
      const double dvn = (Vec3(vel.segment<3>(3 * b.nodes[k])) - v_body).dot(n);
      if (dvn < 0.0) b.solve_impulse += b.mass_each * dvn * n;
    }
  }
}

// Moves the nodes by the solved velocities vel (3|N|), pinned ones to their targets, and
// damps the free ones' velocities by their layer's γ.
void advance_nodes(const SheetModel& model, const std::vector<char>& pinned, const Points3& target,
                   double dt, const Eigen::VectorXd& vel, SheetState& s) {
  parallel_for(model.num_nodes(), [&](std::ptrdiff_t i) {
    if (pinned[static_cast<std::size_t>(i)]) {
      s.v.row(i) = vel.segment<3>(3 * i).transpose();
      s.x.row(i) = target.row(i);
      return;
    }
    const double gamma =
        model.materials[static_cast<std::size_t>(model.node_layer[static_cast<std::size_t>(i)])]
            .gamma;
    s.x.row(i) += dt * vel.segment<3>(3 * i).transpose();
    s.v.row(i) = gamma * vel.segment<3>(3 * i).transpose();
  });
}

}  // namespace

Integrator::Integrator(const SheetModel& model, const AmgOptions& amg) : amg_(amg) {
  const int N = model.num_nodes();
  // Pattern: node pairs of every triangle, hinge and spring.
  std::vector<std::pair<int, int>> pairs;
  pairs.reserve(model.elements.size() * 3 + model.hinges.size() * 6 + model.springs.size());
  for (const auto& e : model.elements)
    for (int i = 0; i < 3; ++i)
      for (int j = i + 1; j < 3; ++j)
        pairs.emplace_back(e.nodes[static_cast<std::size_t>(i)],
                           e.nodes[static_cast<std::size_t>(j)]);
  for (const auto& h : model.hinges)
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j)
        pairs.emplace_back(h.nodes[static_cast<std::size_t>(i)],
                           h.nodes[static_cast<std::size_t>(j)]);
  for (const auto& s : model.springs) pairs.emplace_back(s.a, s.b);
  A_.build_pattern(N, std::move(pairs));
  bend_ = A_;  // the same pattern, all zero

  std::vector<std::array<int, 3>> elem_nodes(model.elements.size());
  for (std::size_t e = 0; e < model.elements.size(); ++e) elem_nodes[e] = model.elements[e].nodes;
  elem_blocks_ = A_.find_blocks(elem_nodes);
  elem_colors_ = color_elements(elem_nodes, N);
  // The rest stiffness in the order the assembly visits the elements, colour by colour.
  std::vector<int>& visit = visit_;
  visit.reserve(model.elements.size());
  for (const auto& color : elem_colors_) {
    color_start_.push_back(static_cast<int>(visit.size()));
    visit.insert(visit.end(), color.begin(), color.end());
  }
  frames_.resize(visit.size());
  rest_stiffness_.resize(visit.size());
  parallel_for(static_cast<std::ptrdiff_t>(visit.size()), [&](std::ptrdiff_t k) {
    const MembraneElement& el = model.elements[static_cast<std::size_t>(visit[k])];
    rest_stiffness_[static_cast<std::size_t>(k)] = membrane_rest_stiffness(
        el.rest, model.materials[static_cast<std::size_t>(el.layer)].elastic);
  });

  spring_blocks_.resize(model.springs.size());
  std::vector<std::array<int, 2>> spring_nodes(model.springs.size());
  for (std::size_t k = 0; k < model.springs.size(); ++k) {
    const auto& s = model.springs[k];
    spring_nodes[k] = {s.a, s.b};
    spring_blocks_[k] = {A_.find(s.a, s.a), A_.find(s.a, s.b), A_.find(s.b, s.a),
                         A_.find(s.b, s.b)};
  }
  spring_colors_ = color_elements(spring_nodes, N);
  spring_stiffness_.assign(model.springs.size(), Mat3::Zero());

  // Multigrid aggregates follow membrane edges and springs, not the wider hinge stencil.
  std::vector<std::pair<int, int>> edges;
  edges.reserve(3 * model.elements.size() + model.springs.size());
  for (const auto& e : model.elements)
    for (int i = 0; i < 3; ++i)
      edges.emplace_back(e.nodes[static_cast<std::size_t>(i)],
                         e.nodes[static_cast<std::size_t>((i + 1) % 3)]);
  for (const auto& s : model.springs) edges.emplace_back(s.a, s.b);
  amg_.setup_structure(A_, edges, spring_groups(model));

  // The bending matrix is constant: assemble it once, hinge by hinge, in order. It has A's
  // pattern, so A's block indices serve.
  std::vector<std::array<int, 4>> hinge_nodes(model.hinges.size());
  for (std::size_t h = 0; h < model.hinges.size(); ++h) hinge_nodes[h] = model.hinges[h].nodes;
  const std::vector<std::array<int, 16>> hinge_blocks = A_.find_blocks(hinge_nodes);
  for (std::size_t h = 0; h < model.hinges.size(); ++h) {
    const Hinge& hg = model.hinges[h];
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        bend_.block(hinge_blocks[h][static_cast<std::size_t>(4 * i + j)]).diagonal().array() +=
            hg.stiffness * hg.Q(i, j);
  }

  stress_ = Points3::Zero(static_cast<Eigen::Index>(model.elements.size()), 3);
  stretch_.assign(model.elements.size(), 1.0);
}

void Integrator::bending_force(const Points3& x, Points3& f) const {
  Eigen::VectorXd y;
  bend_.multiply(flat(x), y);
  f.resize(x.rows(), 3);
  flat(f) = -y;
}

AddedMass AddedMass::from(const std::vector<BodyShare>& shares, int n) {
  AddedMass a;
  a.slot.assign(static_cast<std::size_t>(n), -1);
  for (const BodyShare& b : shares)
    for (std::size_t k = 0; k < b.nodes.size(); ++k) {
      int& slot = a.slot[static_cast<std::size_t>(b.nodes[k])];
      if (slot < 0) {
        slot = static_cast<int>(a.mass.size());
        a.mass.push_back(Mat3::Zero());
      }
      a.mass[static_cast<std::size_t>(slot)] +=
          b.mass_each * b.normals[k] * b.normals[k].transpose();
    }
  return a;
}

StepReport Integrator::step(const SheetModel& model, SheetState& s, const std::vector<char>& pinned,
                            const Points3& target, const StepOptions& opt, Points3& reaction,
                            std::vector<BodyShare>* shares, SurfaceHolds* holds) {
  const auto step_start = std::chrono::steady_clock::now();
  const int N = model.num_nodes();
  const double dt = opt.dt;
  StepReport report;

  Points3 f(N, 3);
  assemble_constant(model, s, opt, f);
  assemble_membranes(model, s, opt, f);
  assemble_springs(model, s, dt, f);
  const Eigen::VectorXd share_rhs = add_body_shares(shares, N, opt);

  // Right-hand side M v + Δt f; pinned nodes get their prescribed velocity.
  Eigen::VectorXd rhs(3 * N), vel(3 * N);
  right_hand_side(model, s, pinned, target, dt, f, shares ? &share_rhs : nullptr, rhs, vel);
  const auto solve_start = std::chrono::steady_clock::now();
  report.assembly_seconds = std::chrono::duration<double>(solve_start - step_start).count();
  double hold_work = 0.0;
  if (holds && !holds->nodes.empty()) {
    hold_work = solve_with_holds(pinned, s.x, opt, rhs, *holds, vel, report);
  } else {
    if (holds) holds->force.clear();
    solve_velocity(pinned, s.x, opt, rhs, solve_start, nullptr, vel, report);
  }
  report.solve_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - solve_start).count();

  pinned_reaction(pinned, vel, rhs, dt, reaction);
  report.energy = solve_energy(model, s, pinned, opt, vel, rhs, shares);
  report.energy.contact = hold_work;
  if (shares) share_impulses(vel, opt, *shares);
  advance_nodes(model, pinned, target, dt, vel, s);
  return report;
}

void Integrator::assemble_constant(const SheetModel& model, const SheetState& s,
                                   const StepOptions& opt, Points3& f) {
  const int N = model.num_nodes();
  const double dt = opt.dt;
  // Constant part: M(1 + Δtα) on the diagonal, plus Δt²·k_b·Q when bending is implicit.
  const double bend_scale = opt.implicit_bending ? dt * dt : 0.0;
  parallel_for(A_.num_blocks(), [&](std::ptrdiff_t k) {
    A_.block(static_cast<int>(k)) = bend_scale * bend_.block(static_cast<int>(k));
  });
  if (opt.implicit_bending) {
    bending_force(s.x, f);
  } else {
    f.setZero();
  }
  parallel_for(N, [&](std::ptrdiff_t i) {
    const double m = model.mass[static_cast<std::size_t>(i)];
    const double alpha =
        model.materials[static_cast<std::size_t>(model.node_layer[static_cast<std::size_t>(i)])]
            .alpha;
    A_.block(A_.diagonal(static_cast<int>(i))).diagonal().array() += m * (1.0 + dt * alpha);
    f.row(i) += m * opt.gravity.transpose();
  });
}

void Integrator::assemble_membranes(const SheetModel& model, const SheetState& s,
                                    const StepOptions& opt, Points3& f) {
  const double dt = opt.dt;
  // Membranes, one colour at a time so no two elements touch the same node concurrently.
  for (std::size_t ci = 0; ci < elem_colors_.size(); ++ci) {
    const std::vector<int>& color = elem_colors_[ci];
    const RestStiffness* K = rest_stiffness_.data() + color_start_[ci];
    ElementFrame* frames = frames_.data() + color_start_[ci];
    parallel_for(static_cast<std::ptrdiff_t>(color.size()), [&](std::ptrdiff_t c) {
      const int e = color[static_cast<std::size_t>(c)];
      const MembraneElement& el = model.elements[static_cast<std::size_t>(e)];
      const LayerMaterial& lm = model.materials[static_cast<std::size_t>(el.layer)];
      MembraneKinematics kin;
      const Eigen::Matrix<double, 9, 1> fe =
          membrane_force(s.x.row(el.nodes[0]), s.x.row(el.nodes[1]), s.x.row(el.nodes[2]), el.rest,
                         lm.elastic, &kin);
      const Eigen::Matrix<double, 9, 9> Ke = membrane_stiffness(kin.R, K[c]);
      const double scale = dt * lm.beta + dt * dt;
      const auto& blocks = elem_blocks_[static_cast<std::size_t>(e)];
      for (int i = 0; i < 3; ++i) {
        f.row(el.nodes[static_cast<std::size_t>(i)]) += fe.segment<3>(3 * i).transpose();
        for (int j = 0; j < 3; ++j)
          A_.block(blocks[static_cast<std::size_t>(3 * i + j)]) +=
              scale * Ke.block<3, 3>(3 * i, 3 * j);
      }
      Mat3 cg = Mat3::Zero();
      if (opt.stress_stiffness) {
        // The stress stiffness joins the elastic Jacobian (Δt²), not the Rayleigh damping.
        // Its blocks are c(a, b)·I₃: only their diagonals change.
        cg = membrane_stress_coefficients(kin, el.rest, lm.elastic);
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            A_.block(blocks[static_cast<std::size_t>(3 * i + j)]).diagonal().array() +=
                (dt * dt) * cg(i, j);
      }
      stress_.row(e) = membrane_stress(kin, lm.elastic).transpose();
      stretch_[static_cast<std::size_t>(e)] = kin.singular_values.x();
      frames[c] = {kin.R, kin.S, cg};
    });
  }
}

void Integrator::assemble_springs(const SheetModel& model, const SheetState& s, double dt,
                                  Points3& f) {
  // Springs (Choi & Ko), as adhesives holding each upper node along the normal above its
  // lower one (spring.hpp); only live ones contribute.
  const Points3 spring_n = spring_normals(model, s.x);
  spring_normals_ = spring_n;
  for (const auto& color : spring_colors_) {
    parallel_for(static_cast<std::ptrdiff_t>(color.size()), [&](std::ptrdiff_t c) {
      const int k = color[static_cast<std::size_t>(c)];
      const Spring& sp = model.springs[static_cast<std::size_t>(k)];
      if (!sp.alive) return;
      const Vec3 xa = s.x.row(sp.a), xb = s.x.row(sp.b);
      const Vec3 n = spring_n.row(k);
      const Vec3 fa = adhesive_force(xa, xb, n, sp.rest_length, sp.stiffness);
      const Mat3 K = adhesive_stiffness(xa, xb, n, sp.rest_length, sp.stiffness);
      spring_stiffness_[static_cast<std::size_t>(k)] = K;
      const Mat3 Ks = (dt * dt) * K;
      f.row(sp.a) += fa.transpose();
      f.row(sp.b) -= fa.transpose();
      const auto& b = spring_blocks_[static_cast<std::size_t>(k)];
      A_.block(b[0]) += Ks;
      A_.block(b[1]) -= Ks;
      A_.block(b[2]) -= Ks;
      A_.block(b[3]) += Ks;
    });
  }
}

Eigen::VectorXd Integrator::add_body_shares(const std::vector<BodyShare>* shares, int N,
                                            const StepOptions& opt) {
  const double dt = opt.dt;
  // Body shares: μ nnᵀ on the diagonal, and their momentum μ nnᵀ(V + Δt g) on the right.
  Eigen::VectorXd share_rhs = Eigen::VectorXd::Zero(shares ? 3 * N : 0);
  if (shares) {
    for (const BodyShare& b : *shares)
      for (std::size_t k = 0; k < b.nodes.size(); ++k) {
        const int i = b.nodes[k];
        const Mat3 mu = b.mass_each * b.normals[k] * b.normals[k].transpose();
        A_.block(A_.diagonal(i)) += mu;
        share_rhs.segment<3>(3 * i) += mu * (b.velocity + dt * opt.gravity);
      }
  }
  return share_rhs;
}

void Integrator::solve_velocity(const std::vector<char>& pinned, const Points3& x,
                                const StepOptions& opt, const Eigen::VectorXd& rhs,
                                std::chrono::steady_clock::time_point solve_start,
                                const std::vector<Vec3>* slide, Eigen::VectorXd& vel,
                                StepReport& report) {
  const int N = A_.block_rows();
  Preconditioner* P = nullptr;
  const Eigen::VectorXd vel_start = vel;
  auto full_setup = [&] {
    amg_.setup_numeric(A_, pinned, x);
    amg_age_ = 0;
    amg_fixed_ = pinned;
  };
  bool fresh = true;
  if (opt.preconditioner == PreconditionerKind::Amg) {
    // Keep the coarse levels while the matrix changes little: same fixed nodes, young enough,
    // and the last solve did not need markedly more iterations than the fresh one.
    const bool reuse =
        opt.reuse_preconditioner && amg_age_ >= 0 && amg_age_ + 1 < opt.preconditioner_max_age &&
        amg_fixed_ == pinned &&
        amg_last_iterations_ <= amg_fresh_iterations_ + amg_fresh_iterations_ / 4 + 1;
    if (reuse) {
      amg_.refresh_fine(A_, pinned);
      ++amg_age_;
      fresh = false;
    } else {
      full_setup();
    }
    P = &amg_;
  } else {
    jacobi_.setup(A_, pinned);
    P = &jacobi_;
  }
  report.setup_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - solve_start).count();
  // PCG multiplies by A once an iteration: from a copy of its rows laid out for that.
  const bool same_pattern = A_rows_.block_rows() == N;
  if (!same_pattern) {
    all_rows_.resize(static_cast<std::size_t>(N));
    for (int i = 0; i < N; ++i) all_rows_[static_cast<std::size_t>(i)] = i;
  }
  A_rows_.gather_rows(A_, all_rows_, same_pattern);
  report.pcg =
      pcg_solve(A_rows_, rhs, vel, pinned, opt.pcg_tolerance, opt.pcg_max_iterations, *P, slide);
  if (!fresh && (report.pcg.breakdown || !report.pcg.converged)) {
    // A stale hierarchy that did not do: rebuild it and solve again from the same start.
    vel = vel_start;
    full_setup();
    fresh = true;
    report.pcg =
        pcg_solve(A_rows_, rhs, vel, pinned, opt.pcg_tolerance, opt.pcg_max_iterations, *P, slide);
  }
  if (opt.preconditioner == PreconditionerKind::Amg) {
    if (fresh) amg_fresh_iterations_ = report.pcg.iterations;
    amg_last_iterations_ = report.pcg.iterations;
  }
  report.preconditioner_reused = !fresh;
}

double Integrator::solve_with_holds(const std::vector<char>& pinned, const Points3& x,
                                    const StepOptions& opt, const Eigen::VectorXd& rhs,
                                    SurfaceHolds& holds, Eigen::VectorXd& vel, StepReport& report) {
  const int N = A_.block_rows();
  const std::size_t H = holds.nodes.size();
  // v = y + z: z the holds' prescribed velocities along their normals, y what is solved for,
  // across the normals. The system for y is the projected S A S y = S (b − A z), S = I − nnᵀ
  // at held nodes, their normal rows kept regular by d·nnᵀ (d of the matrix's scale). The
  // multigrid is built on that matrix, so it knows the holds.
  std::vector<Vec3> slide(static_cast<std::size_t>(N), Vec3::Zero());
  Eigen::VectorXd z = Eigen::VectorXd::Zero(3 * N), Az, rhs_y(3 * N);
  for (std::size_t k = 0; k < H; ++k) {
    const int i = holds.nodes[k];
    const Vec3& n = holds.normals[k];
    slide[static_cast<std::size_t>(i)] = n;
    z.segment<3>(3 * i) = holds.normal_speed[k] * n;
    vel.segment<3>(3 * i) -= n.dot(vel.segment<3>(3 * i)) * n;
  }
  A_.multiply(z, Az);
  parallel_for(N, [&](std::ptrdiff_t i) {
    const Vec3& n = slide[static_cast<std::size_t>(i)];
    Vec3 r = rhs.segment<3>(3 * i) - Az.segment<3>(3 * i);
    if (!pinned[static_cast<std::size_t>(i)]) r -= n.dot(r) * n;
    rhs_y.segment<3>(3 * i) = r;
  });
  const HeldBlocks blocks = held_blocks(A_, holds.nodes);
  project_on_slides(blocks, slide, A_);
  const auto setup_start = std::chrono::steady_clock::now();
  solve_velocity(pinned, x, opt, rhs_y, setup_start, &slide, vel, report);
  restore(blocks, A_);
  vel += z;
  // Each hold's force along n, (A v⁺ − b)·n / Δt, and its work v⁺·force Δt.
  holds.force.assign(H, 0.0);
  double work = 0.0;
  for (std::size_t k = 0; k < H; ++k) {
    const int i = holds.nodes[k];
    const Vec3& n = holds.normals[k];
    holds.force[k] = n.dot(A_.multiply_row(i, vel) - rhs.segment<3>(3 * i)) / opt.dt;
    work += opt.dt * holds.force[k] * n.dot(vel.segment<3>(3 * i));
  }
  return work;
}

namespace {

// Per node: mass damping α m|v⁺|², drag ½(1 − γ²) m|v⁺|² on free nodes (v ← γv after the
// solve) and the kinetic half of backward Euler's dissipation ½ m|v⁺ − v|².
struct NodeTerms {
  double mass_damping = 0.0, drag = 0.0, jump = 0.0;
};
NodeTerms node_terms(const SheetModel& model, const SheetState& s, const std::vector<char>& pinned,
                     const Eigen::VectorXd& vel) {
  auto layer_of = [&](std::ptrdiff_t node) -> const LayerMaterial& {
    return model
        .materials[static_cast<std::size_t>(model.node_layer[static_cast<std::size_t>(node)])];
  };
  auto m = [&](std::ptrdiff_t i) { return model.mass[static_cast<std::size_t>(i)]; };
  const int N = model.num_nodes();
  NodeTerms t;
  t.mass_damping = parallel_sum(N, [&](std::ptrdiff_t i) {
    return layer_of(i).alpha * m(i) * vel.segment<3>(3 * i).squaredNorm();
  });
  t.drag = parallel_sum(N, [&](std::ptrdiff_t i) {
    if (pinned[static_cast<std::size_t>(i)]) return 0.0;
    const double g = layer_of(i).gamma;
    return 0.5 * (1.0 - g * g) * m(i) * vel.segment<3>(3 * i).squaredNorm();
  });
  t.jump = 0.5 * parallel_sum(N, [&](std::ptrdiff_t i) {
             return m(i) * (vel.segment<3>(3 * i) - s.v.row(i).transpose()).squaredNorm();
           });
  return t;
}

// The bodies' work in the solve: the force μnnᵀ(V + Δt g − v⁺)/Δt over Δx = Δt v⁺.
double body_work(const std::vector<BodyShare>* shares, const Eigen::VectorXd& vel,
                 const StepOptions& opt) {
  double work = 0.0;
  if (!shares) return work;
  for (const BodyShare& b : *shares) {
    const Vec3 v_body = b.velocity + opt.dt * opt.gravity;
    for (std::size_t k = 0; k < b.nodes.size(); ++k) {
      const Vec3 v = vel.segment<3>(3 * b.nodes[k]);
      const Vec3& n = b.normals[k];
      work += b.mass_each * v.dot(n) * n.dot(v_body - v);
    }
  }
  return work;
}

}  // namespace

Integrator::QuadraticTerms Integrator::membrane_terms(const SheetModel& model, const SheetState& s,
                                                      const StepOptions& opt,
                                                      const Eigen::VectorXd& vel) const {
  const double dt = opt.dt;
  const std::ptrdiff_t E = static_cast<std::ptrdiff_t>(visit_.size());
  auto corner_velocity = [&](const MembraneElement& el, int a) -> Vec3 {
    return vel.segment<3>(3 * el.nodes[static_cast<std::size_t>(a)]);
  };
  // Per element in visit order: v⁺ᵀK̂v⁺ = uᵀKu, u the corners' velocities turned into the
  // material frame (K̂ = R K Rᵀ), and the model's miss U(x + Δx) − U(x) + f·Δx − ½ΔxᵀK̂Δx
  // with f from the step's stress; then summed in that order.
  std::vector<double> quad(static_cast<std::size_t>(E)), miss(static_cast<std::size_t>(E));
  parallel_for(E, [&](std::ptrdiff_t k) {
    const MembraneElement& el = model.elements[static_cast<std::size_t>(visit_[k])];
    const ElementFrame& kin = frames_[static_cast<std::size_t>(k)];
    const PlaneStress& m = model.materials[static_cast<std::size_t>(el.layer)].elastic;
    Eigen::Matrix<double, 6, 1> u;
    for (int a = 0; a < 3; ++a) u.segment<2>(2 * a) = kin.R.transpose() * corner_velocity(el, a);
    const double q = u.dot(rest_stiffness_[static_cast<std::size_t>(k)] * u);
    const Vec3 strain(kin.S(0, 0) - 1.0, kin.S(1, 1) - 1.0, 2.0 * kin.S(0, 1));
    const Vec3 sigma = m.C() * strain;
    const double Ad = m.thickness * el.rest.area;
    const double before = 0.5 * Ad * strain.dot(sigma);
    Vec3 x1[3];
    for (int a = 0; a < 3; ++a)
      x1[a] =
          s.x.row(el.nodes[static_cast<std::size_t>(a)]).transpose() + dt * corner_velocity(el, a);
    const double after = membrane_energy(x1[0], x1[1], x1[2], el.rest, m);
    // f·Δx = −A d tr((Rσ Dm⁻ᵀ)ᵀ ΔDs), ΔDs the change of the edge vectors from corner 0.
    Mat2 S;
    S << sigma(0), sigma(2), sigma(2), sigma(1);
    Mat32 dDs;
    dDs.col(0) = dt * (corner_velocity(el, 1) - corner_velocity(el, 0));
    dDs.col(1) = dt * (corner_velocity(el, 2) - corner_velocity(el, 0));
    const double work = -Ad * (kin.R * S * el.rest.Dm_inv.transpose()).cwiseProduct(dDs).sum();
    quad[static_cast<std::size_t>(k)] = q;
    miss[static_cast<std::size_t>(k)] = after - before + work - 0.5 * dt * dt * q;
  });
  auto sum = [&](const std::vector<double>& a) {
    return parallel_sum(E, [&](std::ptrdiff_t k) { return a[static_cast<std::size_t>(k)]; });
  };
  QuadraticTerms t;
  t.membranes = sum(quad);
  t.membrane_miss = sum(miss);
  t.stiff_damping = parallel_sum(E, [&](std::ptrdiff_t k) {
    const int layer = model.elements[static_cast<std::size_t>(visit_[k])].layer;
    return model.materials[static_cast<std::size_t>(layer)].beta *
           quad[static_cast<std::size_t>(k)];
  });
  if (opt.stress_stiffness)
    t.geometric = parallel_sum(E, [&](std::ptrdiff_t k) {
      const MembraneElement& el = model.elements[static_cast<std::size_t>(visit_[k])];
      const Mat3& cg = frames_[static_cast<std::size_t>(k)].stress_coefficients;
      double w = 0.0;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          w += cg(a, b) * corner_velocity(el, a).dot(corner_velocity(el, b));
      return w;
    });
  return t;
}

void Integrator::spring_terms(const SheetModel& model, const SheetState& s, double dt,
                              const Eigen::VectorXd& vel, QuadraticTerms& t) const {
  // Springs are exactly quadratic about their frozen normal n, so the model misses only what
  // the normal's turning to n(x + Δx) does to their energy.
  if (model.springs.empty()) return;
  Points3 x1 = s.x;
  flat(x1) += dt * vel;
  const Points3 n1 = spring_normals(model, x1);
  for (std::size_t k = 0; k < model.springs.size(); ++k) {
    const Spring& sp = model.springs[k];
    if (!sp.alive) continue;
    const Vec3 d = vel.segment<3>(3 * sp.a) - vel.segment<3>(3 * sp.b);
    t.springs += d.dot(spring_stiffness_[k] * d);
    const auto row = static_cast<Eigen::Index>(k);
    t.spring_miss +=
        adhesive_energy(x1.row(sp.a), x1.row(sp.b), n1.row(row).transpose(), sp.rest_length,
                        sp.stiffness) -
        adhesive_energy(x1.row(sp.a), x1.row(sp.b), spring_normals_.row(row).transpose(),
                        sp.rest_length, sp.stiffness);
  }
}

EnergyFlows Integrator::solve_energy(const SheetModel& model, const SheetState& s,
                                     const std::vector<char>& pinned, const StepOptions& opt,
                                     const Eigen::VectorXd& vel, const Eigen::VectorXd& rhs,
                                     const std::vector<BodyShare>* shares) const {
  const double dt = opt.dt;
  EnergyFlows e;
  // The handles' work: v⁺·(A v⁺ − b) on their rows.
  e.handles = parallel_sum(model.num_nodes(), [&](std::ptrdiff_t i) {
    if (!pinned[static_cast<std::size_t>(i)]) return 0.0;
    return vel.segment<3>(3 * i).dot(A_.multiply_row(static_cast<int>(i), vel) -
                                     rhs.segment<3>(3 * i));
  });
  e.bodies = body_work(shares, vel, opt);
  const NodeTerms nodes = node_terms(model, s, pinned, vel);
  QuadraticTerms q = membrane_terms(model, s, opt, vel);
  spring_terms(model, s, dt, vel, q);
  // Hinges, in the solve only when bending is implicit, are exactly quadratic.
  double hinges = 0.0;
  if (opt.implicit_bending) {
    Eigen::VectorXd y;
    bend_.multiply(vel, y);
    hinges = vel.dot(y);
  }
  e.damping = dt * (nodes.mass_damping + q.stiff_damping);
  e.drag = nodes.drag;
  e.integrator = nodes.jump + 0.5 * dt * dt * (q.membranes + q.geometric + hinges + q.springs);
  // The stress stiffness is part of the model too (its share of ½ΔxᵀKΔx).
  e.linearisation = -(q.membrane_miss - 0.5 * dt * dt * q.geometric + q.spring_miss);
  return e;
}

void Integrator::pinned_reaction(const std::vector<char>& pinned, const Eigen::VectorXd& vel,
                                 const Eigen::VectorXd& rhs, double dt, Points3& reaction) const {
  const int N = A_.block_rows();
  // Reaction at pinned nodes: the force the handle must add so that the pinned rows of the
  // system balance, (A v⁺ − b)/Δt.
  reaction = Points3::Zero(N, 3);
  parallel_for(N, [&](std::ptrdiff_t i) {
    if (!pinned[static_cast<std::size_t>(i)]) return;
    reaction.row(i) =
        ((A_.multiply_row(static_cast<int>(i), vel) - rhs.segment<3>(3 * i)) / dt).transpose();
  });
}

void Integrator::explicit_bending(const SheetModel& model, SheetState& s,
                                  const std::vector<char>& pinned, double dt) const {
  Points3 f;
  bending_force(s.x, f);
  parallel_for(model.num_nodes(), [&](std::ptrdiff_t i) {
    if (pinned[static_cast<std::size_t>(i)]) return;
    const Eigen::RowVector3d dv = dt / model.mass[static_cast<std::size_t>(i)] * f.row(i);
    s.v.row(i) += dv;
    s.x.row(i) += dt * dv;
  });
}

double Integrator::elastic_energy(const SheetModel& model, const Points3& x) const {
  const double membrane =
      parallel_sum(static_cast<std::ptrdiff_t>(model.elements.size()), [&](std::ptrdiff_t e) {
        const MembraneElement& el = model.elements[static_cast<std::size_t>(e)];
        return membrane_energy(x.row(el.nodes[0]), x.row(el.nodes[1]), x.row(el.nodes[2]), el.rest,
                               model.materials[static_cast<std::size_t>(el.layer)].elastic);
      });
  Eigen::VectorXd y;
  bend_.multiply(flat(x), y);
  const double bending = 0.5 * flat(x).dot(y);
  double springs = 0.0;
  const Points3 spring_n = spring_normals(model, x);
  for (std::size_t k = 0; k < model.springs.size(); ++k) {
    const Spring& sp = model.springs[k];
    if (sp.alive)
      springs += adhesive_energy(x.row(sp.a), x.row(sp.b),
                                 spring_n.row(static_cast<Eigen::Index>(k)).transpose(),
                                 sp.rest_length, sp.stiffness);
  }
  return membrane + bending + springs;
}

}  // namespace lamina
