#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "sim/operators.hpp"
#include "sim/policies.hpp"
#include "workcell/robot_motion.hpp"
#include "workcell/scenario.hpp"
#include "workcell/task_program.hpp"

namespace hrisk::sim {

/// How the day is simulated.
struct DayOptions {
  std::size_t steps = 0;  ///< steps of Δt in the day
  /// Checks of the true trajectories per step (contacts are looked for at Δt/substeps).
  int substeps = 10;
  /// s: after a halt command takes effect the robot keeps following its path, slowing to a
  /// stop over this time along `braking_profile` (its plan time advancing at a rate falling
  /// from 1 to 0; from a lower rate the profile is continued from that rate); 0: it stops at once.
  double braking_time = 0;
  std::vector<std::pair<double, double>> braking_profile{{0.0, 1.0}, {1.0, 0.0}};
  /// s: a decision taken at a tracker sample takes effect this long after it.
  double decision_latency = 0;
  /// s: a resuming robot's plan rate ramps linearly from its value to 1 over this time (the
  /// time the plan's fast moves take to reach their cruise speed); 0: at once.
  double resume_time = 0;
  /// m/s: a contact is a moving-robot impact when the robot's link point nearest the operator
  /// moves faster than this during it.
  double robot_speed_threshold = 0.25;
  /// The resume rule: a halted robot moves again after this many consecutive go decisions
  /// (1: at the first step the policy says go). Steps without any tracked human count as go.
  std::size_t resume_after = 1;
  /// The tracker (issue 24): Gaussian position noise per sample, m per axis (0: exact), and the
  /// probability that a sample is missed. Every policy sees the same samples: they are a
  /// function of tracker_seed, the operator and the step. The view is the workspace, tested on
  /// the true position; a noisy sample is reported clamped to it.
  double tracker_noise = 0;
  double dropout = 0;
  std::uint64_t tracker_seed = 0;
  /// Called after each step with (steps done, steps in the day).
  std::function<void(std::size_t, std::size_t)> progress;
};

/// One impact episode (a contact that is an impact by either rule), at its first substep
/// above a threshold; the speeds are the largest of the episode.
struct ImpactEvent {
  std::size_t operator_id = 0;
  std::size_t step = 0;
  double relative_speed = 0;    ///< m/s, largest in the episode
  double robot_speed = 0;       ///< m/s, of the link point nearest the operator, largest
  bool halt_commanded = false;  ///< a halt was in effect (braking or stopped) when it began
  bool relative = false;        ///< relative speed above DayOutcome's threshold (impacts)
  bool moving = false;          ///< robot speed above robot_speed_threshold (impacts_robot_moving)
};

/// What a policy did over the day. Times are wall-clock seconds; every step is either halted
/// (a halt is commanded over it) or running: halted_steps + running_steps = steps.
struct DayOutcome {
  std::string policy;
  std::size_t steps = 0;
  std::size_t halted_steps = 0;
  std::size_t running_steps = 0;
  double total_time = 0;
  double halted_time = 0;
  double running_time = 0;
  std::size_t halts = 0;          ///< halt commands (go → halt transitions)
  std::size_t cycles = 0;         ///< task cycles completed (plan time reached their end)
  double plan_time = 0;           ///< plan time reached at the end of the day
  std::size_t tracked_steps = 0;  ///< steps with at least one human tracked (decisions taken)
  /// On the true trajectories (checked every Δt/substeps): a contact is an episode in which an
  /// operator's centre is inside the inflated link (human radius + half the link width); it is
  /// an impact if the relative speed ‖v_h − v_robot‖ at the nearest link point exceeded the
  /// scenario's threshold during it. The robot's velocity is its actual one: zero once stopped.
  std::size_t contacts = 0;
  std::size_t impacts = 0;
  /// Contacts during which the robot itself moved faster than DayOptions::robot_speed_threshold
  /// at the contact point: the impacts a halt can prevent (the score of the comparison).
  /// Operators walking into a stopped arm are impacts but not these.
  std::size_t impacts_robot_moving = 0;
  double contact_time = 0;
  double impact_time = 0;       ///< time with the relative speed above the threshold in contact
  double max_impact_speed = 0;  ///< m/s, largest relative speed in contact
  std::vector<ImpactEvent> impact_events;
};

/// Simulates one day: the robot runs `plan` (plan time advancing with the wall clock except
/// while a halt is commanded: the plan is delayed, never skipped); at each step k (wall time
/// k·Δt) the tracked humans are measured — their true positions at that instant, velocities
/// and accelerations by finite differences, nothing of their future — and, if any is in the
/// workspace, `policy` decides halt or go for the step [kΔt, (k+1)Δt). `halted` (optional)
/// receives one flag per step.
DayOutcome simulate_day(const workcell::Scenario& scenario, const workcell::Plan& plan,
                        std::span<const Operator> operators, Policy& policy,
                        const DayOptions& options, std::vector<std::uint8_t>* halted = nullptr);

/// The day options a scenario implies: braking over T_stop along its profile, its decision
/// latency and robot-speed threshold, and a resume ramp as long as the fastest joint takes to
/// reach its fast-class speed at its fast-class acceleration.
DayOptions day_options(const workcell::Scenario& scenario, std::size_t steps);

/// The outcome a prediction at tracker step k claims to forecast: whether `op`, on its true
/// path from wall time k·Δt, comes into contact with the robot following `motion` (e.g. what
/// a GO at k commits it to: workcell::Scenario::motion) while the link point nearest it moves
/// faster than `robot_speed_threshold`, within motion time [0, horizon]. Checked every
/// Δt/substeps, as the day's impacts are; positions between samples are interpolated.
bool impact_on_motion(const workcell::Scenario& scenario, const workcell::RobotMotion& motion,
                      const Operator& op, std::size_t k, double horizon, int substeps,
                      double robot_speed_threshold);

/// Cycles of `plan` completed by plan time t: the segments of the cycle's last phase ending
/// at or before t.
std::size_t cycles_completed(const workcell::Plan& plan, double t);

}  // namespace hrisk::sim
