#include "lamina/scene/scene_io.hpp"

#include "lamina/core/atomic_file.hpp"
#include "lamina/core/error.hpp"
#include "lamina/scene/json_text.hpp"
#include "lamina/scene/overrides.hpp"
#include "lamina/scene/scene_checks.hpp"
#include "lamina/scene/scene_fields.hpp"

namespace lamina {

using nlohmann::json;

Scene parse_scene(const std::string& text, const std::string& source_name,
                  const std::filesystem::path& directory,
                  const std::vector<std::string>& overrides) {
  scene_detail::Context ctx;
  ctx.source = source_name;
  ctx.directory = std::filesystem::absolute(directory).lexically_normal();

  json doc = scene_detail::parse_json_text(text, source_name);
  scene_detail::apply_overrides(doc, overrides, scene_schema(), ctx);

  Scene scene;
  scene_detail::scene_codec().read(scene, doc, "", ctx);

  // Defaults that depend on more than the field itself.
  if (!doc.contains("name")) {
    const std::string stem = std::filesystem::path(source_name).stem().string();
    if (!scene_detail::scene_name_problem(stem)) scene.name = stem;
  }
  if (!doc.at("sheet").contains("layers")) {
    if (scene.materials.size() != 1) {
      std::string names;
      for (const auto& [name, m] : scene.materials) names += (names.empty() ? "" : ", ") + name;
      ctx.fail("/sheet", "missing key \"layers\", expected it when there are " +
                             std::to_string(scene.materials.size()) + " materials (" + names + ")");
    }
    Layer layer;
    layer.material = scene.materials.begin()->first;
    scene.sheet.layers = {layer};
  }

  scene_detail::check_scene(scene, ctx);
  scene.directory = ctx.directory.string();
  return scene;
}

Scene load_scene(const std::filesystem::path& path, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(ErrorKind::MissingInput, path.string(),
                std::filesystem::exists(path, ec) ? "is not a file, expected a scene file"
                                                  : "scene file not found");
  const std::filesystem::path folder = std::filesystem::absolute(path).parent_path();
  return parse_scene(read_file(path), path.string(), folder, overrides);
}

json scene_to_json(const Scene& scene) { return scene_detail::scene_codec().write(scene); }

}  // namespace lamina
