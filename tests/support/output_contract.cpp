#include "support/output_contract.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "lamina/core/numbered_name.hpp"

namespace lamina::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// The problems found so far, each prefixed by the file it is about.
struct Report {
  fs::path out;
  std::vector<std::string> problems;
  void add(const std::string& file, const std::string& what) {
    problems.push_back(file + ": " + what);
  }
};

std::optional<std::string> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string digits5(int frame) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%05d", frame);
  return buf;
}

std::string layer_file(int layer, int frame) {
  return "frames/layer" + std::to_string(layer) + "_" + digits5(frame) + ".ply";
}

bool is_count(const json& j) { return j.is_number_integer() && j.get<std::int64_t>() >= 0; }
// nlohmann writes NaN and infinities as null, so a non-finite value shows up as a non-number.
bool is_real(const json& j) { return j.is_number() && std::isfinite(j.get<double>()); }
bool is_vec3(const json& j) {
  return j.is_array() && j.size() == 3 && is_real(j[0]) && is_real(j[1]) && is_real(j[2]);
}
bool is_text(const json& j) { return j.is_string() && !j.get<std::string>().empty(); }

// Times agree if they differ by rounding only (the simulator adds Δt once per substep).
bool same_time(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b)); }

// ---------------------------------------------------------------------------------------
// PLY

struct PlyProperty {
  std::string name, type, count_type;  ///< count_type non-empty ⇒ a list
};
struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> props;
};

/// What a PLY of one kind must hold: per element, its scalar and list properties.
struct ElementSpec {
  std::string name;
  std::vector<std::string> scalars, lists;
};

// DESIGN §6.3 for the layer meshes; the per-face stress and the material mesh use the
// names lamina documents in io/ply.hpp.
const std::vector<ElementSpec> kLayerPly = {
    {"vertex", {"x", "y", "z", "u", "v", "vx", "vy", "vz"}, {}},
    {"face", {"sxx", "syy", "sxy"}, {"vertex_indices"}}};
const std::vector<ElementSpec> kMaterialPly = {
    {"vertex", {"u", "v", "id"}, {}},
    {"face", {}, {"vertex_indices"}},
    {"edge", {"vertex1", "vertex2", "mask", "kind"}, {}}};

// Properties that index the vertex element.
bool indexes_vertices(const std::string& name) {
  return name == "vertex_indices" || name == "vertex1" || name == "vertex2";
}

std::size_t type_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32")
    return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

bool is_floating(const std::string& t) {
  return t == "float" || t == "float32" || t == "double" || t == "float64";
}

// The little-endian value of type `t` at `p` (the machine is little-endian, as the test
// platform is).
double value_at(const char* p, const std::string& t) {
  auto as = [p](auto v) {
    std::memcpy(&v, p, sizeof v);
    return static_cast<double>(v);
  };
  if (t == "char" || t == "int8") return as(std::int8_t{});
  if (t == "uchar" || t == "uint8") return as(std::uint8_t{});
  if (t == "short" || t == "int16") return as(std::int16_t{});
  if (t == "ushort" || t == "uint16") return as(std::uint16_t{});
  if (t == "int" || t == "int32") return as(std::int32_t{});
  if (t == "uint" || t == "uint32") return as(std::uint32_t{});
  if (t == "float" || t == "float32") return as(float{});
  return as(double{});
}

