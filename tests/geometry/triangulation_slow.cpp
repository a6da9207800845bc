// Meshing at a fine uniform size: a measurement of CGAL refinement speed and a check that
// the shape bound holds on a large mesh.
#include <gtest/gtest.h>

#include <chrono>
#include <iostream>

#include "geometry/mesh_fixtures.hpp"
#include "lamina/geometry/triangulation.hpp"
#include "lamina/mesh/invariants.hpp"
#include "lamina/mesh/layer_topology.hpp"

namespace lamina {
namespace {

TEST(TriangulationSlow, MeshesAUnitSquareAtOneCentimetre) {
  const auto start = std::chrono::steady_clock::now();
  Triangulation t(test::unit_square(), 1);
  RefineOptions opt;
  opt.max_edge = 0.01;
  t.refine(opt);
  const MaterialMesh m = t.extract();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // A measurement, not a pass/fail criterion (STYLE habit 9).
  std::cout << "unit square at max_edge 0.01: " << m.num_faces() << " triangles, "
            << m.num_vertices() << " vertices, min angle " << m.min_angle_deg() << "°, " << seconds
            << " s (mesh + extract)\n";
  EXPECT_GE(m.min_angle_deg(), 20.7);
  EXPECT_LE(m.max_edge_length(), 0.01);
  EXPECT_GE(m.num_faces(), 23094);  // 1 / (√3/4 · 0.01²)
  EXPECT_NEAR(m.total_area(), 1.0, 1e-12);
  const InvariantReport r = check_material_mesh(m, 1, 1.0);
  EXPECT_TRUE(r.ok()) << r.summary();
  EXPECT_EQ(build_layer_topology(m, 0).num_nodes(), m.num_vertices());

  // The graded mesh of the fast test (h_min 0.01 at the centre) needs far fewer triangles.
  Triangulation graded(test::unit_square(), 1);
  opt.max_edge = 0.2;
  graded.refine(
      opt, [](const Vec2& p) { return std::min(0.2, 0.01 + 0.5 * (p - Vec2(0.5, 0.5)).norm()); });
  const int graded_faces = graded.extract().num_faces();
  std::cout << "graded to 0.01 at the centre: " << graded_faces << " triangles\n";
  EXPECT_LT(graded_faces * 20, m.num_faces());
}

}  // namespace
}  // namespace lamina
