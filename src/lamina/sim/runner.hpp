#pragma once
/// `lamina run`: a scene simulated frame by frame into its output folder (DESIGN §6.3).
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace lamina {

enum class ProgressMode { Auto, Bar, Plain, Json, None };

/// How much of the log reaches stderr (log.txt always gets everything from info up).
enum class Verbosity { Quiet, Normal, Verbose };

struct RunRequest {
  std::filesystem::path scene_path;
  std::optional<std::filesystem::path> out;  ///< empty ⇒ out/<scene name>
  std::optional<int> frames;                 ///< overrides time.frames
  std::optional<std::uint64_t> seed;         ///< overrides the scene's seed
  std::vector<std::string> overrides;        ///< --set PATH=VALUE
  std::optional<int> checkpoint_every;       ///< overrides output.checkpoint_every
  int threads = 0;                           ///< 0 ⇒ all cores
  bool force = false;
  ProgressMode progress = ProgressMode::Auto;
  Verbosity verbosity = Verbosity::Normal;
  std::vector<std::string> argv;                 ///< recorded in the manifest
  const std::atomic<bool>* interrupt = nullptr;  ///< set by a signal handler: stop after the frame
};

struct RunOutcome {
  int exit_code = 0;  ///< 0 done, 1 simulation failed, 130 interrupted
  int frames_done = 0;
  std::filesystem::path out;
  std::string reason;  ///< why it stopped early
};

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

/// `lamina resume OUT`: continues from the newest valid checkpoint (torn or corrupt ones are
/// skipped), drops stats and files of later frames, and runs to the frame count. Refuses a
/// run whose scene.resolved.json no longer matches the run's scene hash.
RunOutcome resume_run(const ResumeRequest& request);

}  // namespace lamina
