#include "lamina/sim/runner.hpp"

#include <unistd.h>

#include <tbb/info.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>

#include "lamina/core/atomic_file.hpp"
#include "lamina/core/error.hpp"
#include "lamina/core/numbered_name.hpp"
#include "lamina/io/checkpoint.hpp"
#include "lamina/io/run_folder.hpp"
#include "lamina/scene/scene_io.hpp"

namespace lamina {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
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

int thread_count(int requested) {
  return requested > 0 ? requested : tbb::info::default_concurrency();
}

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

/// Keeps only what belongs to frames ≤ frame: stats lines, frame files, material meshes,
/// checkpoints, and the manifest's frame table.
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

/// The newest checkpoint in `folder` that reads back whole and belongs to the scene of
/// `scene_hash`, and why the newer ones were skipped.
struct FoundCheckpoint {
  std::optional<CheckpointData> checkpoint;
  std::vector<std::string> skipped;
};

FoundCheckpoint newest_checkpoint(const RunFolder& folder, const std::string& scene_hash) {
  std::vector<fs::path> candidates;
  if (fs::exists(folder.root() / "checkpoints"))
    for (const auto& e : fs::directory_iterator(folder.root() / "checkpoints"))
      if (e.path().extension() == ".ckpt") candidates.push_back(e.path());
  std::sort(candidates.rbegin(), candidates.rend());
  FoundCheckpoint found;
  for (const fs::path& p : candidates) {
    try {
      CheckpointData c = decode_checkpoint(read_file(p), p.string());
      if (c.scene_hash != scene_hash) {
        found.skipped.push_back(p.filename().string() + " (another scene)");
        continue;
      }
      found.checkpoint = std::move(c);
      break;
    } catch (const Error& e) {
      found.skipped.push_back(p.filename().string() + " (" + e.what() + ")");
    }
  }
  return found;
}

std::string joined(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& k : items) s += (s.empty() ? "" : ", ") + k;
  return s;
}

/// The request's scene with its overrides, frames, seed and checkpoint interval applied.
Scene request_scene(const RunRequest& req) {
  std::vector<std::string> overrides = req.overrides;
  if (req.frames) overrides.push_back("time.frames=" + std::to_string(*req.frames));
  if (req.seed) overrides.push_back("seed=" + std::to_string(*req.seed));
  if (req.checkpoint_every)
    overrides.push_back("output.checkpoint_every=" + std::to_string(*req.checkpoint_every));
  return load_scene(req.scene_path, overrides);
}

fs::path request_out(const RunRequest& req, const Scene& scene) {
  return req.out ? *req.out : fs::path("out") / scene.name;
}

ProgressMode progress_of(Verbosity verbosity, ProgressMode progress) {
  return verbosity == Verbosity::Quiet ? ProgressMode::None : progress;
}

std::optional<nlohmann::json> read_summary(const fs::path& out) {
  try {
    if (fs::exists(out / "summary.json"))
      return nlohmann::json::parse(read_file(out / "summary.json"));
  } catch (const std::exception&) {
    // A torn summary counts as none: the run did not end cleanly.
  }
  return std::nullopt;
}

/// `run --continue` on an OUT that holds a lamina run of `scene`: skips it if it finished,
/// resumes it from its newest checkpoint if it stopped early, starts it again if it has
/// none to resume from. A run of another scene is refused.
RunOutcome continue_run(const RunRequest& req, Scene scene, const fs::path& out) {
  const auto manifest = nlohmann::json::parse(read_file(out / "manifest.json"));
  const std::string hash = scene_fingerprint(scene);
  const std::string run_hash = manifest.value("scene_hash", std::string());
  if (run_hash != hash)
    throw Error(ErrorKind::Usage, out.string(),
                "holds a run of another scene (hash " + run_hash + ", this scene's is " + hash +
                    "); --continue takes up only a run of the same scene");
  const auto summary = read_summary(out);
  const std::string status = summary ? summary->value("status", std::string()) : "";
  RunOutcome outcome;
  outcome.out = out;
  outcome.frames_done = summary ? summary->value("frames_done", 0) : 0;
  if (status == "completed" && outcome.frames_done >= scene.time.frames) {
    outcome.reason = "already done";
    return outcome;
  }
  // The same scene fails the same way again.
  if (status == "failed") {
    outcome.exit_code = static_cast<int>(ErrorKind::Simulation);
    outcome.reason = "already failed: " + summary->value("reason", std::string());
    return outcome;
  }
  // Killed, interrupted, or finished at fewer frames: resumed where a checkpoint allows.
  const FoundCheckpoint found = newest_checkpoint(RunFolder::open(out), hash);
  if (found.checkpoint && found.checkpoint->frame < scene.time.frames) {
    ResumeRequest resume;
    resume.out = out;
    resume.frames = scene.time.frames;
    resume.threads = req.threads;
    resume.progress = req.progress;
    resume.verbosity = req.verbosity;
    resume.argv = req.argv;
    resume.interrupt = req.interrupt;
    return resume_run(resume);
  }
  RunRequest again = req;
  again.force = true;
  ActiveRun run = start_run(std::move(scene), again);
  return drive_run(run, progress_of(req.verbosity, req.progress), req.interrupt);
}

}  // namespace

ActiveRun start_run(const RunRequest& req) { return start_run(request_scene(req), req); }

ActiveRun start_run(Scene scene, const RunRequest& req) {
  // Everything that can be refused is checked before the output folder is touched.
  ActiveRun run;
  run.threads = thread_count(req.threads);
  run.thread_limit = std::make_unique<tbb::global_control>(
      tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(run.threads));
  NewRunFolder folder;
  folder.out = request_out(req, scene);
  folder.force = req.force;
  folder.scene_file = req.scene_path.string();
  folder.argv = req.argv;
  folder.threads = run.threads;
  folder.verbosity = req.verbosity;
  run.sim = std::make_shared<Simulation>(std::move(scene));
  run.writer = RunWriter::start(*run.sim, folder);
  return run;
}

