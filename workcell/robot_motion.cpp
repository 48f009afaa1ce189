#include "workcell/robot_motion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hrisk::workcell {

double BrakingProfile::rate(double tau) const {
  if (!(tau > 0)) return 1;
  const double u = tau / stop_time;
  if (u >= 1) return 0;
  for (std::size_t i = 1; i < points.size(); ++i) {
    const auto [u0, r0] = points[i - 1];
    const auto [u1, r1] = points[i];
    if (u <= u1) return u1 > u0 ? r0 + (r1 - r0) * (u - u0) / (u1 - u0) : r1;
  }
  return 0;
}

double BrakingProfile::advance(double tau) const {
  // The integral of a piecewise linear rate: trapezoids of the pieces before u, then part of
  // the piece holding u.
  const double u = std::clamp(tau / stop_time, 0.0, 1.0);
  double area = 0;  // in units of T_stop
  for (std::size_t i = 1; i < points.size(); ++i) {
    const auto [u0, r0] = points[i - 1];
    const auto [u1, r1] = points[i];
    if (u <= u0) break;
    const double end = std::min(u, u1);
    const double r_end = u1 > u0 ? r0 + (r1 - r0) * (end - u0) / (u1 - u0) : r1;
    area += 0.5 * (r0 + r_end) * (end - u0);
  }
  return area * stop_time;
}

double BrakingProfile::time_at_rate(double r) const {
  if (r >= 1) return 0;
  if (r <= 0) return stop_time;
  for (std::size_t i = 1; i < points.size(); ++i) {
    const auto [u0, r0] = points[i - 1];
    const auto [u1, r1] = points[i];
    if (r1 <= r && r0 > r) return stop_time * (u0 + (u1 - u0) * (r0 - r) / (r0 - r1));
  }
  return stop_time;
}

RobotMotion RobotMotion::plan_only(const Plan& plan, double t0) { return RobotMotion(plan, t0); }

RobotMotion RobotMotion::go_then_brake(const Plan& plan, double t0, double go_time,
                                       BrakingProfile braking) {
  GoTiming go;
  go.go_time = go_time;
  go.braking = std::move(braking);
  return go_then_brake(plan, RobotState{t0, 1, false}, go);
}

RobotMotion RobotMotion::go_then_brake(const Plan& plan, const RobotState& now,
                                       const GoTiming& go) {
  RobotMotion m(plan, now.plan_time);
  m.brakes_ = true;
  m.go_time_ = std::max(0.0, go.go_time);
  m.resume_time_ = std::max(0.0, go.resume_time);
  m.braking_ = go.braking;
  const double r0 = std::clamp(now.rate, 0.0, 1.0);
  if (now.halting) {
    m.tau_a_ = std::min(std::max(0.0, go.latency), m.go_time_);
    m.c0_ = m.braking_.time_at_rate(r0);
    m.r_a_ = m.braking_.rate(m.c0_ + m.tau_a_);
    m.adv_a_ = m.braking_.advance(m.c0_ + m.tau_a_) - m.braking_.advance(m.c0_);
  } else {
    m.r_a_ = r0;
  }
  m.adv_b_ = m.adv_a_ + m.ramp_advance(m.go_time_ - m.tau_a_);
  m.c1_ = m.braking_.time_at_rate(m.ramp_rate(m.go_time_ - m.tau_a_));
  return m;
}

double RobotMotion::ramp_rate(double s) const {
  if (resume_time_ <= 0) return 1;
  return std::min(1.0, r_a_ + s / resume_time_);
}

double RobotMotion::ramp_advance(double s) const {
  if (resume_time_ <= 0) return s;
  // r_a + s/T until it reaches 1 (after s_full), then 1.
  const double s_full = std::max(0.0, (1 - r_a_) * resume_time_);
  const double ramp = std::min(s, s_full);
  return r_a_ * ramp + 0.5 * ramp * ramp / resume_time_ + std::max(0.0, s - s_full);
}

double RobotMotion::plan_time(double tau) const {
  if (!brakes_) return t0_ + tau;
  if (tau < tau_a_) return t0_ + braking_.advance(c0_ + tau) - braking_.advance(c0_);
  if (tau <= go_time_) return t0_ + adv_a_ + ramp_advance(tau - tau_a_);
  return t0_ + adv_b_ + braking_.advance(c1_ + tau - go_time_) - braking_.advance(c1_);
}

double RobotMotion::rate(double tau) const {
  if (!brakes_) return 1;
  if (tau < tau_a_) return braking_.rate(c0_ + tau);
  if (tau <= go_time_) return ramp_rate(tau - tau_a_);
  return braking_.rate(c1_ + tau - go_time_);
}

JointRates RobotMotion::velocity(double tau) const {
  JointRates q = plan_->velocity(plan_time(tau));
  const double r = rate(tau);
  q.theta *= r;
  q.rho *= r;
  return q;
}

double RobotMotion::max_point_speed(double tau0, double tau1) const {
  if (tau1 < tau0) std::swap(tau0, tau1);
  // The rate falls, rises (the ramp), falls: its largest value on [τ0, τ1] is at an end or
  // where the ramp ends (go_time). The path covered is the plan's between the two plan times.
  double r = std::max(rate(tau0), rate(tau1));
  if (brakes_ && tau0 < go_time_ && go_time_ < tau1) r = std::max(r, rate(go_time_));
  return plan_->max_point_speed(plan_time(tau0), plan_time(tau1)) * r;
}

double RobotMotion::rest_time() const {
  return brakes_ ? go_time_ + braking_.stop_time - c1_ : std::numeric_limits<double>::infinity();
}

}  // namespace hrisk::workcell
