// Every scene in tests/scenes/bad/ must be refused with the right exit code, and the error
// must say where: the JSON pointer of the offending value, LINE:COLUMN for broken JSON, and
// both for a number too large for a double.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "lamina/core/error.hpp"
#include "lamina/scene/scene_io.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

struct BadScene {
  const char* name;     ///< tests/scenes/bad/NAME.json
  int exit_code;        ///< Error::exit_code()
  const char* locator;  ///< JSON pointer, "LINE:COLUMN", "LINE:COLUMN:/pointer", or "" for
                        ///< the document itself
};

constexpr int kInvalid = 65;
constexpr int kMissing = 66;

// One row per file in tests/scenes/bad/ (a test checks that none is left out).
const std::vector<BadScene> kBadScenes = {
    // Broken JSON: located by line and column.
    {"syntax_error", kInvalid, "4:3"},
    {"unterminated_string", kInvalid, "3:11"},
    // A number that overflows a double parses as JSON, so it also has a pointer.
    {"number_overflow", kInvalid, "3:40:/materials/paper/density"},
    {"number_overflow_in_array", kInvalid, "9:51:/handles/1/keyframes/0/translate/2"},
    {"deep_nesting", kInvalid, "1:142"},
    {"duplicate_key", kInvalid, "/mesh/max_edge"},
    // Document shape and top level.
    {"root_not_object", kInvalid, ""},
    {"missing_version", kInvalid, ""},
    {"version_2", kInvalid, "/version"},
    {"unknown_top_key", kInvalid, "/gravty"},
    {"bad_scene_name", kInvalid, "/name"},
    {"negative_seed", kInvalid, "/seed"},
    // time
    {"wrong_type_fps", kInvalid, "/time/fps"},
    {"substeps_fraction", kInvalid, "/time/substeps"},
    {"frames_zero", kInvalid, "/time/frames"},
    // materials
    {"no_materials", kInvalid, "/materials"},
    {"negative_youngs_modulus", kInvalid, "/materials/paper/youngs_modulus"},
    {"poisson_ratio_half", kInvalid, "/materials/paper/poisson_ratio"},
    {"air_drag_zero", kInvalid, "/materials/paper/air_drag"},
    {"bending_stiffness_word", kInvalid, "/materials/paper/bending_stiffness"},
    {"unknown_material_key", kInvalid, "/materials/paper/densty"},
    {"texture_image_and_noise", kInvalid, "/materials/paper/toughness_texture/noise"},
    {"missing_texture", kMissing, "/materials/paper/toughness_texture/image"},
    // sheet
    {"outline_and_size", kInvalid, "/sheet/size"},
    {"no_outline", kInvalid, "/sheet"},
    {"outline_two_points", kInvalid, "/sheet/outline"},
    {"self_intersecting_outline", kInvalid, "/sheet/outline"},
    {"zero_area_outline", kInvalid, "/sheet/outline"},
    {"hole_outside_sheet", kInvalid, "/sheet/holes/0/1"},
    {"holes_overlap", kInvalid, "/sheet/holes/1"},
    {"notch_outside", kInvalid, "/sheet/notches/0/1"},
    {"notch_zero_length", kInvalid, "/sheet/notches/0"},
    {"spring_break_one", kInvalid, "/sheet/spring_break"},
    {"bad_color", kInvalid, "/sheet/layers/0/color"},
    {"unknown_layer_material", kInvalid, "/sheet/layers/1/material"},
    {"layers_needed", kInvalid, "/sheet"},
    {"too_many_layers", kInvalid, "/sheet/layers"},
    // Every vertex of the hole is inside the U-shaped outline; its edges cross the gap.
    {"hole_across_concave_outline", kInvalid, "/sheet/holes/0"},
    // handles
    {"handle_outside", kInvalid, "/handles/0/region"},
    {"handle_circle_outside", kInvalid, "/handles/0/region"},
    {"handle_bad_layer_index", kInvalid, "/handles/0/layers/0"},
    {"unknown_region_kind", kInvalid, "/handles/0/region/triangle"},
    {"unknown_keyframe_key", kInvalid, "/handles/0/keyframes/0/translation"},
    {"unsorted_keyframes", kInvalid, "/handles/0/keyframes/1/t"},
    {"negative_keyframe_time", kInvalid, "/handles/0/keyframes/0/t"},
    // mesh and solver
    {"min_edge_above_max_edge", kInvalid, "/mesh/min_edge"},
    {"triangle_bomb", kInvalid, "/mesh/min_edge"},
    {"adaptive_triangle_bomb", kInvalid, "/mesh/max_edge"},
    {"refine_outside", kInvalid, "/mesh/refine/0"},
    {"refine_box_inverted", kInvalid, "/mesh/refine/0/box"},
    // 0.28 m² of the sheet at 0.2 mm: 16 M triangles, where max_edge alone gives 1 400.
    {"refine_triangle_bomb", kInvalid, "/mesh/refine"},
    {"strain_limit_inverted", kInvalid, "/solver/strain_limit"},
    {"unknown_bending_scheme", kInvalid, "/solver/bending"},
    // obstacles
    {"plane_zero_normal", kInvalid, "/obstacles/0/normal"},
    {"radius_on_plane", kInvalid, "/obstacles/0/radius"},
    {"dynamic_with_keyframes", kInvalid, "/obstacles/0/keyframes"},
    {"dynamic_zero_mass", kInvalid, "/obstacles/0/mass"},
    {"missing_obj", kMissing, "/obstacles/0/path"},
    {"mesh_obstacle_without_path", kInvalid, "/obstacles/1"},
    {"unsorted_obstacle_keyframes", kInvalid, "/obstacles/0/keyframes/2/t"},
    // camera
    {"camera_target_at_eye", kInvalid, "/camera/target"},
    {"camera_up_along_view", kInvalid, "/camera/up"},
    // output
    {"formats_without_ply", kInvalid, "/output/formats"},
    {"unknown_format", kInvalid, "/output/formats/1"},
};

