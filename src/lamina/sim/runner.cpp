#include "lamina/sim/runner.hpp"

#include <unistd.h>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "lamina/core/atomic_file.hpp"
#include "lamina/core/error.hpp"
#include "lamina/core/hash.hpp"
#include "lamina/core/numbered_name.hpp"
#include "lamina/core/version.hpp"
#include "lamina/io/checkpoint.hpp"
#include "lamina/io/image.hpp"
#include "lamina/io/pvd_collection.hpp"
#include "lamina/io/run_folder.hpp"
#include "lamina/scene/scene_io.hpp"
#include "lamina/sim/simulation.hpp"

namespace lamina {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::shared_ptr<spdlog::logger> make_logger(const RunFolder& folder, bool truncate,
                                            Verbosity verbosity) {
  auto console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  console->set_level(verbosity == Verbosity::Quiet     ? spdlog::level::err
                     : verbosity == Verbosity::Verbose ? spdlog::level::info
                                                       : spdlog::level::warn);
  auto file =
      std::make_shared<spdlog::sinks::basic_file_sink_mt>(folder.log_path().string(), truncate);
  file->set_level(spdlog::level::info);
  auto log = std::make_shared<spdlog::logger>("lamina", spdlog::sinks_init_list{console, file});
  log->set_level(spdlog::level::info);
  log->flush_on(spdlog::level::info);
  return log;
}

/// Progress on stderr: a redrawn bar on a terminal, plain lines, JSON lines, or nothing.
class Progress {
 public:
  Progress(ProgressMode mode, int frames) : frames_(frames) {
    mode_ =
        mode == ProgressMode::Auto ? (::isatty(2) ? ProgressMode::Bar : ProgressMode::Plain) : mode;
  }
  void frame(const FrameStats& s, double elapsed_s, int first_frame) {
    const int done = s.frame - first_frame;
    const double eta = done > 0 ? elapsed_s / done * (frames_ - s.frame) : 0.0;
    int cuts = 0;
    for (int c : s.cuts) cuts += c;
    switch (mode_) {
      case ProgressMode::Bar: {
        const int width = 30, filled = frames_ > 0 ? width * s.frame / frames_ : width;
        std::fprintf(stderr, "\r[%s%s] frame %d/%d  t=%.3f s  ETA %.0f s  %d tris  %d cuts ",
                     std::string(static_cast<std::size_t>(filled), '#').c_str(),
                     std::string(static_cast<std::size_t>(width - filled), '.').c_str(), s.frame,
                     frames_, s.time, eta, s.triangles, cuts);
        if (s.frame == frames_) std::fprintf(stderr, "\n");
        break;
      }
      case ProgressMode::Plain:
        std::fprintf(stderr, "frame %d/%d t=%.4f s %.1f ms %d triangles %d cuts ETA %.0f s\n",
                     s.frame, frames_, s.time, s.wall_ms, s.triangles, cuts, eta);
        break;
      case ProgressMode::Json:
        std::fprintf(stderr,
                     "{\"frame\":%d,\"frames\":%d,\"time\":%.6g,\"wall_ms\":%.3f,\"triangles\":%d,"
                     "\"cuts\":%d,"
                     "\"eta_s\":%.1f}\n",
                     s.frame, frames_, s.time, s.wall_ms, s.triangles, cuts, eta);
        break;
      default:
        break;
    }
    std::fflush(stderr);
  }

