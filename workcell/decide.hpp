#pragma once
// The one decision rule: (the people seen, the robot's state) -> HALT or GO, with a reason and a
// bound of the probability that any of the people is hit by the moving arm. api's Cell::decide,
// the monitor (api/monitor.hpp, `hrisk monitor`) and the simulation's predictor policy
// (sim/policies.hpp) call it; nothing else decides.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "workcell/calibration.hpp"
#include "workcell/collision_predictor.hpp"
#include "workcell/scenario.hpp"

namespace hrisk::workcell {

/// What the robot is doing, as its controller reports it.
enum class RobotMode : std::uint8_t {
  running,   ///< following its plan (rate: its speed along the plan, 1 at full speed)
  braking,   ///< a halt is in effect (this device's or another's): slowing down, or at rest
  held,      ///< at rest, held there by another device; it stays there while the hold lasts
             ///< (its rate must be 0)
  resuming,  ///< released: ramping up from `rate` towards the plan's speed
};
/// "running", "braking", "held", "resuming".
const char* to_string(RobotMode mode);
/// The mode named `name`, or nullopt.
std::optional<RobotMode> robot_mode(std::string_view name);

/// The robot's state as a controller fills it from its drives each tick.
struct RobotInput {
  RobotMode mode = RobotMode::running;
  double plan_time = 0;  ///< s, where the robot is on the scenario's task program
  double rate = 1;       ///< its speed along the plan, a fraction of the plan's, in [0, 1]
  /// Measured joint speeds (rad/s of the base, m/s of the prismatic joint), when the drives
  /// report them: checked against the plan's rates at plan_time scaled by `rate` (held: zero).
  std::optional<JointRates> joint_speeds;
  /// For a robot without a task program: its committed trajectory from now, followed instead
  /// of the scenario's plan (plan_time must then be 0). It is the path at its commanded
  /// timing: `rate` and `mode` act on it as on the plan (braking slows the robot along it).
  /// Checked each decision: dt finite and > 0, 2 to kMaxTrajectorySamples samples, every
  /// position finite, ρ within the robot's reach, |θ| ≤ 2π, joint speeds between samples
  /// within the robot's joint limits (times a speed class's scale when above 1; accelerations
  /// are not checked), and — unless held — covering what
  /// a prediction reads (CollisionPredictor::plan_read). Otherwise a HALT, robot_state.
  std::optional<Trajectory> trajectory = std::nullopt;
};

/// The predictor's view of the robot: plan time, rate, and whether a halt is in effect (no
/// trajectory: DecisionRule::decide builds the committed plan and points the state at it).
RobotState robot_state(const RobotInput& input);

/// One person as the tracker reports them at the tick.
struct PersonSeen {
  std::string id;
  HumanState state;         ///< position (m), velocity (m/s), acceleration (m/s^2) estimates
  std::size_t samples = 3;  ///< consecutive samples of this track (1: velocity unknown)
  double age = 0;           ///< s since the track's last sample
  /// Non-empty: the tracker's estimate is unusable (two samples under one id in the tick,
  /// a sample spacing that does not match dt, ...); a HALT with this text.
  std::string problem;
};

/// Why a decision is what it is. Every reason but `clear` and `held` is a HALT.
enum class Reason : std::uint8_t {
  clear,               ///< GO: the bound is below θ (or nobody is seen)
  held,                ///< GO: another device holds the robot at rest (valid while it lasts)
  impact_bound,        ///< HALT: the impact probability may reach θ
  unknown_velocity,    ///< HALT: a first sighting that could reach the moving arm
  outside_workspace,   ///< HALT: a person outside the scenario's workspace
  cannot_predict,      ///< HALT: a state the predictor cannot represent (its status says why)
  invalid_prediction,  ///< HALT: the prediction's numbers are not a probability interval
  bad_track,           ///< HALT: the tracker's estimate is unusable (PersonSeen::problem)
  stale_track,         ///< HALT: a track not updated for longer than the max age
  deadline_overrun,    ///< HALT: the decision took longer than its deadline
  bad_input,           ///< HALT: an input line or sample was refused (the monitor)
  robot_state,         ///< HALT: the robot's state is invalid or contradicts its drives
  watchdog,            ///< HALT: no complete tick within the max age of wall-clock time
  internal_error,      ///< HALT: an exception inside (memory, a bug): never GO
};
/// The reason's identifier, as the JSON output names it: "clear", "held", "impact_bound", ...
const char* to_string(Reason reason);
/// Whether a HALT for `reason` is a fail-safe one: halted because something could not be
/// judged (not because the bound or the first-sighting rule said so).
bool fail_safe(Reason reason);

/// The decision for one person.
struct PersonDecision {
  std::string id;
  bool halt = true;
  Reason reason = Reason::internal_error;
  std::string detail;  ///< the reason in words (empty for GO)
  /// The impact probability's bounds [lower, upper], when predicted.
  std::optional<double> lower, upper;
  /// With a calibration (DecisionOptions::calibration): the predictor's own upper bound, which
  /// the calibration raised to `upper` (Calibration::bound).
  std::optional<double> model_upper;
  std::optional<Prediction> prediction;  ///< when the predictor ran
  double latency_ms = 0;                 ///< the prediction's wall-clock time
};

/// The decision at one tick. `lower` and `upper` bound P(any of the people is hit by the moving
/// arm before the robot is at rest): the union bound, upper = min(1, Σ upper_i), and
/// lower = max lower_i. HALT when upper ≥ θ, when any person halts, or on any fail-safe reason.
struct Decision {
  bool halt = true;
  Reason reason = Reason::internal_error;
  std::string message;  ///< why it halts ("person 3: impact probability may reach 0.05", ...)
  double lower = 0, upper = 1;
  std::vector<PersonDecision> people;  ///< in the order given
  double latency_ms = 0;               ///< the whole decision's wall-clock time
};

/// The rule's settings. Zeros take the scenario's defaults.
struct DecisionOptions {
  double threshold = 0;    ///< θ (0: the scenario's halt_threshold)
  double max_age = 0;      ///< s, a track older than this halts (0: 1.5 dt)
  double deadline_ms = 0;  ///< a decision slower than this halts (0: dt; < 0: no deadline)
  /// m/s, a first sighting's speed bound for the worst case over velocities (0: the
  /// abstraction's velocity range, which the predictor cannot exceed either).
  double first_sighting_speed = 0;
  double joint_speed_tolerance = 0.05;  ///< rad/s and m/s, for RobotInput::joint_speeds
  /// The predictor's calibration (workcell/calibration.hpp), made for this cell's abstraction;
  /// null: the predictor's own bounds decide. With it a person's bound is
  /// Calibration::bound(the predictor's upper bound), and the union bound adds those.
  std::shared_ptr<const Calibration> calibration;
  /// Run every prediction to the horizon without pruning (no early exit, no drop floor): the
  /// upper bound is then the model's own bound for the state, independent of θ — what a
  /// calibration table bins (`hrisk simulate --write-calibration`). The verdicts are the same
  /// (the early exit and the floor never change one); only slower.
  bool exact_bounds = false;
  /// m, the tracker's position noise: Gaussian, per axis, independent from sample to sample
  /// (its standard deviation, from the tracker's datasheet or a calibration of it). Above 0,
  /// a prediction starts from the cells the estimate's error allows, position and the velocity
  /// differenced from it together (noisy_start, with the scenario's dt as the spacing), not
  /// from the point; a first sighting's reach grows by 4 sigma. 0: the point (an ideal
  /// tracker). Not finite or negative: every prediction halts (cannot_predict).
  double tracker_sigma = 0;
};

/// The rule over one cell's predictor. decide() is const and may run from several threads.
class DecisionRule {
 public:
  /// Keeps references to `transitions`, `predictor`'s tables, `scenario` and `plan` (the plan
  /// `predictor` was built on): they must outlive the rule. Builds its own predictor at θ with
  /// early exit (sharing `predictor`'s tables); when several people's bounds add up to θ, each
  /// is run again against what the others leave of θ.
  DecisionRule(const models::CellTransitions& transitions, const CollisionPredictor& predictor,
               const Scenario& scenario, const Plan& plan, DecisionOptions options = {});

