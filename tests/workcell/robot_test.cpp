// Planar arm kinematics: link geometry, point velocities (finite differences), distances.
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "workcell/robot.hpp"

namespace hrisk::workcell {
namespace {

constexpr double pi = std::numbers::pi;

PlanarRobot arm() { return PlanarRobot({{1.0, 2.0}, 0.2, 0.1, 1.5}, 0.25); }

TEST(PlanarRobot, LinkRunsFromTheBaseAlongTheta) {
  const PlanarRobot r = arm();
  const LinkSegment l = r.link({pi / 2, 1.2});
  EXPECT_DOUBLE_EQ(l.base.x(), 1.0);
  EXPECT_DOUBLE_EQ(l.base.y(), 2.0);
  EXPECT_NEAR(l.tip.x(), 1.0, 1e-12);
  EXPECT_NEAR(l.tip.y(), 3.2, 1e-12);
  EXPECT_NEAR((r.point({0, 1.0}, 0.5) - Eigen::Vector2d(1.5, 2.0)).norm(), 0, 1e-12);
  EXPECT_DOUBLE_EQ(r.inflation(), 0.1 + 0.25);
}

TEST(PlanarRobot, PointVelocityMatchesFiniteDifferences) {
  const PlanarRobot r = arm();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const JointState q{pi * u(rng), 0.8 + 0.5 * u(rng)};
    const JointRates qd{2 * u(rng), 0.5 * u(rng)};
    const double lambda = 0.5 + 0.5 * u(rng);
    const double h = 1e-6;
    const JointState ahead{q.theta + h * qd.theta, q.rho + h * qd.rho};
    const JointState behind{q.theta - h * qd.theta, q.rho - h * qd.rho};
    const Eigen::Vector2d fd = (r.point(ahead, lambda) - r.point(behind, lambda)) / (2 * h);
    const Eigen::Vector2d v = r.point_velocity(q, qd, lambda);
    EXPECT_NEAR((fd - v).norm(), 0, 1e-6) << "trial " << trial;
    EXPECT_LE(v.norm(), PlanarRobot::max_point_speed(q.rho, qd.theta, qd.rho) + 1e-12);
  }
}

TEST(PlanarRobot, TipVelocityByHand) {
  // θ̇ = 1 rad/s at θ = 0, ρ = 2: the tip moves at 2 m/s along +y; ρ̇ = 0.5 adds +x.
  const PlanarRobot r = arm();
  const Eigen::Vector2d v = r.point_velocity({0, 2.0}, {1.0, 0.5}, 1.0);
  EXPECT_NEAR(v.x(), 0.5, 1e-12);
  EXPECT_NEAR(v.y(), 2.0, 1e-12);
  EXPECT_NEAR(r.point_velocity({0, 2.0}, {1.0, 0.5}, 0.0).norm(), 0, 1e-12);
}

TEST(PlanarRobot, NearestPointAndClearance) {
  const PlanarRobot r = arm();  // base (1, 2), inflation 0.35
  const JointState q{0, 1.0};   // link (1, 2) – (2, 2)
  EXPECT_DOUBLE_EQ(r.nearest_fraction(q, {1.25, 3.0}), 0.25);
  EXPECT_DOUBLE_EQ(r.nearest_fraction(q, {0.0, 2.0}), 0.0);
  EXPECT_DOUBLE_EQ(r.nearest_fraction(q, {5.0, 0.0}), 1.0);
  EXPECT_NEAR(r.axis_distance(q, {1.5, 3.0}), 1.0, 1e-12);
  EXPECT_NEAR(r.clearance(q, {1.5, 3.0}), 0.65, 1e-12);
  EXPECT_NEAR(r.clearance(q, {3.0, 2.0}), 0.65, 1e-12);  // beyond the tip
  EXPECT_EQ(r.clearance(q, {1.5, 2.3}), 0.0);            // inside the inflated link
  EXPECT_EQ(r.nearest_fraction({0, 0.0}, {3.0, 3.0}), 0.0);
}

TEST(SegmentDistance, ByHand) {
  EXPECT_DOUBLE_EQ(segment_distance({0, 1}, {-1, 0}, {1, 0}), 1.0);
  EXPECT_DOUBLE_EQ(segment_distance({4, 4}, {0, 0}, {1, 0}), 5.0);
  EXPECT_DOUBLE_EQ(segment_distance({3, 4}, {0, 0}, {0, 0}), 5.0);
}

}  // namespace
}  // namespace hrisk::workcell
