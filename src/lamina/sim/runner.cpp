#include "lamina/sim/runner.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include "lamina/core/atomic_file.hpp"
#include "lamina/core/error.hpp"
#include "lamina/core/hash.hpp"
#include "lamina/core/version.hpp"
#include "lamina/io/run_folder.hpp"
#include "lamina/scene/scene_io.hpp"
#include "lamina/sim/simulation.hpp"

namespace lamina {
namespace {

using Clock = std::chrono::steady_clock;

std::shared_ptr<spdlog::logger> make_logger(const RunFolder& folder) {
  auto console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  console->set_level(spdlog::level::warn);
  auto file = std::make_shared<spdlog::sinks::basic_file_sink_mt>(folder.log_path().string(), true);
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
    mode_ = mode == ProgressMode::Auto ? (::isatty(2) ? ProgressMode::Bar : ProgressMode::Plain) : mode;
  }
  void frame(const FrameStats& s, double elapsed_s) {
    const double eta = s.frame > 0 ? elapsed_s / s.frame * (frames_ - s.frame) : 0.0;
    int cuts = 0;
    for (int c : s.cuts) cuts += c;
    switch (mode_) {
      case ProgressMode::Bar: {
        const int width = 30, done = frames_ > 0 ? width * s.frame / frames_ : width;
        std::fprintf(stderr, "\r[%s%s] frame %d/%d  t=%.3f s  ETA %.0f s  %d tris  %d cuts ",
                     std::string(static_cast<std::size_t>(done), '#').c_str(),
                     std::string(static_cast<std::size_t>(width - done), '.').c_str(), s.frame, frames_, s.time, eta,
                     s.triangles, cuts);
        if (s.frame == frames_) std::fprintf(stderr, "\n");
        break;
      }
      case ProgressMode::Plain:
        std::fprintf(stderr, "frame %d/%d t=%.4f s %.1f ms %d triangles %d cuts ETA %.0f s\n", s.frame, frames_,
                     s.time, s.wall_ms, s.triangles, cuts, eta);
        break;
      case ProgressMode::Json:
        std::fprintf(stderr,
                     "{\"frame\":%d,\"frames\":%d,\"time\":%.6g,\"wall_ms\":%.3f,\"triangles\":%d,\"cuts\":%d,"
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

std::vector<std::string> ply_comments(const Simulation& sim, int layer) {
  return {"lamina " + version() + " " + git_hash(), "scene " + sim.scene().name,
          "layer " + std::to_string(layer), "frame " + std::to_string(sim.frame()),
          "time " + std::to_string(sim.time())};
}

}  // namespace

RunOutcome run_scene(const RunRequest& req) {
  // Everything that can be refused is checked before the output folder is touched.
  std::vector<std::string> overrides = req.overrides;
  if (req.frames) overrides.push_back("time.frames=" + std::to_string(*req.frames));
  if (req.seed) overrides.push_back("seed=" + std::to_string(*req.seed));
  Scene scene = load_scene(req.scene_path, overrides);
  const std::filesystem::path out = req.out ? *req.out : std::filesystem::path("out") / scene.name;
  const int threads = req.threads > 0 ? req.threads : tbb::info::default_concurrency();
  tbb::global_control threads_control(tbb::global_control::max_allowed_parallelism,
                                      static_cast<std::size_t>(threads));
  const nlohmann::json resolved = scene_to_json(scene);
  const std::string resolved_text = resolved.dump(2) + "\n";
  const std::string scene_hash = hex64(fnv1a64(resolved.dump()));
  Simulation sim(scene);

  const RunFolder folder = RunFolder::create(out, req.force);
  write_file_atomic(folder.root() / "scene.resolved.json", resolved_text);
  auto log = make_logger(folder);
  log->info("lamina {} ({}) scene '{}' → {}", version(), git_hash(), scene.name, out.string());
  log->info("{} triangles, {} vertices, {} layers, {} nodes; {} threads", sim.mesh().num_faces(),
            sim.mesh().num_vertices(), sim.layers().size(), sim.model().num_nodes(), threads);

  nlohmann::ordered_json manifest;
  manifest["format"] = "lamina-run";
  manifest["version"] = 1;
  manifest["lamina_version"] = version();
  manifest["git_hash"] = git_hash();
  manifest["argv"] = req.argv;
  manifest["scene"] = std::filesystem::absolute(req.scene_path).string();
  manifest["scene_name"] = scene.name;
  manifest["scene_hash"] = scene_hash;
  manifest["seed"] = scene.seed;
  manifest["threads"] = threads;
  manifest["frames_planned"] = scene.time.frames;
  manifest["fps"] = scene.time.fps;
  manifest["layers"] = scene.sheet.layers.size();
  manifest["frames"] = nlohmann::ordered_json::array();

  auto write_frame = [&](bool topology_changed) {
    nlohmann::ordered_json row;
    row["frame"] = sim.frame();
    row["time"] = sim.time();
    auto& files = row["files"] = nlohmann::ordered_json::array();
    for (int l = 0; l < static_cast<int>(sim.layers().size()); ++l)
      files.push_back(folder.write_layer(l, sim.frame(), sim.layer_frame(l), ply_comments(sim, l)));
    if (topology_changed) files.push_back(folder.write_material(sim.frame(), sim.mesh()));
    manifest["frames"].push_back(row);
    folder.write_json("manifest.json", manifest);
  };

  RunOutcome outcome;
  outcome.out = out;
  const auto t_run = Clock::now();
  auto summary = [&](const std::string& status) {
    nlohmann::ordered_json s;
    s["status"] = status;
    s["reason"] = outcome.reason;
    s["frames_done"] = outcome.frames_done;
    s["frames_planned"] = scene.time.frames;
    s["wall_s"] = std::chrono::duration<double>(Clock::now() - t_run).count();
    const FrameStats m = sim.measure();
    s["triangles"] = m.triangles;
    s["vertices"] = m.vertices;
    s["nodes"] = m.nodes;
    s["cuts"] = m.cuts;
    s["fragments"] = m.fragments;
    s["springs_alive"] = m.springs_alive;
    s["kinetic_energy"] = m.kinetic_energy;
    s["elastic_energy"] = m.elastic_energy;
    folder.write_json("summary.json", s);
  };

  write_frame(true);
  Progress progress(req.progress, scene.time.frames);
  const int every = std::max(1, scene.output.every);
  try {
    while (sim.frame() < scene.time.frames) {
      FrameStats st = sim.advance_frame();
      const auto t_out = Clock::now();
      // Frames are written every `output.every` frames, and always the last one.
      if (sim.frame() % every == 0 || sim.frame() == scene.time.frames) write_frame(false);
      st.output_ms = std::chrono::duration<double, std::milli>(Clock::now() - t_out).count();
      st.wall_ms += st.output_ms;
      folder.append_stats(to_json(st));
      outcome.frames_done = sim.frame();
      if (st.pcg_unconverged > 0)
        log->warn("frame {}: {} substeps stopped at the PCG iteration cap", st.frame, st.pcg_unconverged);
      progress.frame(st, std::chrono::duration<double>(Clock::now() - t_run).count());
      if (req.interrupt && req.interrupt->load()) {
        outcome.exit_code = static_cast<int>(ErrorKind::Interrupted);
        outcome.reason = "interrupted after frame " + std::to_string(sim.frame());
        log->warn("{}", outcome.reason);
        summary("interrupted");
        return outcome;
      }
    }
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::Simulation) throw;
    outcome.exit_code = e.exit_code();
    outcome.reason = e.what();
    log->error("simulation failed: {}", e.what());
    summary("failed");
    return outcome;
  }
  log->info("done: {} frames in {:.2f} s", sim.frame(), std::chrono::duration<double>(Clock::now() - t_run).count());
  summary("completed");
  return outcome;
}

}  // namespace lamina
