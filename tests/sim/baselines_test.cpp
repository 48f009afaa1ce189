#include "sim/baselines.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <vector>

#include "sim/policies.hpp"

namespace hrisk::sim {
namespace {

TEST(Baselines, ProximityRangeIsTheDistanceCoveredInTheStoppingTime) {
  EXPECT_DOUBLE_EQ(proximity_sensor_range(1.6, 1.0), 1.6);
  EXPECT_DOUBLE_EQ(proximity_sensor_range(2.0, 0.5), 1.0);
  EXPECT_DOUBLE_EQ(proximity_sensor_range(1.2, 0.0), 0.0);
}

TEST(Baselines, ProtectiveSeparationDistanceByHand) {
  const SsmParameters p;  // v_h 1.6, T_r 0.1, T_s 1.0, C 0.2, Z_d 0.1, Z_r 0.05
  // S_h = 1.6 * 1.1 = 1.76; S_r = 0.5 * 0.1 = 0.05; S_s = 0.5 * 0.5 * 1.0 = 0.25;
  // C + Z_d + Z_r = 0.35: S_p = 2.41.
  EXPECT_NEAR(protective_separation_distance(p, 0.5), 2.41, 1e-12);
  // A robot moving away counts as standing: 1.76 + 0.35.
  EXPECT_NEAR(protective_separation_distance(p, -1.0), 2.11, 1e-12);
  EXPECT_NEAR(protective_separation_distance(p, 0.0), 2.11, 1e-12);
  // An explicit stopping distance replaces the ramp: 1.76 + 0.1 + 0.3 + 0.35.
  SsmParameters q = p;
  q.stopping_distance = 0.3;
  EXPECT_NEAR(protective_separation_distance(q, 1.0), 2.51, 1e-12);
  // A measured, slow human: 0.5 * 1.1 + 0 + 0 + 0.35.
  SsmParameters slow = p;
  slow.human_speed = 0.5;
  EXPECT_NEAR(protective_separation_distance(slow, 0.0), 0.9, 1e-12);
}

const workcell::PlanarRobot kRobot(workcell::RobotGeometry{Eigen::Vector2d(0, 0), 0.1, 0.2, 1.5},
                                   0.2);

TEST(Baselines, SpeedTowardsTheHumanByHand) {
  // Link along +x, 1 m long, turning at 1 rad/s: the point at x = 0.5 moves at (0, 0.5).
  const workcell::JointState q{0, 1.0};
  const workcell::JointRates turning{1.0, 0};
  EXPECT_NEAR(speed_towards(kRobot, q, turning, {0.5, 1.0}), 0.5, 1e-12);
  EXPECT_NEAR(speed_towards(kRobot, q, turning, {0.5, -1.0}), -0.5, 1e-12);
  // Extending at 0.4 m/s: the tip moves at 0.4 along +x, towards a human ahead of it.
  const workcell::JointRates extending{0, 0.4};
  EXPECT_NEAR(speed_towards(kRobot, q, extending, {2.0, 0.0}), 0.4, 1e-12);
}

TEST(Baselines, ProximityPolicyHaltsWithinRangeOfTheInflatedLink) {
  // Inflation 0.05 + 0.2 = 0.25: a human at (0.5, 1.0) is 1.0 - 0.25 = 0.75 m from the link.
  ProximityPolicy near(kRobot, 0.8), far(kRobot, 0.7);
  const RobotView view{0, 0, 1, false, {0, 1.0}, {}};
  const std::vector<TrackedHuman> humans{
      {0, {0.5, 1.0}, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()}};
  EXPECT_TRUE(near.halt(humans, view));
  EXPECT_FALSE(far.halt(humans, view));
}

TEST(Baselines, SsmPolicyUsesTheMeasuredSpeedWhenAsked) {
  // Separation 0.75 m. Constant 1.6 m/s: S_p = 2.11 > 0.75, halt. Measured 0.2 m/s on a standing
  // robot: S_p = 0.2 * 1.1 + 0.35 = 0.57 < 0.75, go.
  SsmPolicy constant(kRobot, SsmParameters{}, false), measured(kRobot, SsmParameters{}, true);
  const RobotView view{0, 0, 1, false, {0, 1.0}, {}};
  const std::vector<TrackedHuman> humans{{0, {0.5, 1.0}, {0.2, 0}, Eigen::Vector2d::Zero()}};
  EXPECT_TRUE(constant.halt(humans, view));
  EXPECT_FALSE(measured.halt(humans, view));
  // The same human with the robot turning towards it at 1 rad/s: the point moves at 0.5 m/s
  // towards it, S_p = 0.57 + 0.05 + 0.25 = 0.87 > 0.75: halt.
  const RobotView turning{0, 0, 1, false, {0, 1.0}, {1.0, 0}};
  EXPECT_TRUE(measured.halt(humans, turning));
}

}  // namespace
}  // namespace hrisk::sim
