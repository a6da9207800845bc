// A minimal scene resolves to the defaults of scene.hpp, which are the paper's Table 1.
#include <gtest/gtest.h>

#include "lamina/geometry/polygon.hpp"
#include "lamina/scene/scene_io.hpp"

namespace lamina {
namespace {

const char* kMinimal = R"({"version":1,"materials":{"paper":{}},"sheet":{"size":[1,1]}})";

TEST(SceneDefaults, MinimalSceneGetsTableOneMaterial) {
  const Scene s = parse_scene(kMinimal, "minimal.json", "/tmp");
  ASSERT_EQ(s.materials.size(), 1u);
  const Material& m = s.materials.at("paper");
  EXPECT_EQ(m.name, "paper");
  // Table 1 ranges: ρ ∈ [700, 1200], E ∈ [1.5e6, 2e6], ν ∈ [0.15, 0.2], d ∈ [0.2, 0.3] mm,
  // α ∈ [0.4, 0.5], β ∈ [0.05, 0.1], γ ∈ [0.9, 0.9995]; the defaults sit inside them.
  EXPECT_DOUBLE_EQ(m.density, 800.0);
  EXPECT_DOUBLE_EQ(m.youngs_modulus, 1.75e6);
  EXPECT_DOUBLE_EQ(m.poisson_ratio, 0.18);
  EXPECT_DOUBLE_EQ(m.thickness, 0.25e-3);
  EXPECT_DOUBLE_EQ(m.rayleigh_alpha, 0.45);
  EXPECT_DOUBLE_EQ(m.rayleigh_beta, 0.002);  // below Table 1 on purpose: docs/dynamics.md
  EXPECT_DOUBLE_EQ(m.air_drag, 0.999);
  EXPECT_FALSE(m.bending_stiffness.has_value());
  EXPECT_DOUBLE_EQ(m.toughness, 15.0);  // N/m: Table 1 paper cracks at about 3.4 % strain
  EXPECT_EQ(m.toughness_texture.kind, Texture::Kind::None);
  // "auto": G_c = σ_c²·ℓ/E with paper's ℓ_ch = 4 cm (5 GPa, 35 MPa, 10 kJ/m²); with E 1.75 MPa
  // and the strength 15 N/m / 0.25 mm = 60 kPa, 82.3 J/m².
  EXPECT_FALSE(m.fracture_energy.has_value());
  EXPECT_NEAR(fracture_energy_of(m, m.toughness), 82.2857, 1e-4);
  EXPECT_NEAR(fracture_energy_of(m, 2.0 * m.toughness), 4.0 * 82.2857, 1e-3);
  EXPECT_EQ(m.fracture_energy_texture.kind, Texture::Kind::None);
  EXPECT_EQ(m.anisotropy.angle_texture.kind, Texture::Kind::None);
  EXPECT_EQ(m.anisotropy.scales, Vec2(1, 1));
}

TEST(SceneDefaults, MinimalSceneGetsSectionDefaults) {
  const Scene s = parse_scene(kMinimal, "minimal.json", "/tmp");
  EXPECT_EQ(s.version, 1);
  EXPECT_EQ(s.name, "minimal");  // the file's stem
  EXPECT_EQ(s.seed, 0u);
  EXPECT_DOUBLE_EQ(s.time.fps, 30.0);
  EXPECT_EQ(s.time.substeps, 10);
  EXPECT_EQ(s.time.frames, 100);
  EXPECT_DOUBLE_EQ(s.time.dt(), 1.0 / 300.0);
  EXPECT_EQ(s.gravity, Vec3(0, 0, -9.81));
  // Layers: one layer of the only material, Table 1's Δ and k.
  ASSERT_EQ(s.sheet.layers.size(), 1u);
  EXPECT_EQ(s.sheet.layers[0].material, "paper");
  EXPECT_EQ(s.sheet.layers[0].color, Layer{}.color);
  EXPECT_DOUBLE_EQ(s.sheet.layer_gap, 0.15e-3);
  EXPECT_DOUBLE_EQ(s.sheet.spring_stiffness, 2e4);
  EXPECT_DOUBLE_EQ(s.sheet.spring_break, 1.2);
  EXPECT_EQ(s.sheet.spring_limit, Vec2(0.8, 1.2));
  EXPECT_TRUE(s.sheet.holes.empty());
  EXPECT_TRUE(s.sheet.notches.empty());
  EXPECT_EQ(s.sheet.placement.origin, Vec3::Zero());
  EXPECT_TRUE(s.mesh.adaptive);
  EXPECT_FALSE(s.mesh.remesh);
  EXPECT_TRUE(s.mesh.coarsen);
  EXPECT_DOUBLE_EQ(s.mesh.max_edge, 0.04);
  EXPECT_DOUBLE_EQ(s.mesh.min_edge, 0.01);
  EXPECT_DOUBLE_EQ(s.mesh.min_angle_deg, 20.7);
  EXPECT_DOUBLE_EQ(s.mesh.refine_fraction, 0.8);
  EXPECT_TRUE(s.fracture.enabled);
  EXPECT_TRUE(s.fracture.relaxation);
  EXPECT_EQ(s.fracture.criterion, FractureOptions::Criterion::Energy);
  EXPECT_EQ(s.fracture.cut_every, FractureOptions::CutEvery::Substep);
  EXPECT_EQ(s.fracture.max_crack_speed, 0.0);
  EXPECT_DOUBLE_EQ(s.fracture.relaxation_radius, 0.0);
  EXPECT_DOUBLE_EQ(s.fracture.min_vertex_distance, 0.001);
  EXPECT_DOUBLE_EQ(s.fracture.snap_fraction, 0.0);
  EXPECT_DOUBLE_EQ(s.fracture.min_crack_angle_deg, 11.25);
  EXPECT_EQ(s.solver.bending, SolverOptions::Bending::Implicit);
  EXPECT_EQ(s.solver.coarse_space, SolverOptions::CoarseSpace::Translations);
  EXPECT_FALSE(s.solver.reuse_coarse_levels);
  EXPECT_EQ(s.solver.strain_limit, Vec2(0.9, 1.1));
  EXPECT_TRUE(s.handles.empty());
  EXPECT_TRUE(s.obstacles.empty());
  EXPECT_FALSE(s.camera.set);
  EXPECT_EQ(s.output.every, 1);
  EXPECT_EQ(s.output.formats, std::vector<std::string>{"ply"});
  EXPECT_EQ(s.output.checkpoint_every, 10);
  EXPECT_EQ(s.directory, "/tmp");
}

TEST(SceneDefaults, SizeMeansTheCounterClockwiseRectangle) {
  const Scene s = parse_scene(R"({"version":1,"materials":{"paper":{}},"sheet":{"size":[2,0.5]}})",
                              "s.json", "/tmp");
  const std::vector<Vec2> expected{Vec2(0, 0), Vec2(2, 0), Vec2(2, 0.5), Vec2(0, 0.5)};
  EXPECT_EQ(s.sheet.outline, expected);
  EXPECT_DOUBLE_EQ(signed_area(s.sheet.outline), 1.0);
}

TEST(SceneDefaults, ClockwiseOutlineIsReordered) {
  const Scene s = parse_scene(
      R"({"version":1,"materials":{"paper":{}},
          "sheet":{"outline":[[0,0],[0,1],[1,1],[1,0]], "holes":[[[0.2,0.2],[0.2,0.4],[0.4,0.4]]]}})",
      "s.json", "/tmp");
  EXPECT_DOUBLE_EQ(signed_area(s.sheet.outline), 1.0);
  EXPECT_GT(signed_area(s.sheet.holes[0]), 0.0);
}

