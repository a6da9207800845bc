#include "lamina/render/run_data.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "lamina/core/atomic_file.hpp"
#include "lamina/core/error.hpp"
#include "lamina/core/numbered_name.hpp"
#include "lamina/io/image.hpp"

namespace lamina::render {
namespace {

using nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double number(const json& j, const char* key, double fallback) {
  if (j.is_object()) {
    auto it = j.find(key);
    if (it != j.end() && it->is_number()) return it->get<double>();
  }
  return fallback;
}

bool vec3(const json& j, const char* key, Vec3& out) {
  if (!j.is_object()) return false;
  auto it = j.find(key);
  if (it == j.end() || !it->is_array() || it->size() != 3) return false;
  for (int k = 0; k < 3; ++k) {
    if (!(*it)[static_cast<std::size_t>(k)].is_number()) return false;
  }
  for (int k = 0; k < 3; ++k) out[k] = (*it)[static_cast<std::size_t>(k)].get<double>();
  return true;
}

bool parse_color(const json& j, Color& out) {
  if (j.is_string()) return parse_hex_color(j.get<std::string>(), out);
  if (j.is_array() && j.size() == 3) {
    Color c;
    for (int k = 0; k < 3; ++k) {
      if (!j[static_cast<std::size_t>(k)].is_number()) return false;
      c[k] = std::clamp(j[static_cast<std::size_t>(k)].get<float>(), 0.0f, 1.0f);
    }
    out = c;
    return true;
  }
  return false;
}

void read_scene(const json& s, RunData& run) {
  if (s.contains("time")) run.fps = number(s["time"], "fps", run.fps);
  if (s.contains("output"))
    run.output_every = std::max(1, static_cast<int>(number(s["output"], "every", 1)));

  if (s.contains("fracture") && s["fracture"].is_object() && s["fracture"].contains("criterion") &&
      s["fracture"]["criterion"] == "force")
    run.criterion = FractureOptions::Criterion::Force;
  // Layers: colour, and toughness/thickness from their material.
  const json* layers = nullptr;
  if (s.contains("sheet") && s["sheet"].is_object() && s["sheet"].contains("layers") &&
      s["sheet"]["layers"].is_array())
    layers = &s["sheet"]["layers"];
  const std::size_t n = layers ? layers->size() : 0;
  for (std::size_t i = 0; i < n; ++i) {
    const json& layer = (*layers)[i];
    Color c = default_layer_color(static_cast<int>(i));
    if (layer.is_object() && layer.contains("color")) parse_color(layer["color"], c);
    run.layer_colors.push_back(c);
    Vec2 size(1.0, 1.0);
    if (layer.is_object() && layer.contains("texture") && layer["texture"].is_object()) {
      const json& t = layer["texture"];
      if (t.contains("size") && t["size"].is_array() && t["size"].size() == 2 &&
          t["size"][0].is_number() && t["size"][1].is_number())
        size = Vec2(t["size"][0].get<double>(), t["size"][1].get<double>());
      run.texture_sizes.push_back(size);
    } else {
      run.texture_sizes.push_back(Vec2::Zero());  // no texture
    }
    double toughness = 0, thickness = 0;
    if (layer.is_object() && layer.contains("material") && layer["material"].is_string() &&
        s.contains("materials") && s["materials"].is_object()) {
      const std::string name = layer["material"].get<std::string>();
      if (s["materials"].contains(name)) {
        toughness = number(s["materials"][name], "toughness", 0);
        thickness = number(s["materials"][name], "thickness", 0);
      }
    }
    run.toughness.push_back(toughness);
    run.thickness.push_back(thickness);
  }

  vec3(s, "gravity", run.gravity);

  if (s.contains("obstacles") && s["obstacles"].is_array()) {
    for (const json& o : s["obstacles"]) {
      ObstacleShape shape;
      if (o.is_object() && o.contains("type") && o["type"].is_string())
        shape.type = o["type"].get<std::string>();
      vec3(o, "center", shape.reference);
      if (shape.type == "plane") vec3(o, "point", shape.reference);
      shape.radius = number(o, "radius", shape.radius);
      vec3(o, "normal", shape.normal);
      vec3(o, "size", shape.size);
      if (o.is_object() && o.contains("path") && o["path"].is_string())
        shape.path = o["path"].get<std::string>();
      run.obstacles.push_back(shape);
    }
  }

  // A resolved scene may carry the default camera with "set": false; only a camera the
  // scene asks for overrides the automatic framing.
  if (s.contains("camera") && s["camera"].is_object()) {
    const json& c = s["camera"];
    const bool set =
        c.contains("set") && c["set"].is_boolean() ? c["set"].get<bool>() : c.contains("eye");
    Camera cam;
    if (set && vec3(c, "eye", cam.eye)) {
      vec3(c, "target", cam.target);
      vec3(c, "up", cam.up);
      cam.fov_deg = number(c, "fov_deg", cam.fov_deg);
      run.camera = cam;
    }
  }
}

std::vector<int> numbered_files(const std::filesystem::path& dir, const char* pattern,
                                std::map<int, std::set<int>>* per_layer) {
  std::set<int> found;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return {};
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const auto n = match_numbered(entry.path().filename().string(), pattern);
    if (!n) continue;
    if (per_layer) {
      (*per_layer)[(*n)[0]].insert((*n)[1]);
    } else {
      found.insert((*n)[0]);
    }
  }
  return {found.begin(), found.end()};
}

}  // namespace

std::string frame_tag(int frame) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%05d", frame);
  return buf;
}

Color default_layer_color(int layer) {
  static const Color palette[] = {srgb8(236, 226, 198), srgb8(150, 190, 230), srgb8(232, 160, 140),
                                  srgb8(170, 215, 160)};
  return palette[static_cast<std::size_t>(layer) % 4];
}

