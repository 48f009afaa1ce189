// What a GO commits the robot to: the plan until the next decision acts, then the brake; the
// braking profile's rate and distance; and the swept cells of such a motion against every
// instant of it.
#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "workcell/occupancy.hpp"
#include "workcell/robot_motion.hpp"

namespace hrisk::workcell {
namespace {

constexpr double pi = std::numbers::pi;

TEST(BrakingProfile, RateDistanceAndInverseByHand) {
  const BrakingProfile linear{1.0, {{0, 1}, {1, 0}}};
  EXPECT_EQ(linear.rate(0), 1);
  EXPECT_DOUBLE_EQ(linear.rate(0.25), 0.75);
  EXPECT_EQ(linear.rate(1), 0);
  EXPECT_EQ(linear.rate(5), 0);
  EXPECT_DOUBLE_EQ(linear.advance(0.5), 0.5 - 0.125);  // s - s^2 / 2
  EXPECT_DOUBLE_EQ(linear.advance(1), 0.5);
  EXPECT_DOUBLE_EQ(linear.advance(3), 0.5);  // at rest
  EXPECT_DOUBLE_EQ(linear.time_at_rate(0.25), 0.75);
  // Two pieces over T = 2 s: 1 -> 0.2 in the first second, 0.2 -> 0 in the next.
  const BrakingProfile knee{2.0, {{0, 1}, {0.5, 0.2}, {1, 0}}};
  EXPECT_DOUBLE_EQ(knee.rate(0.5), 0.6);
  EXPECT_DOUBLE_EQ(knee.rate(1.5), 0.1);
  EXPECT_DOUBLE_EQ(knee.advance(1), 0.6);            // (1 + 0.2) / 2 * 1 s
  EXPECT_DOUBLE_EQ(knee.advance(2), 0.7);            // + (0.2 + 0) / 2 * 1 s
  EXPECT_DOUBLE_EQ(knee.advance(1.5), 0.6 + 0.075);  // + (0.2 + 0.1) / 2 * 0.5 s
  EXPECT_DOUBLE_EQ(knee.time_at_rate(0.6), 0.5);
  EXPECT_DOUBLE_EQ(knee.time_at_rate(0.1), 1.5);
}

// One fast half turn at ρ = 1 m: θ̇ ≤ π/2 rad/s, θ̈ ≤ π rad/s², so 0.5 s of acceleration,
// 1.5 s of cruise at π/2 rad/s, 0.5 s of deceleration; then back.
TaskProgram half_turns() {
  TaskProgram p;
  p.stations = {{"left", {0, 1.0}}, {"right", {pi, 1.0}}};
  p.limits = {{pi / 2, pi}, {0.5, 1.0}};
  p.phases = {Phase{Phase::Kind::move, "out", 1, SpeedClass::fast, 0, 0},
              Phase{Phase::Kind::move, "back", 0, SpeedClass::fast, 0, 0}};
  return p;
}

TEST(RobotMotion, GoThenBrakeIsTheHandComputedTrapezoid) {
  const Plan plan = realize(half_turns(), 1, 10);
  ASSERT_NEAR(plan.segments()[0].duration, 2.5, 1e-12);
  const PlanarRobot robot({{0, 0}, 0.1, 0.5, 1.5}, 0.25);
  // At plan time 0.8 s (cruising), a GO for 0.43 s, then 1 s of linear braking.
  const double t0 = 0.8, go = 0.43, w = pi / 2;
  const double theta0 = pi / 8 + w * (t0 - 0.5);  // π/8 rad covered while accelerating
  const RobotMotion m = RobotMotion::go_then_brake(plan, t0, go, {1.0, {{0, 1}, {1, 0}}});
  for (const double tau : {0.0, 0.2, 0.43, 0.6, 1.0, 1.2, 1.43, 2.0}) {
    const double s = std::clamp(tau - go, 0.0, 1.0);             // s into the brake
    const double covered = std::min(tau, go) + s - 0.5 * s * s;  // plan seconds run
    const double speed = tau <= go ? w : w * (1 - s);            // rad/s: the trapezoid
    EXPECT_NEAR(m.plan_time(tau), t0 + covered, 1e-12) << tau;
    EXPECT_NEAR(m.pose(tau).theta, theta0 + w * covered, 1e-12) << tau;
    EXPECT_NEAR(m.velocity(tau).theta, speed, 1e-12) << tau;
    // The tip: at (cos θ, sin θ) m, moving at ρ θ̇ m/s.
    const LinkSegment link = robot.link(m.pose(tau));
    EXPECT_NEAR(link.tip.x(), std::cos(theta0 + w * covered), 1e-12) << tau;
    EXPECT_NEAR(link.tip.y(), std::sin(theta0 + w * covered), 1e-12) << tau;
    EXPECT_NEAR(robot.point_velocity(m.pose(tau), m.velocity(tau), 1.0).norm(), speed, 1e-12);
  }
  EXPECT_DOUBLE_EQ(m.rest_time(), 1.43);
  EXPECT_TRUE(m.braking());
  // The plan alone keeps cruising.
  const RobotMotion p = RobotMotion::plan_only(plan, t0);
  EXPECT_NEAR(p.pose(1.0).theta, theta0 + w * 1.0, 1e-12);
  EXPECT_EQ(p.velocity(1.0).theta, w);
  EXPECT_FALSE(p.braking());
}

TEST(RobotMotion, AGoFromRestWaitsForTheLatencyRampsUpThenBrakes) {
  // At rest with a halt in effect, cruising part of the plan: the GO acts after 0.1 s, the
  // rate ramps 0 -> 1 over 0.5 s, so by go_time = 0.43 s it is 0.66; then a linear brake from
  // 0.66 (1 s from full speed: 0.66 s to rest).
  const Plan plan = realize(half_turns(), 1, 10);
  const GoTiming go{0.1, 0.43, 0.5, {1.0, {{0, 1}, {1, 0}}}};
  const RobotMotion m = RobotMotion::go_then_brake(plan, RobotState{0.8, 0.0, true}, go);
  EXPECT_EQ(m.rate(0.05), 0);
  EXPECT_NEAR(m.plan_time(0.1), 0.8, 1e-12);
  EXPECT_NEAR(m.rate(0.3), 0.4, 1e-12);
  EXPECT_NEAR(m.plan_time(0.3), 0.8 + 0.5 * 0.2 * 0.2 / 0.5, 1e-12);  // ∫ s/0.5
  const double r_go = 0.33 / 0.5;
  EXPECT_NEAR(m.rate(0.43), r_go, 1e-12);
  EXPECT_NEAR(m.rate(0.43 + 0.33), r_go - 0.33, 1e-12);
  EXPECT_NEAR(m.rest_time(), 0.43 + r_go, 1e-12);
  // Covered: the ramp's r_go^2 T / 2, then the brake's r_go^2 / 2 (1 s from full speed).
  EXPECT_NEAR(m.plan_time(5), 0.8 + 0.5 * r_go * r_go * 0.5 + 0.5 * r_go * r_go, 1e-12);
  EXPECT_NEAR(m.velocity(0.3).theta, 0.4 * pi / 2, 1e-12);
  // Its speed bound peaks where the ramp ends.
  EXPECT_NEAR(m.max_point_speed(0.3, 0.6), r_go * pi / 2, 1e-12);
  // Running at full speed, it is go_then_brake from t0.
  const RobotMotion a = RobotMotion::go_then_brake(plan, RobotState{0.8, 1.0, false}, go);
  const RobotMotion b = RobotMotion::go_then_brake(plan, 0.8, 0.43, go.braking);
  for (const double tau : {0.0, 0.2, 0.43, 0.9, 1.5}) {
    EXPECT_EQ(a.plan_time(tau), b.plan_time(tau)) << tau;
    EXPECT_EQ(a.rate(tau), b.rate(tau)) << tau;
  }
}

TEST(RobotMotion, SpeedBoundFallsWithTheBrake) {
  const Plan plan = realize(half_turns(), 1, 10);
  const RobotMotion m = RobotMotion::go_then_brake(plan, 0.8, 0.43, {1.0, {{0, 1}, {1, 0}}});
  // Tip speed bound: ρ θ̇ = π/2 before the brake; × the rate at the start of an interval.
  EXPECT_NEAR(m.max_point_speed(0, 0.3), pi / 2, 1e-12);
  EXPECT_NEAR(m.max_point_speed(0.93, 1.2), pi / 4, 1e-12);
  EXPECT_EQ(m.max_point_speed(1.43, 2.0), 0);
}

// Every instant's cells, 100 per step, lie in the step's swept cells, for the moving part too,
// on a motion that accelerates, cruises and brakes.
TEST(SweptCells, ContainEveryInstantOfTheStep) {
  const PlanarRobot robot({{2.0, 2.0}, 0.1, 0, 2}, 0.2);
  const Plan plan = realize(half_turns(), 1, 10);
  const double dx = 0.05, dt = 0.33, threshold = 0.25;
  int moving_steps = 0;
  for (const double t0 : {0.0, 0.3, 0.8, 1.7, 2.2}) {
    const RobotMotion m = RobotMotion::go_then_brake(plan, t0, 0.43, {1.0, {{0, 1}, {1, 0}}});
    for (int k = 0; k <= 5; ++k) {
      const double tau0 = k * dt;
      const StepCells swept = swept_cells(robot, m, tau0, tau0 + dt, dx, 0, threshold);
      for (const Cell& c : swept.moving.cells()) ASSERT_TRUE(swept.occupied.contains(c));
      moving_steps += !swept.moving.empty();
      for (int i = 0; i <= 100; ++i) {
        const double tau = tau0 + dt * i / 100;
        const StepCells at = instant_cells(robot, m, tau, dx, threshold);
        for (const Cell& c : at.occupied.cells())
          ASSERT_TRUE(swept.occupied.contains(c)) << t0 << " " << k << " " << tau;
        for (const Cell& c : at.moving.cells())
          ASSERT_TRUE(swept.moving.contains(c)) << t0 << " " << k << " " << tau;
      }
    }
    // At rest after the brake: nothing moves.
    EXPECT_TRUE(swept_cells(robot, m, 1.5, 1.83, dx, 0, threshold).moving.empty());
  }
  EXPECT_GT(moving_steps, 10);
}

TEST(SweptCells, TheMovingPartIsTheLinkBeyondThresholdOverSpeed) {
  // Cruising at π/2 rad/s with ρ = 1: a point at λ moves at λ π/2 m/s, so with a threshold
  // of π/4 the fast part is the outer half; near the base nothing is moving.
  const PlanarRobot robot({{0, 0}, 0.0, 0.5, 1.5}, 0.1);
  const Plan plan = realize(half_turns(), 1, 10);
  const RobotMotion m = RobotMotion::plan_only(plan, 1.0);
  const StepCells at = instant_cells(robot, m, 0, 0.02, pi / 4);
  const LinkSegment link = robot.link(m.pose(0));
  const Eigen::Vector2d mid = 0.5 * (link.base + link.tip), tip = link.tip;
  const Eigen::Vector2d inner = 0.3 * (link.tip - link.base) + link.base;
  EXPECT_TRUE(at.moving.contains(cell_of(tip.x(), tip.y(), 0.02)));
  EXPECT_TRUE(at.moving.contains(cell_of(mid.x(), mid.y(), 0.02)));
  EXPECT_FALSE(at.moving.contains(cell_of(inner.x(), inner.y(), 0.02)));
  EXPECT_TRUE(at.occupied.contains(cell_of(inner.x(), inner.y(), 0.02)));
  // A threshold above the tip's speed: nothing.
  EXPECT_TRUE(instant_cells(robot, m, 0, 0.02, 2.0).moving.empty());
}

}  // namespace
}  // namespace hrisk::workcell
