#include "workcell/task_program.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

namespace hrisk::workcell {

double TrapezoidProfile::position(double t) const {
  const double total = duration();
  if (t <= 0) return 0;
  if (t >= total) return distance;
  if (t < t_accel) return 0.5 * accel * t * t;
  if (t <= t_accel + t_cruise) return 0.5 * peak_speed * t_accel + peak_speed * (t - t_accel);
  const double left = total - t;
  return distance - 0.5 * accel * left * left;
}

double TrapezoidProfile::speed(double t) const {
  const double total = duration();
  // At t = 0 a ramped profile starts from rest (accel·0); one without ramps (t_accel = 0, a
  // trajectory's interval) is at its speed from its first instant.
  if (t < 0 || t >= total) return 0;
  if (t < t_accel) return accel * t;
  if (t <= t_accel + t_cruise) return peak_speed;
  return accel * (total - t);
}

double TrapezoidProfile::acceleration(double t) const {
  const double total = duration();
  if (t <= 0 || t >= total) return 0;
  if (t < t_accel) return accel;
  if (t <= t_accel + t_cruise) return 0;
  return -accel;
}

TrapezoidProfile fastest_profile(double distance, double max_speed, double max_accel) {
  TrapezoidProfile p;
  if (!(distance > 0)) return p;
  p.distance = distance;
  p.accel = max_accel;
  if (distance * max_accel >= max_speed * max_speed) {
    // Reaches the speed limit: ramps cover v²/a, cruise the rest.
    p.peak_speed = max_speed;
    p.t_accel = max_speed / max_accel;
    p.t_cruise = (distance - max_speed * max_speed / max_accel) / max_speed;
  } else {
    p.t_accel = std::sqrt(distance / max_accel);
    p.peak_speed = max_accel * p.t_accel;
  }
  return p;
}

std::optional<std::size_t> TaskProgram::find_station(std::string_view name) const {
  for (std::size_t i = 0; i < stations.size(); ++i)
    if (stations[i].name == name) return i;
  return std::nullopt;
}

RobotLimits TaskProgram::limits_of(SpeedClass speed) const {
  const SpeedScale& s = speed == SpeedClass::fast ? fast : slow;
  RobotLimits l = limits;
  l.theta.max_speed *= s.speed;
  l.rho.max_speed *= s.speed;
  l.theta.max_accel *= s.accel;
  l.rho.max_accel *= s.accel;
  return l;
}

TrapezoidProfile move_profile(const JointState& from, const JointState& to,
                              const RobotLimits& limits) {
  // Path parameter s ∈ [0, 1]: joint i moves by d_i·s, so ṡ ≤ v_i / d_i and s̈ ≤ a_i / d_i.
  double v = std::numeric_limits<double>::infinity();
  double a = v;
  const double d_theta = std::abs(to.theta - from.theta);
  const double d_rho = std::abs(to.rho - from.rho);
  if (d_theta > 0) {
    v = std::min(v, limits.theta.max_speed / d_theta);
    a = std::min(a, limits.theta.max_accel / d_theta);
  }
  if (d_rho > 0) {
    v = std::min(v, limits.rho.max_speed / d_rho);
    a = std::min(a, limits.rho.max_accel / d_rho);
  }
  if (std::isinf(v)) return {};
  return fastest_profile(1.0, v, a);
}

const PlanSegment& Plan::segment_at(double t) const {
  if (segments_.empty()) throw std::logic_error("Plan: empty plan (use workcell::realize)");
  // The last segment starting at or before t; segments are contiguous and sorted.
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                             [](double time, const PlanSegment& s) { return time < s.start; });
  if (it == segments_.begin()) return segments_.front();
  return *std::prev(it);
}

const std::string& Plan::phase_name(double t) const { return phase_names_[segment_at(t).phase]; }

bool Plan::fast_at(double t) const {
  if (t < 0 || t > duration()) return false;
  return segment_at(t).fast;
}

JointState Plan::pose(double t) const {
  if (segments_.empty()) return {};
  if (t <= 0) return segments_.front().from;
  if (t >= duration()) return segments_.back().to;
  const PlanSegment& s = segment_at(t);
  if (!s.moving) return s.from;
  const double u = s.profile.position(t - s.start);
  return {s.from.theta + u * (s.to.theta - s.from.theta), s.from.rho + u * (s.to.rho - s.from.rho)};
}

