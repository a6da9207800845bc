// The lamina command line: parses arguments, calls the library, maps errors to exit codes
// (DESIGN §6.1). Everything else lives in the library.
#include <unistd.h>
#include <CLI/CLI.hpp>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "lamina/core/atomic_file.hpp"
#include "lamina/core/error.hpp"
#include "lamina/core/memory.hpp"
#include "lamina/core/version.hpp"
#include "lamina/render/render_run.hpp"
#include "lamina/scene/scene_io.hpp"
#include "lamina/sim/run_ledger.hpp"
#include "lamina/sim/runner.hpp"
#include "lamina/sweep/sweep_collect.hpp"
#include "lamina/sweep/sweep_folder.hpp"

namespace {

std::atomic<bool> g_interrupted{false};

extern "C" void on_signal(int) { g_interrupted.store(true); }

/// SIGINT and SIGTERM ask the run to stop after the current frame.
const std::atomic<bool>* watch_signals() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  return &g_interrupted;
}

int fail(const lamina::Error& e) {
  std::fprintf(stderr, "lamina: %s\n", e.what());
  return e.exit_code();
}

lamina::ProgressMode progress_mode(const std::string& name) {
  if (name == "bar") return lamina::ProgressMode::Bar;
  if (name == "plain") return lamina::ProgressMode::Plain;
  if (name == "json") return lamina::ProgressMode::Json;
  if (name == "none") return lamina::ProgressMode::None;
  return lamina::ProgressMode::Auto;
}

int report(const lamina::RunOutcome& r, bool quiet) {
  if (r.exit_code != 0)
    std::fprintf(stderr, "lamina: %s\n", r.reason.c_str());
  else if (!quiet)
    std::fprintf(stderr, "lamina: %d frames in %s%s%s\n", r.frames_done, r.out.string().c_str(),
                 r.reason.empty() ? "" : " (", r.reason.empty() ? "" : (r.reason + ")").c_str());
  return r.exit_code;
}

/// The run's energy ledger, summed over its frames (stats.jsonl "energy").
void print_ledger(const std::filesystem::path& stats) {
  const lamina::RunLedger r = lamina::read_run_ledger(stats);
  if (r.frames == 0) return;
  const lamina::EnergyState& e = r.end;
  const lamina::EnergyFlows& f = r.flows;
  std::printf(
      "energy   at frame %d: %.4g J (kinetic %.4g, membrane %.4g, bending %.4g, "
      "springs %.4g, gravity %.4g); %+.4g J over %d frame(s)\n",
      r.last_frame, e.total(), e.kinetic, e.membrane, e.bending, e.springs, e.gravity, r.change,
      r.frames);
  std::printf("  work        %.4g J: handles %.4g, bodies %.4g, contact %.4g\n", f.work(),
              f.handles, f.bodies, f.contact);
  std::printf(
      "  dissipated  %.4g J: fracture %.4g, damping %.4g, drag %.4g, integrator %.4g, "
      "linearisation %.4g, strain limit %.4g, layer order %.4g, self-contact %.4g, "
      "springs broken %.4g, remesh %.4g\n",
      f.dissipated(), f.fracture, f.damping, f.drag, f.integrator, f.linearisation, f.strain_limit,
      f.layer_order, f.self_contact, f.springs_broken, f.remesh);
  // The balance against the work done, where work was done; else against what was spent.
  const bool worked = std::abs(f.work()) > 0.0;
  const double scale = worked ? std::abs(f.work()) : std::abs(f.dissipated());
  std::printf("  balance     %.4g J unexplained (%.2f %% of the %s)\n", r.balance,
              scale > 0.0 ? 100.0 * std::abs(r.balance) / scale : 0.0,
              worked ? "work" : "energy dissipated");
}

/// `lamina info OUT`: a short summary of a run folder.
int info(const std::filesystem::path& out) {
  const auto manifest = nlohmann::json::parse(lamina::read_file(out / "manifest.json"));
  std::printf("run      %s\n", out.string().c_str());
  std::printf("scene    %s (hash %s)\n", manifest.value("scene_name", "?").c_str(),
              manifest.value("scene_hash", "?").c_str());
  std::printf("lamina   %s (%s)\n", manifest.value("lamina_version", "?").c_str(),
              manifest.value("git_hash", "?").c_str());
  std::printf("frames   %zu written of %d planned, %d layer(s), %d thread(s)\n",
              manifest["frames"].size(), manifest.value("frames_planned", 0),
              manifest.value("layers", 0), manifest.value("threads", 0));
  const auto summary_path = out / "summary.json";
  if (std::filesystem::exists(summary_path)) {
    const auto s = nlohmann::json::parse(lamina::read_file(summary_path));
    std::printf("status   %s%s%s\n", s.value("status", "?").c_str(),
                s.value("reason", "").empty() ? "" : ": ", s.value("reason", "").c_str());
    std::printf("mesh     %d triangles, %d vertices\n", s.value("triangles", 0),
                s.value("vertices", 0));
    std::printf("wall     %.2f s\n", s.value("wall_s", 0.0));
  } else {
    std::printf("status   running or killed (no summary.json)\n");
  }
  if (std::filesystem::exists(out / "stats.jsonl")) print_ledger(out / "stats.jsonl");
  return 0;
}