 private:
  ProgressMode mode_;
  int frames_;
};

/// Each layer's colour texture, read (empty for a layer without one). A file that is not a
/// readable PNG is an invalid scene, named by its field; it is read before the run folder
/// is touched, so a bad image loses nothing.
std::vector<std::optional<Image>> read_layer_textures(const Scene& scene,
                                                      const std::string& scene_file) {
  std::vector<std::optional<Image>> out;
  for (std::size_t l = 0; l < scene.sheet.layers.size(); ++l) {
    const LayerTexture& t = scene.sheet.layers[l].texture;
    out.emplace_back();
    if (t.image.empty()) continue;
    try {
      out.back() = read_png(t.image);
    } catch (const Error& e) {
      throw Error(e.kind() == ErrorKind::Io ? ErrorKind::InvalidScene : e.kind(),
                  scene_file + ": /sheet/layers/" + std::to_string(l) + "/texture/image",
                  std::string(e.what()) + "; expected a colour PNG");
    }
  }
  return out;
}

std::vector<std::string> ply_comments(const Simulation& sim, int layer) {
  return {"lamina " + version() + " " + git_hash(), "scene " + sim.scene().name,
          "layer " + std::to_string(layer), "frame " + std::to_string(sim.frame()),
          "time " + std::to_string(sim.time())};
}

/// Writes a run's frames, stats, checkpoints, manifest and summary as its Simulation
/// advances; shared by `run` and `resume`.
class Driver {
 public:
  Driver(Simulation& sim, const RunFolder& folder, nlohmann::ordered_json manifest,
         std::string scene_hash, std::shared_ptr<spdlog::logger> log)
      : sim_(sim),
        folder_(folder),
        manifest_(std::move(manifest)),
        hash_(std::move(scene_hash)),
        log_(std::move(log)) {
    const Scene& scene = sim_.scene();
    for (const Vec2& p : scene.sheet.outline) uv_box_.extend(p);
    const auto& f = scene.output.formats;
    write_obj_ = std::find(f.begin(), f.end(), "obj") != f.end();
    write_vtu_ = std::find(f.begin(), f.end(), "vtu") != f.end();
    // A resumed run lists the VTU files already written.
    for (const auto& row : manifest_["frames"])
      for (const auto& file : row["files"]) {
        const std::string name = file.get<std::string>();
        if (const auto n = match_numbered(name, "vtu/layer{}_{}.vtu"))
          pvd_.add(row["time"].get<double>(), (*n)[0], name);
      }
  }

  void write_frame(bool topology_changed) {
    nlohmann::ordered_json row;
    row["frame"] = sim_.frame();
    row["time"] = sim_.time();
    auto& files = row["files"] = nlohmann::ordered_json::array();
    for (int l = 0; l < static_cast<int>(sim_.layers().size()); ++l) {
      const LayerFrame fr = sim_.layer_frame(l);
      files.push_back(folder_.write_layer(l, sim_.frame(), fr, ply_comments(sim_, l)));
      if (write_obj_) {
        // A textured layer's texture coordinates are in units of its image, so any viewer
        // repeats the image as the renderer does; others span the sheet's box.
        const Layer& layer = sim_.scene().sheet.layers[static_cast<std::size_t>(l)];
        const bool textured = !layer.texture.image.empty();
        const Vec2 uv_min = textured ? Vec2::Zero().eval() : Vec2(uv_box_.min());
        const Vec2 uv_size = textured ? layer.texture.size : Vec2(uv_box_.sizes());
        for (const std::string& f :
             folder_.write_layer_obj(l, sim_.frame(), fr, layer.color, uv_min, uv_size, textured))
          files.push_back(f);
      }
      if (write_vtu_) {
        const std::string vtu = folder_.write_layer_vtu(l, sim_.frame(), sim_.time(), fr);
        pvd_.add(sim_.time(), l, vtu);
        files.push_back(vtu);
      }
    }
    if (write_vtu_) folder_.write_pvd(pvd_);
    if (topology_changed) files.push_back(folder_.write_material(sim_.frame(), sim_.mesh()));
    manifest_["frames"].push_back(row);
    folder_.write_json("manifest.json", manifest_);
  }

  void write_checkpoint() {
    const fs::path p = folder_.checkpoint_path(sim_.frame());
    write_file_atomic(p, encode_checkpoint(sim_.checkpoint(hash_)));
    log_->info("checkpoint {}", p.filename().string());
  }