JointRates Plan::velocity(double t) const {
  // Right-continuous: at a segment's start, that segment's (a trajectory moves at plan time 0).
  if (t < 0 || t >= duration()) return {};
  const PlanSegment& s = segment_at(t);
  if (!s.moving) return {};
  const double v = s.profile.speed(t - s.start);
  return {v * (s.to.theta - s.from.theta), v * (s.to.rho - s.from.rho)};
}

JointRates Plan::acceleration(double t) const {
  if (t <= 0 || t >= duration()) return {};
  const PlanSegment& s = segment_at(t);
  if (!s.moving) return {};
  const double a = s.profile.acceleration(t - s.start);
  return {a * (s.to.theta - s.from.theta), a * (s.to.rho - s.from.rho)};
}

double Plan::fast_time(double t0, double t1) const {
  double total = 0;
  for (const auto& s : segments_) {
    if (!s.fast) continue;
    total += std::max(0.0, std::min(t1, s.end()) - std::max(t0, s.start));
  }
  return total;
}

double Plan::fast_share() const {
  const double d = duration();
  return d > 0 ? fast_time(0, d) / d : 0;
}

double Plan::max_point_speed(double t0, double t1) const {
  double best = 0;
  // Segments are contiguous and sorted: start from the last one beginning at or before t0
  // (the bound is asked for per sweep sample, on plans of hours).
  auto first = std::upper_bound(segments_.begin(), segments_.end(), t0,
                                [](double time, const PlanSegment& s) { return time < s.start; });
  if (first != segments_.begin()) --first;
  for (auto it = first; it != segments_.end() && it->start <= t1; ++it) {
    const PlanSegment& s = *it;
    if (!s.moving || s.end() < t0) continue;
    // Along a move both joint speeds peak together at profile.peak_speed·|Δq|, and ρ stays
    // between its end values.
    best = std::max(best,
                    PlanarRobot::max_point_speed(std::max(std::abs(s.from.rho), std::abs(s.to.rho)),
                                                 s.profile.peak_speed * (s.to.theta - s.from.theta),
                                                 s.profile.peak_speed * (s.to.rho - s.from.rho)));
  }
  return best;
}

Plan realize(const TaskProgram& program, std::uint64_t seed, double min_duration) {
  Plan plan;
  for (const auto& p : program.phases) plan.phase_names_.push_back(p.name);
  std::mt19937_64 rng(seed);
  // 53 random bits -> [0, 1): std::uniform_real_distribution is implementation-defined.
  auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  JointState q = program.stations.at(program.start).q;
  double t = 0;
  if (program.phases.empty()) {
    plan.segments_.push_back(PlanSegment{0, 0, 0, 0, q, q, {}, false, false});
    plan.phase_names_.push_back("rest");
    plan.cycles_ = 1;
    return plan;
  }
  do {
    for (std::size_t i = 0; i < program.phases.size(); ++i) {
      const Phase& phase = program.phases[i];
      PlanSegment seg;
      seg.phase = i;
      seg.cycle = plan.cycles_;
      seg.start = t;
      seg.from = q;
      if (phase.kind == Phase::Kind::move) {
        seg.to = program.stations.at(phase.target).q;
        seg.profile = move_profile(seg.from, seg.to, program.limits_of(phase.speed));
        seg.duration = seg.profile.duration();
        seg.moving = seg.duration > 0;
        seg.fast = phase.speed == SpeedClass::fast;
      } else {
        seg.to = q;
        seg.duration = phase.min_duration;
        if (phase.max_duration > phase.min_duration)
          seg.duration += (phase.max_duration - phase.min_duration) * uniform();
      }
      t += seg.duration;
      q = seg.to;
      plan.segments_.push_back(seg);
    }
    ++plan.cycles_;
    // Every cycle lasts at least as long as the first's moves and shortest dwells: bound the
    // segments before realising them (a cycle of 1e-9 s over a working day is 10^13).
    if (plan.cycles_ == 1 && t > 0 && t < min_duration) {
      double shortest = 0;
      for (const auto& seg : plan.segments_)
        shortest += program.phases[seg.phase].kind == Phase::Kind::move
                        ? seg.duration
                        : program.phases[seg.phase].min_duration;
      const double segments = shortest > 0 ? std::ceil(min_duration / shortest) *
                                                 static_cast<double>(program.phases.size())
                                           : std::numeric_limits<double>::infinity();
      if (segments > kMaxPlanSegments) {
        char text[256];
        std::snprintf(text, sizeof text,
                      "the task's cycle can last as little as %g s: %g s of plan would take up "
                      "to %.3g segments, more than the %.0e supported (slow the task or shorten "
                      "the run)",
                      shortest, min_duration, segments, kMaxPlanSegments);
        throw std::length_error(text);
      }
    }
  } while (t < min_duration && t > 0);
  return plan;
}

