// docs/scene.md is generated from the field table; this keeps the committed page current.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "lamina/scene/scene_schema.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

TEST(SceneDocs, CommittedReferenceMatchesTheFieldTable) {
  std::ifstream in(test::source_dir() / "docs" / "scene.md");
  ASSERT_TRUE(in) << "docs/scene.md is missing";
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), scene_reference_markdown())
      << "regenerate it: build/release/lamina schema --markdown > docs/scene.md";
}

}  // namespace
}  // namespace lamina
