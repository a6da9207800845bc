#pragma once
/// `lamina sweep`: a sweep folder (docs/sweeps.md) holding one resolved scene per run, the
/// job list (one `lamina run` command a line) and launchers for GNU parallel and Slurm. The
/// jobs run with `--continue`, so launching a sweep again skips its finished runs and
/// resumes the killed ones from their checkpoints.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "lamina/sweep/sweep_plan.hpp"

namespace lamina {

struct SweepRequest {
  std::filesystem::path scene_path;
  std::vector<std::string> overrides;  ///< `--set PATH=VALUE` for every run
  std::vector<SweepAxis> axes;         ///< `--vary`, then `--seeds` as the axis `seed`
  std::optional<int> frames;           ///< overrides time.frames of every run
  std::filesystem::path out;
  bool force = false;  ///< replace an existing sweep folder (one that holds sweep.json)
  int threads = 1;     ///< `--threads` of each run (and Slurm's cpus-per-task)
  std::string lamina;  ///< the command the jobs call (the lamina binary)
};

/// The sweep folder's files, relative to it.
inline constexpr const char* kSweepManifest = "sweep.json";
inline constexpr const char* kSweepJobs = "jobs.txt";
inline constexpr const char* kSweepParallel = "run-parallel";
inline constexpr const char* kSweepSlurm = "slurm.sbatch";

/// Resolves every run's scene (each validated before anything is written: a value one run
/// cannot take is Error(InvalidScene) naming the run's settings), then writes the folder:
/// scenes/<run>.json, jobs.txt, run-parallel, slurm.sbatch, sweep.json, and empty runs/ and
/// logs/. An existing OUT is refused (Error Usage) unless `force`, and even then unless it
/// holds a sweep (sweep.json) or nothing. Returns the runs.
std::vector<SweepRun> write_sweep(const SweepRequest& request);

}  // namespace lamina
