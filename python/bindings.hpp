#pragma once
// What the binding files of the Python module share: the simulation as Python holds it,
// conversions between Python values and JSON, and the numpy views of lamina's arrays.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lamina/scene/scene.hpp"
#include "lamina/sim/frame_stats.hpp"
#include "lamina/sim/simulation.hpp"

namespace lamina::python {

namespace py = pybind11;

void bind_scene(py::module_& m);
void bind_simulation(py::module_& m);
void bind_run(py::module_& m);

/// A Simulation as the Python objects that share it (a Simulation, a Run) hold it. Calls
/// that advance it let go of the interpreter lock, so one thread at a time may use it.
struct SharedSimulation {
  std::shared_ptr<Simulation> sim;
  int threads = 0;  ///< worker threads while it advances; 0 ⇒ all cores
  std::atomic<bool> busy{false};
};

/// Holds a SharedSimulation for one call; raises lamina.UsageError if another thread holds it.
class Busy {
 public:
  explicit Busy(SharedSimulation& shared);
  ~Busy();
  Busy(const Busy&) = delete;
  Busy& operator=(const Busy&) = delete;

 private:
  SharedSimulation& shared_;
};

/// The scene a Python argument gives: a lamina.Scene (copied), a path (str or os.PathLike)
/// to a scene file, or a dict in the scene file's format. `overrides` are `--set` texts; a
/// Scene given as such takes none. Raises lamina.SceneError etc. as loading the file would.
Scene scene_from(py::handle source, const std::vector<std::string>& overrides,
                 py::handle directory = py::none());

/// Python values (dict, list, tuple, str, int, float, bool, None, numpy arrays and
/// scalars) as JSON; anything else raises lamina.UsageError naming where it is.
nlohmann::json to_json_value(py::handle value, const std::string& where = "", int depth = 0);
/// JSON as Python values (objects as dicts in their order).
py::object to_python(const nlohmann::ordered_json& value);
py::object to_python(const nlohmann::json& value);

/// A frame's stats as stats.jsonl has them, with its cracks under "cut_log".
py::dict stats_dict(const FrameStats& stats);

/// A read-only numpy view of a row-major |rows|×cols array that `owner` keeps alive.
template <class Matrix>
py::array matrix_view(const Matrix& m, py::handle owner) {
  using Scalar = typename Matrix::Scalar;
  const auto rows = static_cast<py::ssize_t>(m.rows()), cols = static_cast<py::ssize_t>(m.cols());
  if (rows == 0) return py::array_t<Scalar>({rows, cols});
  py::array_t<Scalar> a(
      {rows, cols},
      {static_cast<py::ssize_t>(sizeof(Scalar)) * cols, static_cast<py::ssize_t>(sizeof(Scalar))},
      m.data(), owner);
  a.attr("flags").attr("writeable") = false;
  return a;
}

/// A read-only numpy view of a vector that `owner` keeps alive.
template <class Scalar>
py::array vector_view(const std::vector<Scalar>& v, py::handle owner) {
  const auto n = static_cast<py::ssize_t>(v.size());
  if (n == 0) return py::array_t<Scalar>(n);
  py::array_t<Scalar> a(n, v.data(), owner);
  a.attr("flags").attr("writeable") = false;
  return a;
}

/// `value` as a 3-vector of finite numbers; raises lamina.UsageError naming `name` and the
/// shape it got otherwise.
Vec3 vec3_from(py::handle value, const std::string& name);

}  // namespace lamina::python
