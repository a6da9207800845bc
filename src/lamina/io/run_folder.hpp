#pragma once
/// The output folder of a run (DESIGN §6.3): creation and refusal rules, and atomic writers
/// for each file in it. Every file appears whole or not at all.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lamina/core/types.hpp"
#include "lamina/io/image.hpp"
#include "lamina/io/ply.hpp"
#include "lamina/io/pvd_collection.hpp"
#include "lamina/mesh/material_mesh.hpp"

namespace lamina {

class RunFolder {
 public:
  /// Opens `root` for a new run. An existing folder is refused (Error Usage, naming it)
  /// unless `force`; with `force` it is cleared only if it is empty or a lamina run folder
  /// (it holds manifest.json), so a mistyped -o cannot wipe unrelated files.
  static RunFolder create(const std::filesystem::path& root, bool force);
  /// Opens an existing run folder (for resume, render, info). Throws MissingInput.
  static RunFolder open(const std::filesystem::path& root);

  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path log_path() const { return root_ / "log.txt"; }
  std::filesystem::path stats_path() const { return root_ / "stats.jsonl"; }
  std::filesystem::path frame_path(int layer, int frame) const;
  std::filesystem::path material_path(int frame) const;
  std::filesystem::path checkpoint_path(int frame) const;
  std::filesystem::path obj_path(int layer, int frame) const;
  std::filesystem::path mtl_path(int layer) const;
  /// textures/layer<L>.png: the layer's colour texture, copied into the run at its start.
  std::filesystem::path texture_path(int layer) const;
  std::filesystem::path vtu_path(int layer, int frame) const;
  std::filesystem::path pvd_path() const { return root_ / "lamina.pvd"; }

  void write_json(const std::string& name, const nlohmann::ordered_json& j) const;
  void append_stats(const nlohmann::ordered_json& line) const;
  /// Writes layer L of frame F; returns the file's name relative to the root.
  std::string write_layer(int layer, int frame, const LayerFrame& fr,
                          const std::vector<std::string>& comments) const;
  std::string write_material(int frame, const MaterialMesh& mesh) const;
  /// Writes layer L of frame F as OBJ (obj/ is made on first use), texture coordinates
  /// (uv − uv_min) / uv_size, and the layer's MTL in `color` if it is not there yet; with
  /// `textured`, the MTL maps textures/layer<L>.png (write_layer_texture) over them.
  /// Returns the files written, relative to the root: the OBJ, and the MTL the first time.
  std::vector<std::string> write_layer_obj(int layer, int frame, const LayerFrame& fr,
                                           const Vec3& color, const Vec2& uv_min,
                                           const Vec2& uv_size, bool textured = false) const;
  /// Writes layer L's colour texture (textures/ is made on first use); returns its name
  /// relative to the root.
  std::string write_layer_texture(int layer, const Image& image) const;
  /// Writes layer L of frame F (at `time`, s) as VTU (vtu/ is made on first use); returns
  /// the file's name relative to the root, which is also its name relative to lamina.pvd.
  std::string write_layer_vtu(int layer, int frame, double time, const LayerFrame& fr) const;
  /// Rewrites lamina.pvd, so it lists exactly the VTU files written so far.
  void write_pvd(const PvdCollection& pvd) const;

 private:
  explicit RunFolder(std::filesystem::path root) : root_(std::move(root)) {}
  std::filesystem::path root_;
};

/// Frame number as the five digits of file names.
std::string frame_digits(int frame);

}  // namespace lamina
