// The simulated working day (issue 7): the robot's plan on a wall clock that stands still while
// a halt is commanded, operators on their true piecewise-linear trajectories, a policy deciding
// at every tracker step, and contacts looked for on the true trajectories between the steps.
#include "sim/working_day.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>

#include "workcell/robot_motion.hpp"

namespace hrisk::sim {

namespace {

/// A uniform in [0, 1) that is a function of (seed, operator, step, which) alone: the tracker's
/// noise and dropouts are the same for every policy of a day (SplitMix64, Steele, Lea & Flood,
/// "Fast splittable pseudorandom number generators", OOPSLA 2014).
double tracker_uniform(std::uint64_t seed, std::size_t op, std::size_t step, std::uint64_t which) {
  std::uint64_t z = seed ^ (static_cast<std::uint64_t>(op) * 0x9E3779B97F4A7C15ull) ^
                    (static_cast<std::uint64_t>(step) * 0xC2B2AE3D27D4EB4Full) ^
                    (which * 0x165667B19E3779F9ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

}  // namespace

DayOptions day_options(const workcell::Scenario& scenario, std::size_t steps) {
  DayOptions o;
  o.steps = steps;
  o.braking_time = scenario.stop_time;
  o.braking_profile = scenario.braking_profile;
  o.decision_latency = scenario.decision_latency;
  o.robot_speed_threshold = scenario.robot_speed_threshold;
  o.resume_time = scenario.resume_time();
  return o;
}

bool impact_on_motion(const workcell::Scenario& scenario, const workcell::RobotMotion& motion,
                      const Operator& op, std::size_t k, double horizon, int substeps,
                      double robot_speed_threshold) {
  if (k < op.enter_step || k > op.leave_step() || op.p.size() < 2) return false;
  const workcell::PlanarRobot robot = scenario.planar_robot();
  const double h = scenario.dt / std::max(1, substeps);
  const auto j0 = static_cast<double>(k - op.enter_step);
  const auto n = static_cast<long>(std::ceil(horizon / h - 1e-9));
  for (long i = 0; i <= n; ++i) {
    const double tau = static_cast<double>(i) * h;
    // The operator at sample j0 + τ/Δt, linearly between samples; gone after the last.
    const double u = j0 + tau / scenario.dt;
    if (u > static_cast<double>(op.p.size() - 1) + 1e-9) break;
    const auto j = std::min(static_cast<std::size_t>(u), op.p.size() - 2);
    const double f = u - static_cast<double>(j);
    const Eigen::Vector2d p = (1 - f) * op.p[j] + f * op.p[j + 1];
    const workcell::JointState q = motion.pose(tau);
    if (robot.clearance(q, p) > 0) continue;
    if (robot.nearest_point_velocity(q, motion.velocity(tau), p).norm() > robot_speed_threshold)
      return true;
  }
  return false;
}

std::size_t cycles_completed(const workcell::Plan& plan, double t) {
  std::size_t last_phase = 0;
  for (const auto& s : plan.segments()) last_phase = std::max(last_phase, s.phase);
  std::size_t n = 0;
  for (const auto& s : plan.segments())
    if (s.phase == last_phase && s.end() <= t + 1e-9) ++n;
  return n;
}

// Long because it is one step loop whose robot state (plan_time, rate, brake_clock, the halt in
// effect, the pending decisions) and the operators' contact episodes carry from step to step and
// substep to substep. The per-operator contact check could be split out, at the cost of passing it
// the episode, `out` and the robot's pose and rates.
DayOutcome simulate_day(const workcell::Scenario& scenario, const workcell::Plan& plan,
                        std::span<const Operator> operators, Policy& policy,
                        const DayOptions& options, std::vector<std::uint8_t>* halted) {
  const double dt = scenario.dt;
  const workcell::PlanarRobot robot = scenario.planar_robot();
  const int substeps = std::max(1, options.substeps);
  const double h = dt / substeps;

  DayOutcome out;
  out.policy = policy.name();
  out.steps = options.steps;
  if (halted) halted->assign(options.steps, 0);

  // Operators in order of entry; `active` holds those whose trajectory may still matter.
  std::vector<std::size_t> order(operators.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return operators[a].enter_step < operators[b].enter_step;
  });
  std::size_t next_entry = 0;
  std::vector<std::size_t> active;
  struct Episode {
    bool contact = false, impact = false, moving_impact = false;
    std::size_t event = static_cast<std::size_t>(-1);  // index into out.impact_events
  };
  std::vector<Episode> episode(operators.size());
  auto close_episode = [&](Episode& e) {
    if (!e.contact) return;
    ++out.contacts;
    out.impacts += e.impact;
    out.impacts_robot_moving += e.moving_impact;
    e = {};
  };

  const workcell::BrakingProfile braking{options.braking_time, options.braking_profile};
  double plan_time = 0;
  double rate = 1;  // plan seconds per wall second: 1 running, 0 stopped, between while braking
  double brake_clock = 0;       // s into the braking profile, while a halt is in effect
  bool commanded_halt = false;  // the policy's decision (halted time is counted on it)
  bool halt_in_effect = false;  // the robot's state: the decision, `decision_latency` later
  std::deque<std::pair<double, bool>> pending;  // (wall time it takes effect, halt)
  std::size_t go_streak = 0;
  std::vector<TrackedHuman> humans;
  // Per operator, the tracker's last reported samples: (step, position).
  std::vector<std::deque<std::pair<std::size_t, Eigen::Vector2d>>> reported(operators.size());

  for (std::size_t k = 0; k < options.steps; ++k) {
    while (next_entry < order.size() && operators[order[next_entry]].enter_step <= k)
      active.push_back(order[next_entry++]);

    // The tracker at wall time k dt: positions now, derivatives from the past samples.
    humans.clear();
    for (std::size_t i : active) {
      const Operator& op = operators[i];
      if (k > op.leave_step()) continue;
      const std::size_t j = k - op.enter_step;
      const Eigen::Vector2d& truth = op.p[j];
      auto& seen = reported[i];
      if (!scenario.workspace.contains(truth.x(), truth.y()) ||
          (options.dropout > 0 &&
           tracker_uniform(options.tracker_seed, i, k, 0) < options.dropout)) {
        continue;  // out of view, or missed: the track's history goes on without this sample
      }
      Eigen::Vector2d p = truth;
      if (options.tracker_noise > 0) {
        // Box-Muller from two of the sample's own uniforms.
        const double u1 = std::max(tracker_uniform(options.tracker_seed, i, k, 1), 1e-300);
        const double u2 = tracker_uniform(options.tracker_seed, i, k, 2);
        const double r = options.tracker_noise * std::sqrt(-2 * std::log(u1));
        p += Eigen::Vector2d(r * std::cos(2 * M_PI * u2), r * std::sin(2 * M_PI * u2));
        const auto& ws = scenario.workspace;
        p = Eigen::Vector2d(std::clamp(p.x(), ws.x_min, ws.x_max),
                            std::clamp(p.y(), ws.y_min, ws.y_max));
      }
      // The finite differences of the samples the tracker reported, one Δt apart (eq. 1); a
      // missed sample restarts them, as the monitor does.
      if (!seen.empty() && seen.back().first + 1 != k) seen.clear();
      seen.emplace_back(k, p);
      if (seen.size() > 3) seen.pop_front();
      TrackedHuman t{i, p, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), seen.size()};
      const std::size_t n = seen.size();
      if (n >= 2) t.v = (p - seen[n - 2].second) / dt;
      if (n >= 3) t.a = (t.v - (seen[n - 2].second - seen[n - 3].second) / dt) / dt;
      humans.push_back(t);
    }
    bool says_halt = false;
    if (!humans.empty() || policy.decides_unseen()) {
      if (!humans.empty()) ++out.tracked_steps;
      const RobotView view{
          k, plan_time, rate, halt_in_effect, plan.pose(plan_time), plan.velocity(plan_time)};
      says_halt = policy.halt(humans, view);
    }
    // The resume rule.
    if (says_halt) {
      if (!commanded_halt) ++out.halts;
      commanded_halt = true;
      go_streak = 0;
    } else if (commanded_halt && ++go_streak >= options.resume_after) {
      commanded_halt = false;
    }
    if (commanded_halt) {
      ++out.halted_steps;
      if (halted) (*halted)[k] = 1;
    } else {
      ++out.running_steps;
    }
    pending.emplace_back(static_cast<double>(k) * dt + options.decision_latency, commanded_halt);

    // The true motion over [k dt, (k+1) dt].
    for (int s = 1; s <= substeps; ++s) {
      // Decisions take effect from the first substep starting at or after their time.
      const double start = (static_cast<double>(k) + static_cast<double>(s - 1) / substeps) * dt;
      while (!pending.empty() && pending.front().first <= start + 1e-9 * dt) {
        if (pending.front().second && !halt_in_effect)
          brake_clock = options.braking_time > 0 ? braking.time_at_rate(rate) : 0;
        halt_in_effect = pending.front().second;
        pending.pop_front();
      }
      double next_rate = 1;
      double advance = 0;
      if (halt_in_effect) {
        if (options.braking_time > 0) {
          advance = braking.advance(brake_clock + h) - braking.advance(brake_clock);
          brake_clock += h;
          next_rate = braking.rate(brake_clock);
        } else {
          next_rate = 0;
        }
      } else {
        // A ramp of slope 1/resume_time to full speed (the trapezoid is exact while it ramps;
        // resume_time 0: full speed at once).
        next_rate = options.resume_time > 0 ? std::min(1.0, rate + h / options.resume_time) : 1.0;
        advance = options.resume_time > 0 ? 0.5 * (rate + next_rate) * h : h;
      }
      plan_time += advance;
      rate = next_rate;
      const workcell::JointState q = plan.pose(plan_time);
      workcell::JointRates qdot = plan.velocity(plan_time);
      qdot.theta *= rate;
      qdot.rho *= rate;
      for (std::size_t i : active) {
        const Operator& op = operators[i];
        // Position at wall time (k + s/substeps) dt, in units of 1/substeps of a sample.
        const long n = (static_cast<long>(k) - static_cast<long>(op.enter_step)) * substeps + s;
        const long last = static_cast<long>(op.p.size() - 1) * substeps;
        if (n < 0 || n > last) {
          if (n > last) close_episode(episode[i]);
          continue;
        }
        const std::size_t j = std::min(static_cast<std::size_t>(n / substeps), op.p.size() - 2);
        const double f = static_cast<double>(n - static_cast<long>(j) * substeps) / substeps;
        const Eigen::Vector2d p = (1 - f) * op.p[j] + f * op.p[j + 1];
        const Eigen::Vector2d v = (op.p[j + 1] - op.p[j]) / dt;
        Episode& e = episode[i];
        if (robot.clearance(q, p) > 0) {
          close_episode(e);
          continue;
        }
        e.contact = true;
        out.contact_time += h;
        const Eigen::Vector2d v_robot = robot.nearest_point_velocity(q, qdot, p);
        const double relspeed = (v - v_robot).norm();
        const double robot_speed = v_robot.norm();
        out.max_impact_speed = std::max(out.max_impact_speed, relspeed);
        const bool relative = relspeed > scenario.relative_speed_threshold;
        const bool moving = robot_speed > options.robot_speed_threshold;
        if (relative || moving) {
          if (e.event == static_cast<std::size_t>(-1)) {
            e.event = out.impact_events.size();
            out.impact_events.push_back({i, k, relspeed, robot_speed, halt_in_effect});
          }
          ImpactEvent& ev = out.impact_events[e.event];
          ev.relative_speed = std::max(ev.relative_speed, relspeed);
          ev.robot_speed = std::max(ev.robot_speed, robot_speed);
          ev.relative = ev.relative || relative;
          ev.moving = ev.moving || moving;
        }
        if (relative) {
          e.impact = true;
          out.impact_time += h;
        }
        if (moving) e.moving_impact = true;
      }
    }
    // Operators past their last sample leave the active set.
    std::erase_if(active, [&](std::size_t i) {
      if (k < operators[i].leave_step()) return false;
      close_episode(episode[i]);
      return true;
    });
    if (options.progress) options.progress(k + 1, options.steps);
  }
  for (auto& e : episode) close_episode(e);

  out.total_time = static_cast<double>(out.steps) * dt;
  out.halted_time = static_cast<double>(out.halted_steps) * dt;
  out.running_time = static_cast<double>(out.running_steps) * dt;
  out.plan_time = plan_time;
  out.cycles = cycles_completed(plan, plan_time);
  return out;
}

}  // namespace hrisk::sim
