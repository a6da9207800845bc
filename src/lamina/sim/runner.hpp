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

struct RunRequest {
  std::filesystem::path scene_path;
  std::optional<std::filesystem::path> out;  ///< empty ⇒ out/<scene name>
  std::optional<int> frames;                 ///< overrides time.frames
  std::optional<std::uint64_t> seed;         ///< overrides the scene's seed
  std::vector<std::string> overrides;        ///< --set PATH=VALUE
  int threads = 0;                           ///< 0 ⇒ all cores
  bool force = false;
  ProgressMode progress = ProgressMode::Auto;
  std::vector<std::string> argv;             ///< recorded in the manifest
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
/// during the run is written to summary.json and returned with exit code 1.
RunOutcome run_scene(const RunRequest& request);

}  // namespace lamina
