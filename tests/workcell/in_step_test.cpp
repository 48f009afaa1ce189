// The person's motion inside a step (docs/prediction.md, "Inside a step"): every continuous
// path that meets the moving arm during a step is bad at that step by the in-step rule,
// checked at 100 sub-steps per step against the robot's committed motion on the shoe cell
// (as Occupancy.SweptCoversEveryPoseOfTheInterval checks the robot's own sweep); and the
// logged case of a fast walker crossing the arm between two samples.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "tests/support/shoe_cell.hpp"
#include "workcell/collision_predictor.hpp"
#include "workcell/occupancy.hpp"
#include "workcell/robot_environment.hpp"
#include "workcell/scenario.hpp"

namespace hrisk::workcell {
namespace {

constexpr double pi = std::numbers::pi;
constexpr int sub_steps = 100;

TEST(InStep, WideningByHand) {
  // 5 cm, the paper's grid (Δv·Δt = Δx), 3.5 m/s²: half a cell + half a velocity cell per
  // axis, 3.5 · 0.33² / 8 = 4.76 cm of bend; 9.76 cm is within 1 + 1 cells.
  const auto w = in_step_widening(0.05, 0.05 / 0.33, 0.33, 3.5);
  EXPECT_DOUBLE_EQ(w.half_width, 0.05);
  EXPECT_NEAR(w.deviation, 3.5 * 0.33 * 0.33 / 8, 1e-15);
  EXPECT_EQ(w.cells, 2);
  EXPECT_EQ(in_step_widening(0.02, 0.02 / 0.33, 0.33, 3.5).cells, 4);  // 6.76 cm: 1 + 3
  EXPECT_EQ(in_step_widening(0.05, 0.05 / 0.33, 0.33, 0).cells, 2);    // exactly 1 + 1
  // A coarse velocity grid quantises v·Δt by 2Δx: 1.5 cells of half width.
  EXPECT_EQ(in_step_widening(0.05, 0.10 / 0.33, 0.33, 0).cells, 2);
}

TEST(InStep, DilatedAndSegmentMeetsByHand) {
  const CellSet one = CellSet::from_rows(3, {{{5, 5}}});
  const CellSet d = dilated(one, 2);
  EXPECT_EQ(d.size(), 25u);
  EXPECT_TRUE(d.contains(3, 1) && d.contains(7, 5) && !d.contains(8, 3) && !d.contains(5, 6));
  const double dx = 0.1;
  // A horizontal segment through row 3 between cell centres 0 and 9 meets cell (5, 3).
  EXPECT_TRUE(segment_meets(one, {0.05, 0.35}, {0.95, 0.35}, dx));
  // Row 4 only touches (5, 3)'s square at y = 0.4 (closed squares): it meets.
  EXPECT_TRUE(segment_meets(one, {0.05, 0.40}, {0.95, 0.40}, dx));
  EXPECT_FALSE(segment_meets(one, {0.05, 0.45}, {0.95, 0.45}, dx));
  // A diagonal passing beside the cell, and one through its corner.
  EXPECT_FALSE(segment_meets(one, {0.0, 0.0}, {0.45, 0.25}, dx));
  EXPECT_TRUE(segment_meets(one, {0.0, 0.0}, {0.5, 0.3}, dx));
  EXPECT_FALSE(segment_meets(CellSet{}, {0, 0}, {1, 1}, dx));
}

/// The fast part of the inflated link at time τ of `motion` (the contact a halt prevents), as
/// a segment; false when no point is faster than the threshold.
bool fast_segment(const PlanarRobot& robot, const RobotMotion& motion, double tau, double threshold,
                  LinkSegment& out) {
  const JointState q = motion.pose(tau);
  const double s = robot.point_velocity(q, motion.velocity(tau), 1.0).norm();
  if (!(s > threshold)) return false;
  const LinkSegment l = robot.link(q);
  const double lambda = threshold / s;
  out = {l.base + lambda * (l.tip - l.base), l.tip};
  return true;
}

struct PathStats {
  int contacts = 0;           // (path, step) pairs with a contact inside the step
  int missed_by_cells = 0;    // ... that the end-of-step cell tests alone miss
  int missed_by_in_step = 0;  // ... that the in-step rule misses (must stay 0)
};

/// For `paths` random continuous paths from random starts near the arm at random plan times
/// inside moves: walk each at 100 sub-steps per step against the robot's committed motion
/// (what a GO commits to); every step in which the path comes within the inflation of the fast
/// part of the link must have `moving` (the in-step rule) at that step for the state the
/// tracker would report there: the cell of p(kΔt) and the velocity cell of the finite
/// difference (p(kΔt) − p((k−1)Δt))/Δt. `curved`: the acceleration is piecewise constant per
/// sub-step with a random direction, |a| ≤ the scenario's bound.
PathStats check_paths(double dx, bool curved, int times, int paths, std::uint64_t seed) {
  testing::ShoeCell cell(1, 1, false);  // only its scenario, robot and plan are used
  Scenario scenario = cell.scenario;
  scenario.dx = dx;
  const double dt = scenario.dt, dv = dx / dt, a_max = scenario.human_max_acceleration;
  const std::size_t m = scenario.steps();
  const PlanarRobot robot = scenario.planar_robot();
  const Eigen::Vector2d base = robot.geometry().base;
  RobotEnvironmentOptions on = environment_options(scenario), off = on;
  on.in_step = true;
  off.in_step = false;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  PathStats stats;
  for (int time = 0; time < times; ++time) {
    double t0 = u(rng) * (cell.plan.duration() - 10);
    while (!cell.plan.segment_at(t0 + 0.3).moving) t0 = u(rng) * (cell.plan.duration() - 10);
    // Resuming, running or braking: the states a GO can be decided from.
    const RobotState now{t0, time % 3 == 0 ? 0.74 : 1.0, time % 3 == 1};
    const RobotMotion motion = scenario.motion(cell.plan, now);
    // The fast part of the link at every sub-step of the horizon.
    std::vector<LinkSegment> fast(m * sub_steps + 1);
    std::vector<bool> has_fast(fast.size());
    for (std::size_t i = 0; i < fast.size(); ++i)
      has_fast[i] = fast_segment(robot, motion, static_cast<double>(i) * dt / sub_steps,
                                 scenario.robot_speed_threshold, fast[i]);
    // The paths, sampled at every sub-step.
    std::vector<std::vector<Eigen::Vector2d>> walk(static_cast<std::size_t>(paths));
    for (auto& w : walk) {
      const double r = 0.3 + 1.6 * u(rng), phi = 2 * pi * u(rng);
      Eigen::Vector2d p = base + r * Eigen::Vector2d(std::cos(phi), std::sin(phi));
      // Mostly towards the arm's current pose, up to 2.3 m/s (inside the grid's 2.5 m/s
      // after a bend of a_max over the horizon is not guaranteed; the rule does not care).
      const LinkSegment l = robot.link(motion.pose(0));
      const Eigen::Vector2d aim = l.base + u(rng) * (l.tip - l.base) - p;
      const double heading = std::atan2(aim.y(), aim.x()) + (u(rng) - 0.5) * pi;
      const double speed = 2.3 * u(rng);
      Eigen::Vector2d v = speed * Eigen::Vector2d(std::cos(heading), std::sin(heading));
      const double h = dt / sub_steps;
      w.reserve(fast.size());
      w.push_back(p);
      double turn = 2 * pi * u(rng);
      for (std::size_t i = 1; i < fast.size(); ++i) {
        Eigen::Vector2d a = Eigen::Vector2d::Zero();
        if (curved) {
          turn += (u(rng) - 0.5) * 0.6;  // a slowly wandering direction, full magnitude
          a = a_max * u(rng) * Eigen::Vector2d(std::cos(turn), std::sin(turn));
        }
        p += v * h + 0.5 * a * h * h;
        v += a * h;
        w.push_back(p);
      }
      // Half of the paths graze the arm: shifted (which keeps their acceleration) to pass just
      // inside the inflation beyond the tip of the fast link at a random sub-step, where the
      // outer arc is the edge of every step's moving cells and a cell-sized error shows.
      if (u(rng) < 0.5) {
        const auto i = static_cast<std::size_t>(u(rng) * static_cast<double>(fast.size() - 1));
        if (!has_fast[i]) continue;
        const Eigen::Vector2d out = (fast[i].tip - base).normalized();
        const double side = (u(rng) - 0.5) * 0.8 * pi;
        const Eigen::Vector2d dir(std::cos(side) * out.x() - std::sin(side) * out.y(),
                                  std::sin(side) * out.x() + std::cos(side) * out.y());
        const Eigen::Vector2d shift = fast[i].tip + (robot.inflation() - 0.002) * dir - w[i];
        for (auto& q : w) q += shift;
      }
    }
    // The tracker's states at steps 1..m, and the contacts inside each step.
    for (std::size_t k = 1; k <= m; ++k) {
      HumanStates humans;
      for (const auto& w : walk) {
        const Eigen::Vector2d p = w[k * sub_steps], q = w[(k - 1) * sub_steps];
        const Cell c = cell_of(p.x(), p.y(), dx);
        const Eigen::Vector2d centre = cell_centre(c, dx);
        const Eigen::Vector2d v = (p - q) / dt;
        humans.x.push_back(centre.x());
        humans.y.push_back(centre.y());
        humans.vx.push_back(std::floor(v.x() / dv + 0.5) * dv);
        humans.vy.push_back(std::floor(v.y() / dv + 0.5) * dv);
      }
      // The end-of-step cell tests alone: `moving` without the rule at k − 1 and at k.
      const std::size_t n = walk.size();
      std::vector<double> with(n), before(n), after(n);
      const RobotEnvironment env_on(robot, motion, humans, on);
      env_on.evaluate(RobotEnvironment::moving_atom, k, with);
      const RobotEnvironment env_off(robot, motion, humans, off);
      env_off.evaluate(RobotEnvironment::moving_atom, k, after);
      HumanStates previous;
      for (const auto& w : walk) {
        const Eigen::Vector2d q = w[(k - 1) * sub_steps];
        const Eigen::Vector2d centre = cell_centre(cell_of(q.x(), q.y(), dx), dx);
        previous.x.push_back(centre.x());
        previous.y.push_back(centre.y());
        previous.vx.push_back(0);
        previous.vy.push_back(0);
      }
      RobotEnvironment(robot, motion, previous, off)
          .evaluate(RobotEnvironment::moving_atom, k - 1, before);
      for (std::size_t s = 0; s < n; ++s) {
        bool contact = false;
        for (std::size_t i = (k - 1) * sub_steps; i <= k * sub_steps && !contact; ++i)
          contact = has_fast[i] &&
                    segment_distance(walk[s][i], fast[i].base, fast[i].tip) <= robot.inflation();
        if (!contact) continue;
        ++stats.contacts;
        stats.missed_by_cells += before[s] == 0 && after[s] == 0;
        if (with[s] == 0) {
          ++stats.missed_by_in_step;
          ADD_FAILURE() << "a path meets the moving arm in step " << k << " but is not bad: t0 "
                        << t0 << ", from (" << walk[s][(k - 1) * sub_steps].transpose() << ") to ("
                        << walk[s][k * sub_steps].transpose() << ")";
        }
      }
    }
  }
  return stats;
}

TEST(InStep, EveryStraightPathThatMeetsTheMovingArmInsideAStepIsBad) {
  for (const double dx : {0.05, 0.10}) {
    SCOPED_TRACE("dx " + std::to_string(dx));
    const PathStats s = check_paths(dx, false, 40, 400, 7);
    EXPECT_EQ(s.missed_by_in_step, 0);
    EXPECT_GT(s.contacts, 500);
    // The cells at the ends of the step alone miss some: what the rule is for.
    EXPECT_GT(s.missed_by_cells, 0);
    std::printf("dx %.2f straight: %d contacts, %d missed by the end-of-step cells\n", dx,
                s.contacts, s.missed_by_cells);
  }
}

TEST(InStep, EveryCurvedPathThatMeetsTheMovingArmInsideAStepIsBad) {
  for (const double dx : {0.02, 0.05}) {
    SCOPED_TRACE("dx " + std::to_string(dx));
    const PathStats s = check_paths(dx, true, 30, 300, 8);
    EXPECT_EQ(s.missed_by_in_step, 0);
    EXPECT_GT(s.contacts, 300);
    std::printf("dx %.2f curved: %d contacts, %d missed by the end-of-step cells\n", dx, s.contacts,
                s.missed_by_cells);
  }
}

}  // namespace
}  // namespace hrisk::workcell

