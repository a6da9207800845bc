// The separation tensor against answers worked by hand, and the fracture criterion's promise:
// a uniform stress gives the same ratio on a fine and a coarse mesh under "traction".
#include "lamina/fracture/separation_tensor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "lamina/fracture/fracture_criterion.hpp"
#include "lamina/geometry/triangulation.hpp"
#include "lamina/mesh/layer_topology.hpp"
#include "mesh/grid_mesh.hpp"

namespace lamina {
namespace {

constexpr double kThickness = 1e-3;

Points3 uniform_stress(const MaterialMesh& mesh, const Mat2& s) {
  Points3 out(mesh.num_faces(), 3);
  for (int f = 0; f < mesh.num_faces(); ++f) out.row(f) << s(0, 0), s(1, 1), s(0, 1);
  return out;
}

Mat2 uniaxial(double s, double angle) {
  const Vec2 d(std::cos(angle), std::sin(angle));
  return s * d * d.transpose();
}

/// Node of the grid vertex (i, j) in a layer without cuts.
int grid_node(const LayerTopology& topo, int n, int i, int j) {
  const int v = j * (n + 1) + i;
  for (int k = 0; k < topo.num_nodes(); ++k)
    if (topo.node_vertex[static_cast<std::size_t>(k)] == v) return k;
  return -1;
}

double angle_mod_pi(const Vec2& a, const Vec2& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized()))));
}

TEST(SeparationTensor, UniformTensionOpensAlongTheLoadWithTheHandWorkedEigenvalue) {
  const int n = 4;
  const MaterialMesh mesh = test::grid_mesh(n);
  const LayerTopology topo = build_layer_topology(mesh, 0);
  const double s = 1000.0;
  const std::vector<Mat2> sep =
      separation_tensors(mesh, topo, uniform_stress(mesh, uniaxial(s, 0.0)), {}, kThickness);
  const Principal p = largest_eigen(sep[static_cast<std::size_t>(grid_node(topo, n, 2, 2))]);
  // Interior node: Σf = 0 and every f_e ∥ x, so ς = ½Σ|f_e| x xᵀ with Σ|f_e| = ½ d s Σ|Δy|
  // over the link hexagon = ½ d s · 4h: λ = d s h = 1e-3 · 1000 · 0.25.
  EXPECT_NEAR(p.value, kThickness * s * 0.25, 1e-12);
  EXPECT_NEAR(std::abs(p.direction.x()), 1.0, 1e-12);
}

TEST(SeparationTensor, RotatedLoadRotatesTheOpeningDirection) {
  const int n = 4;
  const MaterialMesh mesh = test::grid_mesh(n);
  const LayerTopology topo = build_layer_topology(mesh, 0);
  for (double angle : {0.3, 1.0, 2.2}) {
    const std::vector<Mat2> sep = separation_tensors(
        mesh, topo, uniform_stress(mesh, uniaxial(500.0, angle)), {}, kThickness);
    const Principal p = largest_eigen(sep[static_cast<std::size_t>(grid_node(topo, n, 2, 2))]);
    EXPECT_GT(p.value, 0.0);
    EXPECT_LT(angle_mod_pi(p.direction, Vec2(std::cos(angle), std::sin(angle))), 1e-9)
        << "load at " << angle << " rad";
  }
}

TEST(SeparationTensor, UniformCompressionHasNoPositiveEigenvalue) {
  const int n = 4;
  const MaterialMesh mesh = test::grid_mesh(n);
  const LayerTopology topo = build_layer_topology(mesh, 0);
  Mat2 s;
  s << -800.0, 120.0, 120.0, -300.0;
  const std::vector<Mat2> sep =
      separation_tensors(mesh, topo, uniform_stress(mesh, s), {}, kThickness);
  for (int i = 1; i < n; ++i)
    for (int j = 1; j < n; ++j)
      EXPECT_LE(largest_eigen(sep[static_cast<std::size_t>(grid_node(topo, n, i, j))]).value,
                1e-15);
}

TEST(SeparationTensor, NodeOfOneElementFeelsNothing) {
  MaterialMesh mesh;
  mesh.X.resize(3, 2);
  mesh.X << 0, 0, 1, 0, 0.2, 0.7;
  mesh.F.resize(1, 3);
  mesh.F << 0, 1, 2;
  mesh.vertex_id = {0, 1, 2};
  const LayerTopology topo = build_layer_topology(mesh, 0);
  Mat2 s;
  s << 900.0, 200.0, 200.0, 400.0;
  const std::vector<Mat2> sep =
      separation_tensors(mesh, topo, uniform_stress(mesh, s), {}, kThickness);
  for (const Mat2& m : sep) EXPECT_LT(m.norm(), 1e-15);
}

TEST(SeparationTensor, TwoTrianglesMatchTheValueWorkedByHand) {
  // The unit square split along its rising diagonal, σ = diag(3, 4) Pa, d = 2 m. At (0, 0):
  // f_A = −A d σ ∇N = (3, 0) from face (0,0)(1,0)(1,1) and f_B = (0, 4) from (0,0)(1,1)(0,1);
  // ς = ½(m(f_A) + m(f_B) − m(f_A + f_B)) = [[0.6, −1.2], [−1.2, 0.4]].
  MaterialMesh mesh;
  mesh.X.resize(4, 2);
  mesh.X << 0, 0, 1, 0, 1, 1, 0, 1;
  mesh.F.resize(2, 3);
  mesh.F << 0, 1, 2, 0, 2, 3;
  mesh.vertex_id = {0, 1, 2, 3};
  const LayerTopology topo = build_layer_topology(mesh, 0);
  const std::vector<Mat2> sep =
      separation_tensors(mesh, topo, uniform_stress(mesh, Vec2(3, 4).asDiagonal()), {}, 2.0);
  Mat2 expected;
  expected << 0.6, -1.2, -1.2, 0.4;
  EXPECT_LT((sep[static_cast<std::size_t>(topo.corner_node(0, 0))] - expected).norm(), 1e-14);
  const Principal p = largest_eigen(expected);
  EXPECT_NEAR(p.value, 0.5 + std::sqrt(1.45), 1e-14);
}