Plan from_samples(const Trajectory& trajectory, double fast_speed) {
  const auto& q = trajectory.q;
  const double dt = trajectory.dt;
  if (!(std::isfinite(dt) && dt > 0))
    throw std::invalid_argument("from_samples: the sample spacing must be finite and positive");
  if (q.size() < 2 || q.size() > kMaxTrajectorySamples)
    throw std::invalid_argument("from_samples: " + std::to_string(q.size()) +
                                " samples, not 2 to " + std::to_string(kMaxTrajectorySamples));
  for (const auto& s : q)
    if (!std::isfinite(s.theta) || !std::isfinite(s.rho))
      throw std::invalid_argument("from_samples: a joint position is not finite");
  Plan plan;
  plan.phase_names_.push_back("trajectory");
  plan.cycles_ = 1;
  plan.segments_.reserve(q.size() - 1);
  for (std::size_t i = 0; i + 1 < q.size(); ++i) {
    PlanSegment seg;
    seg.start = static_cast<double>(i) * dt;
    // Exact (Sterbenz): consecutive multiples of dt, so end() is (i + 1)·dt to the bit.
    seg.duration = static_cast<double>(i + 1) * dt - seg.start;
    seg.from = q[i];
    seg.to = q[i + 1];
    seg.moving = seg.from.theta != seg.to.theta || seg.from.rho != seg.to.rho;
    if (seg.moving) {
      // s ∈ [0, 1] at the constant speed 1/duration: no ramps (t_accel = 0), so position(t) =
      // t/duration, speed 1/duration, acceleration 0 inside the interval.
      seg.profile.distance = 1;
      seg.profile.peak_speed = 1 / seg.duration;
      seg.profile.t_cruise = seg.duration;
      seg.fast = PlanarRobot::max_point_speed(
                     std::max(std::abs(seg.from.rho), std::abs(seg.to.rho)),
                     seg.profile.peak_speed * (seg.to.theta - seg.from.theta),
                     seg.profile.peak_speed * (seg.to.rho - seg.from.rho)) > fast_speed;
    }
    plan.segments_.push_back(seg);
  }
  return plan;
}

void PlanClock::halt(double wall) {
  if (!halted_since_) halted_since_ = wall;
}

void PlanClock::resume(double wall) {
  if (!halted_since_) return;
  closed_delay_ += std::max(0.0, wall - *halted_since_);
  halted_since_.reset();
}

double PlanClock::delay(double wall) const {
  double d = closed_delay_;
  if (halted_since_) d += std::max(0.0, wall - *halted_since_);
  return d;
}

namespace {

struct CycleTimes {
  double fast = 0, slow_moves = 0, dwells = 0;
};

CycleTimes cycle_times(const TaskProgram& program) {
  CycleTimes c;
  JointState q = program.stations.at(program.start).q;
  for (const auto& phase : program.phases) {
    if (phase.kind == Phase::Kind::move) {
      const JointState to = program.stations.at(phase.target).q;
      const double d = move_profile(q, to, program.limits_of(phase.speed)).duration();
      (phase.speed == SpeedClass::fast ? c.fast : c.slow_moves) += d;
      q = to;
    } else {
      c.dwells += 0.5 * (phase.min_duration + phase.max_duration);
    }
  }
  return c;
}

}  // namespace

double expected_fast_share(const TaskProgram& program) {
  const CycleTimes c = cycle_times(program);
  const double total = c.fast + c.slow_moves + c.dwells;
  return total > 0 ? c.fast / total : 0;
}

std::optional<TaskProgram> with_fast_share(const TaskProgram& program, double share) {
  const CycleTimes c = cycle_times(program);
  if (!(share > 0 && share < 1) || c.fast <= 0 || c.dwells <= 0) return std::nullopt;
  const double factor = (c.fast / share - c.fast - c.slow_moves) / c.dwells;
  if (!(factor > 0)) return std::nullopt;
  TaskProgram scaled = program;
  for (auto& phase : scaled.phases) {
    phase.min_duration *= factor;
    phase.max_duration *= factor;
  }
  return scaled;
}

}  // namespace hrisk::workcell