/// Checks one PLY file against `spec`; returns its element counts, or nothing if the file
/// could not be read far enough to count them.
std::optional<std::map<std::string, std::size_t>> check_ply(Report& r, const std::string& file,
                                                            const std::vector<ElementSpec>& spec) {
  const auto bytes = read_bytes(r.out / file);
  if (!bytes) {
    r.add(file, "cannot be read");
    return std::nullopt;
  }
  const std::string& b = *bytes;
  if (b.rfind("ply\n", 0) != 0) {
    r.add(file, "is not a PLY file (it does not start with \"ply\")");
    return std::nullopt;
  }
  const std::string end_marker = "end_header\n";
  const std::size_t end = b.find(end_marker);
  if (end == std::string::npos) {
    r.add(file, "the PLY header has no end_header line");
    return std::nullopt;
  }

  // Read the header.
  std::istringstream header(b.substr(0, end));
  std::string line, format;
  std::vector<PlyElement> elements;
  bool header_ok = true;
  while (std::getline(header, line)) {
    std::istringstream words(line);
    std::string word;
    words >> word;
    if (word == "format") {
      std::string version;
      words >> format >> version;
      if (version != "1.0") r.add(file, "PLY version is \"" + version + "\", expected 1.0");
    } else if (word == "element") {
      PlyElement e;
      if (!(words >> e.name >> e.count)) {
        r.add(file, "malformed header line \"" + line + "\"");
        header_ok = false;
      }
      elements.push_back(e);
    } else if (word == "property") {
      PlyProperty p;
      words >> p.type;
      if (p.type == "list") words >> p.count_type >> p.type;
      words >> p.name;
      if (elements.empty() || p.name.empty() || type_size(p.type) == 0 ||
          (!p.count_type.empty() && type_size(p.count_type) == 0)) {
        r.add(file, "malformed header line \"" + line + "\"");
        header_ok = false;
      } else {
        elements.back().props.push_back(p);
      }
    } else if (word != "ply" && word != "comment" && word != "obj_info" && !word.empty()) {
      r.add(file, "unknown header line \"" + line + "\"");
      header_ok = false;
    }
  }
  if (format != "binary_little_endian") {
    r.add(file, "format is \"" + format + "\", the contract says binary_little_endian");
    return std::nullopt;
  }
  if (!header_ok) return std::nullopt;

  // The promised elements and properties.
  std::map<std::string, std::size_t> counts;
  for (const PlyElement& e : elements) counts[e.name] = e.count;
  for (const ElementSpec& want : spec) {
    const auto e = std::find_if(elements.begin(), elements.end(),
                                [&](const PlyElement& x) { return x.name == want.name; });
    if (e == elements.end()) {
      r.add(file, "has no element \"" + want.name + "\"");
      continue;
    }
    auto has = [&](const std::string& name, bool list) {
      return std::any_of(e->props.begin(), e->props.end(), [&](const PlyProperty& p) {
        return p.name == name && p.count_type.empty() != list;
      });
    };
    for (const std::string& s : want.scalars)
      if (!has(s, false)) r.add(file, "element " + want.name + " lacks property " + s);
    for (const std::string& l : want.lists)
      if (!has(l, true)) r.add(file, "element " + want.name + " lacks list property " + l);
  }

  // Walk the data: exactly the promised size, triangles, indices in range, finite values.
  const std::size_t vertices = counts.count("vertex") ? counts["vertex"] : 0;
  std::size_t pos = end + end_marker.size();
  bool truncated = false, bad_index = false, non_finite = false, non_triangle = false;
  auto take = [&](const std::string& type, double& v) {
    const std::size_t s = type_size(type);
    if (pos + s > b.size()) {
      truncated = true;
      return false;
    }
    v = value_at(b.data() + pos, type);
    pos += s;
    return true;
  };
  for (const PlyElement& e : elements) {
    for (std::size_t row = 0; row < e.count && !truncated; ++row) {
      for (const PlyProperty& p : e.props) {
        double v = 0;
        if (p.count_type.empty()) {
          if (!take(p.type, v)) break;
          if (is_floating(p.type) && !std::isfinite(v)) non_finite = true;
          if (indexes_vertices(p.name) && (v < 0 || v >= static_cast<double>(vertices)))
            bad_index = true;
          continue;
        }
        double n = 0;
        if (!take(p.count_type, n)) break;
        if (p.name == "vertex_indices" && n != 3) non_triangle = true;
        for (int k = 0; k < static_cast<int>(n); ++k) {
          if (!take(p.type, v)) break;
          if (indexes_vertices(p.name) && (v < 0 || v >= static_cast<double>(vertices)))
            bad_index = true;
        }
        if (truncated) break;
      }
    }
  }
  if (truncated)
    r.add(file, "the data is truncated: the file has " + std::to_string(b.size()) +
                    " bytes, fewer than its header promises");
  else if (pos != b.size())
    r.add(file, std::to_string(b.size() - pos) + " bytes follow the data its header promises");
  if (non_triangle) r.add(file, "a face is not a triangle");
  if (bad_index) r.add(file, "a vertex index is out of range");
  if (non_finite) r.add(file, "a value is NaN or infinite");
  return counts;
}

