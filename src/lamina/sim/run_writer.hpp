#pragma once
/// The writer of a run folder (DESIGN §6.3) as its Simulation advances: frames, stats,
/// checkpoints, manifest, log and summary. `lamina run` and `lamina resume` drive one
/// (runner.hpp), and so does a caller that advances the simulation itself, such as the Python
/// module, which then writes the same bytes.
#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <spdlog/logger.h>
#include <nlohmann/json.hpp>

#include "lamina/io/image.hpp"
#include "lamina/io/pvd_collection.hpp"
#include "lamina/io/run_folder.hpp"
#include "lamina/sim/simulation.hpp"

namespace lamina {

/// How much of the log reaches stderr (log.txt always gets everything from info up).
enum class Verbosity { Quiet, Normal, Verbose };

/// A new run folder: where it goes and what its manifest records.
struct NewRunFolder {
  std::filesystem::path out;
  bool force = false;             ///< replace an existing run folder (RunFolder::create)
  std::string scene_file;         ///< the manifest's "scene": the scene file, as given
  std::vector<std::string> argv;  ///< the manifest's "argv"
  int threads = 1;                ///< the manifest's "threads"
  Verbosity verbosity = Verbosity::Normal;
};

/// How a run ended (or stands).
struct RunOutcome {
  int exit_code = 0;  ///< 0 done, 1 simulation failed, 130 interrupted
  int frames_done = 0;
  std::filesystem::path out;
  std::string reason;  ///< why it stopped early
};

/// Each layer's colour texture, read (empty for a layer without one). A file that is not a
/// readable PNG is an invalid scene (Error InvalidScene naming `scene_file` and the field).
std::vector<std::optional<Image>> read_layer_textures(const Scene& scene,
                                                      const std::string& scene_file);

class RunWriter {
 public:
  /// Opens a new run folder for `sim`, which must be at frame 0, and writes
  /// scene.resolved.json, the layers' colour textures, log.txt, manifest.json and frame 0.
  /// The textures are read first, so a bad one (Error InvalidScene naming its field) leaves
  /// no folder; an existing OUT is refused as RunFolder::create refuses it.
  static std::unique_ptr<RunWriter> start(const Simulation& sim, const NewRunFolder& request);

  /// Goes on writing the run in `folder` with `sim`, restored from a checkpoint: `manifest`
  /// is the folder's, cut back to the checkpoint's frame with the resumption recorded, and
  /// the folder holds nothing of later frames (runner.cpp's resume_run sees to both).
  static std::unique_ptr<RunWriter> reopen(const Simulation& sim, const RunFolder& folder,
                                           nlohmann::ordered_json manifest, Verbosity verbosity);

  /// After sim.advance_frame() gave `stats`: logs its cracks, writes the frame's files when
  /// output.every asks for them (and always the scene's last frame), appends its stats line
  /// (output_ms and wall_ms then include the files' time) and writes a checkpoint every
  /// output.checkpoint_every frames, or now if `checkpoint_now`.
  void record_frame(FrameStats& stats, bool checkpoint_now = false);

  /// Writes checkpoints/<frame>.ckpt of the simulation as it stands (between frames).
  void write_checkpoint();

  /// Writes summary.json: `status` ("completed", "failed", "interrupted"), the outcome's
  /// frames and reason, the wall time since this writer opened the folder and the
  /// simulation's measured totals.
  void write_summary(const std::string& status, const RunOutcome& outcome);

  const std::filesystem::path& root() const { return folder_.root(); }
  spdlog::logger& log() { return *log_; }

 private:
  RunWriter(const Simulation& sim, const RunFolder& folder, nlohmann::ordered_json manifest,
            std::shared_ptr<spdlog::logger> log);
  void write_frame(bool topology_changed);
  /// A scene steered between frames (Simulation::set_handle_keyframes) is a new scene: its
  /// resolved file and hash are rewritten before the next checkpoint names it.
  void follow_scene_edits();

  const Simulation& sim_;
  RunFolder folder_;
  nlohmann::ordered_json manifest_;
  std::string hash_;
  int scene_revision_ = 0;
  std::shared_ptr<spdlog::logger> log_;
  std::chrono::steady_clock::time_point opened_;
  Eigen::AlignedBox2d uv_box_;  ///< OBJ texture coordinates span the sheet's material box
  bool material_changed_ = false;
  bool write_obj_ = false, write_vtu_ = false;
  PvdCollection pvd_;
};

}  // namespace lamina
