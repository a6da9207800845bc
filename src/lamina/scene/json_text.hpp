#pragma once
/// Scene text → JSON, with errors a person can act on: syntax errors as FILE:LINE:COLUMN,
/// duplicate keys by JSON pointer, and documents nested too deeply refused by a cheap scan
/// before any tree is built.
#include <string>

#include <nlohmann/json.hpp>

namespace lamina::scene_detail {

/// Objects and arrays may nest this deep; no scene needs more than about six levels.
inline constexpr int kMaxJsonDepth = 64;

/// Parses `text`. Throws Error(InvalidScene) with where = "SOURCE:LINE:COLUMN" on a syntax
/// error, number overflow (1e999) or nesting deeper than `max_depth`, and where =
/// "SOURCE:/pointer" on a key given twice in one object.
nlohmann::json parse_json_text(const std::string& text, const std::string& source,
                               int max_depth = kMaxJsonDepth);

}  // namespace lamina::scene_detail