// ---------------------------------------------------------------------------------------
// JSON files

std::optional<json> read_json(Report& r, const std::string& file) {
  const auto text = read_bytes(r.out / file);
  if (!text || !fs::is_regular_file(r.out / file)) {
    r.add(file, "missing");
    return std::nullopt;
  }
  json j = json::parse(*text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    r.add(file, "is not a JSON object");
    return std::nullopt;
  }
  return j;
}

/// What the manifest and the resolved scene say about the run.
struct RunShape {
  int layers = 0, handles = 0, obstacles = 0, every = 1, frames_planned = 0;
  double fps = 0;
};

RunShape check_manifest(Report& r, const json& m, const std::optional<json>& scene) {
  RunShape shape;
  const std::string f = "manifest.json";
  if (m.value("format", "") != "lamina-run") r.add(f, "format is not \"lamina-run\"");
  if (!m.contains("version") || m["version"] != 1) r.add(f, "version is not 1");
  for (const char* key : {"git_hash", "scene_hash"})
    if (!m.contains(key) || !is_text(m[key])) r.add(f, std::string(key) + " is not a string");
  if (!m.contains("argv") || !m["argv"].is_array() || m["argv"].empty() ||
      !std::all_of(m["argv"].begin(), m["argv"].end(), [](const json& a) { return a.is_string(); }))
    r.add(f, "argv is not a list of strings");
  if (!m.contains("seed") || !is_count(m["seed"])) r.add(f, "seed is not a count");
  if (!m.contains("threads") || !is_count(m["threads"]) || m["threads"] == 0)
    r.add(f, "threads is not a positive count");
  if (m.contains("layers") && is_count(m["layers"]) && m["layers"] != 0)
    shape.layers = m["layers"].get<int>();
  else
    r.add(f, "layers is not a positive count");
  if (m.contains("frames_planned") && is_count(m["frames_planned"]))
    shape.frames_planned = m["frames_planned"].get<int>();
  else
    r.add(f, "frames_planned is not a count");
  if (m.contains("fps") && is_real(m["fps"]) && m["fps"].get<double>() > 0)
    shape.fps = m["fps"].get<double>();
  else
    r.add(f, "fps is not a positive number");
  if (!m.contains("frames") || !m["frames"].is_array()) r.add(f, "frames is not a frame table");

  // The resolved scene is the one the manifest describes.
  if (!scene) return shape;
  const std::string s = "scene.resolved.json";
  const json& sc = *scene;
  if (!sc.contains("version") || sc["version"] != 1) r.add(s, "version is not 1");
  const json time = sc.value("time", json::object());
  if (!time.contains("frames") || time["frames"] != shape.frames_planned)
    r.add(s, "time.frames differs from manifest.json's frames_planned " +
                 std::to_string(shape.frames_planned));
  if (!time.contains("fps") || !is_real(time["fps"]) ||
      !same_time(time["fps"].get<double>(), shape.fps))
    r.add(s, "time.fps differs from manifest.json's fps");
  const json layers = sc.value("sheet", json::object()).value("layers", json::array());
  if (static_cast<int>(layers.size()) != shape.layers)
    r.add(s, "sheet.layers has " + std::to_string(layers.size()) + " layers, manifest.json says " +
                 std::to_string(shape.layers));
  shape.handles = static_cast<int>(sc.value("handles", json::array()).size());
  shape.obstacles = static_cast<int>(sc.value("obstacles", json::array()).size());
  const json every = sc.value("output", json::object()).value("every", json(1));
  if (is_count(every) && every != 0)
    shape.every = every.get<int>();
  else
    r.add(s, "output.every is not a positive count");
  return shape;
}

// ---------------------------------------------------------------------------------------
// stats.jsonl

