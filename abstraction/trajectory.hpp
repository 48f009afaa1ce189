#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "diagnostics/diagnostic.hpp"

namespace hrisk::abstraction {

/// One observed position of a tracked person.
struct TrackSample {
  double t = 0.0;        ///< s
  double x = 0.0;        ///< m
  double y = 0.0;        ///< m
  std::size_t line = 0;  ///< 1-based line in the source file
};

/// The samples of one person, in time order, evenly spaced by the set's dt (no gaps).
struct Track {
  std::string file;         ///< source file
  std::string id;           ///< track id in that file
  std::size_t segment = 0;  ///< index of this piece when the track was split at gaps
  std::vector<TrackSample> samples;
};

/// A user-input problem, located by file and line (line 0: the whole file): the project's one
/// diagnostic type.
using InputError = hrisk::Diagnostic;
InputError input_error(std::string file, std::size_t line, std::string message);

/// `file:line: error: message` (or `file: error: message` when line is 0), on one line.
std::string format_error(const InputError& e);

}  // namespace hrisk::abstraction
