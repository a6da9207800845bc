// Aggregation multigrid as the PCG preconditioner of the implicit step.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cstring>

#include "grid_fixture.hpp"
#include "lamina/core/rng.hpp"
#include "lamina/physics/amg.hpp"
#include "lamina/physics/integrator.hpp"
#include "lamina/physics/sheet_model.hpp"

namespace lamina {
namespace {

// A paper sheet of side L on an n×n grid (1 cm cells for L = 0.01 n), stretched by 0.5 %,
// lifted into a shallow bump and jittered, so the membranes pull in-plane as well as out of
// plane. Two corners are pinned where they are, or the whole v = 0 edge with `pin_edge`.
struct SheetProblem {
  SheetModel model;
  SheetState state;
  std::vector<char> pinned;
  Points3 target;
};

SheetProblem sheet_problem(double L, int n, bool pin_edge = false) {
  const MaterialMesh mesh = test::grid_mesh(L, L, n, n);
  SheetProblem p;
  p.model = build_sheet_model(test::paper_scene(), mesh, {test::uncut_topology(mesh)});
  const int N = p.model.num_nodes();
  p.state.x.resize(N, 3);
  p.state.v = Points3::Zero(N, 3);
  Rng rng(11);
  const double h = L / n;
  for (int i = 0; i < N; ++i) {
    const double u = mesh.X(i, 0), v = mesh.X(i, 1);
    p.state.x.row(i) << 1.005 * u + 0.05 * h * rng.uniform(-1, 1),
        v + 0.05 * h * rng.uniform(-1, 1),
        0.02 * L * std::sin(M_PI * u / L) * std::sin(M_PI * v / L);
  }
  p.pinned.assign(static_cast<std::size_t>(N), 0);
  if (pin_edge) {
    for (int i = 0; i <= n; ++i) p.pinned[static_cast<std::size_t>(i)] = 1;
  } else {
    p.pinned[0] = 1;
    p.pinned[static_cast<std::size_t>(n)] = 1;
  }
  p.target = p.state.x;
  return p;
}

StepReport step_with(SheetProblem& p, PreconditionerKind kind, double tolerance,
                     const AmgOptions& amg = {}) {
  Integrator integ(p.model, amg);
  StepOptions opt;
  opt.preconditioner = kind;
  opt.pcg_tolerance = tolerance;
  opt.pcg_max_iterations = 20000;
  Points3 reaction;
  return integ.step(p.model, p.state, p.pinned, p.target, opt, reaction);
}

// A = M + c·K̂ of the problem's current shape, assembled directly, for tests of the
// preconditioner on its own.
BlockMatrix system_matrix(const SheetProblem& p, double c) {
  BlockMatrix A;
  std::vector<std::pair<int, int>> pairs;
  for (const auto& e : p.model.elements)
    for (int i = 0; i < 3; ++i) pairs.emplace_back(e.nodes[i], e.nodes[(i + 1) % 3]);
  A.build_pattern(p.model.num_nodes(), pairs);
  for (int i = 0; i < p.model.num_nodes(); ++i)
    A.block(A.diagonal(i)) += p.model.mass[static_cast<std::size_t>(i)] * Mat3::Identity();
  for (const auto& e : p.model.elements) {
    const auto& x = p.state.x;
    const MembraneKinematics kin =
        membrane_kinematics(x.row(e.nodes[0]), x.row(e.nodes[1]), x.row(e.nodes[2]), e.rest);
    const Eigen::Matrix<double, 9, 9> K = membrane_stiffness(
        kin.R, membrane_rest_stiffness(
                   e.rest, p.model.materials[static_cast<std::size_t>(e.layer)].elastic));
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        A.block(A.find(e.nodes[i], e.nodes[j])) += c * K.block<3, 3>(3 * i, 3 * j);
  }
  return A;
}

// Applies the V-cycle to two random vectors (zero on fixed rows) and checks that it is
// symmetric and positive; returns V(u) for further checks.
Eigen::VectorXd expect_symmetric_positive(const Amg& amg, const std::vector<char>& fixed,
                                          Rng& rng) {
  const Eigen::Index n = 3 * static_cast<Eigen::Index>(fixed.size());
  Eigen::VectorXd u(n), v(n), Pu(n), Pv(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const bool f = fixed[static_cast<std::size_t>(k / 3)] != 0;
    u[k] = f ? 0.0 : rng.uniform(-1, 1);
    v[k] = f ? 0.0 : rng.uniform(-1, 1);
  }
  amg.apply(u, Pu);
  amg.apply(v, Pv);
  EXPECT_NEAR(u.dot(Pv), v.dot(Pu), 1e-10 * std::abs(u.dot(Pv)));
  EXPECT_GT(u.dot(Pu), 0.0);
  return Pu;
}

TEST(Amg, HierarchyCoarsensToTheCoarseSize) {
  SheetProblem p = sheet_problem(0.6, 60);
  const BlockMatrix A = system_matrix(p, 2.6e-4);
  Amg amg;
  amg.setup_structure(A);
  ASSERT_GE(amg.num_levels(), 3);
  EXPECT_EQ(amg.level_size(0), 61 * 61);
  for (int l = 1; l < amg.num_levels(); ++l) {
    // Distance-one aggregates on a triangle grid hold about 5–9 nodes.
    EXPECT_LT(amg.level_size(l) * 4, amg.level_size(l - 1)) << "level " << l;
  }
  EXPECT_LE(amg.level_size(amg.num_levels() - 1), amg.options().coarse_size);
}

TEST(Amg, VCycleIsSymmetricPositiveDefinite) {
  // A pinned edge makes whole aggregates fixed, which the coarse levels must drop.
  SheetProblem p = sheet_problem(0.4, 40, true);
  const BlockMatrix A = system_matrix(p, 2.6e-4);
  for (int variant = 0; variant < 5; ++variant) {
    AmgOptions o;
    o.smoother = variant == 1 ? AmgOptions::Smoother::Jacobi : AmgOptions::Smoother::GaussSeidel;
    o.rotations = variant == 2 || variant == 4;
    o.smoothed = variant >= 3;
    o.coarse_size = 40;
    SCOPED_TRACE(variant);
    Amg amg(o);
    amg.setup_structure(A);
    amg.setup_numeric(A, p.pinned, p.state.x);
    Rng rng(3);
    const Eigen::VectorXd Pu = expect_symmetric_positive(amg, p.pinned, rng);
    for (std::size_t i = 0; i < p.pinned.size(); ++i) {
      if (p.pinned[i]) {
        EXPECT_EQ(Pu.segment<3>(3 * static_cast<Eigen::Index>(i)), Vec3::Zero());
      }
    }
  }
}

TEST(Amg, MatchesBlockJacobiSolution) {
  SheetProblem jac = sheet_problem(0.3, 30);
  const StepReport rj = step_with(jac, PreconditionerKind::BlockJacobi, 1e-10);
  ASSERT_TRUE(rj.pcg.converged);
  const double scale = jac.state.v.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0.0);
  for (const bool rotations : {false, true}) {
    SCOPED_TRACE(rotations ? "with rotations" : "translations only");
    AmgOptions o;
    o.rotations = rotations;
    SheetProblem amg = sheet_problem(0.3, 30);
    const StepReport ra = step_with(amg, PreconditionerKind::Amg, 1e-10, o);
    ASSERT_TRUE(ra.pcg.converged);
    // Both solve the same system to 1e-10; the velocities agree to the conditioning of A.
    EXPECT_LT((jac.state.v - amg.state.v).cwiseAbs().maxCoeff(), 1e-6 * scale);
    EXPECT_LT(ra.pcg.iterations * 5, rj.pcg.iterations)
        << "AMG " << ra.pcg.iterations << " vs block-Jacobi " << rj.pcg.iterations;
  }
}

TEST(Amg, IterationsGrowSlowlyUnderRefinement) {
  // The same 0.4 m sheet at 2 cm and 0.5 cm cells: 16× the nodes.
  int iterations[3] = {0, 0, 0};
  const int cells[3] = {20, 40, 80};
  for (int k = 0; k < 3; ++k) {
    SheetProblem p = sheet_problem(0.4, cells[k]);
    const StepReport r = step_with(p, PreconditionerKind::Amg, 1e-6);
    ASSERT_TRUE(r.pcg.converged);
    iterations[k] = r.pcg.iterations;
  }
  // Measured 12, 16, 22.
  std::printf("AMG-PCG iterations at %d, %d, %d cells per side: %d, %d, %d\n", cells[0], cells[1],
              cells[2], iterations[0], iterations[1], iterations[2]);
  EXPECT_LE(iterations[1], 1.5 * iterations[0]);
  EXPECT_LE(iterations[2], 1.5 * iterations[1]);
}

TEST(Amg, SmoothedAggregationNeedsFewerIterationsUnderRefinement) {
  // Measured 9, 9, 10 (unsmoothed: 12, 16, 22).
  AmgOptions o;
  o.smoothed = true;
  int iterations[2] = {0, 0};
  const int cells[2] = {20, 80};
  for (int k = 0; k < 2; ++k) {
    SheetProblem p = sheet_problem(0.4, cells[k]);
    const StepReport r = step_with(p, PreconditionerKind::Amg, 1e-6, o);
    ASSERT_TRUE(r.pcg.converged);
    iterations[k] = r.pcg.iterations;
  }
  EXPECT_LE(iterations[1], iterations[0] + 3);
  EXPECT_LE(iterations[1], 14);
}

TEST(Amg, ReusedHierarchySolvesToTheSameTolerance) {
  // Five steps with the coarse levels kept from the first, against five fresh setups.
  auto run = [](bool reuse, int& reused) {
    SheetProblem p = sheet_problem(0.4, 40);
    AmgOptions o;
    o.smoothed = true;
    Integrator integ(p.model, o);
    StepOptions opt;
    opt.pcg_tolerance = 1e-10;
    opt.reuse_preconditioner = reuse;
    Points3 reaction;
    for (int s = 0; s < 5; ++s) {
      const StepReport r = integ.step(p.model, p.state, p.pinned, p.target, opt, reaction);
      EXPECT_TRUE(r.pcg.converged);
      reused += r.preconditioner_reused ? 1 : 0;
    }
    return p.state;
  };
  int reused_fresh = 0, reused_kept = 0;
  const SheetState fresh = run(false, reused_fresh), kept = run(true, reused_kept);
  EXPECT_EQ(reused_fresh, 0);
  EXPECT_GE(reused_kept, 3);
  const double scale = fresh.v.cwiseAbs().maxCoeff();
  EXPECT_LT((fresh.v - kept.v).cwiseAbs().maxCoeff(), 1e-6 * scale);
  EXPECT_LT((fresh.x - kept.x).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Amg, OneAndTwoThreadsGiveTheSameBits) {
  auto run = [](int threads, bool rotations) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    SheetProblem p = sheet_problem(0.6, 60);
    AmgOptions o;
    o.rotations = rotations;

    Integrator integ(p.model, o);
    StepOptions opt;
    Points3 reaction;
    int iterations = 0;
    for (int s = 0; s < 3; ++s)
      iterations += integ.step(p.model, p.state, p.pinned, p.target, opt, reaction).pcg.iterations;
    EXPECT_GT(iterations, 0);
    return p.state;
  };
  for (const bool rotations : {false, true}) {
    SCOPED_TRACE(rotations ? "with rotations" : "translations only");
    const SheetState one = run(1, rotations), two = run(2, rotations);
    ASSERT_EQ(one.x.size(), two.x.size());
    EXPECT_EQ(std::memcmp(one.x.data(), two.x.data(), sizeof(double) * one.x.size()), 0);
    EXPECT_EQ(std::memcmp(one.v.data(), two.v.data(), sizeof(double) * one.v.size()), 0);
  }
}

// Two paper layers on a 30×30 grid joined by the default adhesive springs (2·10⁴ N/m, some
// 10⁴ times the nodes' mass over Δt²), in the problem's stretched, bumped shape; two corners
// of the top layer pinned.
SheetProblem two_layer_problem() {
  const MaterialMesh mesh = test::grid_mesh(0.3, 0.3, 30, 30);
  Scene scene = test::paper_scene();
  scene.sheet.layers.push_back(scene.sheet.layers.front());
  SheetProblem one = sheet_problem(0.3, 30);
  SheetProblem p;
  p.model =
      build_sheet_model(scene, mesh, std::vector<LayerTopology>(2, test::uncut_topology(mesh)));
  const int N = p.model.num_nodes();
  p.state.x.resize(N, 3);
  p.state.v = Points3::Zero(N, 3);
  for (int n = 0; n < N; ++n) {
    const int vtx = p.model.node_vertex[static_cast<std::size_t>(n)];
    p.state.x.row(n) = one.state.x.row(vtx);
    p.state.x(n, 2) -= scene.sheet.layer_gap * p.model.node_layer[static_cast<std::size_t>(n)];
  }
  p.pinned.assign(static_cast<std::size_t>(N), 0);
  p.pinned[0] = p.pinned[30] = 1;
  p.target = p.state.x;
  return p;
}

/// One step of `p` with the default AMG and with `other`, to 1e-11: both converge, to the
/// same velocities within the tolerance. Returns their reports (default first).
std::pair<StepReport, StepReport> step_both(const SheetProblem& p, const AmgOptions& other) {
  SheetProblem a = p, b = p;
  const StepReport ra = step_with(a, PreconditionerKind::Amg, 1e-11);
  const StepReport rb = step_with(b, PreconditionerKind::Amg, 1e-11, other);
  EXPECT_TRUE(ra.pcg.converged && rb.pcg.converged);
  const double scale = b.state.v.cwiseAbs().maxCoeff();
  EXPECT_GT(scale, 0.0);
  EXPECT_LT((a.state.v - b.state.v).cwiseAbs().maxCoeff(), 1e-5 * scale);
  return {ra, rb};
}

TEST(Amg, RelaxingSpringPairsTogetherSolvesTwoLayersInFarFewerIterations) {
  const SheetProblem start = two_layer_problem();
  ASSERT_EQ(start.model.springs.size(), 31u * 31u);
  AmgOptions off;
  off.relax_groups = false;
  const auto [g, s] = step_both(start, off);
  std::printf("PCG iterations: %d with spring pairs relaxed together, %d node by node\n",
              g.pcg.iterations, s.pcg.iterations);
  EXPECT_LT(3 * g.pcg.iterations, s.pcg.iterations);  // measured 33 against 283
}

// Level 0's aggregation graph of a model: its membrane edges and its springs; the groups are
// the springs' node pairs.
void model_graph(const SheetModel& model, std::vector<std::pair<int, int>>& edges,
                 std::vector<std::vector<int>>& groups) {
  for (const auto& e : model.elements)
    for (int i = 0; i < 3; ++i) edges.emplace_back(e.nodes[i], e.nodes[(i + 1) % 3]);
  for (const Spring& sp : model.springs) {
    edges.emplace_back(sp.a, sp.b);
    groups.push_back({sp.a, sp.b});
  }
}

TEST(Amg, AggregatingSpringPairsTogetherGivesTwoLayersTheCoarseLevelsOfOne) {
  const SheetProblem two = two_layer_problem();
  const SheetProblem one = sheet_problem(0.3, 30);
  auto hierarchy = [](const SheetProblem& p, bool together) {
    std::vector<std::pair<int, int>> edges;
    std::vector<std::vector<int>> groups;
    model_graph(p.model, edges, groups);
    BlockMatrix A;
    A.build_pattern(p.model.num_nodes(), edges);
    AmgOptions o;
    o.aggregate_groups = together;
    Amg amg(o);
    amg.setup_structure(A, edges, groups);
    std::vector<int> sizes;
    for (int l = 0; l < amg.num_levels(); ++l) sizes.push_back(amg.level_size(l));
    return sizes;
  };
  const std::vector<int> single = hierarchy(one, true), paired = hierarchy(two, true),
                         apart = hierarchy(two, false);
  ASSERT_GE(single.size(), 3u);
  ASSERT_EQ(paired[0], 2 * single[0]);
  // Each vertex's two nodes are one unit, numbered as the one layer's nodes: the same
  // aggregates, so every coarse level is the one layer's.
  for (std::size_t l = 1; l < single.size() && l < paired.size(); ++l)
    EXPECT_EQ(paired[l], single[l]) << "level " << l;
  // Node by node, the first coarse level is larger (measured 221 aggregates against 121).
  EXPECT_GT(apart[1], paired[1] + paired[1] / 2);

  // And the solve: fewer iterations, the same velocities to the tolerance.
  AmgOptions off;
  off.aggregate_groups = false;
  const auto [t, s] = step_both(two, off);
  std::printf("PCG iterations: %d with spring pairs aggregated together, %d apart\n",
              t.pcg.iterations, s.pcg.iterations);
  EXPECT_LT(t.pcg.iterations + t.pcg.iterations / 2, s.pcg.iterations);  // measured 33 against 63
}

// A sheet torn into a 3×3 array of separate 10 cm squares (10×10 cells each), stretched,
// bumped and jittered as sheet_problem's; only the first square hangs from two corners, the
// others fly free, each spinning as a rigid body. The loose pieces' rigid turns are resisted
// by their mass alone, which the translations-only coarse levels cannot represent.
SheetProblem torn_problem() {
  constexpr int kPieces = 3, kCells = 10;
  constexpr double kSide = 0.1, kGap = 0.02;
  const MaterialMesh one = test::grid_mesh(kSide, kSide, kCells, kCells);
  MaterialMesh mesh;
  const int nv = one.num_vertices(), nf = one.num_faces();
  mesh.X.resize(kPieces * kPieces * nv, 2);
  mesh.F.resize(kPieces * kPieces * nf, 3);
  for (int k = 0; k < kPieces * kPieces; ++k) {
    const Vec2 offset((kSide + kGap) * (k % kPieces), (kSide + kGap) * (k / kPieces));
    for (int i = 0; i < nv; ++i) mesh.X.row(k * nv + i) = one.X.row(i) + offset.transpose();
    mesh.F.middleRows(k * nf, nf) = one.F.array() + k * nv;
  }
  for (int i = 0; i < mesh.num_vertices(); ++i) mesh.vertex_id.push_back(i);
  SheetProblem p;
  p.model = build_sheet_model(test::paper_scene(), mesh, {test::uncut_topology(mesh)});
  const int N = p.model.num_nodes();
  p.state.x.resize(N, 3);
  p.state.v.resize(N, 3);
  Rng rng(23);
  const double h = kSide / kCells;
  for (int k = 0; k < kPieces * kPieces; ++k) {
    const Vec3 spin(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3));  // rad/s
    const Vec2 centre = mesh.X.middleRows(k * nv, nv).colwise().mean();
    for (int i = k * nv; i < (k + 1) * nv; ++i) {
      const Vec2 r = mesh.X.row(i).transpose() - centre;
      const double bump = 0.02 * kSide * std::sin(M_PI * (r.x() / kSide + 0.5)) *
                          std::sin(M_PI * (r.y() / kSide + 0.5));
      const Vec3 arm(1.005 * r.x(), r.y(), bump);
      p.state.x.row(i) = (Vec3(centre.x(), centre.y(), 0.0) + arm +
                          0.05 * h * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), 0.0))
                             .transpose();
      p.state.v.row(i) = spin.cross(arm).transpose();
    }
  }
  p.pinned.assign(static_cast<std::size_t>(N), 0);
  p.pinned[0] = p.pinned[kCells] = 1;
  p.target = p.state.x;
  return p;
}

