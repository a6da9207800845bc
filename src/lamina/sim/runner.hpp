#pragma once
/// `lamina run`: a scene simulated frame by frame into its output folder (DESIGN §6.3).
#include <tbb/global_control.h>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lamina/scene/scene.hpp"
#include "lamina/sim/run_writer.hpp"
#include "lamina/sim/simulation.hpp"

namespace lamina {

enum class ProgressMode { Auto, Bar, Plain, Json, None };

struct RunRequest {
  std::filesystem::path scene_path;
  std::optional<std::filesystem::path> out;  ///< empty ⇒ out/<scene name>
  std::optional<int> frames;                 ///< overrides time.frames
  std::optional<std::uint64_t> seed;         ///< overrides the scene's seed
  std::vector<std::string> overrides;        ///< --set PATH=VALUE
  std::optional<int> checkpoint_every;       ///< overrides output.checkpoint_every
  int threads = 0;                           ///< 0 ⇒ all cores
  bool force = false;
  /// `--continue`: an OUT that holds a run of the same scene (its hash) is not refused but
  /// taken up: skipped if it finished, resumed from its newest valid checkpoint if it was
  /// killed or interrupted, started again if it has none.
  bool continue_existing = false;
  ProgressMode progress = ProgressMode::Auto;
  Verbosity verbosity = Verbosity::Normal;
  std::vector<std::string> argv;                 ///< recorded in the manifest
  const std::atomic<bool>* interrupt = nullptr;  ///< set by a signal handler: stop after the frame
};

/// A run set up and ready to advance: its simulation, the writer of its folder, and the
/// thread limit it runs under for as long as it lives. `lamina run` and `lamina resume`
/// drive one to its frame count; the Python module advances one frame by frame.
struct ActiveRun {
  std::unique_ptr<tbb::global_control> thread_limit;
  std::shared_ptr<Simulation> sim;
  std::unique_ptr<RunWriter> writer;
  int threads = 1;
};

/// Sets `lamina run` up: loads and validates the scene (with the request's overrides), builds
/// the simulation, opens the folder and writes frame 0. Throws as run_scene does.
ActiveRun start_run(const RunRequest& request);
/// The same for a scene already resolved (request.scene_path is only recorded; its
/// overrides, frames, seed and checkpoint_every are not applied again).
ActiveRun start_run(Scene scene, const RunRequest& request);

/// Advances `run` to its scene's frame count, writing every frame, and writes its summary.
/// A simulation failure is summarised and returned with exit code 1; once `interrupt` is set
/// the run stops after the frame, with a checkpoint, and returns 130.
RunOutcome drive_run(ActiveRun& run, ProgressMode progress, const std::atomic<bool>* interrupt);

/// Loads, validates and runs the scene, writing every output file. Bad input throws
/// Error (usage 2, scene 65, missing file 66, I/O 74) before anything is written; a failure
/// during the run is written to summary.json and returned with exit code 1. Checkpoints go
/// to OUT/checkpoints every output.checkpoint_every frames and when interrupted.
RunOutcome run_scene(const RunRequest& request);

struct ResumeRequest {
  std::filesystem::path out;
  std::optional<int> frames;  ///< new frame count (default: the run's)
  int threads = 0;
  ProgressMode progress = ProgressMode::Auto;
  Verbosity verbosity = Verbosity::Normal;
  std::vector<std::string> argv;
  const std::atomic<bool>* interrupt = nullptr;
};

/// Sets `lamina resume` up: the run's simulation restored from its newest valid checkpoint,
/// the folder cut back to it. Throws as resume_run does.
ActiveRun reopen_run(const ResumeRequest& request);

/// `lamina resume OUT`: continues from the newest valid checkpoint (torn or corrupt ones are
/// skipped), drops stats and files of later frames, and runs to the frame count. Refuses a
/// run whose scene.resolved.json no longer matches the run's scene hash.
RunOutcome resume_run(const ResumeRequest& request);

}  // namespace lamina
