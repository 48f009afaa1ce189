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

/// `value`, when it is a finite number in [lo, hi] ([lo, hi) with `open_high`); else raises
/// ValueError naming the argument and the range (the command line's ranges, cli/*.cpp).
double real_in(const char* name, double value, double lo, double hi, bool open_high = false);
/// The same for 0 (a default) or a finite number in [lo, hi].
double zero_or_real_in(const char* name, double value, double lo, double hi);

/// Worker threads: at most this many (cli/cli_options.hpp's kMaxThreads; 0 is all cores).
inline constexpr unsigned max_threads = 1024;

/// The text of a path-like or str argument (os.fspath).
std::string path_text(const py::handle& path);

/// Adds the robot cell's classes and functions (python/cell.cpp).
void bind_cell(py::module_& m);

}  // namespace hrisk::python
