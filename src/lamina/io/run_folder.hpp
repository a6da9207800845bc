#pragma once
/// The output folder of a run (DESIGN §6.3): creation and refusal rules, and atomic writers
/// for each file in it. Every file appears whole or not at all.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lamina/core/types.hpp"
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
  std::filesystem::path vtu_path(int layer, int frame) const;
  std::filesystem::path pvd_path() const { return root_ / "lamina.pvd"; }

  void write_json(const std::string& name, const nlohmann::ordered_json& j) const;
  void append_stats(const nlohmann::ordered_json& line) const;
  /// Writes layer L of frame F; returns the file's name relative to the root.
  std::string write_layer(int layer, int frame, const LayerFrame& fr,
                          const std::vector<std::string>& comments) const;
  std::string write_material(int frame, const MaterialMesh& mesh) const;
  /// Writes layer L of frame F as OBJ (obj/ is made on first use), texture coordinates
  /// normalised by the sheet's material-space box (uv_min, uv_size), and the layer's MTL in
  /// `color` if it is not there yet. Returns the files written, relative to the root: the
  /// OBJ, and the MTL the first time.
  std::vector<std::string> write_layer_obj(int layer, int frame, const LayerFrame& fr,
                                           const Vec3& color, const Vec2& uv_min,
                                           const Vec2& uv_size) const;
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