/// Checks one stats line, the object for frame `line`.
void check_stats_row(Report& r, const json& row, int line, const RunShape& shape) {
  const std::string f = "stats.jsonl line " + std::to_string(line);
  auto need = [&](const char* key, bool ok, const std::string& expected) {
    if (!row.contains(key))
      r.add(f, std::string("lacks key \"") + key + "\"");
    else if (!ok)
      r.add(f, std::string("\"") + key + "\" is " + row[key].dump() + ", expected " + expected);
  };
  auto has = [&](const char* key) { return row.contains(key); };
  auto per_layer = [&](const char* key) {
    return has(key) && row[key].is_array() && static_cast<int>(row[key].size()) == shape.layers &&
           std::all_of(row[key].begin(), row[key].end(), is_count);
  };
  const std::string layer_list =
      "a list of " + std::to_string(shape.layers) + " counts (per layer)";

  need("frame", has("frame") && row["frame"] == line, "frame " + std::to_string(line));
  need("time",
       has("time") && is_real(row["time"]) &&
           (shape.fps <= 0 || same_time(row["time"].get<double>(), line / shape.fps)),
       "frame / fps = " + std::to_string(line / shape.fps));
  need("wall_ms", has("wall_ms") && is_real(row["wall_ms"]), "a number of milliseconds");
  bool stages = has("stage_ms") && row["stage_ms"].is_object();
  for (const char* stage : {"remesh", "dynamics", "fracture", "output"})
    stages = stages && row["stage_ms"].contains(stage) && is_real(row["stage_ms"][stage]);
  need("stage_ms", stages, "{remesh, dynamics, fracture, output} in milliseconds");
  for (const char* key : {"triangles", "vertices", "new_cuts", "springs_alive", "pcg_iterations"})
    need(key, has(key) && is_count(row[key]), "a count");
  for (const char* key : {"nodes", "cuts", "fragments"}) need(key, per_layer(key), layer_list);
  for (const char* key : {"kinetic_energy", "elastic_energy", "min_angle_deg", "max_stretch"})
    need(key, has(key) && is_real(row[key]), "a finite number");
  // lamina's addition: the energy ledger, every entry a finite number of joules.
  bool ledger = has("energy") && row["energy"].is_object();
  if (ledger) {
    const json& e = row["energy"];
    for (const char* key :
         {"kinetic", "membrane", "bending", "springs", "gravity", "total", "change", "balance"})
      ledger = ledger && e.contains(key) && is_real(e[key]);
    for (const char* key : {"handles", "bodies", "contact"})
      ledger = ledger && e.contains("work") && e["work"].contains(key) && is_real(e["work"][key]);
    for (const char* key :
         {"fracture", "damping", "drag", "integrator", "linearisation", "strain_limit",
          "layer_order", "self_contact", "springs_broken", "remesh"})
      ledger = ledger && e.contains("dissipated") && e["dissipated"].contains(key) &&
               is_real(e["dissipated"][key]);
  }
  need("energy", ledger,
       "{kinetic, membrane, bending, springs, gravity, total, change, work {...}, dissipated "
       "{...}, balance}, each a finite number (docs/dynamics.md)");
  need("handle_forces",
       has("handle_forces") && row["handle_forces"].is_array() &&
           static_cast<int>(row["handle_forces"].size()) == shape.handles &&
           std::all_of(row["handle_forces"].begin(), row["handle_forces"].end(), is_vec3),
       "[fx, fy, fz] for each of the " + std::to_string(shape.handles) + " handles");
  need("obstacles",
       has("obstacles") && row["obstacles"].is_array() &&
           static_cast<int>(row["obstacles"].size()) == shape.obstacles &&
           std::all_of(row["obstacles"].begin(), row["obstacles"].end(),
                       [](const json& o) {
                         return o.is_object() && o.contains("position") && is_vec3(o["position"]) &&
                                o.contains("velocity") && is_vec3(o["velocity"]);
                       }),
       "{position, velocity} for each of the " + std::to_string(shape.obstacles) + " obstacles");
}

struct Stats {
  std::map<int, json> rows;  ///< the lines that parsed, by line number (= frame)
  int lines = 0;             ///< frames that ran
};

/// Reads stats.jsonl and checks every line.
Stats check_stats(Report& r, const RunShape& shape) {
  Stats stats;
  const std::string f = "stats.jsonl";
  const auto text = read_bytes(r.out / f);
  if (!text) {
    r.add(f, "missing");
    return stats;
  }
  if (!text->empty() && text->back() != '\n') r.add(f, "the last line is not ended (torn write)");
  std::istringstream in(*text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    stats.lines = n;
    const json row = json::parse(line, nullptr, false);
    if (row.is_discarded() || !row.is_object()) {
      r.add(f + " line " + std::to_string(n), "is not a JSON object");
      continue;
    }
    check_stats_row(r, row, n, shape);
    stats.rows[n] = row;
  }
  return stats;
}