/// `lamina run`'s options, bound to the command line.
struct RunCommand {
  CLI::App* subcommand = nullptr;
  lamina::RunRequest request;
  std::string scene_path, out, progress = "auto";
  int frames = 0;
  std::uint64_t seed = 0;
  int checkpoint_every = -1;
};

/// Declares `lamina run` and its options.
void add_run_command(CLI::App& app, RunCommand& command) {
  lamina::RunRequest& request = command.request;
  auto* run = command.subcommand =
      app.add_subcommand("run", "simulate a scene into an output folder");
  run->add_option("scene", command.scene_path, "scene file (JSON)")->required();
  run->add_option("-o,--out", command.out, "output folder (default out/<scene name>)");
  run->add_option("--frames", command.frames, "number of frames (overrides time.frames)")
      ->check(CLI::PositiveNumber);
  run->add_option("--threads", request.threads, "worker threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  run->add_option("--seed", command.seed, "random seed (overrides the scene's)");
  run->add_option("--set", request.overrides, "override a scene field: PATH=VALUE (repeatable)");
  run->add_option("--progress", command.progress, "progress on stderr")
      ->check(CLI::IsMember({"auto", "bar", "plain", "json", "none"}));
  run->add_flag("--force", request.force, "replace an existing output folder");
  run->add_flag("--continue", request.continue_existing,
                "take up OUT if it holds a run of this scene: skip it if it finished, resume "
                "it from its newest checkpoint if it was killed");
  run->add_option("--checkpoint-every", command.checkpoint_every,
                  "write a checkpoint every K frames (overrides output.checkpoint_every)")
      ->check(CLI::PositiveNumber);
}

/// Runs `lamina run`: simulates the scene, then reports how it went.
int run_command(RunCommand& command, lamina::Verbosity verbosity, bool quiet, int argc,
                char** argv) {
  lamina::RunRequest& request = command.request;
  request.verbosity = verbosity;
  request.scene_path = command.scene_path;
  if (!command.out.empty()) request.out = command.out;
  if (command.frames > 0) request.frames = command.frames;
  if (command.subcommand->count("--seed")) request.seed = command.seed;
  if (command.checkpoint_every >= 0) request.checkpoint_every = command.checkpoint_every;
  request.progress = progress_mode(command.progress);
  request.argv.assign(argv, argv + argc);
  request.interrupt = watch_signals();
  return report(lamina::run_scene(request), quiet);
}

/// `lamina resume`'s options, bound to the command line.
struct ResumeCommand {
  CLI::App* subcommand = nullptr;
  lamina::ResumeRequest request;
  std::string path, progress = "auto";
  int frames = 0;
};

/// Declares `lamina resume` and its options.
void add_resume_command(CLI::App& app, ResumeCommand& command) {
  auto* resume = command.subcommand =
      app.add_subcommand("resume", "continue a run from its newest valid checkpoint");
  resume->add_option("out", command.path, "run folder")->required();
  resume->add_option("--frames", command.frames, "run to this many frames (default: the run's)")
      ->check(CLI::PositiveNumber);
  resume->add_option("--threads", command.request.threads, "worker threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  resume->add_option("--progress", command.progress, "progress on stderr")
      ->check(CLI::IsMember({"auto", "bar", "plain", "json", "none"}));
}

/// Runs `lamina resume`: continues the run, then reports how it went.
int resume_command(ResumeCommand& command, lamina::Verbosity verbosity, bool quiet, int argc,
                   char** argv) {
  lamina::ResumeRequest& request = command.request;
  request.out = command.path;
  request.verbosity = verbosity;
  if (command.frames > 0) request.frames = command.frames;
  request.progress = progress_mode(command.progress);
  request.argv.assign(argv, argv + argc);
  request.interrupt = watch_signals();
  return report(lamina::resume_run(request), quiet);
}

/// `lamina validate`'s options, bound to the command line.
struct ValidateCommand {
  CLI::App* subcommand = nullptr;
  std::string path;
  std::vector<std::string> sets;
};

/// Declares `lamina validate` and its options.
void add_validate_command(CLI::App& app, ValidateCommand& command) {
  auto* validate = command.subcommand =
      app.add_subcommand("validate", "check a scene and print it with every default filled in");
  validate->add_option("scene", command.path, "scene file (JSON)")->required();
  validate->add_option("--set", command.sets, "override a scene field: PATH=VALUE (repeatable)");
}

/// Runs `lamina validate`: prints the scene with every default filled in.
int validate_command(const ValidateCommand& command) {
  const lamina::Scene s = lamina::load_scene(command.path, command.sets);
  std::cout << lamina::scene_to_json(s).dump(2) << "\n";
  return 0;
}

/// `lamina render`'s options, bound to the command line.
struct RenderCommand {
  CLI::App* subcommand = nullptr;
  std::string path, mp4, frames, camera;
  lamina::render::RenderOptions options;
  bool no_ground = false, no_cuts = false;
};

/// Declares `lamina render` and its options.
void add_render_command(CLI::App& app, RenderCommand& command) {
  lamina::render::RenderOptions& options = command.options;
  auto* render = command.subcommand = app.add_subcommand(
      "render", "render a run folder to PNG frames (and MP4), material views, plots");
  render->add_option("out", command.path, "run folder")->required();
  render->add_option("--mp4", command.mp4,
                     "also encode the frames to this MP4 file (needs ffmpeg)");
  render->add_option("--width", options.width, "image width in pixels")
      ->check(CLI::Range(16, 8192));
  render->add_option("--height", options.height, "image height in pixels")
      ->check(CLI::Range(16, 8192));
  render->add_option("--frames", command.frames, "frame range A:B (inclusive; A: and :B work too)");
  render->add_option("--camera", command.camera, "camera eye:target[:fov], e.g. 0,-2,1:0,0,0:40");
  render->add_flag("--material", options.material,
                   "the material-space triangulation per frame (PNG and SVG)");
  render->add_flag("--plot", options.plot,
                   "plots of stats.jsonl (timings, triangles, energies, handle forces)");
  render->add_flag("--wireframe", options.wireframe, "draw mesh edges over the shaded sheet");
  render->add_flag("--no-ground", command.no_ground,
                   "leave out the ground and the sheet's shadow on it");
  render->add_flag("--no-cuts", command.no_cuts, "leave out the red strokes along cut edges");
  render->add_option("--threads", options.threads, "worker threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
}

/// Runs `lamina render`: renders the run folder as its options ask.
int render_command(RenderCommand& command, bool quiet) {
  lamina::render::RenderOptions& options = command.options;
  if (!command.mp4.empty()) options.mp4 = command.mp4;
  if (!command.frames.empty()) options.frames = lamina::render::parse_frame_range(command.frames);
  if (!command.camera.empty()) options.camera = lamina::render::parse_camera(command.camera);
  options.ground = !command.no_ground;
  options.cuts = !command.no_cuts;
  // Progress and warnings share stderr (render_run prints each warning once); -q
  // silences both.
  options.redraw_progress = ::isatty(2) != 0;
  std::ostream discard(nullptr);  // no buffer: everything written is dropped
  std::ostream& progress_out = quiet ? discard : std::cerr;
  lamina::render::render_run(command.path, options, progress_out);
  return 0;
}

/// `lamina sweep` and `lamina sweep collect`, bound to the command line.
struct SweepCommand {
  CLI::App* subcommand = nullptr;
  CLI::App* collect = nullptr;
  std::string scene_path, out, seeds, lamina, collect_dir, x_axis;
  std::vector<std::string> vary, sets;
  int frames = 0, threads = 1;
  bool force = false;
};

/// Declares `lamina sweep SCENE --vary ... -o DIR` and `lamina sweep collect DIR`.
void add_sweep_command(CLI::App& app, SweepCommand& command) {
  auto* sweep = command.subcommand =
      app.add_subcommand("sweep",
                         "write a sweep folder: a scene per combination of values, a job list, and "
                         "launchers for GNU parallel and Slurm");
  sweep->add_option("scene", command.scene_path, "scene file (JSON)");
  sweep->add_option("--vary", command.vary,
                    "a scene field and its values: PATH=V1,V2,... (repeatable)");
  sweep->add_option("--seeds", command.seeds, "vary the seed too, over A-B (inclusive)");
  sweep->add_option("--set", command.sets, "override a scene field in every run: PATH=VALUE");
  sweep->add_option("--frames", command.frames, "number of frames of every run")
      ->check(CLI::PositiveNumber);
  sweep->add_option("--threads", command.threads, "worker threads of each run (default 1)")
      ->check(CLI::PositiveNumber);
  sweep->add_option("--lamina", command.lamina,
                    "the lamina command the jobs call (default: this binary's path)");
  sweep->add_option("-o,--out", command.out, "sweep folder");
  sweep->add_flag("--force", command.force, "replace an existing sweep folder");
  auto* collect = command.collect = sweep->add_subcommand(
      "collect", "gather a sweep's run summaries into results.csv and plot them");
  collect->add_option("dir", command.collect_dir, "sweep folder")->required();
  collect->add_option("--x", command.x_axis, "the varied path the plots run along");
}

/// The path of the running binary, which the jobs of a sweep call by default.
std::string this_binary(const char* argv0) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(argv0) : self.string();
}

/// Runs `lamina sweep`: writes the sweep folder, or collects one.
int sweep_command(const SweepCommand& command, bool quiet, const char* argv0) {
  if (*command.collect) {
    const lamina::SweepResults results = lamina::collect_sweep(command.collect_dir, command.x_axis);
    if (!quiet)
      std::fprintf(stderr, "lamina: %zu runs in %s/results.csv, plots in %s/plots\n",
                   results.runs.size(), command.collect_dir.c_str(), command.collect_dir.c_str());
    return 0;
  }
  if (command.scene_path.empty() || command.out.empty() ||
      (command.vary.empty() && command.seeds.empty()))
    throw lamina::Error(lamina::ErrorKind::Usage, "sweep",
                        "expected lamina sweep SCENE --vary PATH=V1,V2,... [--seeds A-B] -o DIR "
                        "(or lamina sweep collect DIR)");
  lamina::SweepRequest request;
  request.scene_path = command.scene_path;
  request.overrides = command.sets;
  for (const std::string& v : command.vary) request.axes.push_back(lamina::parse_vary(v));
  if (!command.seeds.empty()) request.axes.push_back(lamina::parse_seeds(command.seeds));
  if (command.frames > 0) request.frames = command.frames;
  request.out = command.out;
  request.force = command.force;
  request.threads = command.threads;
  request.lamina = command.lamina.empty() ? this_binary(argv0) : command.lamina;
  const auto runs = lamina::write_sweep(request);
  if (!quiet)
    std::fprintf(stderr,
                 "lamina: %zu runs in %s; run them with %s/run-parallel (GNU parallel) or "
                 "`cd %s && sbatch slurm.sbatch` (Slurm), then lamina sweep collect %s\n",
                 runs.size(), command.out.c_str(), command.out.c_str(), command.out.c_str(),
                 command.out.c_str());
  return 0;
}

/// Runs `lamina schema`: prints the scene reference, as JSON or as Markdown.
int schema_command(bool markdown) {
  if (markdown)
    std::cout << lamina::scene_reference_markdown();
  else
    std::cout << lamina::scene_schema().dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  lamina::keep_freed_memory();
  CLI::App app{"lamina — simulates how thin plates (paper, foil, leather, layered board) tear"};
  app.set_version_flag("--version", lamina::version() + " (" + lamina::git_hash() + ")");
  app.require_subcommand(1);
  app.fallthrough();  // -v and -q work after the subcommand too
  bool verbose = false, quiet = false;
  app.add_flag("-v,--verbose", verbose, "also print the run's log (info level) on stderr");
  app.add_flag("-q,--quiet", quiet, "print only errors: no progress, no warnings");

  RunCommand run;
  add_run_command(app, run);
  ResumeCommand resume;
  add_resume_command(app, resume);
  ValidateCommand validate;
  add_validate_command(app, validate);
  RenderCommand render;
  add_render_command(app, render);
  SweepCommand sweep;
  add_sweep_command(app, sweep);

  auto* info_cmd = app.add_subcommand("info", "summarise a run folder");
  std::string info_path;
  info_cmd->add_option("out", info_path, "run folder")->required();

  auto* schema = app.add_subcommand("schema", "print the scene reference as JSON");
  bool markdown = false;
  schema->add_flag("--markdown", markdown, "print it as the Markdown page docs/scene.md");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : static_cast<int>(lamina::ErrorKind::Usage);
  }

  const lamina::Verbosity verbosity = quiet     ? lamina::Verbosity::Quiet
                                      : verbose ? lamina::Verbosity::Verbose
                                                : lamina::Verbosity::Normal;
  try {
    if (*run.subcommand) return run_command(run, verbosity, quiet, argc, argv);
    if (*resume.subcommand) return resume_command(resume, verbosity, quiet, argc, argv);
    if (*validate.subcommand) return validate_command(validate);
    if (*render.subcommand) return render_command(render, quiet);
    if (*sweep.subcommand) return sweep_command(sweep, quiet, argv[0]);
    if (*info_cmd) return info(info_path);
    if (*schema) return schema_command(markdown);
  } catch (const lamina::Error& e) {
    return fail(e);
  } catch (const nlohmann::json::exception& e) {
    std::fprintf(stderr, "lamina: %s\n", e.what());
    return static_cast<int>(lamina::ErrorKind::Io);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lamina: internal error: %s\n", e.what());
    return static_cast<int>(lamina::ErrorKind::Simulation);
  }
  return 0;
}
