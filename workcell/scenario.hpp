#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "diagnostics/diagnostic.hpp"
#include "workcell/robot.hpp"
#include "workcell/robot_motion.hpp"
#include "workcell/task_program.hpp"

namespace hrisk::workcell {

/// The rectangle of the floor the tracker covers (m).
struct Workspace {
  double x_min = 0, x_max = 0;
  double y_min = 0, y_max = 0;
  bool contains(double x, double y) const {
    return x >= x_min && x <= x_max && y >= y_min && y <= y_max;
  }
};

/// m = the least integer with m·Δt ≥ T_stop − tolerance (the horizon in steps), with a 1e-9
/// relative guard so that e.g. 0.3 / 0.1 gives 3, not 4.
std::size_t horizon_steps(double stop_time, double dt, double tolerance = 0);

/// The question a prediction answers (docs/prediction.md). `go_commitment`: if the robot goes
/// on now, follows its plan until the next decision can take effect (Δt + decision latency)
/// and is then commanded to stop, is there an impact before it is at rest? `plan`: the
/// paper's question, the full-speed plan over m = ⌈T_stop/Δt⌉ steps.
enum class Question { go_commitment, plan };

/// What makes a contact an impact for the predictor. `robot_speed`: the robot's own speed at
/// the contact exceeds thresholds.robot_speed (what a halt can prevent; ISO/TS 15066 treats a
/// stationary robot apart). `relative_speed`: ‖v_human − v_robot‖ exceeds
/// thresholds.relative_speed (the paper's rule; it also counts people walking into a still arm).
enum class ImpactRule { robot_speed, relative_speed };

/// A robot cell: grid, timing, robot, task program and thresholds (docs/scenario.md).
/// Angles are stored in radians (the file gives degrees).
struct Scenario {
  std::string name;
  Workspace workspace;
  double dx = 0.05;                // m, cell side (Δx = Δy)
  double dt = 0.33;                // s, time step
  double stop_time = 1;            // s, T_stop
  double stop_time_tolerance = 0;  // s, see horizon_steps (question: plan only)
  double decision_latency = 0;     // s, from a tracker sample to the command acting
  std::vector<std::pair<double, double>> braking_profile{{0.0, 1.0}, {1.0, 0.0}};  // BrakingProfile
  Question question = Question::go_commitment;
  ImpactRule impact_rule = ImpactRule::robot_speed;
  double robot_speed_threshold = 0.25;     // m/s: a robot slower at the contact is not an impact
  double human_radius = 0.25;              // m
  double relative_speed_threshold = 0.25;  // m/s: slower contacts are tolerated
  double halt_threshold = 0.05;            // probability of an impact that halts the robot
  bool swept_occupancy = true;             // occupied = covered at some time of [t, t + Δt]
  double sweep_tolerance = 0;              // m, 0: Δx/4 (see swept_cells)
  /// The person's motion inside a step is judged too (with swept occupancy and the robot-speed
  /// rule; docs/prediction.md, "Inside a step"). `occupancy.in_step`.
  bool in_step_motion = true;
  double human_max_acceleration = 3.5;  // m/s², `human.max_acceleration`: bounds the path's bend
  RobotGeometry robot;
  TaskProgram program;

  /// The prediction horizon in steps: for go_commitment the least m with m·Δt ≥ Δt +
  /// decision latency + T_stop (no tolerance); for plan m = ⌈(T_stop − tolerance)/Δt⌉.
  std::size_t steps() const;
  /// s: how long a GO lets the robot follow its plan before a halt can take effect.
  double go_time() const { return dt + decision_latency; }
  BrakingProfile braking() const { return {stop_time, braking_profile}; }
  /// s: a resuming robot's rate ramps from 0 to 1 in this time: the longest any joint takes
  /// to reach its fast-class speed at its fast-class acceleration.
  double resume_time() const;
  /// How a GO plays out (latency, go_time, resume ramp, braking).
  GoTiming go_timing() const;
  /// The robot's motion a prediction at plan time t0 judges (question), the robot running.
  RobotMotion motion(const Plan& plan, double t0) const;
  /// ... from the robot's actual state (braking, at rest, resuming).
  RobotMotion motion(const Plan& plan, const RobotState& now) const;
  RobotMotion motion(const Plan&&, double) const = delete;
  RobotMotion motion(const Plan&&, const RobotState&) const = delete;
  /// m/s: the threshold of the impact rule.
  double impact_threshold() const {
    return impact_rule == ImpactRule::robot_speed ? robot_speed_threshold
                                                  : relative_speed_threshold;
  }
  PlanarRobot planar_robot() const { return PlanarRobot(robot, human_radius); }
};

/// An error in a scenario file, located by line and column (1-based, the column in code
/// points; 0: the whole file), with its source line: the project's one diagnostic type.
using ScenarioIssue = hrisk::Diagnostic;
/// `file:line:column: error: message`, then the source line and a caret under the column.
using hrisk::format;

struct ScenarioResult {
  std::optional<Scenario> scenario;  // absent if any error
  std::vector<ScenarioIssue> issues;
};

/// Parses and validates a scenario from YAML text; `file` names it in the issues. Unknown keys,
/// missing keys, wrong types and values out of range are all reported (not just the first).
ScenarioResult parse_scenario(const std::string& text, const std::string& file);
/// Reads and parses a scenario file.
ScenarioResult load_scenario(const std::filesystem::path& path);

}  // namespace hrisk::workcell
