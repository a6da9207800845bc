// Every scene shipped in scenes/ loads, is named after its file (so `lamina run` writes it to
// out/<file name>), and finds the textures it names.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "lamina/scene/scene_io.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

TEST(ShippedScenes, EachLoadsAndIsNamedAfterItsFile) {
  std::set<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(test::source_dir() / "scenes")) {
    if (e.path().extension() != ".json") continue;
    SCOPED_TRACE(e.path().string());
    Scene s;
    ASSERT_NO_THROW(s = load_scene(e.path()));
    EXPECT_EQ(s.name, e.path().stem().string());
    for (const Layer& l : s.sheet.layers)
      if (!l.texture.image.empty())
        EXPECT_TRUE(std::filesystem::exists(l.texture.image)) << l.texture.image;
    names.insert(s.name);
  }
  // The paper's examples are among them.
  for (const char* example : {"ball_penetration", "paper_two_layer", "foil_tear"})
    EXPECT_EQ(names.count(example), 1u) << example;
}

}  // namespace
}  // namespace lamina
