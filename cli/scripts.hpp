#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace hrisk::cli {

/// The project's helper script `name` (scripts/, e.g. plot_fit.py): looked up in
/// $HRISK_SCRIPTS_DIR, the source tree's scripts/ (compiled in), and scripts/ beside or above
/// the executable. Empty when not found.
std::string find_script(const std::string& name);

/// The Python that has Debian's python3-matplotlib: $HRISK_PYTHON, else /usr/bin/python3 (a
/// PATH python from pyenv or a virtualenv may shadow it), else python3.
std::string python_interpreter();

/// Runs `argv` without a shell and waits; its exit status (127 if it could not start).
int run_program(const std::vector<std::string>& argv);

/// Draws `target` with the plot script `script_name` (scripts/), run by python_interpreter() as
/// `SCRIPT BEFORE... TEMPORARY AFTER...`, into a temporary beside the target (keeping its
/// extension, which sets the format) that is renamed over it once drawn: a failed plot leaves
/// the old one as it was. The error message (one line, no newline), or null. A target that
/// cannot be written, a missing matplotlib and an unknown format are told apart (the script's
/// exit codes 3, 4, 5).
[[nodiscard]] std::optional<std::string> draw_plot(const std::string& script_name,
                                                   const std::filesystem::path& target,
                                                   const std::vector<std::string>& before,
                                                   const std::vector<std::string>& after = {});

}  // namespace hrisk::cli