RunOutcome drive_run(ActiveRun& run, ProgressMode mode, const std::atomic<bool>* interrupt) {
  Simulation& sim = *run.sim;
  RunWriter& writer = *run.writer;
  const Scene& scene = sim.scene();
  RunOutcome outcome;
  outcome.out = writer.root();
  outcome.frames_done = sim.frame();
  const int first = sim.frame();
  const auto t_run = Clock::now();
  Progress progress(mode, scene.time.frames);
  try {
    while (sim.frame() < scene.time.frames) {
      FrameStats stats = sim.advance_frame();
      const bool stop = interrupt && interrupt->load();
      writer.record_frame(stats, stop);
      outcome.frames_done = sim.frame();
      progress.frame(stats, seconds_since(t_run), first);
      if (stop) {
        outcome.exit_code = static_cast<int>(ErrorKind::Interrupted);
        outcome.reason = "interrupted after frame " + std::to_string(sim.frame()) +
                         "; `lamina resume " + writer.root().string() + "` continues";
        writer.log().warn("{}", outcome.reason);
        writer.write_summary("interrupted", outcome);
        return outcome;
      }
    }
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::Simulation) throw;
    outcome.exit_code = e.exit_code();
    outcome.reason = e.what();
    writer.log().error("simulation failed: {}", e.what());
    writer.write_summary("failed", outcome);
    return outcome;
  }
  writer.log().info("done: {} frames, {:.2f} s", sim.frame(), seconds_since(t_run));
  writer.write_summary("completed", outcome);
  return outcome;
}

RunOutcome run_scene(const RunRequest& req) {
  if (req.continue_existing) {
    Scene scene = request_scene(req);
    const fs::path out = request_out(req, scene);
    if (fs::exists(out / "manifest.json")) return continue_run(req, std::move(scene), out);
    ActiveRun run = start_run(std::move(scene), req);
    return drive_run(run, progress_of(req.verbosity, req.progress), req.interrupt);
  }
  ActiveRun run = start_run(req);
  return drive_run(run, progress_of(req.verbosity, req.progress), req.interrupt);
}

ActiveRun reopen_run(const ResumeRequest& req) {
  const RunFolder folder = RunFolder::open(req.out);
  auto manifest = nlohmann::ordered_json::parse(read_file(folder.root() / "manifest.json"));
  std::vector<std::string> overrides;
  if (req.frames) overrides.push_back("time.frames=" + std::to_string(*req.frames));
  const fs::path resolved = folder.root() / "scene.resolved.json";
  Scene scene = parse_scene(read_file(resolved), resolved.string(), folder.root(), overrides);
  const std::string scene_hash = scene_fingerprint(scene);
  if (scene_hash != manifest.value("scene_hash", std::string()))
    throw Error(ErrorKind::InvalidScene, resolved.string(),
                "the scene changed since the run started (hash " + scene_hash + ", the run's is " +
                    manifest.value("scene_hash", std::string("?")) + "); refusing to resume");

  FoundCheckpoint found = newest_checkpoint(folder, scene_hash);
  if (!found.checkpoint)
    throw Error(ErrorKind::Io, folder.root().string(),
                "no valid checkpoint to resume from" +
                    std::string(found.skipped.empty() ? "" : "; skipped: ") +
                    joined(found.skipped));
  const CheckpointData& ckpt = *found.checkpoint;
  if (ckpt.frame >= scene.time.frames)
    throw Error(ErrorKind::Usage, folder.root().string(),
                "the newest checkpoint is at frame " + std::to_string(ckpt.frame) +
                    ", already at the run's " + std::to_string(scene.time.frames) +
                    " frames; pass --frames N with N larger");

  ActiveRun run;
  run.threads = thread_count(req.threads);
  run.thread_limit = std::make_unique<tbb::global_control>(
      tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(run.threads));
  // A texture lost from the folder is copied again from the scene's image.
  std::vector<std::optional<Image>> textures;
  for (std::size_t l = 0; l < scene.sheet.layers.size(); ++l)
    if (!scene.sheet.layers[l].texture.image.empty() &&
        !fs::exists(folder.texture_path(static_cast<int>(l)))) {
      if (textures.empty()) textures = read_layer_textures(scene, resolved.string());
      folder.write_layer_texture(static_cast<int>(l), *textures[l]);
    }
  const std::string resolved_text = scene_to_json(scene).dump(2) + "\n";
  run.sim = std::make_shared<Simulation>(std::move(scene), ckpt);
  const Scene& resumed = run.sim->scene();
  truncate_after(folder, ckpt.frame, manifest);
  manifest["frames_planned"] = resumed.time.frames;
  manifest["resumed"].push_back(
      {{"from_frame", ckpt.frame}, {"argv", req.argv}, {"threads", run.threads}});
  // The resolved scene records the new frame count (its hash leaves time.frames out).
  write_file_atomic(resolved, resolved_text);
  run.writer = RunWriter::reopen(*run.sim, folder, std::move(manifest), req.verbosity);
  for (const auto& k : found.skipped) run.writer->log().warn("skipped checkpoint {}", k);
  run.writer->log().info("resuming at frame {} of {} ({} threads)", ckpt.frame, resumed.time.frames,
                         run.threads);
  return run;
}

RunOutcome resume_run(const ResumeRequest& req) {
  ActiveRun run = reopen_run(req);
  return drive_run(run, progress_of(req.verbosity, req.progress), req.interrupt);
}

}  // namespace lamina
