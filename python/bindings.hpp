#pragma once
// The Python module's two halves (python/module.cpp: errors, models, properties, fits and
// abstractions; python/cell.cpp: the robot cell, its decisions and the monitor) and what they
// share: raising the library's diagnostics as hrisk.Error subclasses.

#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "diagnostics/diagnostic.hpp"

namespace hrisk::python {

namespace py = pybind11;

/// The module's exception types (created in module.cpp; hrisk.Error and its subclasses).
struct Errors {
  py::object error;     ///< hrisk.Error: every error of the library
  py::object load;      ///< hrisk.LoadError: a model, cell, scenario, abstraction or data file
  py::object property;  ///< hrisk.PropertyError: property text that does not parse or resolve
  py::object check;     ///< hrisk.CheckError: a property that cannot be checked on the model
};
const Errors& errors();

/// Raises `type` with the formatted errors as its message (joined by newlines), `.errors` (the
/// same, one string each) and `.diagnostics` (hrisk.Diagnostic objects).
[[noreturn]] void raise(const py::object& type, const std::vector<std::string>& messages,
                        const std::vector<Diagnostic>& diagnostics = {});

/// The text of a path-like or str argument (os.fspath).
std::string path_text(const py::handle& path);

/// Adds the robot cell's classes and functions (python/cell.cpp).
void bind_cell(py::module_& m);

}  // namespace hrisk::python
