// scene → JSON → scene gives back the same scene, and `--set` overrides reach every kind of
// value.
#include <gtest/gtest.h>

#include <fstream>

#include "lamina/core/error.hpp"
#include "lamina/scene/scene_io.hpp"
#include "scene/scene_test_data.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

using nlohmann::json;

const char* kMinimal = R"({"version":1,"materials":{"paper":{}},"sheet":{"size":[1,1]}})";

TEST(SceneRoundTrip, EveryFieldWithANonDefaultValueSurvives) {
  const auto dir = test::fresh_dir("scene_roundtrip_full");
  const json full = test::full_scene_json(dir);
  const Scene s = parse_scene(full.dump(2), "full.json", dir);
  // The canonical form written out is exactly the input: nothing dropped, nothing added.
  EXPECT_EQ(scene_to_json(s), full) << scene_to_json(s).dump(2);
  // Spot checks on the struct itself, one per kind of value.
  EXPECT_EQ(s.seed, 18446744073709551615ull);
  EXPECT_EQ(s.materials.at("paper").toughness_texture.kind, Texture::Kind::Image);
  EXPECT_EQ(s.materials.at("paper").toughness_texture.image, (dir / "fibres.png").string());
  EXPECT_EQ(s.materials.at("paper").fracture_energy, 25.0);
  EXPECT_EQ(s.fracture.cut_every, FractureOptions::CutEvery::Frame);
  EXPECT_DOUBLE_EQ(s.fracture.max_crack_speed, 12.5);
  EXPECT_EQ(s.materials.at("leather").fracture_energy_texture.kind, Texture::Kind::Noise);
  EXPECT_EQ(s.materials.at("paper").anisotropy.angle_texture.kind, Texture::Kind::Noise);
  EXPECT_DOUBLE_EQ(s.materials.at("paper").anisotropy.angle_texture.noise_amplitude, 0.3);
  EXPECT_EQ(s.obstacles.at(3).type, Obstacle::Type::Mesh);
  EXPECT_EQ(s.obstacles.at(3).path, (dir / "bowl.obj").string());
  EXPECT_EQ(s.solver.bending, SolverOptions::Bending::Explicit);
  EXPECT_EQ(s.solver.coarse_space, SolverOptions::CoarseSpace::Rotations);
  EXPECT_TRUE(s.solver.reuse_coarse_levels);
  EXPECT_EQ(s.handles.at(0).layers, (std::vector<int>{0, 1}));
}

TEST(SceneRoundTrip, ParseOfWrittenSceneIsEqual) {
  const auto dir = test::fresh_dir("scene_roundtrip_again");
  for (const std::string& text : {std::string(kMinimal), test::full_scene_json(dir).dump()}) {
    const Scene a = parse_scene(text, "a.json", dir);
    const json ja = scene_to_json(a);
    const Scene b = parse_scene(ja.dump(), "b.json", "/somewhere/else");
    EXPECT_EQ(scene_to_json(b), ja);
    EXPECT_EQ(b.name, a.name);
    EXPECT_EQ(b.sheet.outline, a.sheet.outline);
    EXPECT_EQ(b.sheet.layers.size(), a.sheet.layers.size());
    EXPECT_EQ(b.camera.set, a.camera.set);
  }
}

TEST(SceneRoundTrip, WrittenMinimalSceneSpellsOutEveryDefault) {
  const json j = scene_to_json(parse_scene(kMinimal, "minimal.json", "/tmp"));
  EXPECT_EQ(j.at("name"), "minimal");
  EXPECT_EQ(j.at("materials").at("paper").at("bending_stiffness"), "auto");
  EXPECT_EQ(j.at("materials").at("paper").at("density"), 800.0);
  EXPECT_EQ(j.at("sheet").at("outline"), json::parse("[[0,0],[1,0],[1,1],[0,1]]"));
  EXPECT_FALSE(j.at("sheet").contains("size"));
  EXPECT_EQ(j.at("sheet").at("layers").at(0).at("material"), "paper");
  EXPECT_EQ(j.at("mesh").at("min_angle_deg"), 20.7);
  EXPECT_EQ(j.at("solver").at("bending"), "implicit");
  EXPECT_FALSE(j.contains("camera"));  // unset: the renderer frames the run
  EXPECT_FALSE(j.at("materials").at("paper").contains("toughness_texture"));
  // Keys come out sorted, so the dump is the same every time.
  EXPECT_EQ(j.dump(), scene_to_json(parse_scene(kMinimal, "minimal.json", "/tmp")).dump());
}

