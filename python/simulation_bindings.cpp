// lamina.Simulation: a scene advanced frame by frame or substep by substep from Python, its
// layers and material mesh read as numpy arrays, its handles and obstacles steered.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <tbb/global_control.h>

#include <optional>

#include "bindings.hpp"
#include "errors.hpp"
#include "lamina/core/atomic_file.hpp"
#include "lamina/io/checkpoint.hpp"
#include "lamina/io/ply.hpp"
#include "lamina/sim/steering.hpp"

namespace lamina::python {
namespace {

using SimulationPtr = std::shared_ptr<SharedSimulation>;

/// One layer at one frame, copied out of the simulation once; its arrays view the copy.
struct LayerSnapshot {
  int layer = 0;
  int frame = 0;
  double time = 0.0;
  LayerFrame data;
};

/// The material mesh at one frame, its constrained edges as arrays.
struct MeshSnapshot {
  int frame = 0;
  MaterialMesh mesh;
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> edges;
  std::vector<std::uint32_t> layer_masks;
  std::vector<std::uint8_t> kinds;
};

/// The worker-thread limit for one call (none for 0: all cores).
std::optional<tbb::global_control> thread_limit(int threads) {
  std::optional<tbb::global_control> limit;
  if (threads > 0)
    limit.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  return limit;
}

void check_index(int index, int count, const char* noun) {
  if (index < 0 || index >= count)
    usage_error(std::string(noun) + " " + std::to_string(index),
                "no such " + std::string(noun) + "; there are " + std::to_string(count) +
                    (count ? " (0 to " + std::to_string(count - 1) + ")" : ""));
}

py::list list_of(const Vec3& v) {
  py::list l;
  for (int k = 0; k < 3; ++k) l.append(v[k]);
  return l;
}

/// A keyframe as the scene file (and Scene.to_dict) writes it.
py::dict keyframe_dict(const Keyframe& k) {
  py::dict d;
  if (k.pivot) d["pivot"] = list_of(*k.pivot);
  d["rotate_deg"] = list_of(k.rotate_deg);
  d["t"] = k.t;
  d["translate"] = list_of(k.translate);
  return d;
}

py::list keyframe_list(const std::vector<Keyframe>& keys) {
  py::list l;
  for (const Keyframe& k : keys) l.append(keyframe_dict(k));
  return l;
}

/// Keyframes as dicts {t, translate, rotate_deg, pivot}, the scene file's keyframe objects.
std::vector<Keyframe> keyframes_from(py::handle list, const std::string& where) {
  if (!py::isinstance<py::sequence>(list) || py::isinstance<py::str>(list))
    usage_error(where, "expected a list of keyframe dicts {t, translate, rotate_deg, pivot}");
  std::vector<Keyframe> keys;
  std::size_t index = 0;
  for (const auto& item : list) {
    const std::string at = where + ", keyframe " + std::to_string(index++);
    if (!py::isinstance<py::dict>(item)) usage_error(at, "expected a dict");
    Keyframe k;
    bool has_t = false;
    for (const auto& [key, value] : py::reinterpret_borrow<py::dict>(item)) {
      const std::string name = py::str(key).cast<std::string>();
      if (name == "t") {
        if (!py::isinstance<py::float_>(value) && !py::isinstance<py::int_>(value))
          usage_error(at + ", t", "expected a number of seconds");
        k.t = value.cast<double>();
        has_t = true;
      } else if (name == "translate") {
        k.translate = vec3_from(value, at + ", translate");
      } else if (name == "rotate_deg") {
        k.rotate_deg = vec3_from(value, at + ", rotate_deg");
      } else if (name == "pivot") {
        if (!value.is_none()) k.pivot = vec3_from(value, at + ", pivot");
      } else {
        usage_error(at, "unknown key \"" + name + "\", expected t, translate, rotate_deg, pivot");
      }
    }
    if (!has_t) usage_error(at, "missing key \"t\"");
    keys.push_back(k);
  }
  return keys;
}

/// The time steering starts from: the frame's end between frames, else the substep's.
double steering_now(const Simulation& sim) {
  const int k = sim.substeps_into_frame();
  if (k == 0) return sim.time();
  const Scene& scene = sim.scene();
  return (sim.frame() * scene.time.substeps + k) * scene.time.dt();
}

/// The keyframe a steer call asks for: the pose now, with what the call gives replaced.
Keyframe steer_target(const Simulation& sim, const std::vector<Keyframe>& keys,
                      const Vec3& default_pivot, py::handle translate, py::handle rotate_deg,
                      py::handle pivot, py::handle at) {
  const double now = steering_now(sim);
  Keyframe target = keyframe_at(keys, now, default_pivot);
  // By default the target is reached when the frame under way (or the next) ends.
  if (!at.is_none() && !py::isinstance<py::float_>(at) && !py::isinstance<py::int_>(at))
    usage_error("at", "expected a time in seconds");
  target.t = at.is_none() ? (sim.frame() + 1) / sim.scene().time.fps : at.cast<double>();
  if (!translate.is_none()) target.translate = vec3_from(translate, "translate");
  if (!rotate_deg.is_none()) target.rotate_deg = vec3_from(rotate_deg, "rotate_deg");
  if (!pivot.is_none()) target.pivot = vec3_from(pivot, "pivot");
  return target;
}

py::dict handle_dict(const Simulation& sim, int h) {
  const HandleState& state = sim.handles()[static_cast<std::size_t>(h)];
  const SheetModel& model = sim.model();
  std::vector<int> layers, indices;
  for (int n : state.nodes) {
    const int layer = model.node_layer[static_cast<std::size_t>(n)];
    layers.push_back(layer);
    indices.push_back(n - model.node_offset[static_cast<std::size_t>(layer)]);
  }
  py::dict d;
  d["layers"] = py::array_t<int>(static_cast<py::ssize_t>(layers.size()), layers.data());
  d["indices"] = py::array_t<int>(static_cast<py::ssize_t>(indices.size()), indices.data());
  d["rest"] = py::array_t<double>({static_cast<py::ssize_t>(state.rest.rows()), py::ssize_t{3}},
                                  state.rest.data());
  d["pivot"] = py::make_tuple(state.pivot.x(), state.pivot.y(), state.pivot.z());
  d["keyframes"] = keyframe_list(sim.scene().handles[static_cast<std::size_t>(h)].keyframes);
  return d;
}

py::dict obstacle_dict(const Simulation& sim, int k) {
  const Obstacle& spec = sim.scene().obstacles[static_cast<std::size_t>(k)];
  const ObstacleState& state = sim.obstacles()[static_cast<std::size_t>(k)];
  const Vec3 position = state.pose.apply(state.reference);
  py::dict d;
  d["dynamic"] = spec.dynamic;
  d["position"] = py::make_tuple(position.x(), position.y(), position.z());
  d["velocity"] = py::make_tuple(state.velocity.x(), state.velocity.y(), state.velocity.z());
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> rotation = state.pose.rotation;
  d["rotation"] = py::array_t<double>({py::ssize_t{3}, py::ssize_t{3}}, rotation.data());
  d["keyframes"] = keyframe_list(spec.keyframes);
  return d;
}

MeshSnapshot mesh_snapshot_of(MaterialMesh mesh) {
  MeshSnapshot s;
  s.mesh = std::move(mesh);
  s.edges.resize(static_cast<Eigen::Index>(s.mesh.edges.size()), 2);
  for (std::size_t e = 0; e < s.mesh.edges.size(); ++e) {
    const ConstrainedEdge& edge = s.mesh.edges[e];
    s.edges.row(static_cast<Eigen::Index>(e)) << edge.va, edge.vb;
    s.layer_masks.push_back(edge.layer_mask);
    s.kinds.push_back(static_cast<std::uint8_t>(edge.kind));
  }
  return s;
}

MeshSnapshot mesh_snapshot(const Simulation& sim) {
  MeshSnapshot s = mesh_snapshot_of(sim.mesh());
  s.frame = sim.frame();
  return s;
}

std::string checkpoint_where(const std::string& path) { return "checkpoint " + path; }

void bind_layer_frame(py::module_& m) {
  py::class_<LayerSnapshot>(m, "LayerFrame", R"doc(
One layer at one frame: a vertex per node, as frames/layer<L>_<FFFFF>.ply holds it. The
arrays are read-only views of one copy taken from the simulation: they stay valid and
unchanged however the simulation goes on.
)doc")
      .def_readonly("layer", &LayerSnapshot::layer)
      .def_readonly("frame", &LayerSnapshot::frame)
      .def_readonly("time", &LayerSnapshot::time)
      .def_property_readonly(
          "positions",
          [](py::object self) {
            return matrix_view(self.cast<const LayerSnapshot&>().data.x, self);
          },
          "|N|×3 world positions, m (float64)")
      .def_property_readonly(
          "velocities",
          [](py::object self) {
            return matrix_view(self.cast<const LayerSnapshot&>().data.v, self);
          },
          "|N|×3 velocities, m/s")
      .def_property_readonly(
          "uv",
          [](py::object self) {
            return matrix_view(self.cast<const LayerSnapshot&>().data.uv, self);
          },
          "|N|×2 material coordinates, m")
      .def_property_readonly(
          "faces",
          [](py::object self) {
            return matrix_view(self.cast<const LayerSnapshot&>().data.faces, self);
          },
          "|F|×3 node indices (int32), counter-clockwise in material space")
      .def_property_readonly(
          "stress",
          [](py::object self) {
            return matrix_view(self.cast<const LayerSnapshot&>().data.stress, self);
          },
          "|F|×3 material-frame stress (σ_uu, σ_vv, σ_uv), Pa")
      .def("__repr__", [](const LayerSnapshot& s) {
        return "<lamina.LayerFrame layer " + std::to_string(s.layer) + ", frame " +
               std::to_string(s.frame) + ": " + std::to_string(s.data.x.rows()) + " nodes, " +
               std::to_string(s.data.faces.rows()) + " faces>";
      });
}

void bind_material_mesh(py::module_& m) {
  py::class_<MeshSnapshot>(m, "MaterialMesh", R"doc(
The material mesh every layer shares, with its constrained edges (boundary, notches and
cracks) and the layers each edge is cut in. Read-only views of one copy, like LayerFrame's.
)doc")
      .def_readonly("frame", &MeshSnapshot::frame)
      .def_property_readonly(
          "vertices",
          [](py::object self) {
            return matrix_view(self.cast<const MeshSnapshot&>().mesh.X, self);
          },
          "|V|×2 material coordinates, m")
      .def_property_readonly(
          "faces",
          [](py::object self) {
            return matrix_view(self.cast<const MeshSnapshot&>().mesh.F, self);
          },
          "|F|×3 vertex indices, counter-clockwise")
      .def_property_readonly(
          "vertex_ids",
          [](py::object self) {
            return vector_view(self.cast<const MeshSnapshot&>().mesh.vertex_id, self);
          },
          "|V| stable ids (int64), kept across remeshing and cuts")
      .def_property_readonly(
          "edges",
          [](py::object self) { return matrix_view(self.cast<const MeshSnapshot&>().edges, self); },
          "|E|×2 vertex indices of the constrained edges")
      .def_property_readonly(
          "edge_layers",
          [](py::object self) {
            return vector_view(self.cast<const MeshSnapshot&>().layer_masks, self);
          },
          "|E| masks (uint32): bit L set where the edge is cut in layer L")
      .def_property_readonly(
          "edge_kinds",
          [](py::object self) { return vector_view(self.cast<const MeshSnapshot&>().kinds, self); },
          "|E| kinds (uint8): EDGE_BOUNDARY, EDGE_CUT (a crack) or EDGE_PRECUT (a notch)")
      .def("__repr__", [](const MeshSnapshot& s) {
        return "<lamina.MaterialMesh frame " + std::to_string(s.frame) + ": " +
               std::to_string(s.mesh.num_vertices()) + " vertices, " +
               std::to_string(s.mesh.num_faces()) + " faces, " + std::to_string(s.kinds.size()) +
               " constrained edges>";
      });
}

/// The readers of a run folder's PLY files, and the kinds of constrained edges.
void bind_readers(py::module_& m) {
  m.def(
      "read_layer_frame",
      [](const std::filesystem::path& path) {
        LayerSnapshot s{-1, -1, 0.0, read_layer_ply(path)};
        // The header comments name the layer, frame and time (sim/run_writer.cpp).
        for (const std::string& c : read_ply(path).comments) {
          if (c.rfind("layer ", 0) == 0) s.layer = std::stoi(c.substr(6));
          if (c.rfind("frame ", 0) == 0) s.frame = std::stoi(c.substr(6));
          if (c.rfind("time ", 0) == 0) s.time = std::stod(c.substr(5));
        }
        return s;
      },
      py::arg("path"),
      "a run folder's frames/layer<L>_<FFFFF>.ply as a LayerFrame (positions and velocities "
      "as the file stores them, in float32, widened)");
  m.def(
      "read_material_mesh",
      [](const std::filesystem::path& path) {
        MeshSnapshot s = mesh_snapshot_of(read_material_ply(path));
        s.frame = -1;
        return s;
      },
      py::arg("path"), "a run folder's material/<FFFFF>.ply as a MaterialMesh");
  m.attr("EDGE_BOUNDARY") = static_cast<int>(EdgeKind::Boundary);
  m.attr("EDGE_CUT") = static_cast<int>(EdgeKind::Cut);
  m.attr("EDGE_PRECUT") = static_cast<int>(EdgeKind::PreCut);
}

using SimulationClass = py::class_<SharedSimulation, SimulationPtr>;

/// Making a simulation (from a scene or a checkpoint), and what it reports.
void bind_lifecycle(SimulationClass& cls) {
  cls.def(py::init([](py::handle scene, const std::vector<std::string>& set, int threads) {
            Scene resolved = scene_from(scene, set);
            auto shared = std::make_shared<SharedSimulation>();
            shared->threads = threads;
            const auto limit = thread_limit(threads);
            py::gil_scoped_release release;
            shared->sim = std::make_shared<Simulation>(std::move(resolved));
            return shared;
          }),
          py::arg("scene"), py::arg("set") = std::vector<std::string>(), py::arg("threads") = 0);
  cls.def_static(
      "from_checkpoint",
      [](py::handle scene, const std::filesystem::path& path, int threads) {
        Scene resolved = scene_from(scene, {});
        const CheckpointData c = decode_checkpoint(read_file(path), path.string());
        const std::string hash = scene_fingerprint(resolved);
        if (c.scene_hash != hash)
          usage_error(checkpoint_where(path.string()), "is of another scene (hash " + c.scene_hash +
                                                           ", this scene's is " + hash + ")");
        auto shared = std::make_shared<SharedSimulation>();
        shared->threads = threads;
        const auto limit = thread_limit(threads);
        py::gil_scoped_release release;
        shared->sim = std::make_shared<Simulation>(std::move(resolved), c);
        return shared;
      },
      py::arg("scene"), py::arg("path"), py::arg("threads") = 0,
      "the simulation a checkpoint file (Simulation.checkpoint, checkpoints/*.ckpt) holds, "
      "for the scene it was taken of (Simulation.scene then)");
  cls.def_property_readonly(
      "frame", [](SharedSimulation& s) { return s.sim->frame(); },
      "frames simulated (0: the initial state)");
  cls.def_property_readonly(
      "time", [](SharedSimulation& s) { return s.sim->time(); },
      "simulated time at the end of the last frame, s");
  cls.def_property_readonly(
      "substep", [](SharedSimulation& s) { return s.sim->substeps_into_frame(); },
      "substeps of the frame under way (0 between frames)");
  cls.def_property_readonly(
      "scene",
      [](SharedSimulation& s) {
        Busy busy(s);
        return s.sim->scene();
      },
      "the scene as it stands, with the keyframes steering gave it (a copy)");
  cls.def_property_readonly(
      "num_layers", [](SharedSimulation& s) { return static_cast<int>(s.sim->layers().size()); });
  cls.def_property_readonly(
      "num_handles", [](SharedSimulation& s) { return static_cast<int>(s.sim->handles().size()); });
  cls.def_property_readonly("num_obstacles", [](SharedSimulation& s) {
    return static_cast<int>(s.sim->obstacles().size());
  });
}

/// Advancing a frame or a substep, and the stats of the state.
void bind_advance(SimulationClass& cls) {
  cls.def(
      "advance_frame",
      [](SharedSimulation& s) {
        Busy busy(s);
        FrameStats stats;
        {
          const auto limit = thread_limit(s.threads);
          py::gil_scoped_release release;
          stats = s.sim->advance_frame();
        }
        return stats_dict(stats);
      },
      "simulates a frame (or the rest of the frame under way); returns its stats: the keys "
      "of stats.jsonl, and the frame's cracks under cut_log");
  cls.def(
      "advance_substep",
      [](SharedSimulation& s) -> py::object {
        Busy busy(s);
        std::optional<FrameStats> stats;
        {
          const auto limit = thread_limit(s.threads);
          py::gil_scoped_release release;
          stats = s.sim->advance_substep();
        }
        if (!stats) return py::none();
        return stats_dict(*stats);
      },
      "simulates one substep; after the frame's last returns the frame's stats, else None");
  cls.def(
      "stats",
      [](SharedSimulation& s) {
        Busy busy(s);
        return stats_dict(s.sim->measure());
      },
      "the current state's stats (counts, energies, stretch, obstacles), without timings");
}

/// The state as numpy arrays, and what the handles and obstacles hold and do.
void bind_state(SimulationClass& cls) {
  cls.def(
      "layer",
      [](SharedSimulation& s, int layer) {
        Busy busy(s);
        check_index(layer, static_cast<int>(s.sim->layers().size()), "layer");
        return LayerSnapshot{layer, s.sim->frame(), s.sim->time(), s.sim->layer_frame(layer)};
      },
      py::arg("layer") = 0, "layer L now, as a LayerFrame");
  cls.def(
      "material_mesh",
      [](SharedSimulation& s) {
        Busy busy(s);
        return mesh_snapshot(*s.sim);
      },
      "the material mesh now, with its cuts");
  cls.def(
      "handle",
      [](SharedSimulation& s, int h) {
        Busy busy(s);
        check_index(h, static_cast<int>(s.sim->handles().size()), "handle");
        return handle_dict(*s.sim, h);
      },
      py::arg("handle"),
      "handle H: the nodes it holds (their layers and indices into that layer's arrays), "
      "their rest positions, its pivot and keyframes");
  cls.def(
      "obstacle",
      [](SharedSimulation& s, int k) {
        Busy busy(s);
        check_index(k, static_cast<int>(s.sim->obstacles().size()), "obstacle");
        return obstacle_dict(*s.sim, k);
      },
      py::arg("obstacle"),
      "obstacle K now: dynamic or not, its reference point's position and velocity, its "
      "rotation and keyframes");
}

/// Steering: new keyframes for handles and kinematic obstacles between frames.
void bind_steering(SimulationClass& cls) {
  cls.def(
      "set_handle_keyframes",
      [](SharedSimulation& s, int h, py::handle keys) {
        Busy busy(s);
        s.sim->set_handle_keyframes(h, keyframes_from(keys, "handle " + std::to_string(h)));
      },
      py::arg("handle"), py::arg("keyframes"),
      "replaces handle H's keyframes: dicts {t, translate, rotate_deg, pivot} as in the scene "
      "file");
  cls.def(
      "set_obstacle_keyframes",
      [](SharedSimulation& s, int k, py::handle keys) {
        Busy busy(s);
        s.sim->set_obstacle_keyframes(k, keyframes_from(keys, "obstacle " + std::to_string(k)));
      },
      py::arg("obstacle"), py::arg("keyframes"),
      "replaces kinematic obstacle K's keyframes (a dynamic one raises UsageError)");
  cls.def(
      "steer_handle",
      [](SharedSimulation& s, int h, py::handle translate, py::handle rotate_deg, py::handle pivot,
         py::handle at) {
        Busy busy(s);
        Simulation& sim = *s.sim;
        check_index(h, static_cast<int>(sim.handles().size()), "handle");
        const Vec3 default_pivot = sim.handles()[static_cast<std::size_t>(h)].pivot;
        const auto& keys = sim.scene().handles[static_cast<std::size_t>(h)].keyframes;
        const Keyframe target =
            steer_target(sim, keys, default_pivot, translate, rotate_deg, pivot, at);
        sim.set_handle_keyframes(h,
                                 steer_keyframes(keys, steering_now(sim), target, default_pivot));
      },
      py::arg("handle"), py::arg("translate") = py::none(), py::arg("rotate_deg") = py::none(),
      py::arg("pivot") = py::none(), py::arg("at") = py::none(), R"doc(
Moves handle H from where it is now to a new pose, reached at time `at` (default: the end of
the next frame, or of the frame under way) and held after. The pose is a keyframe's:
`translate` and `rotate_deg` (about `pivot`) relative to the handle at t = 0; what is not
given stays as it is now. The motion becomes the handle's keyframes, which the run's
scene.resolved.json records.
)doc");
  cls.def(
      "steer_obstacle",
      [](SharedSimulation& s, int k, py::handle translate, py::handle rotate_deg, py::handle pivot,
         py::handle at) {
        Busy busy(s);
        Simulation& sim = *s.sim;
        check_index(k, static_cast<int>(sim.obstacles().size()), "obstacle");
        const Vec3 default_pivot = sim.obstacles()[static_cast<std::size_t>(k)].reference;
        const auto& keys = sim.scene().obstacles[static_cast<std::size_t>(k)].keyframes;
        const Keyframe target =
            steer_target(sim, keys, default_pivot, translate, rotate_deg, pivot, at);
        sim.set_obstacle_keyframes(k,
                                   steer_keyframes(keys, steering_now(sim), target, default_pivot));
      },
      py::arg("obstacle"), py::arg("translate") = py::none(), py::arg("rotate_deg") = py::none(),
      py::arg("pivot") = py::none(), py::arg("at") = py::none(),
      "steer_handle for a kinematic obstacle (its pose relative to t = 0)");
}

/// Checkpoints of the simulation as it stands.
void bind_checkpoint(SimulationClass& cls) {
  cls.def(
      "checkpoint",
      [](SharedSimulation& s, const std::filesystem::path& path) {
        Busy busy(s);
        const Simulation& sim = *s.sim;
        write_file_atomic(path, encode_checkpoint(sim.checkpoint(scene_fingerprint(sim.scene()))));
      },
      py::arg("path"),
      "writes the complete state to a checkpoint file (between frames); "
      "Simulation.from_checkpoint(sim.scene, path) continues from it bit for bit");
  cls.def("__repr__", [](SharedSimulation& s) {
    return "<lamina.Simulation '" + s.sim->scene().name + "' at frame " +
           std::to_string(s.sim->frame()) + ">";
  });
}

}  // namespace

void bind_simulation(py::module_& m) {
  bind_layer_frame(m);
  bind_material_mesh(m);
  bind_readers(m);
  SimulationClass cls(m, "Simulation", R"doc(
The simulation of one scene (the paper's Algorithm 1), advanced a frame or a substep at a
time. It writes no files: lamina.Run does, as `lamina run` would.

    Simulation(scene, set=(), threads=0)

`scene` is a lamina.Scene, a path to a scene file or a dict; `threads` caps the worker
threads while it advances (0: all cores; results do not depend on it).
)doc");
  bind_lifecycle(cls);
  bind_advance(cls);
  bind_state(cls);
  bind_steering(cls);
  bind_checkpoint(cls);
}

}  // namespace lamina::python
