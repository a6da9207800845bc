#pragma once
/// Binary little-endian PLY files: the per-layer world meshes of a run (DESIGN §6.3) and the
/// material mesh with its constrained edges, plus a reader for both.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/mesh/layer_frame.hpp"
#include "lamina/mesh/material_mesh.hpp"

namespace lamina {

/// Encodes a layer frame as PLY bytes: vertex `float x y z u v vx vy vz`, face
/// `list uchar int vertex_indices` and `float sxx syy sxy`. `comments` become header comments.
std::string encode_layer_ply(const LayerFrame& frame, const std::vector<std::string>& comments);

/// Encodes the material mesh: vertex `double u v` and `int id` (stable id), face
/// `vertex_indices`, and an `edge` element `int vertex1 vertex2, uint mask, uchar kind`.
std::string encode_material_ply(const MaterialMesh& mesh, const std::vector<std::string>& comments);

/// A PLY file as read back: every element's scalar properties as doubles, lists separately.
struct PlyData {
  std::vector<std::string> comments;
  std::map<std::string, std::size_t> counts;  ///< element → rows
  std::map<std::string, std::map<std::string, std::vector<double>>>
      scalars;  ///< element → property → values
  std::map<std::string, std::map<std::string, std::vector<std::vector<int>>>> lists;
};

/// Reads a binary little-endian or ASCII PLY. Throws Error(Io) naming the file on bad data.
PlyData read_ply(const std::filesystem::path& path);

/// Reads a file written by encode_layer_ply.
LayerFrame read_layer_ply(const std::filesystem::path& path);
/// Reads a file written by encode_material_ply.
MaterialMesh read_material_ply(const std::filesystem::path& path);

}  // namespace lamina
