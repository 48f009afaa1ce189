#pragma once

// The bundled shoe cell (examples/shoe-cell.yaml) on the abstraction of
// examples/motion-model.json at 10 cm, built in memory: the fixture of the predictor's
// comparisons with the general path (predictor_abstraction_test, differential_test).

#include <memory>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "abstraction/kernel.hpp"
#include "abstraction/kernel_transitions.hpp"
#include "abstraction/motion_model_file.hpp"
#include "workcell/scenario.hpp"
#include "workcell/task_program.hpp"

namespace hrisk::testing {

struct ShoeCell {
  workcell::Scenario scenario;
  std::optional<abstraction::Abstraction> abs;
  std::unique_ptr<abstraction::KernelTransitions> transitions;
  workcell::PlanarRobot robot;
  workcell::Plan plan;

  /// `paper`: the paper's question (the plan over ceil(0.99 / 0.33) = 3 steps, at the
  /// instants, relative speed), as before issue 12; otherwise the bundled cell's (a GO's
  /// commitment with the brake over 5 steps, swept, robot speed).
  /// `dx`: the grid (10 cm: the comparisons with the general path stay small).
  explicit ShoeCell(int dv_factor = 1, int da_factor = 1, bool paper = true, double dx = 0.10) {
    const std::string src = HRISK_SOURCE_DIR;
    auto sc = workcell::load_scenario(src + "/examples/shoe-cell.yaml");
    EXPECT_TRUE(sc.scenario);
    scenario = *sc.scenario;
    scenario.dx = dx;
    if (paper) {
      scenario.question = workcell::Question::plan;
      scenario.stop_time_tolerance = 0.01;
      scenario.swept_occupancy = false;
      scenario.impact_rule = workcell::ImpactRule::relative_speed;
    }
    auto mm = abstraction::load_motion_model(src + "/examples/motion-model.json");
    EXPECT_TRUE(mm.model) << mm.error;
    const auto params = abstraction::to_parameters(mm.model->fit, abstraction::PdfChoice::selected);
    std::string error;
    auto grid =
        abstraction::Grid::make({scenario.dx, scenario.dt, 2.5, 1.8, dv_factor, da_factor}, error);
    EXPECT_TRUE(grid) << error;
    abs = abstraction::Abstraction::build(*grid, params);
    transitions =
        std::make_unique<abstraction::KernelTransitions>(*abs, static_cast<int>(scenario.steps()));
    robot = scenario.planar_robot();
    plan = workcell::realize(scenario.program, 3, 120);
  }
};

}  // namespace hrisk::testing
