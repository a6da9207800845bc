#include "errors.hpp"

#include <algorithm>
#include <cctype>
#include <map>

namespace py = pybind11;

namespace lamina::python {
namespace {

/// A lamina::Error that knows the scene source its place starts with.
class SourcedError : public Error {
 public:
  SourcedError(const Error& e, std::string source)
      : Error(e.kind(), e.where(), bare_message(e)), source_(std::move(source)) {}
  const std::string& source() const { return source_; }

 private:
  /// what() without the "WHERE: " prefix the constructor adds again.
  static std::string bare_message(const Error& e) {
    const std::string what = e.what();
    const std::string prefix = e.where().empty() ? "" : e.where() + ": ";
    return what.compare(0, prefix.size(), prefix) == 0 ? what.substr(prefix.size()) : what;
  }
  std::string source_;
};

struct ErrorClass {
  ErrorKind kind;
  const char* name;
  const char* kind_name;
  PyObject* builtin;  // the standard exception it also is
  const char* doc;
};

const ErrorClass kClasses[] = {
    {ErrorKind::Simulation, "SimulationError", "simulation", PyExc_RuntimeError,
     "The simulation failed (non-finite state, solver breakdown): exit code 1."},
    {ErrorKind::Usage, "UsageError", "usage", PyExc_ValueError,
     "A bad argument, override, index or array shape: exit code 2."},
    {ErrorKind::InvalidScene, "SceneError", "invalid_scene", PyExc_ValueError,
     "The scene does not validate: exit code 65. `pointer` names the field."},
    {ErrorKind::MissingInput, "MissingInputError", "missing_input", PyExc_FileNotFoundError,
     "A scene, texture, mesh or run folder does not exist: exit code 66."},
    {ErrorKind::Io, "IoError", "io", PyExc_OSError, "Reading or writing failed: exit code 74."},
    {ErrorKind::Interrupted, "InterruptedError", "interrupted", PyExc_RuntimeError,
     "The run was interrupted: exit code 130."},
};

std::map<ErrorKind, PyObject*>& classes() {
  static std::map<ErrorKind, PyObject*> by_kind;
  return by_kind;
}

const ErrorClass& class_of(ErrorKind kind) {
  for (const ErrorClass& c : kClasses)
    if (c.kind == kind) return c;
  return kClasses[0];
}

/// Raises the Python exception of `e`, its attributes set.
void raise(const Error& e, const std::string& source) {
  const ErrorClass& info = class_of(e.kind());
  PyObject* type = classes().at(e.kind());
  py::object exc = py::reinterpret_steal<py::object>(PyObject_CallFunction(type, "s", e.what()));
  if (!exc) return;  // the call set a Python error of its own
  const ErrorPlace place = error_place(e.where(), source);
  exc.attr("kind") = info.kind_name;
  exc.attr("exit_code") = e.exit_code();
  exc.attr("where") = e.where();
  exc.attr("pointer") = place.pointer.empty() ? py::object(py::none()) : py::str(place.pointer);
  exc.attr("line") = place.line > 0 ? py::object(py::int_(place.line)) : py::object(py::none());
  exc.attr("column") =
      place.column > 0 ? py::object(py::int_(place.column)) : py::object(py::none());
  PyErr_SetObject(type, exc.ptr());
}

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isdigit(static_cast<unsigned char>(c));
  });
}

}  // namespace

ErrorPlace error_place(const std::string& where, const std::string& source) {
  ErrorPlace place;
  if (source.empty() || where.compare(0, source.size() + 1, source + ":") != 0) return place;
  std::string rest = where.substr(source.size() + 1);
  if (!rest.empty() && rest[0] == '/') {
    place.pointer = rest;
    return place;
  }
  // LINE:COLUMN, perhaps followed by :/pointer.
  const std::size_t a = rest.find(':');
  if (a == std::string::npos) return place;
  const std::size_t b = rest.find(':', a + 1);
  const std::string line = rest.substr(0, a);
  const std::string column = rest.substr(a + 1, b == std::string::npos ? b : b - a - 1);
  if (!all_digits(line) || !all_digits(column) || line.size() > 9 || column.size() > 9)
    return place;
  place.line = std::stoi(line);
  place.column = std::stoi(column);
  if (b != std::string::npos && rest.compare(b + 1, 1, "/") == 0)
    place.pointer = rest.substr(b + 1);
  return place;
}

void usage_error(const std::string& where, const std::string& what) {
  throw Error(ErrorKind::Usage, where, what);
}

void rethrow_with_source(const Error& e, const std::string& source) {
  throw SourcedError(e, source);
}

void bind_errors(py::module_& m) {
  // The classes live as long as the interpreter (the module holds them); no C++ static owns
  // a reference that would be released after the interpreter is gone.
  PyObject* base = PyErr_NewExceptionWithDoc(
      "lamina.Error",
      "Every error lamina raises. `kind` and `exit_code` are those of the command line "
      "(usage 2, invalid_scene 65, missing_input 66, io 74, simulation 1, interrupted 130); "
      "`where` is the place it names, `pointer` the JSON pointer of a scene field, `line` and "
      "`column` those of a syntax error.",
      PyExc_Exception, nullptr);
  if (!base) throw py::error_already_set();
  m.add_object("Error", py::handle(base));
  for (const ErrorClass& c : kClasses) {
    PyObject* bases = PyTuple_Pack(2, base, c.builtin);
    const std::string qualified = std::string("lamina.") + c.name;
    PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), c.doc, bases, nullptr);
    Py_DECREF(bases);
    if (!type) throw py::error_already_set();
    m.add_object(c.name, py::handle(type));
    classes()[c.kind] = type;
  }
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const SourcedError& e) {
      raise(e, e.source());
    } catch (const Error& e) {
      raise(e, "");
    }
  });
}

}  // namespace lamina::python
