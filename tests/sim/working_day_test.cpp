#include "sim/working_day.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <numbers>

#include "tests/sim/sim_test_support.hpp"

namespace hrisk::sim {
namespace {

struct Cell {
  workcell::Scenario scenario = testing::shoe_cell();
  workcell::PlanarRobot robot = scenario.planar_robot();
  workcell::Plan plan = workcell::realize(scenario.program, 3, 1200);
  testing::JitterKernel kernel{0.02, 20, scenario.dx, scenario.dt};

  workcell::PredictorOptions predictor_options(double theta) const {
    workcell::PredictorOptions o;
    o.steps = scenario.steps();
    o.relspeed_threshold = scenario.relative_speed_threshold;
    o.halt_threshold = theta;
    return o;
  }
  /// The three policies of the comparison (the predictor at θ = 0.05) and the unprotected cell.
  std::vector<std::unique_ptr<Policy>> policies() const {
    std::vector<std::unique_ptr<Policy>> p;
    p.push_back(
        std::make_unique<PredictorPolicy>(kernel, robot, plan, scenario, predictor_options(0.05)));
    p.push_back(std::make_unique<ProximityPolicy>(robot, proximity_sensor_range(1.6, 1.0)));
    p.push_back(std::make_unique<SsmPolicy>(robot, SsmParameters{}, false));
    p.push_back(std::make_unique<SsmPolicy>(robot, SsmParameters{}, true));
    return p;
  }
  DayOptions day(double seconds) const {
    DayOptions o;
    o.steps = static_cast<std::size_t>(seconds / scenario.dt);
    return o;
  }
};

void expect_counts_add_up(const DayOutcome& o, double dt) {
  EXPECT_EQ(o.halted_steps + o.running_steps, o.steps) << o.policy;
  EXPECT_DOUBLE_EQ(o.halted_time + o.running_time, o.total_time) << o.policy;
  EXPECT_DOUBLE_EQ(o.total_time, static_cast<double>(o.steps) * dt) << o.policy;
  EXPECT_LE(o.impacts, o.contacts) << o.policy;
  EXPECT_LE(o.impacts_robot_moving, o.impacts) << o.policy;
  EXPECT_EQ(o.impact_events.size(), o.impacts) << o.policy;
  EXPECT_LE(o.impact_time, o.contact_time + 1e-12) << o.policy;
  EXPECT_LE(o.halts, o.halted_steps) << o.policy;
  // A halted plan is delayed: plan time = running time, less what braking loses.
  EXPECT_LE(o.plan_time, o.running_time + o.halts * 1.0 + 1e-9) << o.policy;
  EXPECT_GE(o.plan_time, o.running_time - 1e-6) << o.policy;
}

TEST(WorkingDay, NoHumansHaltsNobody) {
  Cell cell;
  for (auto& policy : cell.policies()) {
    std::vector<std::uint8_t> halted;
    const auto o = simulate_day(cell.scenario, cell.plan, {}, *policy, cell.day(600), &halted);
    EXPECT_EQ(o.halted_steps, 0u) << o.policy;
    EXPECT_EQ(o.halts, 0u) << o.policy;
    EXPECT_EQ(o.tracked_steps, 0u) << o.policy;
    EXPECT_EQ(o.contacts, 0u) << o.policy;
    EXPECT_EQ(std::count(halted.begin(), halted.end(), 1), 0) << o.policy;
    EXPECT_NEAR(o.plan_time, 600 - std::fmod(600, cell.scenario.dt), 1e-6) << o.policy;
    EXPECT_EQ(o.cycles, cycles_completed(cell.plan, o.plan_time));
    EXPECT_GE(o.cycles, 15u) << o.policy;  // ~28.6 s per cycle
    expect_counts_add_up(o, cell.scenario.dt);
  }
  // The unprotected cell and the predictor's plan: the same number of cycles.
  EXPECT_EQ(cycles_completed(cell.plan, 600), 20u);
}

/// An operator standing all day at a point the fast move conveyor -> laser_in sweeps over
/// (theta 135 degrees, rho 1.1 m from the base).
Operator standing_in_the_path(const workcell::Scenario& s, std::size_t steps) {
  const double a = 135 * std::numbers::pi / 180;
  const Eigen::Vector2d p = s.robot.base + 1.1 * Eigen::Vector2d(std::cos(a), std::sin(a));
  return {0, 0, "standing", std::vector<Eigen::Vector2d>(steps + 1, p)};
}

TEST(WorkingDay, AHumanStandingInThePathIsStoppedByEveryPolicy) {
  Cell cell;
  const auto day = cell.day(300);
  const std::vector<Operator> ops{standing_in_the_path(cell.scenario, day.steps)};
  // Unprotected, the robot runs into the operator at speed.
  NoPolicy never;
  const auto unprotected = simulate_day(cell.scenario, cell.plan, ops, never, day);
  EXPECT_GT(unprotected.impacts_robot_moving, 0u);
  EXPECT_GE(unprotected.contacts, 5u);  // every cycle, twice (there and back)
  for (auto& policy : cell.policies()) {
    const auto o = simulate_day(cell.scenario, cell.plan, ops, *policy, day);
    EXPECT_GT(o.halted_steps, 0u) << o.policy;
    EXPECT_EQ(o.impacts, 0u) << o.policy;
    EXPECT_EQ(o.impacts_robot_moving, 0u) << o.policy;
    EXPECT_EQ(o.tracked_steps, o.steps) << o.policy;
    // Once stopped it stays stopped: the operator never leaves. The predictor also halts at
    // its first sighting (no velocity yet: the worst case over every speed), then resumes
    // when the next sample shows them standing.
    EXPECT_EQ(o.halts, o.policy.rfind("hrisk", 0) == 0 ? 2u : 1u) << o.policy;
    EXPECT_LT(o.cycles, unprotected.cycles) << o.policy;
    expect_counts_add_up(o, cell.scenario.dt);
  }
}

TEST(WorkingDay, BrakingCarriesTheRobotOnAfterTheHaltCommand) {
  Cell cell;
  auto day = cell.day(120);
  const std::vector<Operator> ops{standing_in_the_path(cell.scenario, day.steps)};
  day.braking_time = 1.0;
  PredictorPolicy predictor(cell.kernel, cell.robot, cell.plan, cell.scenario,
                            cell.predictor_options(0.05));
  const auto braking = simulate_day(cell.scenario, cell.plan, ops, predictor, day);
  day.braking_time = 0;
  PredictorPolicy instant(cell.kernel, cell.robot, cell.plan, cell.scenario,
                          cell.predictor_options(0.05));
  const auto stopped = simulate_day(cell.scenario, cell.plan, ops, instant, day);
  EXPECT_GT(braking.plan_time, stopped.plan_time);
  // Each halt lets the braking robot run on at most half its braking time of plan (linear
  // braking from full speed), and a resume ramps up no faster than the instant one.
  EXPECT_EQ(braking.halts, stopped.halts);
  EXPECT_LE(braking.plan_time - stopped.plan_time,
            0.5 * 1.0 * static_cast<double>(braking.halts) + 1e-9);
  expect_counts_add_up(braking, cell.scenario.dt);
}

std::vector<Operator> walkers(const workcell::Scenario& s, std::size_t steps, std::uint64_t seed) {
  std::vector<SourcePath> paths;
  for (int n = 0; n < 4; ++n) {
    SourcePath p{"walk#" + std::to_string(n), {}};
    for (int j = 0; j <= 40; ++j)
      p.points.emplace_back(0.33 * (0.8 + 0.2 * n) * j, 0.3 * std::sin(0.2 * j + n));
    paths.push_back(p);
  }
  OperatorOptions options;
  options.arrivals_per_hour = 120;
  return schedule_operators(paths, s, steps, options, seed);
}

bool same(const DayOutcome& a, const DayOutcome& b) {
  return a.policy == b.policy && a.steps == b.steps && a.halted_steps == b.halted_steps &&
         a.running_steps == b.running_steps && a.halts == b.halts && a.cycles == b.cycles &&
         a.plan_time == b.plan_time && a.tracked_steps == b.tracked_steps &&
         a.contacts == b.contacts && a.impacts == b.impacts &&
         a.impacts_robot_moving == b.impacts_robot_moving && a.contact_time == b.contact_time &&
         a.impact_time == b.impact_time && a.max_impact_speed == b.max_impact_speed;
}

TEST(WorkingDay, SeededRunsAreReproducibleBitForBit) {
  Cell cell;
  auto day = cell.day(1200);
  day.braking_time = 1.0;
  const auto ops = walkers(cell.scenario, day.steps, 11);
  ASSERT_GT(ops.size(), 20u);
  auto first = cell.policies(), second = cell.policies();
  bool any_halt = false;
  for (std::size_t i = 0; i < first.size(); ++i) {
    std::vector<std::uint8_t> h1, h2;
    const auto a = simulate_day(cell.scenario, cell.plan, ops, *first[i], day, &h1);
    const auto b = simulate_day(cell.scenario, cell.plan, walkers(cell.scenario, day.steps, 11),
                                *second[i], day, &h2);
    EXPECT_TRUE(same(a, b)) << a.policy;
    EXPECT_EQ(h1, h2) << a.policy;
    any_halt = any_halt || a.halted_steps > 0;
    expect_counts_add_up(a, cell.scenario.dt);
    EXPECT_GT(a.tracked_steps, 0u);
  }
  EXPECT_TRUE(any_halt);
  // Another seed, another day.
  const auto other = walkers(cell.scenario, day.steps, 12);
  ProximityPolicy p1(cell.robot, 1.6), p2(cell.robot, 1.6);
  EXPECT_FALSE(same(simulate_day(cell.scenario, cell.plan, ops, p1, day),
                    simulate_day(cell.scenario, cell.plan, other, p2, day)));
}

TEST(WorkingDay, PredictorHaltsLessThanTheProximitySensorAndRecordsLatencies) {
  Cell cell;
  auto day = cell.day(1200);
  const auto ops = walkers(cell.scenario, day.steps, 4);
  PredictorPolicy predictor(cell.kernel, cell.robot, cell.plan, cell.scenario,
                            cell.predictor_options(0.05));
  ProximityPolicy proximity(cell.robot, 1.6);
  const auto a = simulate_day(cell.scenario, cell.plan, ops, predictor, day);
  const auto b = simulate_day(cell.scenario, cell.plan, ops, proximity, day);
  EXPECT_LT(a.halted_steps, b.halted_steps);
  EXPECT_GE(predictor.latencies_us().size(), a.tracked_steps / 2);
  // Every step is a tick of the monitor, with the union bound beside the people.
  EXPECT_EQ(predictor.ticks().size(), day.steps);
}

/// Records what the tracker reported at every step, never halts.
class Recording final : public Policy {
 public:
  std::string name() const override { return "recording"; }
  bool halt(std::span<const TrackedHuman> humans, const RobotView& robot) override {
    for (const auto& h : humans) seen.push_back({robot.step, h});
    return false;
  }
  std::vector<std::pair<std::size_t, TrackedHuman>> seen;
};

// The noisy tracker: every policy of a day sees the same samples (a function of the seed, the
// operator and the step), the noise has the stated spread and the dropouts the stated rate,
// and a missed sample restarts the finite differences.
TEST(WorkingDay, TheNoisyTrackerIsTheSameForEveryPolicyAndHasItsStatedSpread) {
  Cell cell;
  auto day = cell.day(3600);
  day.tracker_noise = 0.05;
  day.dropout = 0.1;
  day.tracker_seed = 99;
  const auto ops = walkers(cell.scenario, day.steps, 4);
  Recording a, b, exact;
  simulate_day(cell.scenario, cell.plan, ops, a, day);
  simulate_day(cell.scenario, cell.plan, ops, b, day);
  auto clean = day;
  clean.tracker_noise = 0;
  clean.dropout = 0;
  simulate_day(cell.scenario, cell.plan, ops, exact, clean);
  ASSERT_EQ(a.seen.size(), b.seen.size());
  for (std::size_t i = 0; i < a.seen.size(); ++i) {
    ASSERT_EQ(a.seen[i].first, b.seen[i].first);
    ASSERT_EQ(a.seen[i].second.p, b.seen[i].second.p);
  }
  // Dropout: the share of samples missed, within a 99.9 % binomial interval (±3.3 σ).
  const double n = static_cast<double>(exact.seen.size());
  ASSERT_GT(n, 3000);
  const double missed = 1 - static_cast<double>(a.seen.size()) / n;
  EXPECT_NEAR(missed, 0.1, 3.3 * std::sqrt(0.1 * 0.9 / n));
  // Noise: per axis, the differences to the true positions have σ = 0.05 m (the sample
  // standard deviation of m values within ±4 σ/√(2m) at the 99.99 % level), away from the
  // workspace's edges where samples are clamped.
  std::map<std::pair<std::size_t, std::size_t>, Eigen::Vector2d> truth;
  for (const auto& [k, h] : exact.seen) truth[{k, h.id}] = h.p;
  double sum2 = 0;
  std::size_t m = 0, restarted = 0;
  for (const auto& [k, h] : a.seen) {
    const auto& ws = cell.scenario.workspace;
    const Eigen::Vector2d d = h.p - truth.at({k, h.id});
    if (h.p.x() - ws.x_min < 0.3 || ws.x_max - h.p.x() < 0.3 || h.p.y() - ws.y_min < 0.3 ||
        ws.y_max - h.p.y() < 0.3)
      continue;
    sum2 += d.squaredNorm();
    m += 2;
    restarted += h.samples == 1 && truth.count({k - 1, h.id}) == 1;
  }
  const double sigma = std::sqrt(sum2 / static_cast<double>(m));
  EXPECT_NEAR(sigma, 0.05, 4 * 0.05 / std::sqrt(2.0 * static_cast<double>(m)));
  EXPECT_GT(restarted, 0u);  // a sample after a missed one has no velocity yet
}

TEST(WorkingDay, APersonVanishingBesideTheArmIsAFailSafeHaltUntilForgotten) {
  Cell cell;
  auto day = cell.day(30);
  // Standing beside the arm's path for 10 s, then gone (the tracker lost them) inside the
  // workspace: stale, HALT, until the monitor forgets the track (forget_inside, 2 s).
  Operator op = standing_in_the_path(cell.scenario, day.steps);
  op.p.resize(static_cast<std::size_t>(10 / cell.scenario.dt));
  PredictorPolicy predictor(cell.kernel, cell.robot, cell.plan, cell.scenario,
                            cell.predictor_options(0.05));
  simulate_day(cell.scenario, cell.plan, std::vector<Operator>{op}, predictor, day);
  // Stale from age > max age (1.5 dt) up to 2 s: the ticks at 2 dt .. 6 dt after the last sample.
  EXPECT_EQ(predictor.fail_safe_halts(), 5u);
  std::size_t stale = 0;
  for (const auto& d : predictor.decisions()) stale += d.fail_safe;
  EXPECT_EQ(stale, 5u);
}

}  // namespace
}  // namespace hrisk::sim