  /// Simulates to the scene's frame count. Returns the outcome; simulation failures are
  /// caught, logged and summarised, everything else propagates.
  RunOutcome drive(ProgressMode mode, const std::atomic<bool>* interrupt) {
    const Scene& scene = sim_.scene();
    RunOutcome outcome;
    outcome.out = folder_.root();
    outcome.frames_done = sim_.frame();
    const int first = sim_.frame();
    const int every = std::max(1, scene.output.every);
    const int ckpt_every = scene.output.checkpoint_every;
    const auto t_run = Clock::now();
    Progress progress(mode, scene.time.frames);
    try {
      while (sim_.frame() < scene.time.frames) {
        FrameStats st = sim_.advance_frame();
        const auto t_out = Clock::now();
        for (const CutRecord& c : st.cut_log)
          log_->info(
              "frame {}: crack in layer {} at ({:.6f}, {:.6f}) along ({:.4f}, {:.4f}), "
              "ratio {:.4f}, released {:.3e} J, dissipated {:.3e} J",
              st.frame, c.layer, c.point.x(), c.point.y(), c.direction.x(), c.direction.y(),
              c.ratio, c.released_energy, c.dissipated_energy);
        // A changed material mesh is written with the next frame that is written.
        material_changed_ = material_changed_ || st.new_cuts > 0;
        // Frames are written every `output.every` frames, and always the last one.
        if (sim_.frame() % every == 0 || sim_.frame() == scene.time.frames) {
          write_frame(material_changed_);
          material_changed_ = false;
        }
        st.output_ms = std::chrono::duration<double, std::milli>(Clock::now() - t_out).count();
        st.wall_ms += st.output_ms;
        folder_.append_stats(to_json(st));
        outcome.frames_done = sim_.frame();
        const bool stop = interrupt && interrupt->load();
        if ((ckpt_every > 0 && sim_.frame() % ckpt_every == 0) || stop) write_checkpoint();
        if (st.pcg_unconverged > 0)
          log_->warn("frame {}: {} substeps stopped at the PCG iteration cap", st.frame,
                     st.pcg_unconverged);
        progress.frame(st, seconds_since(t_run), first);
        if (stop) {
          outcome.exit_code = static_cast<int>(ErrorKind::Interrupted);
          outcome.reason = "interrupted after frame " + std::to_string(sim_.frame()) +
                           "; `lamina resume " + folder_.root().string() + "` continues";
          log_->warn("{}", outcome.reason);
          summary("interrupted", outcome, t_run);
          return outcome;
        }
      }
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::Simulation) throw;
      outcome.exit_code = e.exit_code();
      outcome.reason = e.what();
      log_->error("simulation failed: {}", e.what());
      summary("failed", outcome, t_run);
      return outcome;
    }
    log_->info("done: {} frames, {:.2f} s", sim_.frame(), seconds_since(t_run));
    summary("completed", outcome, t_run);
    return outcome;
  }

 private:
  void summary(const std::string& status, const RunOutcome& outcome, Clock::time_point t_run) {
    nlohmann::ordered_json s;
    s["status"] = status;
    s["reason"] = outcome.reason;
    s["frames_done"] = outcome.frames_done;
    s["frames_planned"] = sim_.scene().time.frames;
    s["wall_s"] = seconds_since(t_run);
    const FrameStats m = sim_.measure();
    s["triangles"] = m.triangles;
    s["vertices"] = m.vertices;
    s["nodes"] = m.nodes;
    s["cuts"] = m.cuts;
    s["fragments"] = m.fragments;
    s["springs_alive"] = m.springs_alive;
    s["kinetic_energy"] = m.kinetic_energy;
    s["elastic_energy"] = m.elastic_energy;
    folder_.write_json("summary.json", s);
  }

  Simulation& sim_;
  const RunFolder& folder_;
  nlohmann::ordered_json manifest_;
  std::string hash_;
  std::shared_ptr<spdlog::logger> log_;
  Eigen::AlignedBox2d uv_box_;  ///< OBJ texture coordinates span the sheet's material box
  bool material_changed_ = false;
  bool write_obj_ = false, write_vtu_ = false;
  PvdCollection pvd_;
};

int thread_count(int requested) {
  return requested > 0 ? requested : tbb::info::default_concurrency();
}

