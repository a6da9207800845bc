#pragma once
/// Rules that relate several scene values, checked once every field has been read on its
/// own: sheet geometry, references between sections, motion and the mesh-size budget.
#include "lamina/scene/field_table.hpp"
#include "lamina/scene/scene.hpp"

namespace lamina::scene_detail {

/// Scenes estimated to need more triangles than this are refused before meshing starts.
inline constexpr double kMaxTriangles = 2.0e6;

/// Triangles the first mesh is expected to have: 2.3 × area / h², with h = max_edge when
/// adaptive and min_edge when uniform.
double estimated_triangles(const Scene& scene);

/// Checks the cross-field rules and normalises what they allow (a clockwise outline becomes
/// counter-clockwise, plane normals become unit). Throws Error(InvalidScene) naming the
/// JSON pointer of the offending value.
void check_scene(Scene& scene, const Context& ctx);

}  // namespace lamina::scene_detail
