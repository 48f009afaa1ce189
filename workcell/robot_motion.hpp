#pragma once

#include <utility>
#include <vector>

#include "workcell/robot.hpp"
#include "workcell/task_program.hpp"

namespace hrisk::workcell {

/// How the robot brakes after a halt command takes effect: its speed along the planned path,
/// as a fraction of the speed it had then, through the points (u, r) with u the fraction of
/// T_stop elapsed; piecewise linear, from (0, 1) to (1, 0), non-increasing. The default is
/// linear deceleration. The robot stays on its path: braking only slows the plan's clock.
struct BrakingProfile {
  double stop_time = 1;  ///< s, T_stop: from the command taking effect to rest
  std::vector<std::pair<double, double>> points{{0.0, 1.0}, {1.0, 0.0}};

  /// Fraction of the path speed τ seconds after the command took effect (0 after T_stop).
  double rate(double tau) const;
  /// Plan seconds covered within τ seconds of braking: the integral of rate over [0, τ].
  double advance(double tau) const;
  /// The least τ with rate(τ) ≤ r (to continue a profile from a robot already slower).
  double time_at_rate(double r) const;
};

/// The robot when a prediction is made: where it is on its plan, how fast it goes along it,
/// and whether a halt is in effect (it is braking, or at rest).
struct RobotState {
  double plan_time = 0;
  double rate = 1;       ///< fraction of the plan's speed (< 1 while braking or resuming)
  bool halting = false;  ///< a halt is in effect: it keeps braking until a GO acts
  /// Non-null: the robot's committed trajectory (from_samples), followed instead of the
  /// predictor's plan for this prediction; plan_time is then on it (0: now). Not owned.
  const Plan* trajectory = nullptr;
};

/// How a GO plays out, from the scenario: the command acts `latency` after the decision, a
/// resuming robot ramps its rate up linearly over `resume_time` (0: at once), the next
/// decision's halt acts at `go_time` (one tracker period plus the latency), then `braking`.
struct GoTiming {
  double latency = 0;
  double go_time = 0;
  double resume_time = 0;
  BrakingProfile braking;
};

/// The robot's motion over a prediction horizon, in time τ ≥ 0 from now (plan time t0):
/// either the plan itself (the paper's question), or what a GO commits the robot to — the
/// plan for `go_time` (until the next decision can take effect: one tracker period plus the
/// decision latency), then the braking path until it is at rest. Holds the plan by reference.
class RobotMotion {
 public:
  /// The plan from plan time t0, at full speed.
  static RobotMotion plan_only(const Plan& plan, double t0);
  /// The plan from t0 for go_time seconds, then braking along the path.
  static RobotMotion go_then_brake(const Plan& plan, double t0, double go_time,
                                   BrakingProfile braking);
  /// What a GO commits to from the robot's actual state: until the GO acts (`latency`) a
  /// halting robot keeps braking; then its rate ramps up (resume_time) until go_time; then it
  /// brakes along the profile from the rate it reached. go_then_brake(plan, t0, ...) is this
  /// from {t0, 1, false}.
  static RobotMotion go_then_brake(const Plan& plan, const RobotState& now, const GoTiming& go);
  static RobotMotion plan_only(const Plan&&, double) = delete;  // the plan would dangle
  static RobotMotion go_then_brake(const Plan&&, double, double, BrakingProfile) = delete;
  static RobotMotion go_then_brake(const Plan&&, const RobotState&, const GoTiming&) = delete;

  /// Plan time reached at τ.
  double plan_time(double tau) const;
  /// Fraction of the plan's speed at τ (1 before the brake, then the profile).
  double rate(double tau) const;
  JointState pose(double tau) const { return plan_->pose(plan_time(tau)); }
  /// Joint rates at τ: the plan's, scaled by rate(τ).
  JointRates velocity(double tau) const;
  /// An upper bound of the speed (m/s) of every link point during [τ0, τ1].
  double max_point_speed(double tau0, double tau1) const;
  /// τ from which the robot is at rest for good (infinite for plan_only).
  double rest_time() const;
  bool braking() const { return brakes_; }

 private:
  RobotMotion(const Plan& plan, double t0) : plan_(&plan), t0_(t0) {}
  double ramp_rate(double s) const;
  double ramp_advance(double s) const;
  const Plan* plan_;
  double t0_;
  bool brakes_ = false;
  double go_time_ = 0;
  double resume_time_ = 0;
  BrakingProfile braking_;
  // The three pieces: [0, tau_a) still braking from brake clock c0 (a halt in effect), then
  // the ramp from rate r_a (plan advanced adv_a) until go_time, then braking from clock c1
  // (plan advanced adv_b by go_time).
  double tau_a_ = 0, c0_ = 0, r_a_ = 1, adv_a_ = 0, adv_b_ = 0, c1_ = 0;
};

}  // namespace hrisk::workcell