// ---------------------------------------------------------------------------------------
// Frame table and frame files

void check_frames(Report& r, const json& manifest, const std::optional<json>& summary,
                  const RunShape& shape, const std::map<int, json>& stats, int ran) {
  const std::string mf = "manifest.json";

  // Which frames the table must list: 0 … ran every `output.every`, and the last one of a
  // completed run.
  std::set<int> expected;
  for (int fr = 0; fr <= ran; fr += shape.every) expected.insert(fr);
  if (summary && summary->value("status", "") == "completed") expected.insert(ran);

  std::set<std::string> listed;
  std::set<int> seen;
  int previous = -1;
  const json table = manifest.value("frames", json::array());
  for (const json& row : table) {
    if (!row.is_object() || !row.contains("frame") || !is_count(row["frame"]) ||
        !row.contains("time") || !is_real(row["time"]) || !row.contains("files") ||
        !row["files"].is_array()) {
      r.add(mf, "a frame table row is not {frame, time, files}: " + row.dump());
      continue;
    }
    const int fr = row["frame"].get<int>();
    const std::string at = "frame " + std::to_string(fr);
    if (fr <= previous) r.add(mf, "the frame table is not in increasing order at " + at);
    previous = fr;
    seen.insert(fr);
    if (!expected.count(fr))
      r.add(mf, "the frame table lists " + at + ", which is not a written frame of the " +
                    std::to_string(ran) + " that ran");
    const double t = row["time"].get<double>();
    if (fr == 0 && t != 0) r.add(mf, "frame 0 has time " + std::to_string(t) + ", expected 0");
    if (stats.count(fr) && stats.at(fr).contains("time") && is_real(stats.at(fr)["time"]) &&
        !same_time(t, stats.at(fr)["time"].get<double>()))
      r.add(mf, at + " has time " + std::to_string(t) + ", stats.jsonl says " +
                    stats.at(fr)["time"].dump());

    std::set<std::string> files;
    for (const json& file : row["files"]) {
      if (!is_text(file)) {
        r.add(mf, at + " lists a file that is not a name: " + file.dump());
        continue;
      }
      const std::string name = file.get<std::string>();
      files.insert(name);
      listed.insert(name);
      // A frame file named after another frame than the row's.
      std::optional<int> numbered;
      if (const auto in_frames = match_numbered(name, "frames/layer{}_{5}.ply"))
        numbered = (*in_frames)[1];
      else if (const auto in_material = match_numbered(name, "material/{5}.ply"))
        numbered = (*in_material)[0];
      if (numbered && *numbered != fr) r.add(name, "listed under " + at + " in manifest.json");
      if (!fs::is_regular_file(r.out / name))
        r.add(name, "missing (manifest.json " + at + " lists it)");
    }
    for (int l = 0; l < shape.layers; ++l)
      if (!files.count(layer_file(l, fr))) r.add(mf, at + " does not list " + layer_file(l, fr));
    if (fr == 0 && !files.count("material/00000.ply"))
      r.add(mf, "frame 0 does not list material/00000.ply");
  }
  for (int fr : expected)
    if (!seen.count(fr)) r.add(mf, "the frame table lacks frame " + std::to_string(fr));

  // Every frame file: named by the contract, listed, and a valid PLY of the right size.
  auto stats_count = [&](int fr, const char* key, int layer) -> std::optional<std::int64_t> {
    if (!stats.count(fr) || !stats.at(fr).contains(key)) return std::nullopt;
    json item = stats.at(fr)[key];
    if (layer >= 0)
      item = item.is_array() && layer < static_cast<int>(item.size())
                 ? item[static_cast<std::size_t>(layer)]
                 : json();
    if (!is_count(item)) return std::nullopt;
    return item.get<std::int64_t>();
  };
  auto expect_count = [&](const std::string& file, const std::map<std::string, std::size_t>& c,
                          const char* element, std::optional<std::int64_t> want,
                          const std::string& source) {
    const std::size_t have = c.count(element) ? c.at(element) : 0;
    if (want && static_cast<std::int64_t>(have) != *want)
      r.add(file, std::to_string(have) + " " + element + " rows, stats.jsonl says " +
                      std::to_string(*want) + " " + source);
  };
  for (const auto& [dir, pattern] :
       {std::pair<std::string, const char*>{"frames", "layer{1,6}_{5}.ply"},
        {"material", "{5}.ply"}}) {
    if (!fs::is_directory(r.out / dir)) {
      r.add(dir + "/", "missing");
      continue;
    }
    for (const auto& entry : fs::directory_iterator(r.out / dir)) {
      const std::string leaf = entry.path().filename().string();
      const std::string name = dir + "/" + leaf;
      const auto m = match_numbered(leaf, pattern);
      if (!m) {
        r.add(name, dir == "frames" ? "does not match layer<L>_<FFFFF>.ply"
                                    : "does not match <FFFFF>.ply");
        continue;
      }
      if (!listed.count(name)) r.add(name, "not listed in manifest.json's frame table");
      if (dir == "frames") {
        const int layer = (*m)[0], fr = (*m)[1];
        if (layer >= shape.layers)
          r.add(name, "layer " + std::to_string(layer) + " but the run has " +
                          std::to_string(shape.layers));
        const auto counts = check_ply(r, name, kLayerPly);
        if (!counts) continue;
        expect_count(name, *counts, "vertex", stats_count(fr, "nodes", layer), "nodes");
        expect_count(name, *counts, "face", stats_count(fr, "triangles", -1), "triangles");
      } else {
        const int fr = (*m)[0];
        const auto counts = check_ply(r, name, kMaterialPly);
        if (!counts) continue;
        expect_count(name, *counts, "vertex", stats_count(fr, "vertices", -1), "vertices");
        expect_count(name, *counts, "face", stats_count(fr, "triangles", -1), "triangles");
      }
    }
  }
}

