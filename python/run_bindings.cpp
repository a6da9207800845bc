// lamina.Run: a run folder written as `lamina run` writes it, while Python advances (and
// steers) its simulation; lamina.resume and lamina.run.
#include <pybind11/stl.h>

#include <optional>

#include "bindings.hpp"
#include "errors.hpp"
#include "lamina/sim/runner.hpp"

namespace lamina::python {
namespace {

/// A run being written from Python.
struct PyRun {
  ActiveRun run;
  std::shared_ptr<SharedSimulation> shared;
  int recorded = 0;  ///< the frame the folder holds last
  bool closed = false;
  RunOutcome outcome;

  ~PyRun() {
    // A run dropped without close() is closed as an interruption, so it can be resumed;
    // nothing may escape a destructor.
    try {
      if (!closed && run.writer) stop("the Python object was dropped");
    } catch (...) {
    }
  }

  const Scene& scene() const { return run.sim->scene(); }

  /// Ends the run early: a checkpoint (so it resumes), and the summary "interrupted".
  void stop(const std::string& why) {
    outcome.exit_code = static_cast<int>(ErrorKind::Interrupted);
    outcome.frames_done = run.sim->frame();
    outcome.reason = why + " after frame " + std::to_string(run.sim->frame()) +
                     "; lamina.resume or `lamina resume " + run.writer->root().string() +
                     "` continues";
    if (run.sim->substeps_into_frame() == 0) run.writer->write_checkpoint();
    run.writer->log().warn("{}", outcome.reason);
    run.writer->write_summary("interrupted", outcome);
    closed = true;
  }