// What Simulation chooses once a layer is in pieces (rebuild_solvers): rotations in the
// near-null space and smoothed prolongation. Same velocities, far fewer iterations.
TEST(Amg, RotationsAndSmoothingSolveASheetInPiecesInFarFewerIterations) {
  const SheetProblem torn = torn_problem();
  AmgOptions pieces;
  pieces.rotations = true;
  pieces.smoothed = true;
  const auto [plain, rich] = step_both(torn, pieces);
  std::printf(
      "PCG iterations on 9 loose pieces: %d with translations, %d with rotations and "
      "smoothing\n",
      plain.pcg.iterations, rich.pcg.iterations);
  EXPECT_LT(2 * rich.pcg.iterations, plain.pcg.iterations);
}

TEST(Amg, TheVCycleWithGroupsStaysSymmetricAndKeepsFixedNodesAtZero) {
  const SheetProblem p = two_layer_problem();
  // The assembled matrix of a step, groups from the springs; node 0 (pinned) is in a group.
  Integrator integ(p.model);
  BlockMatrix A;
  std::vector<std::pair<int, int>> edges;
  for (const auto& e : p.model.elements)
    for (int i = 0; i < 3; ++i) edges.emplace_back(e.nodes[i], e.nodes[(i + 1) % 3]);
  std::vector<std::vector<int>> groups;
  for (const Spring& sp : p.model.springs) {
    edges.emplace_back(sp.a, sp.b);
    groups.push_back({sp.a, sp.b});
  }
  A.build_pattern(p.model.num_nodes(), edges);
  Rng rng(5);
  for (int i = 0; i < A.block_rows(); ++i) {
    for (int k = A.row_start()[static_cast<std::size_t>(i)];
         k < A.row_start()[static_cast<std::size_t>(i) + 1]; ++k) {
      const int j = A.cols()[static_cast<std::size_t>(k)];
      if (j < i) continue;
      Mat3 B = Mat3::Zero();
      if (j != i) {
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) B(r, c) = rng.uniform(-1, 1);
        A.block(k) = B;
        A.block(A.find(j, i)) = B.transpose();
      }
    }
  }
  // Diagonally dominant: SPD.
  for (int i = 0; i < A.block_rows(); ++i) A.block(A.diagonal(i)) += 60.0 * Mat3::Identity();
  Amg amg;
  amg.setup_structure(A, edges, groups);
  amg.setup_numeric(A, p.pinned, p.state.x);
  const Eigen::VectorXd Pu = expect_symmetric_positive(amg, p.pinned, rng);
  EXPECT_EQ(Pu.segment<3>(0), Vec3::Zero());
  EXPECT_EQ(Pu.segment<3>(90), Vec3::Zero());
  // A node in two groups is refused.
  Amg bad;
  EXPECT_THROW(bad.setup_structure(A, edges, {{0, 1}, {1, 2}}), std::invalid_argument);
}

}  // namespace
}  // namespace lamina
