#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "models/dtmc.hpp"
#include "models/environment.hpp"
#include "workcell/occupancy.hpp"
#include "workcell/robot.hpp"
#include "workcell/scenario.hpp"
#include "workcell/task_program.hpp"

namespace hrisk::workcell {

/// The human's position (m) and velocity (m/s) in each DTMC state.
struct HumanStates {
  std::vector<double> x, y, vx, vy;
  std::size_t size() const { return x.size(); }
};

struct RobotEnvironmentOptions {
  double dx = 0.05;  // m, grid cell side
  double dt = 0.33;  // s, step length
  /// `occupied` at step k covers the sweep over [t_k, t_k + Δt], not only the pose at t_k.
  bool swept = false;
  double sweep_tolerance = 0;           // m, 0: Δx/4 (swept_cells)
  double robot_speed_threshold = 0.25;  // m/s, of the `moving` atom
  /// With `swept`: `moving` at step k ≥ 1 also holds when the person's path inside the step
  /// (the thin segment of the state, widened by InStepWidening) meets the moving cells of step
  /// k − 1, the robot's sweep over [τ_{k−1}, τ_k] (docs/prediction.md, "Inside a step").
  bool in_step = false;
  double human_max_acceleration = 3.5;  // m/s², the bound on the path's curvature in a step
  double velocity_cell = 0;             // m/s, Δv of the states' velocity cells; 0: Δx/Δt
};

/// The robot's motion (the plan, or what a GO commits to: RobotMotion) as the environment of
/// the language's time-varying atoms. Step k is time τ = k·Δt of the motion. Per state s, with
/// p the human's position and v its velocity:
///   occupied  (bool) the cell containing p is covered by the inflated link (occupancy.hpp);
///   moving    (bool) it is covered by the part of the inflated link moving faster than
///                    robot_speed_threshold (StepCells::moving): a contact a halt can prevent;
///   relspeed  (m/s)  ‖v − v_robot(λ*)‖, λ* the link point nearest p;
///   dist      (m)    distance from p to the inflated link, 0 inside.
/// With `swept`, occupied and moving cover the step [τ, τ + Δt]; with `in_step` too, moving at
/// k ≥ 1 also covers the person's motion over [τ − Δt, τ] against the robot's over that step
/// (in_step_cells). Holds the motion's plan by
/// reference: it must outlive the environment. Thread-safe (no caches).
class RobotEnvironment final : public models::Environment {
 public:
  RobotEnvironment(PlanarRobot robot, RobotMotion motion, HumanStates humans,
                   RobotEnvironmentOptions options);

  static constexpr std::size_t occupied_atom = 0, relspeed_atom = 1, dist_atom = 2, moving_atom = 3;

  std::vector<models::AtomInfo> atoms() const override;
  void evaluate(std::size_t atom, std::size_t step, std::span<double> values) const override;

  /// Time τ of step k from the start of the motion.
  double tau(std::size_t step) const { return static_cast<double>(step) * options_.dt; }
  /// Plan time of step k.
  double time(std::size_t step) const { return motion_.plan_time(tau(step)); }
  /// The cells `occupied` and `moving` test at step k.
  StepCells cells_at(std::size_t step) const;
  CellSet occupancy_at(std::size_t step) const { return cells_at(step).occupied; }
  /// The cells a state's in-step segment is tested against at step k ≥ 1 (the moving cells of
  /// step k − 1 dilated by the widening), empty when the rule is off or k = 0.
  CellSet in_step_cells(std::size_t step) const;
  const HumanStates& humans() const { return humans_; }
  const RobotMotion& motion() const { return motion_; }

 private:
  PlanarRobot robot_;
  RobotMotion motion_;
  HumanStates humans_;
  RobotEnvironmentOptions options_;
};

/// The cells of step k of `motion` as RobotEnvironment and the collision predictor see them.
StepCells step_cells(const PlanarRobot& robot, const RobotMotion& motion, std::size_t step,
                     const RobotEnvironmentOptions& options);

/// Whether the rule applies (in_step and swept).
inline bool in_step_on(const RobotEnvironmentOptions& options) {
  return options.in_step && options.swept;
}
/// The widening of `options` (velocity_cell 0: Δx/Δt).
InStepWidening in_step_widening(const RobotEnvironmentOptions& options);

/// Reads the human states from variables x, y, vx, vy of `model` (values × the scales, e.g.
/// scale Δx if the variables hold cell indices); the error names the first missing variable.
/// The environment options of a scenario (grid, sweep, robot-speed threshold).
RobotEnvironmentOptions environment_options(const Scenario& scenario);

std::optional<HumanStates> human_states(const models::Dtmc& model, std::string& error,
                                        double position_scale = 1, double velocity_scale = 1);

/// The environment of `scenario`'s robot from plan time t0 (the motion its question judges:
/// Scenario::motion), over `model`'s states (variables x, y, vx, vy in m and m/s). Empty, with
/// `error` set, if a variable is missing.
/// `velocity_cell`: Δv of the model's velocity cells (the abstraction's; 0: Δx/Δt, the paper's
/// grid), for the in-step widening.
std::optional<RobotEnvironment> make_robot_environment(const Scenario& scenario, const Plan& plan,
                                                       double t0, const models::Dtmc& model,
                                                       std::string& error,
                                                       double velocity_cell = 0);
std::optional<RobotEnvironment> make_robot_environment(const Scenario&, const Plan&&, double,
                                                       const models::Dtmc&, std::string&,
                                                       double = 0) = delete;

}  // namespace hrisk::workcell
