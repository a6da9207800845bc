#include "lamina/sweep/sweep_folder.hpp"

#include "lamina/core/atomic_file.hpp"
#include "lamina/core/error.hpp"
#include "lamina/scene/scene_io.hpp"

namespace lamina {
namespace {

namespace fs = std::filesystem;

/// The scene of one run: the base scene with the sweep's overrides and the run's settings.
std::string resolved_scene(const SweepRequest& request, const SweepRun& run) {
  std::vector<std::string> overrides = request.overrides;
  if (request.frames) overrides.push_back("time.frames=" + std::to_string(*request.frames));
  overrides.insert(overrides.end(), run.settings.begin(), run.settings.end());
  try {
    return scene_to_json(load_scene(request.scene_path, overrides)).dump(2) + "\n";
  } catch (const Error& e) {
    std::string settings;
    for (const std::string& s : run.settings) settings += (settings.empty() ? "" : " ") + s;
    throw Error(e.kind(), "run " + run.name + " (" + settings + ")", e.what());
  }
}

/// The job of one run, relative to the sweep folder.
std::string job_line(const SweepRequest& request, const SweepRun& run) {
  return shell_quote(request.lamina) + " run scenes/" + run.name + ".json -o runs/" + run.name +
         " --continue --threads " + std::to_string(request.threads) + " --progress none";
}

std::string parallel_launcher() {
  return R"sh(#!/usr/bin/env bash
# Runs this sweep's jobs (jobs.txt, one lamina run a line) with GNU parallel, from this
# folder: one job per core of this machine by default, or across machines with
# --sshloginfile FILE (this folder must then be at the same path under the home directory
# on each, or on a shared file system; put ":" in FILE to use this machine too). Other
# arguments go to parallel as they are, e.g. -j 4 or --dry-run. Launch it again after an
# interruption: finished runs are skipped, killed ones resume from their checkpoints.
set -euo pipefail
args=()
while [ $# -gt 0 ]; do
  case $1 in
    --sshloginfile|--slf)
      args+=(--sshloginfile "$(realpath "$2")" --workdir .)
      shift 2 ;;
    *) args+=("$1"); shift ;;
  esac
done
cd "$(dirname "$0")"
exec parallel --joblog joblog.txt "${args[@]}" < jobs.txt
)sh";
}

std::string slurm_script(const SweepRequest& request, std::size_t runs) {
  const std::string name = fs::path(request.scene_path).stem().string();
  return "#!/usr/bin/env bash\n"
         "#SBATCH --job-name=" +
         shell_quote("lamina-" + name) +
         "\n"
         "#SBATCH --array=0-" +
         std::to_string(runs - 1) +
         "\n"
         "#SBATCH --cpus-per-task=" +
         std::to_string(request.threads) +
         "\n"
         "#SBATCH --output=logs/%A_%a.out\n" +
         R"sh(# One array task per line of jobs.txt: task K runs line K + 1. Submit it from this
# folder (cd SWEEP && sbatch slurm.sbatch); options given to sbatch override the ones
# above, e.g. --partition, --time, --mem, or --array=0-N%8 for at most 8 tasks at once.
# Submitting it again after an interruption skips the finished runs and resumes the
# killed ones from their checkpoints.
set -euo pipefail
cd "${SLURM_SUBMIT_DIR:-$(dirname "$0")}"
if [ ! -f jobs.txt ]; then
  echo "slurm.sbatch: no jobs.txt in $PWD; submit from the sweep folder" >&2
  exit 2
fi
job=$(sed -n "$((SLURM_ARRAY_TASK_ID + 1))p" jobs.txt)
if [ -z "$job" ]; then
  echo "slurm.sbatch: jobs.txt has no line for task $SLURM_ARRAY_TASK_ID" >&2
  exit 2
fi
exec bash -c "$job"
)sh";
}

nlohmann::ordered_json sweep_manifest(const SweepRequest& request,
                                      const std::vector<SweepRun>& runs) {
  nlohmann::ordered_json m;
  m["format"] = "lamina-sweep";
  m["version"] = 1;
  m["scene"] = fs::absolute(request.scene_path).lexically_normal().string();
  m["overrides"] = request.overrides;
  if (request.frames) m["frames"] = *request.frames;
  m["axes"] = nlohmann::ordered_json::array();
  for (const SweepAxis& axis : request.axes)
    m["axes"].push_back({{"path", axis.path}, {"values", axis.values}});
  m["runs"] = nlohmann::ordered_json::array();
  for (const SweepRun& run : runs)
    m["runs"].push_back({{"name", run.name},
                         {"scene", "scenes/" + run.name + ".json"},
                         {"out", "runs/" + run.name},
                         {"values", run.values}});
  return m;
}

/// Makes OUT empty, or refuses: an existing folder goes only with `force`, and only if it is
/// a sweep folder.
void prepare_folder(const fs::path& out, bool force) {
  std::error_code ec;
  if (fs::exists(out, ec) && !(fs::is_directory(out, ec) && fs::is_empty(out, ec))) {
    if (!force)
      throw Error(ErrorKind::Usage, out.string(),
                  "the sweep folder exists; pass --force to replace it");
    if (!fs::exists(out / kSweepManifest, ec))
      throw Error(ErrorKind::Usage, out.string(),
                  "the folder exists and is not a lamina sweep (no sweep.json); refusing to "
                  "replace it even with --force");
    fs::remove_all(out, ec);
    if (ec)
      throw Error(ErrorKind::Io, out.string(), "cannot remove the old sweep: " + ec.message());
  }
  for (const fs::path& p : {out, out / "scenes", out / "runs", out / "logs"}) {
    fs::create_directories(p, ec);
    if (ec) throw Error(ErrorKind::Io, p.string(), "cannot create folder: " + ec.message());
  }
}

void write_script(const fs::path& path, const std::string& text) {
  write_file_atomic(path, text);
  std::error_code ec;
  fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                  fs::perm_options::add, ec);
  if (ec) throw Error(ErrorKind::Io, path.string(), "cannot make it executable: " + ec.message());
}

}  // namespace

std::vector<SweepRun> write_sweep(const SweepRequest& request) {
  const std::vector<SweepRun> runs = sweep_runs(request.axes);
  // Every scene resolves before anything is written.
  std::vector<std::string> scenes;
  for (const SweepRun& run : runs) scenes.push_back(resolved_scene(request, run));
  prepare_folder(request.out, request.force);
  std::string jobs;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    write_file_atomic(request.out / "scenes" / (runs[r].name + ".json"), scenes[r]);
    jobs += job_line(request, runs[r]) + "\n";
  }
  write_file_atomic(request.out / kSweepJobs, jobs);
  write_script(request.out / kSweepParallel, parallel_launcher());
  write_script(request.out / kSweepSlurm, slurm_script(request, runs.size()));
  write_file_atomic(request.out / kSweepManifest, sweep_manifest(request, runs).dump(2) + "\n");
  return runs;
}

}  // namespace lamina
