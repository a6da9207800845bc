#pragma once
/// Triangle meshes of obstacles for drawing: a sphere as a latitude–longitude mesh, a box
/// as 12 triangles, an infinite plane as a checkered square around the region of interest,
/// and a mesh obstacle from its OBJ file.
#include <Eigen/Geometry>

#include "lamina/render/run_data.hpp"
#include "lamina/render/world_view.hpp"

namespace lamina::render {

/// The obstacle at `pose`, outward-facing. `focus` (the run's bounding box) sizes and
/// places a plane's square. A mesh whose OBJ cannot be read gives an empty surface.
Surface obstacle_surface(const ObstacleShape& shape, const ObstaclePose& pose,
                         const Eigen::AlignedBox3d& focus);

/// The box spanned by a sphere, box or mesh obstacle at `pose`; empty for planes, which
/// have no extent.
Eigen::AlignedBox3d obstacle_bounds(const ObstacleShape& shape, const ObstaclePose& pose);

/// Reads the vertices and faces of an OBJ file (polygons fanned into triangles). Returns
/// false if the file cannot be read.
bool read_obj(const std::string& path, Points3& x, Triangles& faces);

}  // namespace lamina::render
