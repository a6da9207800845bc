// The Python module `lamina` (docs/python.md): scenes, simulations steered from Python,
// run folders written as the command line writes them.
#include "bindings.hpp"
#include "errors.hpp"
#include "lamina/core/version.hpp"

PYBIND11_MODULE(lamina, m) {
  m.doc() =
      "lamina: thin sheets that bend, drape and tear. Scenes (lamina.Scene), simulations "
      "advanced and steered from Python (lamina.Simulation), run folders as `lamina run` "
      "writes them (lamina.Run, lamina.run, lamina.resume). docs/python.md has the tour.";
  m.attr("__version__") = lamina::version();
  m.attr("git_hash") = lamina::git_hash();
  lamina::python::bind_errors(m);
  lamina::python::bind_scene(m);
  lamina::python::bind_simulation(m);
  lamina::python::bind_run(m);
}