TEST(SeparationTensor, AnisotropyScalesTurnTheOpeningAcrossTheStrongerScale) {
  // Equal biaxial tension: with stress scaled by 0.5 along fibres at 30° and 1 across them,
  // the scaled stress pulls hardest across the fibres, so cracks open at 120° and run along
  // the fibres.
  const int n = 4;
  const MaterialMesh mesh = test::grid_mesh(n);
  const LayerTopology topo = build_layer_topology(mesh, 0);
  const double fibre = 30.0 * M_PI / 180.0;
  const std::vector<Mat2> transform(static_cast<std::size_t>(mesh.num_faces()),
                                    anisotropy_transform(fibre, Vec2(0.5, 1.0)));
  const Mat2 a = transform[0];
  EXPECT_NEAR((a * Vec2(std::cos(fibre), std::sin(fibre))).norm(), 0.5, 1e-15);
  EXPECT_NEAR((a * Vec2(-std::sin(fibre), std::cos(fibre))).norm(), 1.0, 1e-15);
  const std::vector<Mat2> sep = separation_tensors(
      mesh, topo, uniform_stress(mesh, 700.0 * Mat2::Identity()), transform, kThickness);
  const Principal p = largest_eigen(sep[static_cast<std::size_t>(grid_node(topo, n, 2, 2))]);
  const Vec2 across(-std::sin(fibre), std::cos(fibre));
  // Both principal stresses are tensile, so the f_e are not all parallel: the grid's own
  // directions pull the answer by a few degrees.
  EXPECT_LT(angle_mod_pi(p.direction, across), 6.0 * M_PI / 180.0);
  const std::vector<Mat2> plain = separation_tensors(
      mesh, topo, uniform_stress(mesh, 700.0 * Mat2::Identity()), {}, kThickness);
  const Principal q = largest_eigen(plain[static_cast<std::size_t>(grid_node(topo, n, 2, 2))]);
  EXPECT_GT(angle_mod_pi(q.direction, across), 10.0 * M_PI / 180.0)
      << "without the scales the grid alone must not give the fibre answer";
}

/// Ratios of the interior nodes at least `margin` from the outline of a unit square meshed at
/// `edge`, under uniform uniaxial stress s along x.
std::vector<double> interior_ratios(double edge, double s, double toughness,
                                    FractureOptions::Criterion criterion) {
  Domain d;
  d.outline = {Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)};
  Triangulation tri(d, 1);
  RefineOptions ro;
  ro.max_edge = edge;
  tri.refine(ro);
  const MaterialMesh mesh = tri.extract();
  const LayerTopology topo = build_layer_topology(mesh, 0);
  const VertexFans fans(mesh, 1);
  const std::vector<Mat2> sep =
      separation_tensors(mesh, topo, uniform_stress(mesh, uniaxial(s, 0.0)), {}, kThickness);
  const std::vector<double> tough(static_cast<std::size_t>(mesh.num_faces()), toughness);
  const std::vector<NodeFracture> nodes =
      evaluate_nodes(mesh, topo, fans, 0, sep, tough, criterion);
  std::vector<double> out;
  for (int k = 0; k < topo.num_nodes(); ++k) {
    const Vec2 p = mesh.X.row(topo.node_vertex[static_cast<std::size_t>(k)]);
    if (p.minCoeff() > 0.1 && p.maxCoeff() < 0.9)
      out.push_back(nodes[static_cast<std::size_t>(k)].ratio);
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(FractureCriterion, TractionGivesTheSameRatioOnFineAndCoarseMeshes) {
  // d·s = 1e-3 m · 2e4 Pa = 20 N/m against a toughness of 25 N/m: ratio 0.8 on any mesh.
  const auto fine = interior_ratios(0.01, 2e4, 25.0, FractureOptions::Criterion::Traction);
  const auto coarse = interior_ratios(0.04, 2e4, 25.0, FractureOptions::Criterion::Traction);
  ASSERT_GT(fine.size(), 1000u);
  ASSERT_GT(coarse.size(), 100u);
  EXPECT_NEAR(median(fine), 0.8, 0.8 * 0.05);
  EXPECT_NEAR(median(coarse), 0.8, 0.8 * 0.05);
  EXPECT_NEAR(median(fine) / median(coarse), 1.0, 0.05);
  // The largest ratio is what decides a crack: it too must agree.
  const double fine_max = *std::max_element(fine.begin(), fine.end());
  const double coarse_max = *std::max_element(coarse.begin(), coarse.end());
  EXPECT_NEAR(fine_max / coarse_max, 1.0, 0.05);
  EXPECT_LT(fine_max, 0.8 * 1.05);
}

TEST(FractureCriterion, ForceRatioShrinksWithTheElements) {
  const auto fine = interior_ratios(0.01, 2e4, 0.01, FractureOptions::Criterion::Force);
  const auto coarse = interior_ratios(0.04, 2e4, 0.01, FractureOptions::Criterion::Force);
  // λ ∝ d·s·h: four times the edge, about four times the ratio.
  EXPECT_GT(median(coarse) / median(fine), 3.0);
  EXPECT_LT(median(coarse) / median(fine), 5.0);
}

}  // namespace
}  // namespace lamina
