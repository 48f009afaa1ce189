// Trapezoidal profiles by hand, synchronised moves, realised plans, the plan clock, and the
// fast share of the bundled cell.
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "workcell/scenario.hpp"
#include "workcell/task_program.hpp"

namespace hrisk::workcell {
namespace {

constexpr double pi = std::numbers::pi;

TEST(TrapezoidProfile, WithCruiseByHand) {
  // 2 m at ≤ 1 m/s, ≤ 1 m/s²: 1 s up (0.5 m), 1 s cruise (1 m), 1 s down (0.5 m).
  const TrapezoidProfile p = fastest_profile(2, 1, 1);
  EXPECT_DOUBLE_EQ(p.duration(), 3);
  EXPECT_DOUBLE_EQ(p.peak_speed, 1);
  EXPECT_DOUBLE_EQ(p.t_accel, 1);
  EXPECT_DOUBLE_EQ(p.t_cruise, 1);
  EXPECT_DOUBLE_EQ(p.position(0.5), 0.125);
  EXPECT_DOUBLE_EQ(p.position(1.5), 1.0);
  EXPECT_DOUBLE_EQ(p.position(2.5), 1.875);
  EXPECT_DOUBLE_EQ(p.position(3), 2);
  EXPECT_DOUBLE_EQ(p.position(10), 2);
  EXPECT_DOUBLE_EQ(p.speed(0.5), 0.5);
  EXPECT_DOUBLE_EQ(p.speed(2.0), 1.0);
  EXPECT_DOUBLE_EQ(p.speed(2.75), 0.25);
  EXPECT_DOUBLE_EQ(p.acceleration(0.5), 1);
  EXPECT_DOUBLE_EQ(p.acceleration(1.5), 0);
  EXPECT_DOUBLE_EQ(p.acceleration(2.5), -1);
}

TEST(TrapezoidProfile, TriangularByHand) {
  // 1 m at ≤ 2 m/s, ≤ 1 m/s²: never reaches 2 m/s; peaks at 1 m/s after 1 s.
  const TrapezoidProfile p = fastest_profile(1, 2, 1);
  EXPECT_DOUBLE_EQ(p.duration(), 2);
  EXPECT_DOUBLE_EQ(p.peak_speed, 1);
  EXPECT_DOUBLE_EQ(p.t_cruise, 0);
  EXPECT_DOUBLE_EQ(p.position(1), 0.5);
  // Exactly at the limit: v²/a = D.
  const TrapezoidProfile q = fastest_profile(4, 2, 1);
  EXPECT_DOUBLE_EQ(q.duration(), 4);
  EXPECT_DOUBLE_EQ(q.peak_speed, 2);
  EXPECT_EQ(fastest_profile(0, 1, 1).duration(), 0);
}

TEST(TrapezoidProfile, ContinuousAndWithinLimits) {
  for (const auto& [d, v, a] : {std::tuple{2.0, 1.0, 1.0}, {0.3, 1.0, 4.0}, {5.0, 0.7, 0.2}}) {
    const TrapezoidProfile p = fastest_profile(d, v, a);
    const double T = p.duration();
    double last_pos = 0, last_speed = 0;
    for (int k = 1; k <= 20000; ++k) {
      const double t = T * k / 20000;
      const double pos = p.position(t), speed = p.speed(t);
      EXPECT_LE(std::abs(pos - last_pos), v * T / 20000 + 1e-12);
      EXPECT_LE(std::abs(speed - last_speed), a * T / 20000 + 1e-12);
      EXPECT_LE(speed, v + 1e-12);
      last_pos = pos;
      last_speed = speed;
    }
    EXPECT_NEAR(last_pos, d, 1e-12);
    // The position is the integral of the speed (midpoint rule).
    double integral = 0;
    for (int k = 0; k < 20000; ++k) integral += p.speed(T * (k + 0.5) / 20000) * T / 20000;
    EXPECT_NEAR(integral, d, 1e-6);
  }
}

RobotLimits limits() { return {{pi / 2, pi}, {0.5, 1.0}}; }

TEST(MoveProfile, SynchronisedBySlowerJoint) {
  // Δθ = π/2 at ≤ π/2 rad/s, ≤ π rad/s²: s̈ ≤ 2, ṡ ≤ 1 -> 1.5 s; Δρ = 0.2 allows faster.
  const TrapezoidProfile p = move_profile({0, 1.0}, {pi / 2, 1.2}, limits());
  EXPECT_DOUBLE_EQ(p.duration(), 1.5);
  EXPECT_DOUBLE_EQ(p.peak_speed * (pi / 2), pi / 2);  // θ hits its limit, ρ does not
  EXPECT_LT(p.peak_speed * 0.2, 0.5);
  // ρ-limited: Δρ = 1 m at ≤ 0.5 m/s, ≤ 1 m/s²: 0.5 s up, 1.5 s cruise -> 2.5 s.
  EXPECT_DOUBLE_EQ(move_profile({0, 0.2}, {0.1, 1.2}, limits()).duration(), 2.5);
  EXPECT_EQ(move_profile({1, 1}, {1, 1}, limits()).duration(), 0);
}

TaskProgram two_stations() {
  TaskProgram p;
  p.stations = {{"a", {0, 1.0}}, {"b", {pi / 2, 1.2}}};
  p.limits = limits();
  p.slow = {0.5, 0.25};
  p.phases = {Phase{Phase::Kind::dwell, "pick", 0, SpeedClass::slow, 1.0, 3.0},
              Phase{Phase::Kind::move, "go", 1, SpeedClass::fast, 0, 0},
              Phase{Phase::Kind::dwell, "work", 0, SpeedClass::slow, 2.0, 2.0},
              Phase{Phase::Kind::move, "back", 0, SpeedClass::slow, 0, 0}};
  return p;
}

TEST(Plan, RealisesCyclesWithSeededDwells) {
  const TaskProgram program = two_stations();
  const Plan a = realize(program, 42, 100), b = realize(program, 42, 100),
             c = realize(program, 43, 100);
  ASSERT_GE(a.duration(), 100);
  ASSERT_EQ(a.segments().size(), 4 * a.cycles());
  ASSERT_EQ(a.segments().size(), b.segments().size());
  bool differs = false;
  for (std::size_t i = 0; i < a.segments().size(); ++i) {
    EXPECT_EQ(a.segments()[i].duration, b.segments()[i].duration);
    if (i < c.segments().size() && a.segments()[i].duration != c.segments()[i].duration)
      differs = true;
  }
  EXPECT_TRUE(differs);
  for (const auto& s : a.segments()) {
    if (s.phase == 0) {
      EXPECT_GE(s.duration, 1.0);
      EXPECT_LT(s.duration, 3.0);
    }
    // Fast: 1.5 s (see MoveProfile). Slow: speed ×0.5, accel ×0.25 -> ṡ ≤ 0.5, s̈ ≤ 0.5:
    // 1 s up, 1 s cruise, 1 s down.
    const double expected[] = {0, 1.5, 2.0, 3.0};
    if (s.phase > 0) {
      EXPECT_DOUBLE_EQ(s.duration, expected[s.phase]);
    }
  }
  EXPECT_EQ(realize(program, 1, 0).cycles(), 1u);
}

// A cycle of 1e-9 s over a working day would be 10^13 segments: refused before building them.
TEST(Plan, RefusesToRealiseMoreSegmentsThanItCanHold) {
  TaskProgram program = two_stations();
  for (auto& phase : program.phases) phase.min_duration = phase.max_duration = 1e-9;
  program.limits.theta = {1e12, 1e12};
  program.limits.rho = {1e12, 1e12};
  try {
    (void)realize(program, 1, 8 * 3600);
    ADD_FAILURE() << "no exception";
  } catch (const std::length_error& e) {
    EXPECT_NE(std::string(e.what()).find("segments, more than the 1e+07 supported"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW((void)realize(two_stations(), 1, 8 * 3600));  // ~3000 cycles
}

TEST(Plan, PoseVelocityAndPhases) {
  const TaskProgram program = two_stations();
  const Plan plan = realize(program, 5, 60);
  const double go = plan.segments()[1].start;
  EXPECT_EQ(plan.phase_name(go - 0.01), "pick");
  EXPECT_EQ(plan.phase_name(go + 0.01), "go");
  EXPECT_TRUE(plan.fast_at(go + 0.75));
  EXPECT_FALSE(plan.fast_at(go + 1.6));
  EXPECT_DOUBLE_EQ(plan.pose(go + 0.75).theta, pi / 4);  // halfway, by symmetry
  EXPECT_NEAR(plan.pose(go + 1.5 + 1.0).theta, pi / 2, 1e-12);
  // Cruise: ṡ = 1 -> θ̇ = π/2, ρ̇ = 0.2.
  EXPECT_NEAR(plan.velocity(go + 0.75).theta, pi / 2, 1e-12);
  EXPECT_NEAR(plan.velocity(go + 0.75).rho, 0.2, 1e-12);
  // Velocity is the derivative of the pose, and the pose is continuous, everywhere.
  const double h = 1e-6;
  for (double t = 0.001; t < plan.duration(); t += 0.0371) {
    const JointState a = plan.pose(t - h), b = plan.pose(t + h);
    const JointRates v = plan.velocity(t);
    EXPECT_NEAR((b.theta - a.theta) / (2 * h), v.theta, 1e-4) << t;
    EXPECT_NEAR((b.rho - a.rho) / (2 * h), v.rho, 1e-4) << t;
    EXPECT_LE(std::abs(b.theta - a.theta), 2 * h * (pi / 2) + 1e-12);
  }
  for (const auto& s : plan.segments()) {
    const JointState before = plan.pose(s.start - 1e-9), after = plan.pose(s.start + 1e-9);
    EXPECT_NEAR(before.theta, after.theta, 1e-8);
    EXPECT_NEAR(before.rho, after.rho, 1e-8);
  }
  // Outside the plan the robot rests at the start station.
  EXPECT_DOUBLE_EQ(plan.pose(-5).theta, 0);
  EXPECT_DOUBLE_EQ(plan.pose(plan.duration() + 5).theta, 0);
  EXPECT_EQ(plan.velocity(plan.duration() + 5).theta, 0);
}

TEST(Plan, FastTimeAndPointSpeedBound) {
  const Plan plan = realize(two_stations(), 9, 200);
  double fast = 0;
  for (const auto& s : plan.segments())
    if (s.fast) fast += s.duration;
  EXPECT_DOUBLE_EQ(plan.fast_time(0, plan.duration()), fast);
  EXPECT_NEAR(plan.fast_share(), fast / plan.duration(), 1e-15);
  const double go = plan.segments()[1].start;
  EXPECT_DOUBLE_EQ(plan.fast_time(go + 0.5, go + 1.0), 0.5);
  // The bound holds at every sampled time: |ρ̇| + ρ|θ̇|.
  for (double t = go; t < go + 1.5; t += 0.01) {
    const JointState q = plan.pose(t);
    const JointRates v = plan.velocity(t);
    EXPECT_LE(PlanarRobot::max_point_speed(q.rho, v.theta, v.rho),
              plan.max_point_speed(t, t + 0.01) + 1e-12);
  }
  EXPECT_DOUBLE_EQ(plan.max_point_speed(go + 0.5, go + 0.6), 0.2 + 1.2 * pi / 2);
  EXPECT_EQ(plan.max_point_speed(0.1, 0.2), 0);  // picking
}

TEST(TrapezoidProfile, ConstantSpeedWithoutRampsHasNoNaN) {
  // What from_samples builds: t_accel = 0, accel = 0, cruise over the whole interval.
  TrapezoidProfile p;
  p.distance = 1;
  p.peak_speed = 1 / 0.1;
  p.t_cruise = 0.1;
  EXPECT_DOUBLE_EQ(p.duration(), 0.1);
  for (double t : {-1.0, 0.0, 1e-12, 0.025, 0.05, 0.0999999, 0.1, 5.0}) {
    EXPECT_TRUE(std::isfinite(p.position(t)) && std::isfinite(p.speed(t)) &&
                std::isfinite(p.acceleration(t)))
        << t;
    EXPECT_EQ(p.acceleration(t), 0) << t;
  }
  EXPECT_DOUBLE_EQ(p.position(0.025), 0.25);
  EXPECT_DOUBLE_EQ(p.speed(0.05), 10);
  EXPECT_DOUBLE_EQ(p.speed(0), 10);  // no ramp: at speed from its first instant
  EXPECT_EQ(p.speed(0.1), 0);
  EXPECT_EQ(p.position(0.1), 1);
  EXPECT_EQ(p.position(0), 0);
}

TEST(FromSamples, PiecewiseLinearThroughTheSamplesThenAtRest) {
  Trajectory tr;
  tr.dt = 0.1;
  tr.q = {{0, 1.0}, {0.1, 1.0}, {0.1, 1.0}, {0.05, 1.2}};
  // Fast: a link point faster than 0.5 m/s (|ρ̇| + ρ|θ̇|: 1 m/s, 0, 2 + 1.2·0.5 = 2.6 m/s).
  const Plan plan = from_samples(tr, 0.5);
  ASSERT_EQ(plan.segments().size(), 3u);
  EXPECT_DOUBLE_EQ(plan.duration(), 0.3);
  EXPECT_EQ(plan.duration(), tr.duration());  // to the bit: the coverage checks compare them
  EXPECT_TRUE(plan.segments()[0].moving);
  EXPECT_TRUE(plan.segments()[0].fast);
  EXPECT_FALSE(plan.segments()[1].moving);
  EXPECT_FALSE(plan.segments()[1].fast);
  EXPECT_TRUE(plan.segments()[2].fast);
  EXPECT_FALSE(from_samples(tr, 5).segments()[2].fast);
  for (std::size_t i = 0; i < tr.q.size(); ++i) {
    const JointState q = plan.pose(0.1 * static_cast<double>(i));
    EXPECT_NEAR(q.theta, tr.q[i].theta, 1e-15) << i;
    EXPECT_NEAR(q.rho, tr.q[i].rho, 1e-15) << i;
  }
  // In between: the straight joint-space line at constant speed.
  EXPECT_NEAR(plan.pose(0.025).theta, 0.025, 1e-15);
  EXPECT_NEAR(plan.pose(0.275).theta, 0.0625, 1e-15);
  EXPECT_NEAR(plan.pose(0.275).rho, 1.15, 1e-15);
  EXPECT_NEAR(plan.velocity(0.05).theta, 1, 1e-12);
  // At a sample instant, the next interval's (right-continuous): moving from now, at t = 0.
  EXPECT_NEAR(plan.velocity(0).theta, 1, 1e-12);
  EXPECT_EQ(plan.velocity(0.1).theta, 0);
  EXPECT_NEAR(plan.velocity(0.2).rho, 2, 1e-12);
  EXPECT_EQ(plan.velocity(plan.duration()).rho, 0);  // at rest from the last sample on
  EXPECT_EQ(plan.velocity(0.15).theta, 0);
  EXPECT_NEAR(plan.velocity(0.25).theta, -0.5, 1e-12);
  EXPECT_NEAR(plan.velocity(0.25).rho, 2, 1e-12);
  EXPECT_EQ(plan.acceleration(0.05).theta, 0);
  EXPECT_DOUBLE_EQ(plan.max_point_speed(0, 0.3), 2 + 1.2 * 0.5);
  EXPECT_DOUBLE_EQ(plan.max_point_speed(0.11, 0.19), 0);
  // After the last sample: at rest there.
  EXPECT_EQ(plan.pose(1).theta, 0.05);
  EXPECT_EQ(plan.pose(1).rho, 1.2);
  EXPECT_EQ(plan.velocity(1).rho, 0);
  EXPECT_EQ(plan.phase_name(0.2), "trajectory");
}

TEST(FromSamples, ASampledPlanFollowsThePlan) {
  // The plan's own motion sampled every 5 ms: within a·h²/8 of it between the samples.
  const Plan plan = realize(two_stations(), 5, 60);
  const double go = plan.segments()[1].start;
  Trajectory tr;
  tr.dt = 0.005;
  for (int i = 0; i <= 400; ++i) tr.q.push_back(plan.pose(go - 0.2 + tr.dt * i));
  const Plan sampled = from_samples(tr, 0.25);
  const double a = pi;  // the fast class's θ acceleration bound
  for (double t = 0; t <= 2; t += 0.0013) {
    EXPECT_NEAR(sampled.pose(t).theta, plan.pose(go - 0.2 + t).theta, a * 0.005 * 0.005 / 8 + 1e-12)
        << t;
    EXPECT_NEAR(sampled.velocity(t).theta, plan.velocity(go - 0.2 + t).theta, a * 0.005 + 1e-9)
        << t;
  }
}

TEST(FromSamples, RefusesWhatIsNotATrajectory) {
  const auto refused = [](double dt, std::vector<JointState> q) {
    Trajectory tr{dt, std::move(q)};
    EXPECT_THROW((void)from_samples(tr, 0.25), std::invalid_argument) << dt;
  };
  refused(0, {{0, 1}, {0, 1}});
  refused(-0.1, {{0, 1}, {0, 1}});
  refused(std::nan(""), {{0, 1}, {0, 1}});
  refused(0.1, {{0, 1}});
  refused(0.1, {{0, 1}, {std::nan(""), 1}});
  refused(0.1, std::vector<JointState>(kMaxTrajectorySamples + 1, JointState{0, 1}));
}

TEST(PlanClock, DelaysWhileHalted) {
  PlanClock clock(10);
  EXPECT_DOUBLE_EQ(clock.plan_time(12), 2);
  clock.halt(12);
  EXPECT_TRUE(clock.halted());
  EXPECT_DOUBLE_EQ(clock.plan_time(14), 2);  // stands still
  clock.halt(13);                            // already halted: no effect
  clock.resume(15);
  EXPECT_FALSE(clock.halted());
  EXPECT_DOUBLE_EQ(clock.plan_time(16), 3);
  clock.halt(17);
  clock.resume(17.5);
  EXPECT_DOUBLE_EQ(clock.delay(20), 3.5);
  EXPECT_DOUBLE_EQ(clock.plan_time(20), 6.5);
}

TEST(FastShare, ExpectedAndRescaled) {
  const TaskProgram p = two_stations();
  // Fast 1.5 s, slow moves 3 s, dwells 2 + 2 s (means).
  EXPECT_DOUBLE_EQ(expected_fast_share(p), 1.5 / 8.5);
  const auto scaled = with_fast_share(p, 0.25);
  ASSERT_TRUE(scaled);
  EXPECT_NEAR(expected_fast_share(*scaled), 0.25, 1e-12);
  EXPECT_FALSE(with_fast_share(p, 0.4));  // moves alone: 1.5 / 4.5 = 0.33
  EXPECT_FALSE(with_fast_share(p, 0));
}

TEST(FastShare, BundledShoeCellIsAboutTwentyPercent) {
  const auto loaded = load_scenario(HRISK_SOURCE_DIR "/examples/shoe-cell.yaml");
  ASSERT_TRUE(loaded.scenario) << (loaded.issues.empty() ? "" : format(loaded.issues[0]));
  const TaskProgram& program = loaded.scenario->program;
  EXPECT_NEAR(expected_fast_share(program), 0.2, 0.01);
  const Plan day = realize(program, 2026, 8 * 3600);
  EXPECT_NEAR(day.fast_share(), 0.2, 0.01);
  EXPECT_NEAR(day.fast_share(), expected_fast_share(program), 0.002);
  // One cycle is ~28 s: roughly a thousand cycles in a shift.
  EXPECT_GT(day.cycles(), 900u);
  EXPECT_LT(day.cycles(), 1100u);
  // The working-day simulation sweeps the fast share by scaling the dwells.
  for (const double share : {0.4, 0.6}) {
    const auto scaled = with_fast_share(program, share);
    ASSERT_TRUE(scaled) << share;
    EXPECT_NEAR(realize(*scaled, 7, 8 * 3600).fast_share(), share, 0.01) << share;
  }
}

}  // namespace
}  // namespace hrisk::workcell
