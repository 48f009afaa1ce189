#pragma once

#include <Eigen/Core>

namespace hrisk::workcell {

/// Joint coordinates of the planar arm: base angle θ (rad, from the +x axis, counter-clockwise)
/// and prismatic extension ρ (m, the length of the link from the base point).
struct JointState {
  double theta = 0;
  double rho = 0;
};

/// Joint velocities (rad/s, m/s), or accelerations (rad/s², m/s²).
struct JointRates {
  double theta = 0;
  double rho = 0;
};

/// The link at one instant: the segment from `base` to `tip`.
struct LinkSegment {
  Eigen::Vector2d base;
  Eigen::Vector2d tip;
};

/// The floor-plane projection of the arm: a revolute base joint at `base` and a prismatic joint;
/// the link is the segment base → base + ρ·(cos θ, sin θ) with width `link_width`.
struct RobotGeometry {
  Eigen::Vector2d base = Eigen::Vector2d::Zero();  // m
  double link_width = 0;                           // m, full width of the link
  double rho_min = 0;                              // m, joint limits of ρ
  double rho_max = 1;
};

/// Kinematics of the planar arm, inflated by the human's radius for the collision geometry.
/// A point of the link is named by its fraction λ ∈ [0, 1] of the current length: the
/// projection of a folding arm stretches, so the point at λ sits at base + λρ·u(θ).
class PlanarRobot {
 public:
  PlanarRobot() = default;
  PlanarRobot(RobotGeometry geometry, double human_radius);

  const RobotGeometry& geometry() const { return geometry_; }
  double human_radius() const { return human_radius_; }
  /// Half the link width plus the human radius: the radius of the inflated link (a capsule).
  double inflation() const { return 0.5 * geometry_.link_width + human_radius_; }

  LinkSegment link(const JointState& q) const;
  /// Position of the link point at fraction `lambda` of its length.
  Eigen::Vector2d point(const JointState& q, double lambda) const;
  /// Velocity (m/s) of the link point at fraction `lambda`: λρ̇·u + λρθ̇·u⊥.
  Eigen::Vector2d point_velocity(const JointState& q, const JointRates& qdot, double lambda) const;
  /// Fraction λ of the link point nearest `p` (0 when ρ = 0).
  double nearest_fraction(const JointState& q, const Eigen::Vector2d& p) const;
  /// Velocity (m/s) of the link point nearest `p`: what a person at p would be hit by.
  Eigen::Vector2d nearest_point_velocity(const JointState& q, const JointRates& qdot,
                                         const Eigen::Vector2d& p) const {
    return point_velocity(q, qdot, nearest_fraction(q, p));
  }
  /// Distance (m) from `p` to the link's centre line.
  double axis_distance(const JointState& q, const Eigen::Vector2d& p) const;
  /// Distance (m) from the human centre `p` to the inflated link; 0 inside.
  double clearance(const JointState& q, const Eigen::Vector2d& p) const;
  /// An upper bound of the speed of every link point when |θ̇| ≤ theta_rate, |ρ̇| ≤ rho_rate
  /// and ρ ≤ rho.
  static double max_point_speed(double rho, double theta_rate, double rho_rate);

 private:
  RobotGeometry geometry_;
  double human_radius_ = 0;
};

/// Distance from `p` to the segment [a, b].
double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b);

}  // namespace hrisk::workcell
