#pragma once

#include <optional>
#include <string>
#include <vector>

#include "abstraction/load_trajectories.hpp"
#include "abstraction/motion_model_fit.hpp"
#include "diagnostics/diagnostic.hpp"

namespace hrisk::abstraction {

/// The schema version written and read by this hrisk.
inline constexpr int kMotionModelVersion = 1;

/// The contents of a motion-model.json file (schema in docs/file-formats.md).
struct MotionModelFile {
  MotionModelFit fit;
  std::vector<LoadedFile> inputs;  ///< the trajectory files and their SHA-256
  std::string generator;           ///< the program and command that wrote it
};

/// The file's JSON text (pretty-printed, numbers round-trip exactly).
std::string motion_model_json(const MotionModelFile& model);

/// Result of reading a model file: on error `model` is empty and `error` says where, as
/// `file: error: $.pdfs[2].a_par.three_kernels.kernels[1].width: must be > 0 (found -0.1)`.
struct MotionModelLoad {
  std::optional<MotionModelFile> model;
  Diagnostic diagnostic;  ///< the error, as data (file, message)
  std::string error;      ///< headline(diagnostic); empty when loaded
};

/// Parses and validates a model file's text; `name` is used in messages.
MotionModelLoad parse_motion_model(const std::string& name, const std::string& text);

/// Reads and validates a model file.
MotionModelLoad load_motion_model(const std::string& path);

}  // namespace hrisk::abstraction
