#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "api/cell.hpp"

namespace hrisk::cli {

/// The command line's robot cell: the embedding API's (api/cell.hpp).
using CellSetup = hrisk::Cell;

/// hrisk::load_cell, printing every error and warning to stderr; null on error.
std::unique_ptr<CellSetup> load_cell(const std::string& scenario_path,
                                     const std::string& abstraction_path, std::uint64_t seed,
                                     double plan_duration);
/// The same with every option of the cell.
std::unique_ptr<CellSetup> load_cell(const std::string& scenario_path,
                                     const std::string& abstraction_path,
                                     const CellOptions& options);

}  // namespace hrisk::cli
