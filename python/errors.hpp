#pragma once
// lamina's errors as Python exceptions (docs/python.md): lamina.Error and one subclass per
// exit-code class, carrying the place the library named (a file, a JSON pointer, a frame).
#include <pybind11/pybind11.h>

#include <string>

#include "lamina/core/error.hpp"

namespace lamina::python {

/// Creates lamina.Error and its subclasses in `m` and translates lamina::Error into them.
void bind_errors(pybind11::module_& m);

/// A lamina::Error of kind Usage (lamina.UsageError, a ValueError) for `what` at `where`.
[[noreturn]] void usage_error(const std::string& where, const std::string& what);

/// The parts of an error's place when it begins with `source` (a scene file's path or the
/// name given to a scene from a dict): "SOURCE:/pointer", "SOURCE:LINE:COLUMN" or
/// "SOURCE:LINE:COLUMN:/pointer". Fields that are absent stay empty / 0.
struct ErrorPlace {
  std::string pointer;
  int line = 0;
  int column = 0;
};
ErrorPlace error_place(const std::string& where, const std::string& source);

/// Rethrows `e` with `source` recorded, so that its Python exception gets `pointer`, `line`
/// and `column` from its place.
[[noreturn]] void rethrow_with_source(const Error& e, const std::string& source);

}  // namespace lamina::python