namespace hrisk::workcell {
namespace {

/// The first plan segment from `after` on that satisfies `pred`.
template <class Pred>
const PlanSegment* find_segment(const Plan& plan, double after, Pred pred) {
  for (const auto& seg : plan.segments())
    if (seg.start >= after && pred(seg)) return &seg;
  return nullptr;
}

TEST(InStep, AFastWalkerCrossingTheArmBetweenSamplesIsNotZero) {
  // The logged case (docs/evaluation.md): a GO with P = 0 for a person 0.81 m from the base
  // walking straight at 1.6 m/s towards the arm while the robot resumed (rate 0.74), whose
  // true path the committed motion hit. Here: the same person at every angle within 60° of
  // the link, walking at the link's point 0.81 m out, at times through a fast move.
  testing::ShoeCell cell(1, 1, false, 0.05);
  PredictorOptions on = predictor_options(cell.scenario), off = on;
  on.early_exit = off.early_exit = false;
  off.in_step = false;
  ASSERT_TRUE(on.in_step);
  const CollisionPredictor with(*cell.transitions, cell.robot, cell.plan, on);
  const CollisionPredictor without(*cell.transitions, cell.robot, cell.plan, off);
  const auto* move = find_segment(
      cell.plan, 0, [](const PlanSegment& s) { return s.fast && s.from.theta > s.to.theta + 1; });
  ASSERT_NE(move, nullptr);
  const Eigen::Vector2d base = cell.robot.geometry().base;
  // The near-zero GOs (P < 1e-3, no in-step rule): the person behind the turning arm,
  // crossing the line it just swept.
  int near_zero = 0;
  double least = 1;
  for (double t0 = move->start - 0.3; t0 < move->start + 0.6; t0 += 0.1)
    for (int deg = -150; deg <= 150; deg += 5) {
      const RobotState now{t0, 0.74, false};
      const double theta = cell.plan.pose(t0).theta;
      const double angle = theta + deg * pi / 180;
      const Eigen::Vector2d p = base + 0.81 * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      const Eigen::Vector2d aim =
          base + 0.81 * Eigen::Vector2d(std::cos(theta), std::sin(theta)) - p;
      const Eigen::Vector2d v = deg == 0 ? Eigen::Vector2d(0, 0) : 1.6 * aim.normalized();
      const HumanState h{p.x(), p.y(), v.x(), v.y(), 0, 0};
      const auto a = without.predict(h, now), b = with.predict(h, now);
      ASSERT_EQ(a.status, PredictionStatus::ok);
      EXPECT_GE(b.bad, a.bad - 1e-12) << t0 << " " << deg;  // the rule only adds bad states
      if (a.bad >= 1e-3) continue;
      ++near_zero;
      least = std::min(least, b.bad);
      EXPECT_GT(b.bad, 0.5) << "t0 " << t0 << ", " << deg << "° from the link: " << a.bad
                            << " without the rule";
    }
  EXPECT_GE(near_zero, 4);
  std::printf("%d near-zero GOs without the rule; with it, the least is %.3g\n", near_zero, least);
}

}  // namespace
}  // namespace hrisk::workcell