  /// The decision for `people` with the robot in state `robot`. Never throws: an exception
  /// inside is a HALT (internal_error).
  Decision decide(std::span<const PersonSeen> people, const RobotInput& robot) const noexcept;

  /// The same cell's rule with other settings (sharing the predictor's tables); a null
  /// calibration keeps this rule's (other settings never drop it).
  DecisionRule with(DecisionOptions options) const {
    if (!options.calibration) options.calibration = calibration_;
    return DecisionRule(transitions_, early_, scenario_, plan_, options);
  }

  /// The watchdog's decision: no complete tick for `silence` s of wall-clock time.
  Decision watchdog(double silence) const;
  /// A HALT for `reason` with `message`, no people (an input failure, the watchdog).
  static Decision halt_for(Reason reason, std::string message);

  double threshold() const { return threshold_; }
  double max_age() const { return max_age_; }
  double deadline_ms() const { return deadline_ms_; }
  const Scenario& scenario() const { return scenario_; }
  const Plan& plan() const { return plan_; }
  bool exact_bounds() const { return exact_bounds_; }
  double tracker_sigma() const { return tracker_sigma_; }
  /// The calibration the bounds go through, or null.
  const std::shared_ptr<const Calibration>& calibration() const { return calibration_; }

 private:
  PersonDecision judge(const PersonSeen& person, const RobotState& state,
                       const RobotInput& robot) const;
  /// Why `robot` cannot be judged, or nullopt; with a trajectory that passes its checks,
  /// `committed` is its plan (from_samples).
  std::optional<std::string> robot_problem(const RobotInput& robot,
                                           std::optional<Plan>& committed) const;
  std::optional<std::string> trajectory_problem(const Trajectory& trajectory) const;
  /// `predictor`'s prediction for the person's estimate `h`: from the point, or with a
  /// tracker_sigma from noisy_start.
  Prediction predict_person(const CollisionPredictor& predictor, const HumanState& h,
                            const RobotState& state) const;

  const models::CellTransitions& transitions_;
  const Scenario& scenario_;
  const Plan& plan_;
  double threshold_, max_age_, deadline_ms_, first_sighting_speed_, joint_tolerance_;
  std::shared_ptr<const Calibration> calibration_;
  bool exact_bounds_;
  double tracker_sigma_;
  /// The predictor's threshold: θ, or with a calibration the least model upper bound whose
  /// calibrated bound reaches θ (Calibration::model_threshold).
  double model_threshold_;
  CollisionPredictor early_;
};

}  // namespace hrisk::workcell
