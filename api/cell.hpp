#pragma once
// The predictor as a library: load a robot cell (a scenario and its abstraction), ask for a
// HALT/GO decision for the people the tracker sees, or run the monitor over a sample stream.
// Errors come back as data; no call prints, exits or throws.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "abstraction/kernel.hpp"
#include "abstraction/kernel_transitions.hpp"
#include "api/monitor.hpp"
#include "diagnostics/diagnostic.hpp"
#include "workcell/collision_predictor.hpp"
#include "workcell/decide.hpp"
#include "workcell/scenario.hpp"
#include "workcell/task_program.hpp"

namespace hrisk {

struct CellOptions {
  std::uint64_t seed = 1;           ///< the plan's random dwell times
  double plan_duration = 8 * 3600;  ///< s of plan realised (at least)
  /// The task program's dwells scaled to this fast share first (workcell::with_fast_share,
  /// as `hrisk simulate --fast-share` does); unset: the scenario's program as it is.
  std::optional<double> fast_share;
  /// When the abstraction is given as a motion model (.json): bytes its build may take
  /// (0: the memory available), and its threads (0: the hardware's).
  double memory_limit = 0;
  unsigned threads = 0;
  /// A calibration table made with this cell's abstraction (`hrisk simulate
  /// --write-calibration`, workcell/calibration.hpp): the decisions use its calibrated bounds.
  /// Empty: the predictor's own bounds.
  std::filesystem::path calibration;
};

/// The decision for the people seen at one instant (workcell/decide.hpp): HALT or GO, the
/// reason, the union bound of P(any of them is hit), and each person's decision.
using Decision = workcell::Decision;
using PersonSeen = workcell::PersonSeen;
using RobotInput = workcell::RobotInput;
using RobotMode = workcell::RobotMode;
/// A robot without a task program: its committed joint positions from now (RobotInput).
using Trajectory = workcell::Trajectory;
using Reason = workcell::Reason;

/// A robot cell ready for prediction: the scenario, the abstraction and its on-the-fly view,
/// the robot's realised plan, and the collision predictor over them. Not movable (the pieces
/// refer to each other); decide() and predictor() may be used from several threads at once.
struct Cell {
  workcell::Scenario scenario;
  abstraction::Abstraction abstraction;
  std::unique_ptr<abstraction::KernelTransitions> transitions;
  workcell::PlanarRobot robot;
  workcell::Plan plan;
  std::unique_ptr<workcell::CollisionPredictor> predictor;
  std::unique_ptr<workcell::DecisionRule> rule;  ///< the one decision rule over the predictor
  /// The calibration the rule's bounds go through (CellOptions::calibration), or null.
  std::shared_ptr<const workcell::Calibration> calibration;

  Cell(workcell::Scenario s, abstraction::Abstraction a, workcell::Plan p);
  Cell(const Cell&) = delete;
  Cell& operator=(const Cell&) = delete;

  /// The predictor's options from the scenario.
  workcell::PredictorOptions predictor_options() const;
  /// The decision for `people` with the robot in state `state` (DecisionRule::decide):
  /// fail-safe, a person outside the workspace or one the predictor cannot represent is a HALT
  /// with the reason; nobody seen is GO.
  [[nodiscard]] Decision decide(std::span<const PersonSeen> people,
                                const RobotInput& state) const noexcept {
    return rule->decide(people, state);
  }
  /// The same for people whose tracks are established (three samples), the robot running its
  /// plan at `plan_time`.
  [[nodiscard]] Decision decide(const std::vector<workcell::HumanState>& people,
                                double plan_time) const noexcept;
  /// A monitor over this cell (it keeps a reference: the cell must outlive it).
  Monitor monitor(MonitorOptions options = {}) const { return Monitor(*rule, options); }
};

/// A loaded cell, or the reasons it could not be loaded (`file:line:col: error: ...`).
struct LoadedCell {
  std::unique_ptr<Cell> cell;
  std::vector<Diagnostic> diagnostics;  ///< every error and warning, as data
  std::vector<std::string> errors;      ///< the errors, formatted (with carets where located)
  std::vector<std::string> warnings;
  explicit operator bool() const { return cell != nullptr; }
};

/// Loads a scenario (.yaml) and its abstraction: an abstraction file (.hra, `hrisk abstract`)
/// or a motion model (.json, `hrisk fit`) whose abstraction is then built on the scenario's
/// grid (dx, dt; 0.7 s and 2 MB for the bundled cell at 5 cm). Checks that they fit (same dx
/// and dt), realises the plan and builds the predictor.
LoadedCell load_cell(const std::filesystem::path& scenario,
                     const std::filesystem::path& abstraction, const CellOptions& options = {});

}  // namespace hrisk