/// Keeps only what belongs to frames ≤ frame: stats lines, frame files, material meshes,
/// checkpoints, and the manifest's frame table.
/// The frame of a numbered output file (`layer1_00042.ply`, `00042.ckpt`): the five digits
/// before its extension.
std::optional<int> file_frame(const std::string& name) {
  const std::size_t dot = name.rfind('.');
  if (dot == std::string::npos || dot < 5) return std::nullopt;
  const std::string ext = name.substr(dot + 1);
  if (ext != "ply" && ext != "ckpt" && ext != "obj" && ext != "vtu") return std::nullopt;
  const auto n = match_numbered(std::string_view(name).substr(dot - 5), "{5}." + ext);
  if (!n) return std::nullopt;
  return (*n)[0];
}

void truncate_after(const RunFolder& folder, int frame, nlohmann::ordered_json& manifest) {
  std::ifstream in(folder.stats_path());
  std::string line, kept;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    try {
      if (nlohmann::json::parse(line).at("frame").get<int>() <= frame) kept += line + "\n";
    } catch (const nlohmann::json::exception&) {
      // A torn last line from the killed run: drop it.
    }
  }
  write_file_atomic(folder.stats_path(), kept);
  for (const char* sub : {"frames", "material", "checkpoints", "obj", "vtu"}) {
    const fs::path dir = folder.root() / sub;
    if (!fs::exists(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      const std::optional<int> numbered = file_frame(name);
      if (numbered && *numbered > frame)
        fs::remove(e.path());
      else if (name.size() > 4 && name.substr(name.size() - 4) == ".tmp")
        fs::remove(e.path());
    }
  }
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const auto& row : manifest["frames"])
    if (row["frame"].get<int>() <= frame) rows.push_back(row);
  manifest["frames"] = rows;
}

}  // namespace

RunOutcome run_scene(const RunRequest& req) {
  // Everything that can be refused is checked before the output folder is touched.
  std::vector<std::string> overrides = req.overrides;
  if (req.frames) overrides.push_back("time.frames=" + std::to_string(*req.frames));
  if (req.seed) overrides.push_back("seed=" + std::to_string(*req.seed));
  if (req.checkpoint_every)
    overrides.push_back("output.checkpoint_every=" + std::to_string(*req.checkpoint_every));
  Scene scene = load_scene(req.scene_path, overrides);
  const fs::path out = req.out ? *req.out : fs::path("out") / scene.name;
  const int threads = thread_count(req.threads);
  tbb::global_control threads_control(tbb::global_control::max_allowed_parallelism,
                                      static_cast<std::size_t>(threads));
  const std::string resolved_text = scene_to_json(scene).dump(2) + "\n";
  const std::string scene_hash = scene_fingerprint(scene);
  const auto textures = read_layer_textures(scene, req.scene_path.string());
  Simulation sim(scene);

  const RunFolder folder = RunFolder::create(out, req.force);
  write_file_atomic(folder.root() / "scene.resolved.json", resolved_text);
  for (std::size_t l = 0; l < textures.size(); ++l)
    if (textures[l]) folder.write_layer_texture(static_cast<int>(l), *textures[l]);
  auto log = make_logger(folder, true, req.verbosity);
  log->info("lamina {} ({}) scene '{}' → {}", version(), git_hash(), scene.name, out.string());
  log->info("{} triangles, {} vertices, {} layers, {} nodes; {} threads", sim.mesh().num_faces(),
            sim.mesh().num_vertices(), sim.layers().size(), sim.model().num_nodes(), threads);

  nlohmann::ordered_json manifest;
  manifest["format"] = "lamina-run";
  manifest["version"] = 1;
  manifest["lamina_version"] = version();
  manifest["git_hash"] = git_hash();
  manifest["argv"] = req.argv;
  manifest["scene"] = fs::absolute(req.scene_path).string();
  manifest["scene_name"] = scene.name;
  manifest["scene_hash"] = scene_hash;
  manifest["seed"] = scene.seed;
  manifest["threads"] = threads;
  manifest["frames_planned"] = scene.time.frames;
  manifest["fps"] = scene.time.fps;
  manifest["layers"] = scene.sheet.layers.size();
  manifest["resumed"] = nlohmann::ordered_json::array();
  manifest["frames"] = nlohmann::ordered_json::array();

  Driver driver(sim, folder, manifest, scene_hash, log);
  driver.write_frame(true);
  return driver.drive(req.verbosity == Verbosity::Quiet ? ProgressMode::None : req.progress,
                      req.interrupt);
}

