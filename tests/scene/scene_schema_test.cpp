// The reference (scene_schema, the Markdown page) lists exactly the keys parsing accepts.
#include <gtest/gtest.h>

#include <set>

#include "lamina/core/error.hpp"
#include "lamina/scene/scene_io.hpp"
#include "scene/scene_test_data.hpp"
#include "support/test_support.hpp"

namespace lamina {
namespace {

using nlohmann::json;

// Dotted paths of every key the schema describes: arrays as "[]", map entries as "NAME".
void schema_paths(const json& node, const std::string& prefix, std::set<std::string>& out) {
  const std::string type = node.value("type", std::string());
  if (type == "object") {
    for (const json& f : node.at("fields")) {
      const std::string path =
          prefix + (prefix.empty() ? "" : ".") + f.at("key").get<std::string>();
      out.insert(path);
      schema_paths(f, path, out);
    }
  } else if (type == "array") {
    schema_paths(node.at("items"), prefix + "[]", out);
  } else if (type == "map") {
    schema_paths(node.at("values"), prefix + ".NAME", out);
  }
}

// The same paths taken from a scene document, guided by the schema so that arrays of
// numbers (points) are not mistaken for nested values.
void document_paths(const json& doc, const json& node, const std::string& prefix,
                    std::set<std::string>& out) {
  const std::string type = node.value("type", std::string());
  if (type == "object" && doc.is_object()) {
    for (const auto& [key, value] : doc.items()) {
      const std::string path = prefix + (prefix.empty() ? "" : ".") + key;
      out.insert(path);
      const json& fields = node.at("fields");
      for (const json& f : fields)
        if (f.at("key") == key) document_paths(value, f, path, out);
    }
  } else if (type == "array" && doc.is_array()) {
    for (const json& item : doc) document_paths(item, node.at("items"), prefix + "[]", out);
  } else if (type == "map" && doc.is_object()) {
    for (const auto& [name, value] : doc.items())
      document_paths(value, node.at("values"), prefix + ".NAME", out);
  }
}

TEST(SceneSchema, DescribesEveryAcceptedKeyAndNoOther) {
  const json schema = scene_schema();
  std::set<std::string> described;
  schema_paths(schema, "", described);

  // The full scene uses every key of the canonical form, which has no `size` (written as the
  // outline).
  const auto dir = test::fresh_dir("scene_schema_full");
  json full = test::full_scene_json(dir);
  ASSERT_NO_THROW(parse_scene(full.dump(), "full.json", dir));
  std::set<std::string> used;
  document_paths(full, schema, "", used);
  described.erase("sheet.size");
  for (const std::string& path : described) EXPECT_TRUE(used.count(path)) << "not used: " << path;
  for (const std::string& path : used)
    EXPECT_TRUE(described.count(path)) << "not described: " << path;

  // And every described key is accepted by the parser (a key outside the table is not).
  EXPECT_THROW(parse_scene(R"({"version":1,"materials":{"paper":{}},"sheet":{"size":[1,1]},
                               "mesh":{"not_in_schema":1}})",
                           "s.json", dir),
               Error);
}

TEST(SceneSchema, EveryFieldHasTypeDocAndDefaultOrReason) {
  std::function<void(const json&, const std::string&)> visit = [&](const json& node,
                                                                   const std::string& path) {
    if (node.value("type", "") == "object")
      for (const json& f : node.at("fields")) {
        const std::string key = path + "." + f.at("key").get<std::string>();
        EXPECT_TRUE(f.contains("type")) << key;
        EXPECT_FALSE(f.value("doc", "").empty()) << key;
        EXPECT_TRUE(f.contains("default") || f.contains("default_note") ||
                    f.value("required", false) || f.contains("alternatives"))
            << key;
        visit(f, key);
      }
    if (node.value("type", "") == "array") visit(node.at("items"), path + "[]");
    if (node.value("type", "") == "map") visit(node.at("values"), path + ".NAME");
  };
  visit(scene_schema(), "");
}

TEST(SceneSchema, DefaultsInTheSchemaAreTheParsedDefaults) {
  const json schema = scene_schema();
  const json written = scene_to_json(parse_scene(
      R"({"version":1,"materials":{"paper":{}},"sheet":{"size":[1,1]}})", "s.json", "/tmp"));
  auto section = [&](const std::string& key) -> const json& {
    for (const json& f : schema.at("fields"))
      if (f.at("key") == key) return f;
    throw std::runtime_error(key);
  };
  for (const char* key : {"time", "mesh", "fracture", "solver", "contact", "output"})
    for (const json& f : section(key).at("fields"))
      EXPECT_EQ(f.at("default"), written.at(key).at(f.at("key").get<std::string>()))
          << key << "." << f.at("key");
  const json& material = section("materials").at("values");
  for (const json& f : material.at("fields"))
    if (f.contains("default")) {
      EXPECT_EQ(f.at("default"),
                written.at("materials").at("paper").at(f.at("key").get<std::string>()))
          << f.at("key");
    }
  EXPECT_EQ(section("time").at("fields").at(0).at("unit"), "1/s");
  EXPECT_EQ(material.at("fields").at(0).at("range"), "> 0");
}

TEST(SceneSchema, MarkdownMentionsEverySectionAndKey) {
  const std::string md = scene_reference_markdown();
  const json schema = scene_schema();
  for (const json& f : schema.at("fields")) {
    const std::string key = f.at("key").get<std::string>();
    EXPECT_NE(md.find("`" + key + "`"), std::string::npos) << key;
  }
  for (const char* section :
       {"## `time`", "## `materials`", "## `sheet`", "## `mesh`", "## `fracture`", "## `solver`",
        "## `handles`", "## `obstacles`", "## `camera`", "## `output`"})
    EXPECT_NE(md.find(section), std::string::npos) << section;
  for (const char* row : {"`materials.NAME.youngs_modulus`", "`sheet.layers[].color`",
                          "`handles[].keyframes[].pivot`", "`obstacles[].radius`",
                          "`materials.NAME.toughness_texture.noise.scale`"})
    EXPECT_NE(md.find(row), std::string::npos) << row;
}

}  // namespace
}  // namespace lamina
