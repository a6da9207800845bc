#pragma once
/// `--set PATH=VALUE` overrides (DESIGN §6.1), applied to the scene's JSON before it is read.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lamina/scene/field_table.hpp"

namespace lamina::scene_detail {

/// Writes each override into `doc`. PATH is dotted (`mesh.adaptive`, `sheet.layers.0.material`)
/// and must name a key of `schema` (scene_schema()); missing objects are created, and an
/// array may grow by one element at its end. VALUE is parsed as JSON and, if that fails,
/// taken as a string. Setting one key of an exclusive group (sheet outline | size) drops the
/// other. Records each written pointer in `ctx.overridden`.
/// Throws Error(Usage, "--set TEXT", …) for a malformed override or a path not in the schema.
void apply_overrides(nlohmann::json& doc, const std::vector<std::string>& overrides,
                     const nlohmann::json& schema, Context& ctx);

}  // namespace lamina::scene_detail
