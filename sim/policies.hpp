#pragma once

#include <cstddef>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "models/cell_transitions.hpp"
#include "sim/baselines.hpp"
#include "workcell/collision_predictor.hpp"
#include "workcell/decide.hpp"
#include "workcell/monitor.hpp"
#include "workcell/robot.hpp"
#include "workcell/scenario.hpp"
#include "workcell/task_program.hpp"

namespace hrisk::sim {

/// A human as the tracker reports it at one step: the measured position and the finite
/// differences v(k) = (p(k) − p(k−1))/Δt, a(k) = (v(k) − v(k−1))/Δt (paper eq. 1); zero until
/// enough samples exist (v at the first sample, a at the first two).
struct TrackedHuman {
  std::size_t id = 0;
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  std::size_t samples = 3;  ///< samples of this track so far (1: v unknown, 2: a unknown)
};

/// The robot as a policy sees it at one step: the pose at the current plan time and the joint
/// rates it will move with if it goes (the plan's, also while halted: a policy decides whether
/// the robot may move, so it judges the motion it would allow).
struct RobotView {
  std::size_t step = 0;  ///< the tracker step of the decision
  double plan_time = 0;
  double rate = 1;       ///< the robot's speed along its plan, a fraction of the plan's
  bool halting = false;  ///< a halt is in effect (braking or at rest)
  workcell::JointState q;
  workcell::JointRates planned_rates;
};

/// Decides halt (true) or go (false) at every step where at least one human is tracked.
class Policy {
 public:
  virtual ~Policy() = default;
  virtual std::string name() const = 0;
  virtual bool halt(std::span<const TrackedHuman> humans, const RobotView& robot) = 0;
  /// Whether halt() is called at every step, also when nobody is tracked (a policy with a
  /// memory of its tracks and a watchdog); otherwise only at steps with someone tracked.
  virtual bool decides_unseen() const { return false; }
};

/// No protection: never halts. The reference for the impacts the other policies prevent.
class NoPolicy final : public Policy {
 public:
  std::string name() const override { return "none"; }
  bool halt(std::span<const TrackedHuman>, const RobotView&) override { return false; }
};

/// The hrisk predictor at threshold θ, as a controller runs it: every step, the tracker's
/// samples and the robot's state go to the shipped monitor (workcell::Monitor) as its input
/// lines (a robot line, the samples, an end-of-tick line, at the simulated wall time), and the
/// monitor's decision — workcell::DecisionRule's — is the policy's. So the identities, finite
/// differences, first sightings (CollisionPredictor::may_reach), stale tracks, the union bound
/// over the people and every fail-safe rule are the monitor's. Records every decision and,
/// when asked, the input stream and the decisions as JSON lines (`hrisk monitor` replays them).
class PredictorPolicy final : public Policy {
 public:
  /// Keeps references: they must outlive the policy.
  /// `calibration` (null: none) turns the predictor's bounds into calibrated ones;
  /// `exact_bounds` runs every prediction to the horizon (DecisionOptions::exact_bounds);
  /// `tracker_sigma` is the noise the rule assumes of its tracker (DecisionOptions).
  PredictorPolicy(const models::CellTransitions& transitions, const workcell::PlanarRobot& robot,
                  const workcell::Plan& plan, const workcell::Scenario& scenario,
                  workcell::PredictorOptions options,
                  std::shared_ptr<const workcell::Calibration> calibration = nullptr,
                  bool exact_bounds = false, double tracker_sigma = 0);
  std::string name() const override;
  bool halt(std::span<const TrackedHuman> humans, const RobotView& robot) override;
  bool decides_unseen() const override { return true; }

  double threshold() const { return rule_.threshold(); }
  /// Wall-clock time of each prediction, µs.
  const std::vector<float>& latencies_us() const { return latencies_us_; }
  /// One person's decision: the tracker step, the person, the impact probability's bounds.
  struct Decision {
    std::size_t step = 0;
    std::size_t operator_id = 0;
    double bad = 0, upper = 1;
    /// The predictor's own upper bound, before a calibration (workcell/calibration.hpp)
    /// raised it to `upper`; equal to `upper` without one.
    double model_upper = 1;
    bool halt = true;
    bool fail_safe = false;  ///< halted because it could not be judged (workcell::fail_safe)
    /// Decided without a prediction: a first sighting (CollisionPredictor::may_reach, the worst
    /// case over every velocity up to the speed bound) or a track the tick did not see.
    bool no_velocity = false;
    workcell::RobotState robot;  ///< the robot when it was decided (plan time, rate, halting)
    /// Set by the study: whether that person, on their true path, would have an impact with
    /// the robot doing what this GO committed it to (sim::impact_on_motion).
    bool committed_impact = false;
  };
  const std::vector<Decision>& decisions() const { return decisions_; }
  /// One tick: the union bound of P(any person is hit) beside the per-person values.
  struct Tick {
    std::size_t step = 0;
    double lower = 0, upper = 0;
    bool halt = false;
    std::size_t people = 0;
  };
  const std::vector<Tick>& ticks() const { return ticks_; }
  /// HALTs for a reason other than the bound or a first sighting (workcell::fail_safe).
  std::size_t fail_safe_halts() const { return fail_safe_; }
  /// Writes the monitor's input lines to `stream` and its decisions to `decisions` (JSON lines)
  /// from now on; null: stop.
  void record(std::ostream* stream, std::ostream* decisions) {
    stream_ = stream;
    decisions_out_ = decisions;
  }

 private:
  workcell::CollisionPredictor predictor_;
  workcell::DecisionRule rule_;
  workcell::Monitor monitor_;
  std::vector<float> latencies_us_;
  std::vector<Decision> decisions_;
  std::vector<Tick> ticks_;
  std::size_t fail_safe_ = 0;
  std::ostream* stream_ = nullptr;
  std::ostream* decisions_out_ = nullptr;
};

/// The paper's baseline, a proximity sensor: halt while any human is closer than `range` to
/// the inflated link (PlanarRobot::clearance), whatever the robot does.
class ProximityPolicy final : public Policy {
 public:
  ProximityPolicy(const workcell::PlanarRobot& robot, double range)
      : robot_(robot), range_(range) {}
  std::string name() const override { return "proximity"; }
  bool halt(std::span<const TrackedHuman> humans, const RobotView& robot) override;
  double range() const { return range_; }

 private:
  const workcell::PlanarRobot& robot_;
  double range_;
};

/// ISO/TS 15066 speed and separation monitoring: halt while the separation between the human
/// and the inflated link is below S_p (protective_separation_distance), with v_h the constant
/// of `parameters` or, when `measured_human_speed`, the tracked speed ‖v‖; v_r is the planned
/// velocity of the link point nearest the human, projected on the direction to the human
/// (0 when moving away).
class SsmPolicy final : public Policy {
 public:
  SsmPolicy(const workcell::PlanarRobot& robot, SsmParameters parameters, bool measured_human_speed)
      : robot_(robot), parameters_(parameters), measured_(measured_human_speed) {}
  std::string name() const override { return measured_ ? "iso_ssm_measured" : "iso_ssm"; }
  bool halt(std::span<const TrackedHuman> humans, const RobotView& robot) override;

 private:
  const workcell::PlanarRobot& robot_;
  SsmParameters parameters_;
  bool measured_;
};

/// The speed (m/s) of the link point nearest `p` towards `p`, for the joint rates `qdot`;
/// negative when it moves away.
double speed_towards(const workcell::PlanarRobot& robot, const workcell::JointState& q,
                     const workcell::JointRates& qdot, const Eigen::Vector2d& p);

}  // namespace hrisk::sim