std::filesystem::path RunData::layer_path(int layer, int frame) const {
  return dir / "frames" / ("layer" + std::to_string(layer) + "_" + frame_tag(frame) + ".ply");
}

std::filesystem::path RunData::material_path(int frame) const {
  auto it = std::upper_bound(material_frames.begin(), material_frames.end(), frame);
  if (it == material_frames.begin()) return {};
  return dir / "material" / (frame_tag(*std::prev(it)) + ".ply");
}

std::vector<ObstaclePose> RunData::obstacle_poses(int frame) const {
  std::vector<ObstaclePose> poses(obstacles.size());
  for (std::size_t i = 0; i < obstacles.size(); ++i) poses[i].position = obstacles[i].reference;
  auto it = stats.find(frame);
  if (it != stats.end()) {
    for (std::size_t i = 0; i < poses.size() && i < it->second.obstacles.size(); ++i)
      poses[i] = it->second.obstacles[i];
  }
  for (std::size_t i = 0; i < poses.size(); ++i)
    if (!poses[i].position.allFinite()) poses[i].position = obstacles[i].reference;
  return poses;
}

std::map<int, FrameStats> parse_stats(const std::string& jsonl) {
  std::map<int, FrameStats> out;
  std::istringstream in(jsonl);
  std::string line;
  while (std::getline(in, line)) {
    const json j = json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (!j.is_object() || !j.contains("frame") || !j["frame"].is_number()) continue;
    FrameStats st;
    st.frame = j["frame"].get<int>();
    st.time = number(j, "time", kNaN);
    st.wall_ms = number(j, "wall_ms", kNaN);
    if (j.contains("stage_ms") && j["stage_ms"].is_object())
      for (const auto& [k, v] : j["stage_ms"].items())
        if (v.is_number()) st.stage_ms[k] = v.get<double>();
    st.triangles = number(j, "triangles", kNaN);
    st.vertices = number(j, "vertices", kNaN);
    st.kinetic_energy = number(j, "kinetic_energy", kNaN);
    st.elastic_energy = number(j, "elastic_energy", kNaN);
    if (j.contains("handle_forces") && j["handle_forces"].is_array()) {
      for (const json& f : j["handle_forces"]) {
        Vec3 v = Vec3::Constant(kNaN);
        if (f.is_array() && f.size() == 3 && f[0].is_number() && f[1].is_number() &&
            f[2].is_number())
          v = Vec3(f[0].get<double>(), f[1].get<double>(), f[2].get<double>());
        st.handle_forces.push_back(v);
      }
    }
    if (j.contains("obstacles") && j["obstacles"].is_array()) {
      for (const json& o : j["obstacles"]) {
        ObstaclePose pose;
        pose.position = Vec3::Constant(kNaN);  // filled from the scene when absent
        vec3(o, "position", pose.position);
        if (o.is_object() && o.contains("rotation") && o["rotation"].is_array() &&
            o["rotation"].size() == 9) {
          for (int k = 0; k < 9; ++k) {
            const json& r = o["rotation"][static_cast<std::size_t>(k)];
            if (r.is_number()) pose.rotation(k / 3, k % 3) = r.get<double>();
          }
        }
        st.obstacles.push_back(pose);
      }
    }
    out[st.frame] = st;
  }
  return out;
}

RunData load_run(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw Error(ErrorKind::MissingInput, dir.string(), "run folder does not exist");
  const std::filesystem::path scene_path = dir / "scene.resolved.json";
  if (!std::filesystem::exists(scene_path, ec))
    throw Error(ErrorKind::MissingInput, scene_path.string(),
                "not found; is this a lamina run folder?");
  RunData run;
  run.dir = dir;
  const json scene = json::parse(read_file(scene_path), nullptr, /*allow_exceptions=*/false);
  if (scene.is_discarded()) throw Error(ErrorKind::Io, scene_path.string(), "not valid JSON");
  read_scene(scene, run);

  // Frames: every layer the scene lists (or the files show) must have a PLY.
  std::map<int, std::set<int>> per_layer;
  numbered_files(dir / "frames", "layer{}_{}.ply", &per_layer);
  int layers = static_cast<int>(run.layer_colors.size());
  if (!per_layer.empty()) layers = std::max(layers, per_layer.rbegin()->first + 1);
  run.num_layers = layers;
  while (static_cast<int>(run.layer_colors.size()) < layers) {
    run.layer_colors.push_back(default_layer_color(static_cast<int>(run.layer_colors.size())));
    run.toughness.push_back(0);
    run.thickness.push_back(0);
    run.texture_sizes.push_back(Vec2::Zero());
  }
  // A layer's texture shows only if the scene asks for it and its copy is in the folder.
  for (int l = 0; l < layers; ++l) {
    const Vec2& size = run.texture_sizes[static_cast<std::size_t>(l)];
    const std::filesystem::path tex = dir / "textures" / ("layer" + std::to_string(l) + ".png");
    if (size.x() > 0 && size.y() > 0 && std::filesystem::exists(tex, ec))
      run.layer_textures.push_back(std::make_shared<const TextureImage>(read_png(tex), size));
    else
      run.layer_textures.push_back(nullptr);
  }
  if (layers > 0 && per_layer.count(0)) {
    for (int f : per_layer[0]) {
      bool all = true;
      for (int l = 1; l < layers; ++l) all = all && per_layer[l].count(f) > 0;
      if (all) run.frames.push_back(f);
    }
  }
  run.material_frames = numbered_files(dir / "material", "{}.ply", nullptr);

  const std::filesystem::path stats_path = dir / "stats.jsonl";
  if (std::filesystem::exists(stats_path, ec)) run.stats = parse_stats(read_file(stats_path));
  return run;
}

}  // namespace lamina::render
