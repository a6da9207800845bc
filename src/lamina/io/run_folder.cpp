#include "lamina/io/run_folder.hpp"

#include <cstdio>

#include "lamina/core/atomic_file.hpp"
#include "lamina/core/error.hpp"
#include "lamina/io/obj_export.hpp"
#include "lamina/io/vtu_export.hpp"

namespace lamina {
namespace {

std::string layer_stem(int layer, int frame) {
  return "layer" + std::to_string(layer) + "_" + frame_digits(frame);
}

/// Makes the folder of an optional format the first time a file goes into it.
void ensure_parent(const std::filesystem::path& file) {
  std::error_code ec;
  std::filesystem::create_directories(file.parent_path(), ec);
  if (ec)
    throw Error(ErrorKind::Io, file.parent_path().string(),
                "cannot create folder: " + ec.message());
}

}  // namespace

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
      throw Error(ErrorKind::Usage, root.string(),
                  "the output folder exists; pass --force to replace it");
    if (!empty) {
      if (!fs::exists(root / "manifest.json", ec))
        throw Error(ErrorKind::Usage, root.string(),
                    "the output folder exists and is not a lamina run folder (no manifest.json); "
                    "refusing to "
                    "replace it even with --force");
      fs::remove_all(root, ec);
      if (ec)
        throw Error(ErrorKind::Io, root.string(), "cannot remove the old run: " + ec.message());
    }
  }
  for (const fs::path& p : {root, root / "frames", root / "material", root / "checkpoints"}) {
    fs::create_directories(p, ec);
    if (ec) throw Error(ErrorKind::Io, p.string(), "cannot create folder: " + ec.message());
  }
  return RunFolder(root);
}

RunFolder RunFolder::open(const std::filesystem::path& root) {
  if (!std::filesystem::exists(root / "manifest.json"))
    throw Error(ErrorKind::MissingInput, root.string(),
                "not a lamina run folder (no manifest.json)");
  return RunFolder(root);
}

std::filesystem::path RunFolder::frame_path(int layer, int frame) const {
  return root_ / "frames" / (layer_stem(layer, frame) + ".ply");
}

std::filesystem::path RunFolder::obj_path(int layer, int frame) const {
  return root_ / "obj" / (layer_stem(layer, frame) + ".obj");
}

std::filesystem::path RunFolder::mtl_path(int layer) const {
  return root_ / "obj" / ("layer" + std::to_string(layer) + ".mtl");
}

std::filesystem::path RunFolder::texture_path(int layer) const {
  return root_ / "textures" / ("layer" + std::to_string(layer) + ".png");
}

std::filesystem::path RunFolder::vtu_path(int layer, int frame) const {
  return root_ / "vtu" / (layer_stem(layer, frame) + ".vtu");
}

std::filesystem::path RunFolder::checkpoint_path(int frame) const {
  return root_ / "checkpoints" / (frame_digits(frame) + ".ckpt");
}

std::filesystem::path RunFolder::material_path(int frame) const {
  return root_ / "material" / (frame_digits(frame) + ".ply");
}

void RunFolder::write_json(const std::string& name, const nlohmann::ordered_json& j) const {
  write_file_atomic(root_ / name, j.dump(2) + "\n");
}

void RunFolder::append_stats(const nlohmann::ordered_json& line) const {
  append_line(stats_path(), line.dump());
}

std::string RunFolder::write_layer(int layer, int frame, const LayerFrame& fr,
                                   const std::vector<std::string>& comments) const {
  const std::filesystem::path p = frame_path(layer, frame);
  write_file_atomic(p, encode_layer_ply(fr, comments));
  return "frames/" + p.filename().string();
}

std::string RunFolder::write_material(int frame, const MaterialMesh& mesh) const {
  const std::filesystem::path p = material_path(frame);
  write_file_atomic(
      p, encode_material_ply(mesh, {"lamina material mesh, frame " + std::to_string(frame)}));
  return "material/" + p.filename().string();
}

std::vector<std::string> RunFolder::write_layer_obj(int layer, int frame, const LayerFrame& fr,
                                                    const Vec3& color, const Vec2& uv_min,
                                                    const Vec2& uv_size, bool textured) const {
  const std::filesystem::path obj = obj_path(layer, frame), mtl = mtl_path(layer);
  const std::string material = "lamina_layer" + std::to_string(layer);
  ensure_parent(obj);
  std::vector<std::string> written;
  // The colour is fixed for the run, so the MTL is written once and shared by every frame.
  if (!std::filesystem::exists(mtl)) {
    const std::string map =
        textured ? "../textures/" + texture_path(layer).filename().string() : std::string();
    write_file_atomic(mtl, encode_layer_mtl(material, color, map));
    written.push_back("obj/" + mtl.filename().string());
  }
  write_file_atomic(obj, encode_layer_obj(fr, mtl.filename().string(), material, uv_min, uv_size));
  written.insert(written.begin(), "obj/" + obj.filename().string());
  return written;
}

std::string RunFolder::write_layer_texture(int layer, const Image& image) const {
  const std::filesystem::path p = texture_path(layer);
  ensure_parent(p);
  write_png(p, image);
  return "textures/" + p.filename().string();
}

std::string RunFolder::write_layer_vtu(int layer, int frame, double time,
                                       const LayerFrame& fr) const {
  const std::filesystem::path p = vtu_path(layer, frame);
  ensure_parent(p);
  write_file_atomic(p, encode_layer_vtu(fr, layer, time));
  return "vtu/" + p.filename().string();
}

void RunFolder::write_pvd(const PvdCollection& pvd) const {
  write_file_atomic(pvd_path(), pvd.encode());
}

}  // namespace lamina