void check_checkpoints(Report& r, int ran) {
  const fs::path dir = r.out / "checkpoints";
  if (!fs::is_directory(dir)) return;  // a run may write none
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string leaf = entry.path().filename().string();
    const auto m = match_numbered(leaf, "{5}.ckpt");
    if (!m)
      r.add("checkpoints/" + leaf, "does not match <FFFFF>.ckpt");
    else if ((*m)[0] > ran)
      r.add("checkpoints/" + leaf, "is after the last frame that ran, " + std::to_string(ran));
  }
}

}  // namespace

std::vector<std::string> output_contract_problems(const std::filesystem::path& out) {
  Report r{out, {}};
  if (!fs::is_directory(out)) {
    r.add(out.string(), "not a folder");
    return r.problems;
  }

  // The files every run writes.
  const auto manifest = read_json(r, "manifest.json");
  const auto scene = read_json(r, "scene.resolved.json");
  const auto summary = read_json(r, "summary.json");
  const auto log = read_bytes(out / "log.txt");
  if (!log)
    r.add("log.txt", "missing");
  else if (log->empty())
    r.add("log.txt", "is empty");

  // What the run is, what ran, and what the summary says about it.
  const RunShape shape = manifest ? check_manifest(r, *manifest, scene) : RunShape{};
  const Stats stats = check_stats(r, shape);
  const int ran = stats.lines;
  if (summary) {
    const std::string status = summary->value("status", "");
    if (status != "completed" && status != "failed" && status != "interrupted")
      r.add("summary.json",
            "status is \"" + status + "\", expected completed, failed or interrupted");
    if (!summary->contains("frames_done") || (*summary)["frames_done"] != ran)
      r.add("summary.json", "frames_done is " + summary->value("frames_done", json()).dump() +
                                ", stats.jsonl has " + std::to_string(ran) + " frames");
    if (manifest && status == "completed" && ran != shape.frames_planned)
      r.add("manifest.json", "frames_planned is " + std::to_string(shape.frames_planned) +
                                 " but the completed run has " + std::to_string(ran) + " frames");
    if (status != "completed" && !is_text(summary->value("reason", json())))
      r.add("summary.json", "a run that did not complete gives no reason");
  }
  if (manifest) check_frames(r, *manifest, summary, shape, stats.rows, ran);
  check_checkpoints(r, ran);
  return r.problems;
}

}  // namespace lamina::test
