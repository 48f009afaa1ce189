#include "cli/cell_setup.hpp"

#include <iostream>

namespace hrisk::cli {

std::unique_ptr<CellSetup> load_cell(const std::string& scenario_path,
                                     const std::string& abstraction_path, std::uint64_t seed,
                                     double plan_duration) {
  CellOptions options;
  options.seed = seed;
  options.plan_duration = plan_duration;
  return load_cell(scenario_path, abstraction_path, options);
}

std::unique_ptr<CellSetup> load_cell(const std::string& scenario_path,
                                     const std::string& abstraction_path,
                                     const CellOptions& options) {
  auto loaded = hrisk::load_cell(scenario_path, abstraction_path, options);
  for (const auto& w : loaded.warnings) std::cerr << w << "\n";
  for (const auto& e : loaded.errors) std::cerr << e << "\n";
  return std::move(loaded.cell);
}

}  // namespace hrisk::cli
