// The robot environment's atoms on a tiny hand-built DTMC.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/chains.hpp"
#include "workcell/robot_environment.hpp"

namespace hrisk::workcell {
namespace {
using namespace hrisk::models;  // NOLINT: the DTMC types the cell is tested on

constexpr double pi = std::numbers::pi;

// Four states with a human at (x, y) moving at (vx, vy).
Dtmc four_humans(bool with_vy = true) {
  DtmcBuilder b(4);
  for (std::size_t s = 0; s < 4; ++s) b.add_transition(s, (s + 1) % 4, 1.0);
  const std::vector<std::vector<double>> columns = {{1.52, 1.5, 3.0, 1.0},  // x
                                                    {1.02, 2.5, 1.0, 1.0},  // y
                                                    {0.0, 0.3, -1.0, 0.0},  // vx
                                                    {0.0, 0.4, 0.0, 0.0}};  // vy
  const char* names[] = {"x", "y", "vx", "vy"};
  for (int v = 0; v < (with_vy ? 4 : 3); ++v)
    b.add_variable({names[v], StateVariable::Type::real, columns[static_cast<std::size_t>(v)]});
  return testing::build(std::move(b));
}

// Base (1, 1); rests at θ = 0, ρ = 1 for 2 s, then turns to θ = π/2 (1.5 s), dwells.
TaskProgram quarter_turn() {
  TaskProgram p;
  p.stations = {{"east", {0, 1.0}}, {"north", {pi / 2, 1.0}}};
  p.limits = {{pi / 2, pi}, {0.5, 1.0}};
  p.phases = {Phase{Phase::Kind::dwell, "wait", 0, SpeedClass::slow, 2, 2},
              Phase{Phase::Kind::move, "turn", 1, SpeedClass::fast, 0, 0},
              Phase{Phase::Kind::dwell, "work", 0, SpeedClass::slow, 2, 2},
              Phase{Phase::Kind::move, "back", 0, SpeedClass::fast, 0, 0}};
  return p;
}

Scenario cell() {
  Scenario s;
  s.workspace = {0, 4, 0, 4};
  s.dx = 0.1;
  s.dt = 0.5;
  s.human_radius = 0.2;
  s.robot = {{1.0, 1.0}, 0.1, 0, 2};  // inflation 0.25
  s.program = quarter_turn();
  s.question = Question::plan;  // the plan at the instants (the braking motion: below)
  s.swept_occupancy = false;
  return s;
}

std::vector<double> eval(const RobotEnvironment& env, std::size_t atom, std::size_t step) {
  std::vector<double> out(env.humans().size(), -1);
  env.evaluate(atom, step, out);
  return out;
}

TEST(RobotEnvironment, AtomsWhileTheRobotRests) {
  const Dtmc model = four_humans();
  const Scenario s = cell();
  const Plan plan = realize(s.program, 1, 10);
  std::string error;
  const auto env = make_robot_environment(s, plan, 0.0, model, error);
  ASSERT_TRUE(env) << error;
  const auto atoms = env->atoms();
  ASSERT_EQ(atoms.size(), 4u);
  EXPECT_EQ(atoms[0].name, "occupied");
  EXPECT_TRUE(atoms[0].boolean);
  EXPECT_EQ(atoms[1].name, "relspeed");
  EXPECT_FALSE(atoms[1].boolean);
  EXPECT_EQ(atoms[2].name, "dist");
  EXPECT_EQ(atoms[3].name, "moving");
  EXPECT_TRUE(atoms[3].boolean);
  // At rest, nothing is moving.
  EXPECT_EQ(eval(*env, RobotEnvironment::moving_atom, 0), (std::vector<double>{0, 0, 0, 0}));
  // Link (1, 1)–(2, 1), inflated by 0.25. State 0 on the link, 1 above it, 2 beyond the tip,
  // 3 on the base.
  EXPECT_EQ(eval(*env, RobotEnvironment::occupied_atom, 0), (std::vector<double>{1, 0, 0, 1}));
  const auto dist = eval(*env, RobotEnvironment::dist_atom, 0);
  EXPECT_EQ(dist[0], 0);
  EXPECT_NEAR(dist[1], 1.5 - 0.25, 1e-12);
  EXPECT_NEAR(dist[2], 1.0 - 0.25, 1e-12);
  EXPECT_EQ(dist[3], 0);
  // The robot is still: relspeed is the human's speed.
  const auto rel = eval(*env, RobotEnvironment::relspeed_atom, 3);
  EXPECT_NEAR(rel[0], 0, 1e-12);
  EXPECT_NEAR(rel[1], 0.5, 1e-12);
  EXPECT_NEAR(rel[2], 1.0, 1e-12);
  EXPECT_NEAR(rel[3], 0, 1e-12);
}

TEST(RobotEnvironment, AtomsFollowThePlanStepByStep) {
  const Dtmc model = four_humans();
  const Scenario s = cell();
  const Plan plan = realize(s.program, 1, 10);
  std::string error;
  // From t0 = 2.0 (the turn starts), steps of 0.5 s: step 3 = 3.5 s, the turn is done.
  const auto env = make_robot_environment(s, plan, 2.0, model, error);
  ASSERT_TRUE(env) << error;
  EXPECT_EQ(env->time(3), 3.5);
  // State 1 (1.5, 2.5) is 1.5 above the base: not covered by a link of length 1 at north
  // either (clearance 0.5 - 0.25).
  EXPECT_EQ(eval(*env, RobotEnvironment::occupied_atom, 3), (std::vector<double>{0, 0, 0, 1}));
  EXPECT_NEAR(eval(*env, RobotEnvironment::dist_atom, 3)[1], std::hypot(0.5, 0.5) - 0.25, 1e-12);
  // Mid-turn (step 1, t = 2.5 s in a 1.5 s move that started at 2.0): cruising, θ̇ = π/2.
  // State 2 at (3, 1): nearest link point is the tip ((1, 1) + (cos θ, sin θ), θ = π/4 at the
  // middle... at t = 2.5, s(0.5) = 0.25 -> θ = π/8). The tip moves at ρθ̇ = π/2 m/s.
  const JointState q = plan.pose(2.5);
  EXPECT_NEAR(q.theta, pi / 8, 1e-12);
  const Eigen::Vector2d tip_velocity =
      (pi / 2) * Eigen::Vector2d(-std::sin(pi / 8), std::cos(pi / 8));
  const auto rel = eval(*env, RobotEnvironment::relspeed_atom, 1);
  EXPECT_NEAR(rel[2], (Eigen::Vector2d(-1.0, 0.0) - tip_velocity).norm(), 1e-12);
  // State 3 sits on the base: the robot point there does not move.
  EXPECT_NEAR(rel[3], 0, 1e-12);
  // State 0 at (1.52, 1.02): λ* = projection / ρ.
  const PlanarRobot robot = s.planar_robot();
  const double lambda = robot.nearest_fraction(q, {1.52, 1.02});
  EXPECT_GT(lambda, 0.4);
  EXPECT_NEAR(rel[0], (lambda * tip_velocity).norm(), 1e-12);
}

TEST(RobotEnvironment, SweptOccupancyCoversTheWholeStep) {
  Scenario s = cell();
  s.swept_occupancy = true;
  const Plan plan = realize(s.program, 1, 10);
  // A human at 45° from the base, 0.9 m out: passed by the link during [2.5, 3.0] only.
  DtmcBuilder b(1);
  b.add_transition(0, 0, 1);
  const double c = 1.0 + 0.9 * std::cos(pi / 4);
  for (const auto& [name, value] : {std::pair{"x", c}, {"y", c}, {"vx", 0.0}, {"vy", 0.0}})
    b.add_variable({name, StateVariable::Type::real, {value}});
  const Dtmc one = testing::build(std::move(b));
  std::string error;
  const auto swept = make_robot_environment(s, plan, 2.0, one, error);
  s.swept_occupancy = false;
  const auto instant = make_robot_environment(s, plan, 2.0, one, error);
  ASSERT_TRUE(swept && instant);
  // At the instants 2.5 (θ = π/8) and 3.0 (θ = 3π/8) the link is ~0.34 m off the human.
  EXPECT_EQ(eval(*instant, 0, 1)[0], 0);
  EXPECT_EQ(eval(*instant, 0, 2)[0], 0);
  EXPECT_EQ(eval(*swept, 0, 1)[0], 1);  // swept over [2.5, 3.0], through θ = π/4
  EXPECT_EQ(eval(*swept, 0, 0)[0], 0);  // [2.0, 2.5]: θ ≤ π/8
}

TEST(RobotEnvironment, AtomsFollowWhatAGoCommitsTo) {
  // From t0 = 2.0 (the quarter turn starts), a GO runs the plan for Δt = 0.5 s, then brakes
  // linearly for T_stop = 1 s: plan time 2.5 at step 1, 2.5 + 0.5 - 0.125 at step 2, and
  // 2.5 + 0.5 = 3.0 from step 3 on, at rest.
  const Dtmc model = four_humans();
  Scenario s = cell();
  s.question = Question::go_commitment;
  const Plan plan = realize(s.program, 1, 10);
  std::string error;
  const auto env = make_robot_environment(s, plan, 2.0, model, error);
  ASSERT_TRUE(env) << error;
  EXPECT_EQ(env->time(1), 2.5);
  EXPECT_DOUBLE_EQ(env->time(2), 2.875);
  EXPECT_DOUBLE_EQ(env->time(3), 3.0);
  EXPECT_DOUBLE_EQ(env->time(4), 3.0);
  EXPECT_EQ(s.steps(), 3u);  // (0.5 + 1) / 0.5
  // Braking halves the speed by τ = 1 s: the tip moves at π/2 · 0.5 m/s.
  const JointRates r = env->motion().velocity(1.0);
  EXPECT_NEAR(r.theta, 0.5 * plan.velocity(2.875).theta, 1e-12);
  // At rest: relspeed is the human's own speed, nothing moves.
  const auto rel = eval(*env, RobotEnvironment::relspeed_atom, 3);
  EXPECT_NEAR(rel[1], 0.5, 1e-12);
  EXPECT_NEAR(rel[2], 1.0, 1e-12);
  EXPECT_EQ(eval(*env, RobotEnvironment::moving_atom, 3), (std::vector<double>{0, 0, 0, 0}));
  // Mid-turn the link moves: whoever it covers is touched by a part faster than 0.25 m/s
  // (λ > 0.25 / (π/2) ≈ 0.16, within the inflation of the base too).
  const auto moving1 = eval(*env, RobotEnvironment::moving_atom, 1);
  const auto occupied1 = eval(*env, RobotEnvironment::occupied_atom, 1);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_LE(moving1[i], occupied1[i]);
  EXPECT_EQ(moving1[3], 1);
}

// On the bundled cell, over random human states and times: `occupied` agrees with the exact
// distance from the link to the human's cell square, `dist` with the distance to the segment,
// and `relspeed` with a finite difference of the nearest link point's position.
TEST(RobotEnvironment, AgreesWithIndependentGeometryOnTheShoeCell) {
  const auto loaded = load_scenario(HRISK_SOURCE_DIR "/examples/shoe-cell.yaml");
  ASSERT_TRUE(loaded.scenario);
  const Scenario& s = *loaded.scenario;
  const Plan plan = realize(s.program, 3, 120);
  const PlanarRobot robot = s.planar_robot();
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> ux(0.5, 3.5), uy(0.2, 2.8), uv(-1.5, 1.5);
  HumanStates h;
  for (int k = 0; k < 500; ++k) {
    h.x.push_back(ux(rng));
    h.y.push_back(uy(rng));
    h.vx.push_back(uv(rng));
    h.vy.push_back(uv(rng));
  }
  std::size_t occupied_count = 0;
  for (const double t0 : {0.0, 3.5, 10.9, 11.3, 24.6, 25.9}) {
    const RobotEnvironment env(robot, RobotMotion::plan_only(plan, t0), h, {s.dx, s.dt, false, 0});
    for (std::size_t step = 0; step <= s.steps(); ++step) {
      const auto occ = eval(env, RobotEnvironment::occupied_atom, step);
      const auto dist = eval(env, RobotEnvironment::dist_atom, step);
      const auto rel = eval(env, RobotEnvironment::relspeed_atom, step);
      const double t = env.time(step);
      const JointState q = plan.pose(t);
      const LinkSegment link = robot.link(q);
      for (std::size_t i = 0; i < h.size(); ++i) {
        const Eigen::Vector2d p(h.x[i], h.y[i]);
        // The human's cell square against the inflated link (sampled densely: the square is
        // covered iff some point of it is within the inflation of the segment); the samples
        // overestimate the distance by at most Δx·√2/40.
        const Cell c = cell_of(p.x(), p.y(), s.dx);
        double best = 1e9;
        for (int a = 0; a <= 20; ++a)
          for (int b = 0; b <= 20; ++b)
            best =
                std::min(best, segment_distance({(c.i + a / 20.0) * s.dx, (c.j + b / 20.0) * s.dx},
                                                link.base, link.tip));
        if (best <= robot.inflation() - 1e-3) {
          EXPECT_EQ(occ[i], 1) << t << " " << i;
        }
        if (best > robot.inflation() + 0.04 * s.dx) {  // > sampling error dx·√2/40
          EXPECT_EQ(occ[i], 0) << t << " " << i;
        }
        occupied_count += occ[i] == 1;
        EXPECT_NEAR(dist[i],
                    std::max(0.0, segment_distance(p, link.base, link.tip) - robot.inflation()),
                    1e-12);
        const double lambda = robot.nearest_fraction(q, p);
        const double e = 1e-6;
        const Eigen::Vector2d v_robot =
            (robot.point(plan.pose(t + e), lambda) - robot.point(plan.pose(t - e), lambda)) /
            (2 * e);
        EXPECT_NEAR(rel[i], (Eigen::Vector2d(h.vx[i], h.vy[i]) - v_robot).norm(), 1e-5);
      }
    }
  }
  EXPECT_GT(occupied_count, 50u);  // the test is not vacuous
}

TEST(RobotEnvironment, ErrorsAndMisuse) {
  const Dtmc model = four_humans(false);
  const Scenario s = cell();
  const Plan plan = realize(s.program, 1, 10);
  std::string error;
  EXPECT_FALSE(make_robot_environment(s, plan, 0, model, error));
  EXPECT_EQ(error,
            "the model has no variable 'vy': the robot environment needs x, y, vx, vy per state");
  const auto scaled = human_states(four_humans(), error, 10, 2);
  ASSERT_TRUE(scaled);
  EXPECT_DOUBLE_EQ(scaled->x[2], 30);
  EXPECT_DOUBLE_EQ(scaled->vx[2], -2);
  const RobotEnvironment env(s.planar_robot(), RobotMotion::plan_only(plan, 0),
                             *human_states(four_humans(), error), {0.1, 0.5, false, 0});
  std::vector<double> wrong(3);
  EXPECT_THROW(env.evaluate(0, 0, wrong), std::invalid_argument);
  std::vector<double> right(4);
  EXPECT_THROW(env.evaluate(7, 0, right), std::out_of_range);
}

}  // namespace
}  // namespace hrisk::workcell
