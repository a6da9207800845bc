// lamina.Scene: a scene file read, checked and resolved (DESIGN §6.2), from a file or a dict.
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "errors.hpp"
#include "lamina/scene/scene_io.hpp"

namespace lamina::python {
namespace {

/// The name a scene from a dict goes by in errors.
constexpr const char* kDictSource = "<dict>";

Scene parse_with_source(const std::string& text, const std::string& source,
                        const std::filesystem::path& directory,
                        const std::vector<std::string>& overrides) {
  try {
    return parse_scene(text, source, directory, overrides);
  } catch (const Error& e) {
    rethrow_with_source(e, source);
  }
}

}  // namespace

Scene scene_from(py::handle source, const std::vector<std::string>& overrides,
                 py::handle directory) {
  if (py::isinstance<Scene>(source)) {
    const Scene& scene = source.cast<const Scene&>();
    if (overrides.empty()) return scene;
    // A resolved scene reads back equal from its JSON, so overrides apply to that.
    return parse_with_source(scene_to_json(scene).dump(), scene.name, scene.directory, overrides);
  }
  if (py::isinstance<py::dict>(source)) {
    const std::string text = to_json_value(source).dump();
    const py::object os = py::module_::import("os");
    const std::string dir = directory.is_none() ? os.attr("getcwd")().cast<std::string>()
                                                : os.attr("fspath")(directory).cast<std::string>();
    return parse_with_source(text, kDictSource, dir, overrides);
  }
  if (py::isinstance<py::str>(source) || py::hasattr(source, "__fspath__")) {
    const std::string path = py::module_::import("os").attr("fspath")(source).cast<std::string>();
    try {
      return load_scene(path, overrides);
    } catch (const Error& e) {
      rethrow_with_source(e, path);
    }
  }
  usage_error("scene",
              "got a " + py::str(py::type::handle_of(source).attr("__name__")).cast<std::string>() +
                  ", expected a lamina.Scene, a path to a scene file or a dict");
}

void bind_scene(py::module_& m) {
  py::class_<Scene>(m, "Scene", R"doc(
A scene, checked and with every default filled in (the scene file format, docs/scene.md).

    Scene(source, set=(), directory=None)

`source` is a path to a scene file, a dict in the same format, or another Scene. `set` holds
`PATH=VALUE` overrides as `lamina run --set` takes them. Relative paths in a dict resolve
against `directory` (default: the working directory). A scene that does not validate
raises lamina.SceneError with the JSON pointer of the field in `pointer`.
)doc")
      .def(py::init([](py::handle source, const std::vector<std::string>& set,
                       py::handle directory) { return scene_from(source, set, directory); }),
           py::arg("source"), py::arg("set") = std::vector<std::string>(),
           py::arg("directory") = py::none())
      .def_property_readonly("name", [](const Scene& s) { return s.name; })
      .def_property_readonly("seed", [](const Scene& s) { return s.seed; })
      .def_property_readonly(
          "directory", [](const Scene& s) { return s.directory; },
          "the folder relative paths resolve against")
      .def_property_readonly("frames", [](const Scene& s) { return s.time.frames; })
      .def_property_readonly("fps", [](const Scene& s) { return s.time.fps; })
      .def_property_readonly("substeps", [](const Scene& s) { return s.time.substeps; })
      .def_property_readonly(
          "dt", [](const Scene& s) { return s.time.dt(); }, "substep, s")
      .def_property_readonly("num_layers",
                             [](const Scene& s) { return static_cast<int>(s.sheet.layers.size()); })
      .def_property_readonly("num_handles",
                             [](const Scene& s) { return static_cast<int>(s.handles.size()); })
      .def_property_readonly("num_obstacles",
                             [](const Scene& s) { return static_cast<int>(s.obstacles.size()); })
      .def(
          "to_dict", [](const Scene& s) { return to_python(scene_to_json(s)); },
          "the resolved scene in the file format, every default written out")
      .def(
          "to_json", [](const Scene& s, int indent) { return scene_to_json(s).dump(indent); },
          py::arg("indent") = 2, "the resolved scene as scene.resolved.json holds it")
      .def("__repr__", [](const Scene& s) {
        return "<lamina.Scene '" + s.name + "': " + std::to_string(s.time.frames) + " frames, " +
               std::to_string(s.sheet.layers.size()) + " layer(s)>";
      });

  m.def(
      "schema", [] { return to_python(scene_schema()); },
      "the scene reference (lamina schema) as a dict");
}

}  // namespace lamina::python