RunOutcome resume_run(const ResumeRequest& req) {
  const RunFolder folder = RunFolder::open(req.out);
  auto manifest = nlohmann::ordered_json::parse(read_file(folder.root() / "manifest.json"));
  std::vector<std::string> overrides;
  if (req.frames) overrides.push_back("time.frames=" + std::to_string(*req.frames));
  const fs::path resolved = folder.root() / "scene.resolved.json";
  const Scene scene = parse_scene(read_file(resolved), resolved.string(), folder.root(), overrides);
  const std::string scene_hash = scene_fingerprint(scene);
  if (scene_hash != manifest.value("scene_hash", std::string()))
    throw Error(ErrorKind::InvalidScene, resolved.string(),
                "the scene changed since the run started (hash " + scene_hash + ", the run's is " +
                    manifest.value("scene_hash", std::string("?")) + "); refusing to resume");

  // The newest checkpoint that reads back whole and belongs to this scene.
  std::vector<fs::path> candidates;
  if (fs::exists(folder.root() / "checkpoints"))
    for (const auto& e : fs::directory_iterator(folder.root() / "checkpoints"))
      if (e.path().extension() == ".ckpt") candidates.push_back(e.path());
  std::sort(candidates.rbegin(), candidates.rend());
  std::optional<CheckpointData> ckpt;
  std::vector<std::string> skipped;
  for (const fs::path& p : candidates) {
    try {
      CheckpointData c = decode_checkpoint(read_file(p), p.string());
      if (c.scene_hash != scene_hash) {
        skipped.push_back(p.filename().string() + " (another scene)");
        continue;
      }
      ckpt = std::move(c);
      break;
    } catch (const Error& e) {
      skipped.push_back(p.filename().string() + " (" + e.what() + ")");
    }
  }
  if (!ckpt)
    throw Error(
        ErrorKind::Io, folder.root().string(),
        "no valid checkpoint to resume from" + std::string(skipped.empty() ? "" : "; skipped: ") +
            [&] {
              std::string s;
              for (const auto& k : skipped) s += (s.empty() ? "" : ", ") + k;
              return s;
            }());
  if (ckpt->frame >= scene.time.frames)
    throw Error(ErrorKind::Usage, folder.root().string(),
                "the newest checkpoint is at frame " + std::to_string(ckpt->frame) +
                    ", already at the run's " + std::to_string(scene.time.frames) +
                    " frames; pass --frames N with N larger");

  const int threads = thread_count(req.threads);
  tbb::global_control threads_control(tbb::global_control::max_allowed_parallelism,
                                      static_cast<std::size_t>(threads));
  // A texture lost from the folder is copied again from the scene's image.
  std::vector<std::optional<Image>> textures;
  for (std::size_t l = 0; l < scene.sheet.layers.size(); ++l)
    if (!scene.sheet.layers[l].texture.image.empty() &&
        !fs::exists(folder.texture_path(static_cast<int>(l)))) {
      if (textures.empty()) textures = read_layer_textures(scene, resolved.string());
      folder.write_layer_texture(static_cast<int>(l), *textures[l]);
    }
  Simulation sim(scene, *ckpt);
  auto log = make_logger(folder, false, req.verbosity);
  for (const auto& k : skipped) log->warn("skipped checkpoint {}", k);
  log->info("resuming at frame {} of {} ({} threads)", ckpt->frame, scene.time.frames, threads);
  truncate_after(folder, ckpt->frame, manifest);
  manifest["frames_planned"] = scene.time.frames;
  manifest["resumed"].push_back(
      {{"from_frame", ckpt->frame}, {"argv", req.argv}, {"threads", threads}});
  // The resolved scene records the new frame count (its hash leaves time.frames out).
  write_file_atomic(resolved, scene_to_json(scene).dump(2) + "\n");

  Driver driver(sim, folder, manifest, scene_hash, log);
  return driver.drive(req.verbosity == Verbosity::Quiet ? ProgressMode::None : req.progress,
                      req.interrupt);
}

}  // namespace lamina
