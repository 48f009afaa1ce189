#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "diagnostics/diagnostic.hpp"
#include "models/dtmc.hpp"

namespace hrisk::models {

/// A problem found while loading a file, located by file and line (0: no particular line):
/// the project's one diagnostic type.
using FileIssue = hrisk::Diagnostic;
/// `file:line: error: message` (diagnostics/diagnostic.hpp).
using hrisk::format;
using hrisk::headline;

/// Paths of a PRISM explicit model; all but tra optional.
struct ExplicitPaths {
  std::filesystem::path tra;
  std::optional<std::filesystem::path> lab;
  std::optional<std::filesystem::path> sta;
  /// PRISM reward files (`.srew`, `.trew`): the i-th of each list together form reward
  /// structure i, as PRISM's -importstaterewards / -importtransrewards pair them; either
  /// list may be shorter (that structure then has no rewards of that kind). A structure is
  /// named by its files' `# Reward structure "NAME"` line; two files of one structure must
  /// not name it differently.
  std::vector<std::filesystem::path> state_rewards = {};
  std::vector<std::filesystem::path> transition_rewards = {};
  /// The paths above that were found beside the `.tra` rather than given (sibling_paths): read
  /// only if they are regular files, so that a FIFO named `model.lab` is refused instead of
  /// blocking the load forever.
  std::vector<std::filesystem::path> found = {};
};

/// `model.tra` -> with the files beside it that exist: `model.lab`, `model.sta`, and the
/// reward files as PRISM exports them: `model.srew`, or else `model1.srew`, `model2.srew`, ...
/// up to the first missing number (the same for `.trew`); all of them listed in `found`. A name
/// that exists only as a symbolic link that leads nowhere (dangling, a loop) is taken too, so
/// that the load names it instead of leaving its labels out silently.
ExplicitPaths sibling_paths(const std::filesystem::path& tra);

struct LoadResult {
  std::optional<Dtmc> model;      // absent if any error
  std::vector<FileIssue> issues;  // errors and warnings
};

/// Loads PRISM explicit files (see ../shared/PRISM-FORMATS.md): `#` comment lines, fields
/// separated by any blanks, an optional action column in `.tra`, rows in any order. Files are
/// memory-mapped (pipes and devices are read into a buffer); the `.tra` is parsed straight
/// into the CSR matrix, by two threads above 16 MB; peak memory is about 12 bytes per
/// transition and 4 per state beside the mapped file (plus 4 per state when rows are out of
/// order). Errors are located by file and line, and are the first in file order. Never
/// throws on bad input.
LoadResult load_prism_explicit(const ExplicitPaths& paths, const BuildOptions& options = {});

/// Writes `stem.tra`, `stem.lab` (always) and `stem.sta` (when the model has variables) into
/// `dir`, as PRISM writes them, probabilities in the shortest form that reads back as the
/// same double; and the reward structures as PRISM exports them: one `.srew` and one `.trew`
/// per structure (header only where it has no rewards of that kind), `stem.srew` for a
/// single structure, `stem1.srew`, `stem2.srew`, ... for several. Returns the error message
/// on I/O failure.
std::optional<std::string> save_prism_explicit(const Dtmc& model, const std::filesystem::path& dir,
                                               const std::string& stem);

}  // namespace hrisk::models
