#include "cli/cell_setup.hpp"

#include <cmath>
#include <iostream>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>

#include "abstraction/abstraction_file.hpp"

namespace hrisk::cli {

checker::PredictorOptions CellSetup::predictor_options() const {
  return checker::predictor_options(scenario);
}

std::unique_ptr<CellSetup> load_cell(const std::string& scenario_path,
                                     const std::string& abstraction_path, std::uint64_t seed,
                                     double plan_duration) {
  auto loaded = models::load_scenario(scenario_path);
  for (const auto& issue : loaded.issues) std::cerr << models::format(issue) << "\n";
  if (!loaded.scenario) return nullptr;
  auto abs = abstraction::load_abstraction(abstraction_path);
  if (!abs.abstraction) {
    std::cerr << abs.error << "\n";
    return nullptr;
  }
  const auto& s = *loaded.scenario;
  const auto& grid = abs.abstraction->grid();
  auto differs = [](double a, double b) {
    return std::abs(a - b) > 1e-9 * std::max(1.0, std::abs(b));
  };
  if (differs(grid.dx(), s.dx) || differs(grid.dt(), s.dt)) {
    std::cerr << fmt::format(
        "{}: error: the abstraction was built for dx = {} m, dt = {} s, but the scenario {} asks "
        "for dx = {} m, dt = {} s (rebuild it with hrisk abstract --dx {} --dt {})\n",
        abstraction_path, grid.dx(), grid.dt(), scenario_path, s.dx, s.dt, s.dx, s.dt);
    return nullptr;
  }
  std::optional<models::Plan> plan;
  try {
    plan = models::realize(s.program, seed, plan_duration);
  } catch (const std::length_error& e) {
    std::cerr << scenario_path << ": error: " << e.what() << "\n";
    return nullptr;
  }
  auto setup = std::unique_ptr<CellSetup>(new CellSetup{
      s, std::move(*abs.abstraction), nullptr, s.planar_robot(), std::move(*plan), nullptr});
  setup->transitions = std::make_unique<abstraction::KernelTransitions>(
      setup->abstraction, static_cast<int>(s.steps()));
  setup->predictor = std::make_unique<checker::CollisionPredictor>(
      *setup->transitions, setup->robot, setup->plan, setup->predictor_options());
  return setup;
}

}  // namespace hrisk::cli
