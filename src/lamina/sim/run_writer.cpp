#include "lamina/sim/run_writer.hpp"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <algorithm>
#include <optional>

#include "lamina/core/atomic_file.hpp"
#include "lamina/core/error.hpp"
#include "lamina/core/numbered_name.hpp"
#include "lamina/core/version.hpp"
#include "lamina/io/checkpoint.hpp"
#include "lamina/io/image.hpp"
#include "lamina/scene/scene_io.hpp"

namespace lamina {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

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

std::vector<std::string> ply_comments(const Simulation& sim, int layer) {
  return {"lamina " + version() + " " + git_hash(), "scene " + sim.scene().name,
          "layer " + std::to_string(layer), "frame " + std::to_string(sim.frame()),
          "time " + std::to_string(sim.time())};
}

nlohmann::ordered_json new_manifest(const Simulation& sim, const NewRunFolder& request,
                                    const std::string& scene_hash) {
  const Scene& scene = sim.scene();
  nlohmann::ordered_json manifest;
  manifest["format"] = "lamina-run";
  manifest["version"] = 1;
  manifest["lamina_version"] = version();
  manifest["git_hash"] = git_hash();
  manifest["argv"] = request.argv;
  manifest["scene"] =
      request.scene_file.empty() ? std::string() : fs::absolute(request.scene_file).string();
  manifest["scene_name"] = scene.name;
  manifest["scene_hash"] = scene_hash;
  manifest["seed"] = scene.seed;
  manifest["threads"] = request.threads;
  manifest["frames_planned"] = scene.time.frames;
  manifest["fps"] = scene.time.fps;
  manifest["layers"] = scene.sheet.layers.size();
  manifest["resumed"] = nlohmann::ordered_json::array();
  manifest["frames"] = nlohmann::ordered_json::array();
  return manifest;
}

}  // namespace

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

std::unique_ptr<RunWriter> RunWriter::start(const Simulation& sim, const NewRunFolder& request) {
  const Scene& scene = sim.scene();
  // Everything that can be refused is checked before the output folder is touched.
  const auto textures = read_layer_textures(scene, request.scene_file);
  const std::string resolved_text = scene_to_json(scene).dump(2) + "\n";
  const RunFolder folder = RunFolder::create(request.out, request.force);
  write_file_atomic(folder.root() / "scene.resolved.json", resolved_text);
  for (std::size_t l = 0; l < textures.size(); ++l)
    if (textures[l]) folder.write_layer_texture(static_cast<int>(l), *textures[l]);
  auto log = make_logger(folder, true, request.verbosity);
  log->info("lamina {} ({}) scene '{}' → {}", version(), git_hash(), scene.name,
            request.out.string());
  log->info("{} triangles, {} vertices, {} layers, {} nodes; {} threads", sim.mesh().num_faces(),
            sim.mesh().num_vertices(), sim.layers().size(), sim.model().num_nodes(),
            request.threads);
  std::unique_ptr<RunWriter> writer(new RunWriter(
      sim, folder, new_manifest(sim, request, scene_fingerprint(scene)), std::move(log)));
  writer->write_frame(true);
  return writer;
}

std::unique_ptr<RunWriter> RunWriter::reopen(const Simulation& sim, const RunFolder& folder,
                                             nlohmann::ordered_json manifest, Verbosity verbosity) {
  return std::unique_ptr<RunWriter>(
      new RunWriter(sim, folder, std::move(manifest), make_logger(folder, false, verbosity)));
}

RunWriter::RunWriter(const Simulation& sim, const RunFolder& folder,
                     nlohmann::ordered_json manifest, std::shared_ptr<spdlog::logger> log)
    : sim_(sim),
      folder_(folder),
      manifest_(std::move(manifest)),
      hash_(manifest_.value("scene_hash", std::string())),
      scene_revision_(sim.scene_revision()),
      log_(std::move(log)),
      opened_(Clock::now()) {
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

void RunWriter::write_frame(bool topology_changed) {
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

void RunWriter::follow_scene_edits() {
  if (sim_.scene_revision() == scene_revision_) return;
  scene_revision_ = sim_.scene_revision();
  const std::string hash = scene_fingerprint(sim_.scene());
  if (hash == hash_) return;
  hash_ = hash;
  write_file_atomic(folder_.root() / "scene.resolved.json",
                    scene_to_json(sim_.scene()).dump(2) + "\n");
  manifest_["scene_hash"] = hash_;
  folder_.write_json("manifest.json", manifest_);
  log_->info("frame {}: the scene was steered; its keyframes and hash ({}) are rewritten",
             sim_.frame(), hash_);
}

void RunWriter::write_checkpoint() {
  follow_scene_edits();
  const fs::path p = folder_.checkpoint_path(sim_.frame());
  write_file_atomic(p, encode_checkpoint(sim_.checkpoint(hash_)));
  log_->info("checkpoint {}", p.filename().string());
}

void RunWriter::record_frame(FrameStats& stats, bool checkpoint_now) {
  const Scene& scene = sim_.scene();
  const auto t_out = Clock::now();
  for (const CutRecord& c : stats.cut_log)
    log_->info(
        "frame {}: crack in layer {} at ({:.6f}, {:.6f}) along ({:.4f}, {:.4f}), "
        "ratio {:.4f}, released {:.3e} J, dissipated {:.3e} J",
        stats.frame, c.layer, c.point.x(), c.point.y(), c.direction.x(), c.direction.y(), c.ratio,
        c.released_energy, c.dissipated_energy);
  follow_scene_edits();
  // A changed material mesh is written with the next frame that is written.
  material_changed_ = material_changed_ || stats.new_cuts > 0;
  // Frames are written every `output.every` frames, and always the last one.
  const int every = std::max(1, scene.output.every);
  if (sim_.frame() % every == 0 || sim_.frame() == scene.time.frames) {
    write_frame(material_changed_);
    material_changed_ = false;
  }
  stats.output_ms = std::chrono::duration<double, std::milli>(Clock::now() - t_out).count();
  stats.wall_ms += stats.output_ms;
  folder_.append_stats(to_json(stats));
  const int checkpoint_every = scene.output.checkpoint_every;
  if ((checkpoint_every > 0 && sim_.frame() % checkpoint_every == 0) || checkpoint_now)
    write_checkpoint();
  if (stats.pcg_unconverged > 0)
    log_->warn("frame {}: {} substeps stopped at the PCG iteration cap", stats.frame,
               stats.pcg_unconverged);
}

void RunWriter::write_summary(const std::string& status, const RunOutcome& outcome) {
  nlohmann::ordered_json s;
  s["status"] = status;
  s["reason"] = outcome.reason;
  s["frames_done"] = outcome.frames_done;
  s["frames_planned"] = sim_.scene().time.frames;
  s["wall_s"] = std::chrono::duration<double>(Clock::now() - opened_).count();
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

}  // namespace lamina
