#include "workcell/robot.hpp"

#include <algorithm>
#include <cmath>

namespace hrisk::workcell {

namespace {

Eigen::Vector2d direction(double theta) { return {std::cos(theta), std::sin(theta)}; }

}  // namespace

PlanarRobot::PlanarRobot(RobotGeometry geometry, double human_radius)
    : geometry_(std::move(geometry)), human_radius_(human_radius) {}

LinkSegment PlanarRobot::link(const JointState& q) const {
  return {geometry_.base, geometry_.base + q.rho * direction(q.theta)};
}

Eigen::Vector2d PlanarRobot::point(const JointState& q, double lambda) const {
  return geometry_.base + lambda * q.rho * direction(q.theta);
}

Eigen::Vector2d PlanarRobot::point_velocity(const JointState& q, const JointRates& qdot,
                                            double lambda) const {
  const Eigen::Vector2d u = direction(q.theta);
  const Eigen::Vector2d normal(-u.y(), u.x());
  return lambda * (qdot.rho * u + q.rho * qdot.theta * normal);
}

double PlanarRobot::nearest_fraction(const JointState& q, const Eigen::Vector2d& p) const {
  if (q.rho <= 0) return 0;
  const double along = (p - geometry_.base).dot(direction(q.theta));
  return std::clamp(along / q.rho, 0.0, 1.0);
}

double PlanarRobot::axis_distance(const JointState& q, const Eigen::Vector2d& p) const {
  return (p - point(q, nearest_fraction(q, p))).norm();
}

double PlanarRobot::clearance(const JointState& q, const Eigen::Vector2d& p) const {
  return std::max(0.0, axis_distance(q, p) - inflation());
}

double PlanarRobot::max_point_speed(double rho, double theta_rate, double rho_rate) {
  // |λρ̇ u + λρθ̇ u⊥| ≤ |ρ̇| + ρ|θ̇| for λ ≤ 1.
  return std::abs(rho_rate) + std::abs(rho) * std::abs(theta_rate);
}

double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 <= 0) return (p - a).norm();
  const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

}  // namespace hrisk::workcell
