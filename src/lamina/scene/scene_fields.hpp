#pragma once
/// The field table of the scene file (DESIGN §6.2): every key with its type, unit, range,
/// default (the members of a default-constructed struct in scene.hpp) and a one-line doc.
/// Reading, writing and the reference (scene_schema) are all driven by it.
#include "lamina/scene/field_table.hpp"
#include "lamina/scene/scene.hpp"

namespace lamina::scene_detail {

/// The codec of a whole scene file. It checks each value on its own (types, ranges, unknown
/// keys, files that must exist); rules that relate several values live in scene_checks.
const Codec<Scene>& scene_codec();

/// Why `name` cannot name an output folder (empty, a leading dot, a character outside
/// letters, digits, '-', '_', '.'), or nothing when it can.
std::optional<std::string> scene_name_problem(const std::string& name);

}  // namespace lamina::scene_detail