  void check_open() const {
    if (closed)
      usage_error(run.writer->root().string(), "the run is closed (" + outcome.reason + ")");
  }
};

py::dict outcome_dict(const RunOutcome& o) {
  py::dict d;
  d["exit_code"] = o.exit_code;
  d["frames_done"] = o.frames_done;
  d["out"] = o.out.string();
  d["reason"] = o.reason;
  return d;
}

/// What the manifest records as the command: the interpreter and its arguments.
std::vector<std::string> python_argv() {
  const py::object sys = py::module_::import("sys");
  std::vector<std::string> argv = {sys.attr("executable").cast<std::string>()};
  for (const auto& a : sys.attr("argv")) argv.push_back(py::str(a).cast<std::string>());
  if (argv.size() == 1 || argv[1].empty()) argv.resize(1);
  return argv;
}

/// Wraps a set-up run for Python; the simulation is shared with Run.simulation.
std::unique_ptr<PyRun> wrap(ActiveRun run) {
  auto py_run = std::make_unique<PyRun>();
  py_run->shared = std::make_shared<SharedSimulation>();
  py_run->shared->sim = run.sim;
  py_run->shared->threads = run.threads;
  // The limit applies to each call that advances, not to the process while the run is open.
  run.thread_limit.reset();
  py_run->recorded = run.sim->frame();
  py_run->outcome.out = run.writer->root();
  py_run->outcome.frames_done = run.sim->frame();
  py_run->run = std::move(run);
  return py_run;
}

std::unique_ptr<PyRun> start(py::handle scene, py::handle out, bool force,
                             const std::vector<std::string>& set, std::optional<int> frames,
                             std::optional<std::uint64_t> seed, std::optional<int> checkpoint_every,
                             int threads, bool quiet) {
  const py::object os = py::module_::import("os");
  RunRequest request;
  request.out = os.attr("fspath")(out).cast<std::string>();
  request.force = force;
  request.overrides = set;
  request.frames = frames;
  request.seed = seed;
  request.checkpoint_every = checkpoint_every;
  request.threads = threads;
  request.verbosity = quiet ? Verbosity::Quiet : Verbosity::Normal;
  request.argv = python_argv();
  const bool from_file = py::isinstance<py::str>(scene) || py::hasattr(scene, "__fspath__");
  if (from_file) {
    request.scene_path = os.attr("fspath")(scene).cast<std::string>();
    try {
      return wrap(start_run(request));
    } catch (const Error& e) {
      rethrow_with_source(e, request.scene_path.string());
    }
  }
  std::vector<std::string> overrides = set;
  if (frames) overrides.push_back("time.frames=" + std::to_string(*frames));
  if (seed) overrides.push_back("seed=" + std::to_string(*seed));
  if (checkpoint_every)
    overrides.push_back("output.checkpoint_every=" + std::to_string(*checkpoint_every));
  Scene resolved = scene_from(scene, overrides);
  return wrap(start_run(std::move(resolved), request));
}

/// One frame of the run: advanced, then written. A simulation failure is summarised (as
/// `lamina run` does) and raised.
py::dict advance_one(PyRun& r) {
  r.check_open();
  Simulation& sim = *r.run.sim;
  if (sim.frame() != r.recorded)
    usage_error(r.run.writer->root().string(),
                "the simulation is at frame " + std::to_string(sim.frame()) +
                    " but the run folder holds frame " + std::to_string(r.recorded) +
                    "; advance a run's simulation through the run");
  if (sim.frame() >= r.scene().time.frames)
    usage_error(r.run.writer->root().string(),
                "the run is at its " + std::to_string(r.scene().time.frames) +
                    " frames; lamina.resume(out, frames=N) goes on to N");
  FrameStats stats;
  try {
    std::optional<tbb::global_control> limit;
    limit.emplace(tbb::global_control::max_allowed_parallelism,
                  static_cast<std::size_t>(r.shared->threads));
    py::gil_scoped_release release;
    stats = sim.advance_frame();
    r.run.writer->record_frame(stats);
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::Simulation) {
      r.outcome.exit_code = e.exit_code();
      r.outcome.reason = e.what();
      r.run.writer->log().error("simulation failed: {}", e.what());
      r.run.writer->write_summary("failed", r.outcome);
      r.closed = true;
    }
    throw;
  }
  r.recorded = sim.frame();
  r.outcome.frames_done = sim.frame();
  if (sim.frame() == r.scene().time.frames) {
    r.run.writer->log().info("done: {} frames", sim.frame());
    r.run.writer->write_summary("completed", r.outcome);
    r.closed = true;
  }
  return stats_dict(stats);
}

/// Frames until the run's end (or `frames` of them), the interpreter's signals checked
/// between frames: Ctrl-C stops the run as SIGINT stops `lamina run`, then raises.
py::dict advance_many(PyRun& r, std::optional<int> frames) {
  r.check_open();
  const int end = frames ? std::min(r.scene().time.frames, r.run.sim->frame() + *frames)
                         : r.scene().time.frames;
  while (!r.closed && r.run.sim->frame() < end) {
    {
      Busy busy(*r.shared);
      advance_one(r);
    }
    if (PyErr_CheckSignals() != 0) {
      py::error_already_set interrupted;
      r.stop("interrupted");
      throw interrupted;
    }
  }
  return outcome_dict(r.outcome);
}

void bind_run_class(py::module_& m) {
  py::class_<PyRun> cls(m, "Run", R"doc(
A run folder written as `lamina run` writes it (DESIGN §6.3: manifest, resolved scene,
frames, stats, checkpoints, log, summary), byte for byte the same but for timings and the
recorded command, while Python advances the run and may steer its simulation between frames.

    Run(scene, out, force=False, set=(), frames=None, seed=None, checkpoint_every=None,
        threads=0, quiet=False)

The folder is made and frame 0 written at once. advance_frame() runs and writes one frame,
advance() the rest; the summary is written when the last frame is, or by close() (also at
the end of a `with` block), which leaves a checkpoint to resume from.
)doc");
  cls.def(py::init(&start), py::arg("scene"), py::arg("out"), py::arg("force") = false,
          py::arg("set") = std::vector<std::string>(), py::arg("frames") = py::none(),
          py::arg("seed") = py::none(), py::arg("checkpoint_every") = py::none(),
          py::arg("threads") = 0, py::arg("quiet") = false);
  cls.def_property_readonly(
      "simulation", [](PyRun& r) { return r.shared; },
      "the run's Simulation: read it, steer it, advance substeps");
  cls.def_property_readonly("out", [](PyRun& r) { return r.run.writer->root().string(); });
  cls.def_property_readonly("closed", [](PyRun& r) { return r.closed; });
  cls.def_property_readonly(
      "outcome", [](PyRun& r) { return outcome_dict(r.outcome); },
      "exit_code (as lamina run's), frames_done, out, reason");
  cls.def(
      "advance_frame",
      [](PyRun& r) {
        Busy busy(*r.shared);
        return advance_one(r);
      },
      "simulates the next frame (or the rest of the frame under way) and writes it; returns "
      "its stats");
  cls.def("advance", &advance_many, py::arg("frames") = py::none(),
          "advances to the run's last frame (or by `frames`); returns the outcome");
  cls.def(
      "checkpoint",
      [](PyRun& r) {
        Busy busy(*r.shared);
        r.check_open();
        r.run.writer->write_checkpoint();
      },
      "writes checkpoints/<frame>.ckpt now");
  cls.def(
      "close",
      [](PyRun& r) {
        Busy busy(*r.shared);
        if (!r.closed) r.stop("stopped from Python");
        return outcome_dict(r.outcome);
      },
      "ends the run: a run not at its last frame is summarised as interrupted, with a "
      "checkpoint to resume from");
  cls.def("__enter__", [](py::object self) { return self; });
  cls.def("__exit__", [](PyRun& r, py::handle, py::handle, py::handle) {
    Busy busy(*r.shared);
    if (!r.closed) r.stop("stopped from Python");
    return false;
  });
}

}  // namespace

void bind_run(py::module_& m) {
  bind_run_class(m);
  m.def(
      "resume",
      [](py::handle out, std::optional<int> frames, int threads, bool quiet) {
        ResumeRequest request;
        request.out = py::module_::import("os").attr("fspath")(out).cast<std::string>();
        request.frames = frames;
        request.threads = threads;
        request.verbosity = quiet ? Verbosity::Quiet : Verbosity::Normal;
        request.argv = python_argv();
        return wrap(reopen_run(request));
      },
      py::arg("out"), py::arg("frames") = py::none(), py::arg("threads") = 0,
      py::arg("quiet") = false,
      "a run folder continued from its newest valid checkpoint (as `lamina resume`), as a Run");
  m.def(
      "run",
      [](py::handle scene, py::handle out, bool force, const std::vector<std::string>& set,
         std::optional<int> frames, std::optional<std::uint64_t> seed,
         std::optional<int> checkpoint_every, int threads, bool quiet) {
        std::unique_ptr<PyRun> r =
            start(scene, out, force, set, frames, seed, checkpoint_every, threads, quiet);
        return advance_many(*r, std::nullopt);
      },
      py::arg("scene"), py::arg("out"), py::arg("force") = false,
      py::arg("set") = std::vector<std::string>(), py::arg("frames") = py::none(),
      py::arg("seed") = py::none(), py::arg("checkpoint_every") = py::none(),
      py::arg("threads") = 0, py::arg("quiet") = false,
      "`lamina run` from Python: the whole run into `out`; returns the outcome");
}

}  // namespace lamina::python
