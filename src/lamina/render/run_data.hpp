#pragma once
/// What the renderer reads from a run folder (DESIGN §6.3): the few scene fields it needs
/// (read straight from scene.resolved.json), the frames on disk, the material meshes and the
/// per-frame statistics. Missing optional keys get defaults, so early runs still render.
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lamina/core/types.hpp"
#include "lamina/io/ply.hpp"
#include "lamina/mesh/material_mesh.hpp"
#include "lamina/render/camera.hpp"
#include "lamina/render/color.hpp"
#include "lamina/render/texture_image.hpp"
#include "lamina/scene/scene.hpp"

namespace lamina::render {

/// An obstacle as the scene gives it, at t = 0.
struct ObstacleShape {
  std::string type;          ///< "sphere", "plane", "box" or "mesh"
  Vec3 reference{0, 0, 0};   ///< c0: sphere/box centre, plane point (mesh: its `center`, or 0)
  double radius = 0.1;       ///< sphere
  Vec3 normal{0, 0, 1};      ///< plane
  Vec3 size{0.1, 0.1, 0.1};  ///< box: full extents
  std::string path;          ///< mesh: OBJ file
};

/// An obstacle's rigid motion at one frame: world point = rotation·(p − c0) + position.
struct ObstaclePose {
  Vec3 position{0, 0, 0};
  Mat3 rotation = Mat3::Identity();
};

/// One line of stats.jsonl; a value the line lacks is NaN (or an empty vector).
struct FrameStats {
  int frame = 0;
  double time = 0;
  double wall_ms = 0;
  std::map<std::string, double> stage_ms;  ///< remesh, dynamics, fracture, output
  double triangles = 0;
  double vertices = 0;
  double kinetic_energy = 0;
  double elastic_energy = 0;
  std::vector<Vec3> handle_forces;      ///< one per handle
  std::vector<ObstaclePose> obstacles;  ///< one per obstacle
};

/// A run folder, indexed.
struct RunData {
  std::filesystem::path dir;
  double fps = 30.0;
  int output_every = 1;  ///< frames on disk are this many simulated frames apart
  int num_layers = 0;
  std::vector<Color> layer_colors;  ///< linear RGB per layer
  /// Per layer: textures/layer<L>.png over the scene's layers[L].texture.size, or null.
  std::vector<std::shared_ptr<const TextureImage>> layer_textures;
  std::vector<Vec2> texture_sizes;  ///< per layer: layers[L].texture.size, 0 without one
  std::vector<double> toughness;    ///< per layer, in the criterion's unit (0 if unknown)
  FractureOptions::Criterion criterion = FractureOptions::Criterion::Traction;
  std::vector<double> thickness;  ///< m per layer (0 if unknown)
  std::vector<ObstacleShape> obstacles;
  Vec3 gravity{0.0, 0.0, -9.81};     ///< the scene's gravity: the ground lies against it
  std::optional<Camera> camera;      ///< the scene's camera, when it sets one
  std::vector<int> frames;           ///< frame numbers with a PLY for every layer, ascending
  std::vector<int> material_frames;  ///< frame numbers of material/<FFFFF>.ply, ascending
  std::map<int, FrameStats> stats;   ///< by frame number

  /// frames/layer<L>_<FFFFF>.ply
  std::filesystem::path layer_path(int layer, int frame) const;
  /// material/<FFFFF>.ply for the newest material mesh numbered ≤ frame; empty if none.
  std::filesystem::path material_path(int frame) const;
  /// The obstacles' poses at a frame: from its stats line, else their t = 0 placement.
  std::vector<ObstaclePose> obstacle_poses(int frame) const;
};

/// Reads scene.resolved.json, lists frames/ and material/ and parses stats.jsonl (if any).
/// Throws Error(MissingInput) if `dir` or its scene.resolved.json does not exist, Error(Io)
/// if the scene is not valid JSON. Stats lines that do not parse are skipped.
RunData load_run(const std::filesystem::path& dir);

/// Reads stats.jsonl text: one FrameStats per parsable line, keyed by `frame`.
std::map<int, FrameStats> parse_stats(const std::string& jsonl);

/// The file name part of frame numbers: five digits, zero-padded ("00042").
std::string frame_tag(int frame);

/// A layer's colour when the scene gives none: distinct, light hues in layer order.
Color default_layer_color(int layer);

}  // namespace lamina::render
