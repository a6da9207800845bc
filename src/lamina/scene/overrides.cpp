#include "lamina/scene/overrides.hpp"

#include <algorithm>
#include <cctype>

#include "lamina/core/error.hpp"
#include "lamina/scene/json_text.hpp"

namespace lamina::scene_detail {
namespace {

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = path.find('.', start);
    parts.push_back(path.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

json parse_value(const std::string& text) {
  try {
    return parse_json_text(text, "--set");
  } catch (const Error&) {
    return json(text);
  }
}

void apply_one(json& doc, const std::string& text, const json& schema, Context& ctx) {
  const std::string where = "--set " + text;
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw Error(ErrorKind::Usage, where, "expected PATH=VALUE, e.g. mesh.adaptive=false");
  const std::string path = text.substr(0, eq);
  const json value = parse_value(text.substr(eq + 1));
  const std::vector<std::string> parts = split_path(path);

  const json* node = &schema;
  json* cur = &doc;
  std::string pointer;
  std::string walked = "the scene";
  for (const std::string& part : parts) {
    if (part.empty()) throw Error(ErrorKind::Usage, where, "got an empty name in \"" + path + "\"");
    const std::string type = node->value("type", std::string());
    auto container = [&](json::value_t kind, const char* noun) {
      if (cur->is_null()) *cur = json(kind);
      if (cur->type() != kind)
        throw Error(ErrorKind::Usage, where,
                    walked + " is " + describe_value(*cur) + " in the scene, expected " + noun);
    };
    if (type == "object") {
      const json& fields = node->at("fields");
      const auto field = std::find_if(fields.begin(), fields.end(),
                                      [&](const json& f) { return f.at("key") == part; });
      if (field == fields.end()) {
        std::string keys;
        for (const json& f : fields)
          keys += (keys.empty() ? "" : ", ") + f.at("key").get<std::string>();
        throw Error(ErrorKind::Usage, where,
                    "unknown key \"" + part + "\" in " + walked + ", expected one of: " + keys);
      }
      container(json::value_t::object, "an object");
      // The other keys of an exclusive group would make the scene invalid: the override wins.
      for (const json& group : node->value("one_of", json::array()))
        if (std::find(group.begin(), group.end(), part) != group.end())
          for (const json& other : group)
            if (other != part) cur->erase(other.get<std::string>());
      node = &*field;
      cur = &(*cur)[part];
    } else if (type == "map") {
      container(json::value_t::object, "an object");
      node = &node->at("values");
      cur = &(*cur)[part];
    } else if (type == "array") {
      container(json::value_t::array, "an array");
      const bool digits = std::all_of(part.begin(), part.end(), [](char ch) {
        return std::isdigit(static_cast<unsigned char>(ch));
      });
      if (!digits || part.size() > 9 || std::stoul(part) > cur->size())
        throw Error(ErrorKind::Usage, where,
                    "got index \"" + part + "\" into " + walked + ", expected an index in [0, " +
                        std::to_string(cur->size()) + "]");
      const std::size_t index = std::stoul(part);
      if (index == cur->size()) cur->push_back(json());
      node = &node->at("items");
      cur = &(*cur)[index];
    } else {
      throw Error(ErrorKind::Usage, where,
                  "\"" + part + "\" goes inside " + walked + ", which is a " + type +
                      " value without keys");
    }
    pointer = child_pointer(pointer, part);
    walked = pointer.substr(1);
    std::replace(walked.begin(), walked.end(), '/', '.');
  }
  *cur = value;
  ctx.overridden.emplace_back(pointer, text);
}

}  // namespace

void apply_overrides(json& doc, const std::vector<std::string>& overrides, const json& schema,
                     Context& ctx) {
  if (!overrides.empty() && !doc.is_object()) return;  // reading the document will say why
  for (const std::string& text : overrides) apply_one(doc, text, schema, ctx);
}

}  // namespace lamina::scene_detail