std::filesystem::path bad_dir() { return test::source_dir() / "tests" / "scenes" / "bad"; }

// Names the row in test listings (instead of its bytes).
void PrintTo(const BadScene& bad, std::ostream* os) { *os << bad.name; }

class BadSceneTest : public ::testing::TestWithParam<BadScene> {};

TEST_P(BadSceneTest, IsRefusedWithExitCodeAndLocation) {
  const BadScene& bad = GetParam();
  const std::filesystem::path path = bad_dir() / (std::string(bad.name) + ".json");
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  try {
    load_scene(path);
    FAIL() << bad.name << " was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_code(), bad.exit_code) << e.what();
    const std::string locator = bad.locator;
    const std::string where = locator.empty() ? path.string() : path.string() + ":" + locator;
    EXPECT_EQ(e.where(), where) << e.what();
    EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
    // The message says what was found or what is missing, and what was expected.
    const std::string what = e.what();
    EXPECT_TRUE(what.find("expected") != std::string::npos ||
                what.find("invalid JSON") != std::string::npos ||
                what.find("does not exist") != std::string::npos ||
                what.find("missing") != std::string::npos)
        << what;
  }
}

INSTANTIATE_TEST_SUITE_P(Files, BadSceneTest, ::testing::ValuesIn(kBadScenes),
                         [](const ::testing::TestParamInfo<BadScene>& info) {
                           return std::string(info.param.name);
                         });

TEST(BadScenes, TableCoversEveryFileAndMoreThan25) {
  std::set<std::string> listed;
  for (const BadScene& bad : kBadScenes) EXPECT_TRUE(listed.insert(bad.name).second) << bad.name;
  std::set<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(bad_dir()))
    if (entry.path().extension() == ".json") files.insert(entry.path().stem().string());
  EXPECT_EQ(files, listed);
  EXPECT_GE(listed.size(), 25u);
}

TEST(BadScenes, MissingSceneFileIsMissingInput) {
  const std::filesystem::path path = bad_dir() / "no_such_scene.json";
  try {
    load_scene(path);
    FAIL() << "a missing file was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.exit_code(), kMissing);
    EXPECT_EQ(e.where(), path.string());
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos) << e.what();
  }
}

TEST(BadScenes, MessagesNameTheValueAndTheExpectation) {
  try {
    parse_scene(
        R"({"version":1,"materials":{"paper":{"youngs_modulus":-3}},"sheet":{"size":[1,1]}})",
        "scene.json", ".");
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "scene.json:/materials/paper/youngs_modulus: got -3, expected a number > 0");
  }
}

TEST(BadScenes, NumberOverflowNamesItsPointerAndItsLineAndColumn) {
  struct Case {
    const char* text;
    const char* what;
  };
  const std::vector<Case> cases = {
      // In a nested object.
      {"{\"version\":1,\n "
       "\"materials\":{\"paper\":{\"thickness\":1e400}},\"sheet\":{\"size\":[1,1]}}",
       "scene.json:2:36:/materials/paper/thickness: got 1e400, expected a finite number (it "
       "overflows a double)"},
      // In an array element of the second handle, after the first was read whole.
      {R"({"version":1,"materials":{"paper":{}},"sheet":{"size":[1,1]},"handles":[)"
       R"({"region":{"box":[[0,0],[0.1,1]]},"keyframes":[{"t":0,"translate":[0,0,0]}]},)"
       R"({"region":{"box":[[0.9,0],[1,1]]},"keyframes":[{"t":0,"translate":[1,2,-1e999]}]}]})",
       "scene.json:1:221:/handles/1/keyframes/0/translate/2: got -1e999, expected a finite "
       "number (it overflows a double)"},
      // A key that needs escaping in a pointer.
      {R"({"materials":{"a/b~c":{"density":[1E+309]}}})",
       "scene.json:1:35:/materials/a~1b~0c/density/0: got 1E+309, expected a finite number (it "
       "overflows a double)"},
      // The document itself: there is no pointer to name, only the place.
      {"  1e400", "scene.json:1:3: got 1e400, expected a finite number (it overflows a double)"},
  };
  for (const Case& c : cases) {
    try {
      parse_scene(c.text, "scene.json", ".");
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const Error& e) {
      EXPECT_EQ(e.exit_code(), kInvalid) << e.what();
      EXPECT_STREQ(e.what(), c.what);
    }
  }
}

TEST(BadScenes, ErrorsFromOverridesSaySo) {
  try {
    parse_scene(R"({"version":1,"materials":{"paper":{}},"sheet":{"size":[1,1]}})", "scene.json",
                ".", {"time.frames=-5"});
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "scene.json:/time/frames");
    EXPECT_NE(std::string(e.what()).find("--set time.frames=-5"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lamina