TEST(SceneRoundTrip, RelativePathsResolveAgainstTheSceneFolder) {
  const auto dir = test::fresh_dir("scene_relative_paths");
  std::filesystem::create_directories(dir / "tex");
  std::ofstream(dir / "tex" / "grain.png") << "png";
  std::ofstream(dir / "ball.obj") << "v 0 0 0\n";
  const std::string text = R"({"version":1,"sheet":{"size":[1,1]},
      "materials":{"paper":{"toughness_texture":{"image":"tex/../tex/grain.png"}}},
      "obstacles":[{"type":"mesh","path":"ball.obj"}]})";
  std::ofstream(dir / "scene.json") << text;
  const Scene s = load_scene(dir / "scene.json");
  EXPECT_EQ(s.materials.at("paper").toughness_texture.image, (dir / "tex" / "grain.png").string());
  EXPECT_EQ(s.obstacles.at(0).path, (dir / "ball.obj").string());
  EXPECT_EQ(s.directory, dir.string());
  EXPECT_EQ(s.name, "scene");
}

const char* kTwoLayers = R"({"version":1,"name":"base",
    "materials":{"paper":{},"foil":{"density":2700}},
    "sheet":{"outline":[[0,0],[1,0],[1,1],[0,1]],
             "layers":[{"material":"paper"},{"material":"paper"}]},
    "handles":[{"region":{"circle":{"center":[0,0],"radius":0.1}}}]})";

TEST(SceneOverrides, ReachBooleansNumbersNestedKeysAndArrayElements) {
  const Scene s =
      parse_scene(kTwoLayers, "two.json", "/tmp",
                  {"mesh.adaptive=false", "time.frames=5", "sheet.layers.1.material=foil",
                   "materials.paper.density=900", "handles.0.region.circle.radius=0.25",
                   "name=run2", "output.formats=[\"ply\",\"vtu\"]", "mesh.min_edge=0.02"});
  EXPECT_FALSE(s.mesh.adaptive);
  EXPECT_EQ(s.time.frames, 5);
  EXPECT_EQ(s.sheet.layers[1].material, "foil");  // not JSON, so taken as a string
  EXPECT_EQ(s.sheet.layers[0].material, "paper");
  EXPECT_DOUBLE_EQ(s.materials.at("paper").density, 900);
  EXPECT_DOUBLE_EQ(s.handles[0].region.radius, 0.25);
  EXPECT_EQ(s.name, "run2");
  EXPECT_EQ(s.output.formats, (std::vector<std::string>{"ply", "vtu"}));
}

TEST(SceneOverrides, CreateMissingSectionsAndAppendElements) {
  const Scene s = parse_scene(kMinimal, "m.json", "/tmp",
                              {"camera.fov_deg=60", "sheet.layers.0.material=paper",
                               "sheet.layers.1.material=paper", "sheet.size=[2,1]"});
  EXPECT_TRUE(s.camera.set);
  EXPECT_DOUBLE_EQ(s.camera.fov_deg, 60);
  EXPECT_EQ(s.sheet.layers.size(), 2u);
  EXPECT_EQ(s.sheet.outline[2], Vec2(2, 1));
}

TEST(SceneOverrides, OneOfAnExclusivePairReplacesTheOther) {
  const Scene s = parse_scene(kTwoLayers, "two.json", "/tmp", {"sheet.size=[3,1]"});
  EXPECT_EQ(s.sheet.outline[1], Vec2(3, 0));
  const Scene t =
      parse_scene(kTwoLayers, "two.json", "/tmp", {"handles.0.region.box=[[0,0],[0.1,0.1]]"});
  EXPECT_EQ(t.handles[0].region.kind, Region::Kind::Box);
}

void expect_usage_error(const std::string& override_text) {
  try {
    parse_scene(kTwoLayers, "two.json", "/tmp", {override_text});
    ADD_FAILURE() << override_text << " was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Usage) << e.what();
    EXPECT_EQ(e.where(), "--set " + override_text);
  }
}

TEST(SceneOverrides, PathsOutsideTheSchemaAreErrors) {
  expect_usage_error("mesh.adaptiv=false");          // unknown key
  expect_usage_error("bogus=1");                     // unknown section
  expect_usage_error("materials.paper.densty=1");    // unknown key below a map
  expect_usage_error("sheet.layers.7.material=x");   // index past the end
  expect_usage_error("sheet.layers.first.color=x");  // not an index
  expect_usage_error("mesh.adaptive.deep=1");        // inside a leaf
  expect_usage_error("mesh..adaptive=1");            // empty name
  expect_usage_error("mesh.adaptive");               // no value
}

TEST(SceneOverrides, ValuesAreStillValidated) {
  try {
    parse_scene(kTwoLayers, "two.json", "/tmp", {"mesh.adaptive=maybe"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_code(), 65);
    EXPECT_EQ(e.where(), "two.json:/mesh/adaptive");
    EXPECT_NE(std::string(e.what()).find("got \"maybe\", expected true or false"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace lamina
