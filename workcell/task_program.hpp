#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "workcell/robot.hpp"

namespace hrisk::workcell {

/// A 1-D rest-to-rest velocity profile over [0, duration()]: accelerate at `accel` for
/// `t_accel`, cruise at `peak_speed` for `t_cruise`, decelerate; triangular when t_cruise = 0.
struct TrapezoidProfile {
  double distance = 0;
  double peak_speed = 0;
  double accel = 0;
  double t_accel = 0;
  double t_cruise = 0;

  double duration() const { return 2 * t_accel + t_cruise; }
  /// Covered distance at time t (clamped to [0, duration()]).
  double position(double t) const;
  /// Speed at time t; 0 outside [0, duration()), right-continuous at 0 (peak_speed there
  /// when t_accel = 0).
  double speed(double t) const;
  double acceleration(double t) const;
};

/// The fastest profile covering `distance` ≥ 0 with |v| ≤ max_speed and |a| ≤ max_accel.
TrapezoidProfile fastest_profile(double distance, double max_speed, double max_accel);

/// Speed and acceleration limits of one joint (θ: rad/s, rad/s²; ρ: m/s, m/s²).
struct JointLimits {
  double max_speed = 1;
  double max_accel = 1;
};

struct RobotLimits {
  JointLimits theta;
  JointLimits rho;
};

/// How a speed class scales the joint limits.
struct SpeedScale {
  double speed = 1;
  double accel = 1;
};

enum class SpeedClass { slow, fast };

/// A named joint configuration the program moves between.
struct Station {
  std::string name;
  JointState q;
};

/// One phase of the cycle: a joint-space move to a station, or a dwell in place.
struct Phase {
  enum class Kind { move, dwell };
  Kind kind = Kind::dwell;
  std::string name;
  std::size_t target = 0;               // move: index of the destination station
  SpeedClass speed = SpeedClass::slow;  // move
  double min_duration = 0;              // dwell: uniform on [min, max] s; fixed when equal
  double max_duration = 0;
};

/// A cyclic task program: starts at `start`, runs `phases` in order, and repeats.
struct TaskProgram {
  std::vector<Station> stations;
  std::size_t start = 0;
  RobotLimits limits;
  SpeedScale slow{0.25, 0.25};
  SpeedScale fast{1, 1};
  std::vector<Phase> phases;

  std::optional<std::size_t> find_station(std::string_view name) const;
  /// Limits of a speed class.
  RobotLimits limits_of(SpeedClass speed) const;
};

/// The synchronised move from `from` to `to`: q(t) = from + s(t)·(to − from) with s a trapezoid
/// from 0 to 1, so both joints start, cruise and stop together on a straight joint-space line,
/// and the slower joint sets the pace.
TrapezoidProfile move_profile(const JointState& from, const JointState& to,
                              const RobotLimits& limits);

/// One phase instance of a realised plan.
struct PlanSegment {
  std::size_t phase = 0;  // index into TaskProgram::phases
  std::size_t cycle = 0;
  double start = 0;  // s, plan time
  double duration = 0;
  JointState from;
  JointState to;
  TrapezoidProfile profile;  // of the path parameter s ∈ [0, 1]; zero for dwells
  bool moving = false;
  bool fast = false;

  double end() const { return start + duration; }
};

/// A committed trajectory, as a robot without a task program reports it: joint positions
/// q[0], q[1], ..., q[n] at times 0, dt, ..., n·dt from now (q[0]: where the robot is now).
/// Between two samples the robot follows the straight joint-space line between them at
/// constant speed: that piecewise-linear motion is what its controller guarantees to follow.
struct Trajectory {
  double dt = 0;              ///< s between consecutive samples
  std::vector<JointState> q;  ///< θ (rad), ρ (m)