TEST(SceneDefaults, ComputedAndAlternativeForms) {
  const Scene s = parse_scene(R"({"version":1,"name":"x",
      "materials":{"paper":{"bending_stiffness":0.002},"foil":{"bending_stiffness":"auto"}},
      "sheet":{"size":[1,1],"layers":[{"material":"paper","color":"#ff8000"},{"material":"foil"}]},
      "handles":[{"region":{"circle":{"center":[0,0.5],"radius":0.1}},"layers":[1]},
                 {"region":{"box":[[0.9,0],[1,1]]},"layers":"all",
                  "keyframes":[{"t":0},{"t":1,"translate":[0.1,0,0],"pivot":[1,0.5,0]}]}],
      "obstacles":[{"type":"plane","point":[0,0,-1],"normal":[0,0,2]}],
      "camera":{"eye":[0,-3,1]}})",
                              "s.json", "/tmp");
  EXPECT_EQ(s.materials.at("paper").bending_stiffness, 0.002);
  EXPECT_FALSE(s.materials.at("foil").bending_stiffness.has_value());
  EXPECT_TRUE(s.sheet.layers[0].color.isApprox(Vec3(1.0, 128.0 / 255.0, 0.0)));
  EXPECT_EQ(s.handles[0].region.kind, Region::Kind::Circle);
  EXPECT_EQ(s.handles[0].layers, std::vector<int>{1});
  EXPECT_EQ(s.handles[1].region.kind, Region::Kind::Box);
  EXPECT_TRUE(s.handles[1].layers.empty());
  EXPECT_FALSE(s.handles[1].keyframes[0].pivot.has_value());
  EXPECT_EQ(*s.handles[1].keyframes[1].pivot, Vec3(1, 0.5, 0));
  EXPECT_EQ(s.obstacles[0].normal, Vec3(0, 0, 1));  // normalised
  EXPECT_TRUE(s.camera.set);
  EXPECT_EQ(s.camera.eye, Vec3(0, -3, 1));
  EXPECT_EQ(s.camera.target, Camera{}.target);
}

}  // namespace
}  // namespace lamina
