// The strength half of the coupled criterion: the stress averaged over a disc of half the
// characteristic length, against toughness / thickness.
#include "lamina/fracture/averaged_strength.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "lamina/fracture/node_tests.hpp"
#include "lamina/scene/scene_io.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

/// A 0.2 m square plate of Table 1 paper with toughness 4 N/m on a uniform mesh of `edge`,
/// with a 6 cm notch from its left edge at mid-height when `notch`.
Scene plate(double edge, bool notch) {
  const std::string notches = notch ? R"([[[0.0, 0.1], [0.06, 0.1]]])" : "[]";
  return parse_scene(R"({"version": 1, "gravity": [0, 0, 0],
    "materials": {"paper": {"toughness": 4}},
    "sheet": {"size": [0.2, 0.2], "notches": )" +
                         notches + R"(, "layers": [{"material": "paper"}]},
    "mesh": {"max_edge": )" +
                         std::to_string(edge) + R"(, "min_edge": )" + std::to_string(edge) +
                         R"(, "adaptive": false}})",
                     "averaged_strength_test.json", test::source_dir() / "tests" / "scenes");
}

SheetData sheet_of(const Scene& scene) {
  TopologyOp op;
  op.kind = TopologyOp::Kind::Refine;
  op.max_edge = scene.mesh.min_edge;
  const double sin_min = std::sin(scene.mesh.min_angle_deg * M_PI / 180.0);
  op.shape_bound_b = sin_min * sin_min;
  op.sizing.h_max = op.sizing.h_min = scene.mesh.min_edge;
  op.sizing.gradation = scene.mesh.gradation;
  return SheetData(scene, std::vector<LayerTextures>(1), {op});
}

/// Stretches the sheet by `strain` along y, nothing along x.
void stretch_y(SheetData& sheet, double strain) {
  for (int n = 0; n < sheet.model.num_nodes(); ++n) sheet.state.x(n, 1) *= 1.0 + strain;
}

TEST(AveragedStrength, AUniformStressAveragesToItselfOnAnyMesh) {
  // Strain ε along y with x held: σ_yy = E·ε/(1 − ν²), the largest principal stress.
  const double strain = 0.01, E = 1.75e6, nu = 0.18, d = 0.25e-3, toughness = 4.0;
  const double expected = E * strain / (1.0 - nu * nu) * d / toughness;
  for (double edge : {0.02, 0.01}) {
    SheetData sheet = sheet_of(plate(edge, false));
    stretch_y(sheet, strain);
    const std::vector<double> ratios = averaged_strength_ratios(sheet, 0);
    ASSERT_EQ(ratios.size(), static_cast<std::size_t>(sheet.layers[0].num_nodes()));
    for (double r : ratios) EXPECT_NEAR(r, expected, 1e-9 * expected) << edge;
  }
}

TEST(AveragedStrength, OneNodeAloneEqualsItsEntryBitForBit) {
  SheetData sheet = sheet_of(plate(0.01, true));
  stretch_y(sheet, 0.01);
  const std::vector<double> ratios = averaged_strength_ratios(sheet, 0);
  for (int n = 0; n < sheet.layers[0].num_nodes(); ++n)
    ASSERT_EQ(averaged_strength_ratio(sheet, 0, n), ratios[static_cast<std::size_t>(n)]) << n;
}

TEST(AveragedStrength, TheRadiusIsHalfTheCharacteristicLength) {
  // "auto" fracture energy: G_c = σ_c²·4 cm / E, so ½·E·G_c/σ_c² = 2 cm whatever the strength.
  SheetData sheet = sheet_of(plate(0.01, false));
  for (int n = 0; n < sheet.layers[0].num_nodes(); n += 7)
    EXPECT_NEAR(averaging_radius(sheet, 0, n), 0.02, 1e-12);
}

TEST(AveragedStrength, ANotchTipsConcentrationIsAveragedAwayAndSoOnFinerMeshes) {
  // At the notch tip the local traction test sees the singular stress over the tip's own
  // wedge, which depends on the mesh; the average over 2 cm is less than half of it and the
  // same on both meshes (0.565 on each when this was written).
  double averaged_coarse = 0.0, averaged_fine = 0.0, local_coarse = 0.0, local_fine = 0.0;
  for (double edge : {0.01, 0.005}) {
    SheetData sheet = sheet_of(plate(edge, true));
    stretch_y(sheet, 0.005);
    const std::vector<double> averaged = averaged_strength_ratios(sheet, 0);
    const std::vector<NodeFracture> local =
        fracture_tests(sheet, 0, FractureOptions::Criterion::Traction);
    for (int n = 0; n < sheet.layers[0].num_nodes(); ++n) {
      if (local[static_cast<std::size_t>(n)].path.origin != Vec2(0.06, 0.1)) continue;
      (edge > 0.007 ? averaged_coarse : averaged_fine) = averaged[static_cast<std::size_t>(n)];
      (edge > 0.007 ? local_coarse : local_fine) = local[static_cast<std::size_t>(n)].ratio;
    }
  }
  ASSERT_GT(local_coarse, 0.0);
  ASSERT_GT(local_fine, 0.0);
  std::printf("notch tip: local %.3f / %.3f, averaged %.3f / %.3f (1 cm / 5 mm)\n", local_coarse,
              local_fine, averaged_coarse, averaged_fine);
  EXPECT_LT(averaged_coarse, 0.8 * local_coarse);
  EXPECT_LT(averaged_fine, 0.8 * local_fine);
  EXPECT_NEAR(averaged_fine, averaged_coarse, 0.1 * averaged_coarse);
}

}  // namespace
}  // namespace lamina