  /// s covered: n·dt (0 with fewer than two samples).
  double duration() const { return q.size() < 2 ? 0 : dt * static_cast<double>(q.size() - 1); }
};

/// The most samples a trajectory may have (each becomes a PlanSegment of ~200 bytes, per
/// decision): 10 s at 1 kHz.
inline constexpr std::size_t kMaxTrajectorySamples = 10'000;

/// A concrete timeline of whole cycles, random dwells drawn. Plan time starts at 0; outside
/// [0, duration()] the robot rests at the start station. Halts are modelled outside, by
/// mapping wall time to plan time (PlanClock): a halted plan is delayed, not skipped.
class Plan {
 public:
  double duration() const { return segments_.empty() ? 0 : segments_.back().end(); }
  std::size_t cycles() const { return cycles_; }
  const std::vector<PlanSegment>& segments() const { return segments_; }

  /// The segment running at plan time t (the first at t ≤ 0, the last at t ≥ duration()).
  const PlanSegment& segment_at(double t) const;
  const std::string& phase_name(double t) const;
  bool fast_at(double t) const;

  JointState pose(double t) const;
  /// Joint rates at t, right-continuous (at a segment's start, that segment's; zero outside
  /// [0, duration())).
  JointRates velocity(double t) const;
  JointRates acceleration(double t) const;

  /// Time spent in fast moves within [t0, t1].
  double fast_time(double t0, double t1) const;
  /// fast_time over the whole plan / duration().
  double fast_share() const;
  /// An upper bound of the speed (m/s) of every link point during [t0, t1].
  double max_point_speed(double t0, double t1) const;

 private:
  friend Plan realize(const TaskProgram& program, std::uint64_t seed, double min_duration);
  friend Plan from_samples(const Trajectory& trajectory, double fast_speed);
  std::vector<PlanSegment> segments_;
  std::vector<std::string> phase_names_;
  std::size_t cycles_ = 0;
};

/// The most segments realize() builds (~200 bytes each).
inline constexpr double kMaxPlanSegments = 1e7;

/// Realises whole cycles of `program` until they last at least `min_duration` (at least one
/// cycle); std::length_error, before building them, when that would take more than
/// kMaxPlanSegments segments. Dwell durations come from a seeded std::mt19937_64 (53-bit uniforms,
/// the same on every platform): the same seed gives the same plan.
Plan realize(const TaskProgram& program, std::uint64_t seed, double min_duration = 0);

/// A trajectory as a plan from plan time 0 (now): one segment per sample interval, moving at
/// constant speed from q[i] to q[i + 1] (a profile with t_accel = 0), at rest at q[n] after the
/// last sample (the predictor refuses a trajectory shorter than what it reads, so that rest is
/// never judged). A segment is `moving` when its samples differ, and `fast` when its link
/// points may move faster than `fast_speed` m/s (the scenario's robot-speed threshold: the
/// speed at which a contact counts as an impact), by PlanarRobot::max_point_speed.
/// std::invalid_argument unless dt is finite and > 0, there are 2 to kMaxTrajectorySamples
/// samples, and every coordinate is finite (the decision rule checks all of that, and the
/// robot's limits, before).
Plan from_samples(const Trajectory& trajectory, double fast_speed);

/// Maps wall-clock time to plan time for a robot that is halted now and then: while halted the
/// plan time stands still. Calls must come in non-decreasing wall time.
class PlanClock {
 public:
  explicit PlanClock(double wall_start = 0) : wall_start_(wall_start) {}
  /// The robot stops at `wall` (no effect if already halted).
  void halt(double wall);
  /// The robot moves again from `wall` (no effect if not halted).
  void resume(double wall);
  bool halted() const { return halted_since_.has_value(); }
  /// Total halted time before `wall`.
  double delay(double wall) const;
  double plan_time(double wall) const { return wall - wall_start_ - delay(wall); }

 private:
  double wall_start_;
  double closed_delay_ = 0;  // of finished halts
  std::optional<double> halted_since_;
};

}  // namespace hrisk::workcell

namespace hrisk::workcell {

/// Fast-move time / cycle time with every dwell at its mean (the long-run fast share).
double expected_fast_share(const TaskProgram& program);

/// The program with every dwell range scaled by one factor so that expected_fast_share is
/// `share`; empty if the moves alone are too slow for it (share ≥ fast / (fast + slow moves))
/// or the program has no fast move or no dwell.
std::optional<TaskProgram> with_fast_share(const TaskProgram& program, double share);

}  // namespace hrisk::workcell
