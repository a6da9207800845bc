#include "lamina/io/run_folder.hpp"

#include <cstdio>

#include "lamina/core/atomic_file.hpp"
#include "lamina/core/error.hpp"

namespace lamina {

std::string frame_digits(int frame) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%05d", frame);
  return buf;
}

RunFolder RunFolder::create(const std::filesystem::path& root, bool force) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(root, ec)) {
    const bool empty = fs::is_directory(root, ec) && fs::is_empty(root, ec);
    if (!force && !empty)
      throw Error(ErrorKind::Usage, root.string(), "the output folder exists; pass --force to replace it");
    if (!empty) {
      if (!fs::exists(root / "manifest.json", ec))
        throw Error(ErrorKind::Usage, root.string(),
                    "the output folder exists and is not a lamina run folder (no manifest.json); refusing to "
                    "replace it even with --force");
      fs::remove_all(root, ec);
      if (ec) throw Error(ErrorKind::Io, root.string(), "cannot remove the old run: " + ec.message());
    }
  }
  for (const fs::path& p : {root, root / "frames", root / "material"}) {
    fs::create_directories(p, ec);
    if (ec) throw Error(ErrorKind::Io, p.string(), "cannot create folder: " + ec.message());
  }
  return RunFolder(root);
}

RunFolder RunFolder::open(const std::filesystem::path& root) {
  if (!std::filesystem::exists(root / "manifest.json"))
    throw Error(ErrorKind::MissingInput, root.string(), "not a lamina run folder (no manifest.json)");
  return RunFolder(root);
}

std::filesystem::path RunFolder::frame_path(int layer, int frame) const {
  return root_ / "frames" / ("layer" + std::to_string(layer) + "_" + frame_digits(frame) + ".ply");
}

std::filesystem::path RunFolder::material_path(int frame) const {
  return root_ / "material" / (frame_digits(frame) + ".ply");
}

void RunFolder::write_json(const std::string& name, const nlohmann::ordered_json& j) const {
  write_file_atomic(root_ / name, j.dump(2) + "\n");
}

void RunFolder::append_stats(const nlohmann::ordered_json& line) const { append_line(stats_path(), line.dump()); }

std::string RunFolder::write_layer(int layer, int frame, const LayerFrame& fr,
                                   const std::vector<std::string>& comments) const {
  const std::filesystem::path p = frame_path(layer, frame);
  write_file_atomic(p, encode_layer_ply(fr, comments));
  return "frames/" + p.filename().string();
}

std::string RunFolder::write_material(int frame, const MaterialMesh& mesh) const {
  const std::filesystem::path p = material_path(frame);
  write_file_atomic(p, encode_material_ply(mesh, {"lamina material mesh, frame " + std::to_string(frame)}));
  return "material/" + p.filename().string();
}

}  // namespace lamina