namespace hrisk::sim {
namespace {

// The outcome a GO's prediction forecasts, on a person standing 45° into the fast turn from
// the conveyor (180°) to the laser (90°), 1.1 m out.
TEST(ImpactOnMotion, IsTheContactWithTheRobotDoingWhatTheGoCommittedTo) {
  Cell cell;
  const workcell::Scenario& s = cell.scenario;
  const Operator op = standing_in_the_path(s, 100);
  const workcell::PlanSegment* move = nullptr;
  for (const auto& seg : cell.plan.segments())
    if (seg.fast && seg.from.theta > seg.to.theta + 1) {
      move = &seg;
      break;
    }
  ASSERT_NE(move, nullptr);
  const double horizon = static_cast<double>(s.steps()) * s.dt;
  auto hit = [&](const workcell::RobotMotion& m) {
    return impact_on_motion(s, m, op, 10, horizon, 10, s.robot_speed_threshold);
  };
  // 50 ms before the turn: 0.43 s of plan, then 0.5 s of braking path, ~55° of the turn.
  EXPECT_TRUE(hit(s.motion(cell.plan, move->start - 0.05)));
  // 0.5 s before: the brake ends 16° into the turn; the plan alone would get there.
  EXPECT_FALSE(hit(s.motion(cell.plan, move->start - 0.5)));
  EXPECT_TRUE(hit(workcell::RobotMotion::plan_only(cell.plan, move->start - 0.5)));
  // A robot slower than any threshold never impacts; a person already gone neither.
  EXPECT_FALSE(
      impact_on_motion(s, s.motion(cell.plan, move->start - 0.05), op, 10, horizon, 10, 100.0));
  const Operator gone{0, 0, "gone", std::vector<Eigen::Vector2d>(5, op.p[0])};
  EXPECT_FALSE(impact_on_motion(s, s.motion(cell.plan, move->start - 0.05), gone, 10, horizon, 10,
                                s.robot_speed_threshold));
}

}  // namespace
}  // namespace hrisk::sim
