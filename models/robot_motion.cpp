#include "models/robot_motion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hrisk::models {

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
  RobotMotion m(plan, t0);
  m.brakes_ = true;
  m.go_time_ = std::max(0.0, go_time);
  m.braking_ = std::move(braking);
  return m;
}

double RobotMotion::plan_time(double tau) const {
  if (!brakes_ || tau <= go_time_) return t0_ + tau;
  return t0_ + go_time_ + braking_.advance(tau - go_time_);
}

double RobotMotion::rate(double tau) const {
  if (!brakes_ || tau <= go_time_) return 1;
  return braking_.rate(tau - go_time_);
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
  // The rate never rises, so it is largest at τ0; the path covered is the plan's between the
  // two plan times.
  return plan_->max_point_speed(plan_time(tau0), plan_time(tau1)) * rate(tau0);
}

double RobotMotion::rest_time() const {
  return brakes_ ? go_time_ + braking_.stop_time : std::numeric_limits<double>::infinity();
}

}  // namespace hrisk::models
