#pragma once
/// The scene reference, generated from the same field table that reads scene files.
#include <string>

#include <nlohmann/json.hpp>

namespace lamina {

/// The scene file format as JSON (what `lamina schema` prints). Every value is described by
/// {"type", "range"?, "unit"?, "doc", "default" | "default_note" | "required" |
/// "alternatives", "when"?}; an object has a "description" and lists its keys in "fields" (in
/// file order) and its groups of mutually exclusive keys in "one_of", an array its element in
/// "items", a NAME → value object its value in "values".
nlohmann::json scene_schema();

/// The same reference as a Markdown page (docs/scene.md): one table per top-level section.
std::string scene_reference_markdown();

}  // namespace lamina
