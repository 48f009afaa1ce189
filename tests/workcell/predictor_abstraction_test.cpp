// The collision fast path on the real abstraction (built from examples/motion-model.json at
// 10 cm, on the paper's grid and on coarser velocity/acceleration grids) equals the general
// path: P=? [ F<=m "impact" ] checked on the exported local DTMC with the robot of
// examples/shoe-cell.yaml as the environment; and the last step by row sums equals the
// successor-by-successor sum.
#include <gtest/gtest.h>

#include <numbers>
#include <random>
#include <tuple>

#include "abstraction/kernel.hpp"
#include "abstraction/kernel_transitions.hpp"
#include "abstraction/local_dtmc.hpp"
#include "abstraction/motion_model_file.hpp"
#include "tests/support/check_text.hpp"
#include "tests/support/shoe_cell.hpp"
#include "workcell/collision_predictor.hpp"
#include "workcell/robot_environment.hpp"
#include "workcell/scenario.hpp"

namespace hrisk::workcell {
namespace {
using namespace hrisk::models;   // NOLINT: the DTMC types the cell is tested on
using namespace hrisk::checker;  // NOLINT

using testing::ShoeCell;

/// Up to `trials` random states around the robot: the predictor (early exit off) against
/// P=? [ F<=m "impact" ] on the exported local DTMC. Returns how many had a non-zero answer.
int compare_with_general_path(const ShoeCell& cell, int trials, std::uint64_t seed,
                              std::size_t m = 0) {
  if (m == 0) m = cell.scenario.steps();
  PredictorOptions options = predictor_options(cell.scenario);
  options.steps = m;
  options.early_exit = false;
  const bool by_robot = cell.scenario.impact_rule == workcell::ImpactRule::robot_speed;
  // The local DTMC's truncation sink carries the start cell's variables: it is not an impact
  // (the predictor reports that mass as truncation).
  const std::string impact =
      by_robot ? "moving & !\"truncated\"" : "occupied & relspeed > 0.25 & !\"truncated\"";
  CollisionPredictor predictor(*cell.transitions, cell.robot, cell.plan, options);
  std::mt19937_64 rng(seed);
  // Around the robot's base (2, 1.5), at times inside fast moves and dwells alike.
  std::uniform_real_distribution<double> px(0.8, 3.2), py(0.4, 2.6), v(-1.0, 1.0), t(0, 60);
  int nonzero = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const auto s = cell_state_of(*cell.transitions, px(rng), py(rng), v(rng), v(rng));
    double t0 = t(rng);
    // Under the robot-speed rule only a moving arm can be bad: start around the moves.
    if (by_robot)
      while (!cell.plan.segment_at(t0 + 0.5).moving) t0 = t(rng);
    std::string error;
    auto local = abstraction::build_local_dtmc(*cell.abs, {s.px, s.py, s.vx, s.vy, s.ax, s.ay}, m,
                                               std::nullopt, error);
    EXPECT_TRUE(local) << error;
    if (!local) return nonzero;
    auto env = workcell::make_robot_environment(cell.scenario, cell.plan, t0, local->dtmc, error,
                                                cell.transitions->dv());
    EXPECT_TRUE(env) << error;
    if (!env) return nonzero;
    auto general = testing::check_text(
        "label \"impact\" = " + impact + "; P=? [ F<=" + std::to_string(m) + " \"impact\" ]",
        local->dtmc, &*env);
    EXPECT_TRUE(general.error.empty()) << general.error;
    const auto fast = predictor.predict(s, t0);
    EXPECT_NEAR(fast.bad, general.value, 1e-12) << trial;
    nonzero += general.value > 1e-6;
  }
  return nonzero;
}

TEST(PredictorOnAbstraction, EqualsTheGeneralPathOnTheExportedLocalDtmc) {
  ShoeCell cell;
  EXPECT_GE(compare_with_general_path(cell, 8, 11), 2);  // not all trivially zero
}

TEST(PredictorOnAbstraction, EqualsTheGeneralPathForOtherHorizons) {
  // m = 1: the last step straight from the start; m = 2: the last two steps from the start;
  // m = 4: two ordinary steps before them.
  ShoeCell cell;
  for (const std::size_t m : {1u, 2u, 4u})
    EXPECT_GE(compare_with_general_path(cell, 5, 13 + m, m), 1) << m;
}

TEST(PredictorOnAbstraction, ASpreadStartIsTheMixtureOfItsCells) {
  // A measurement spread over neighbouring cells: states merge from the first step on, and
  // the answer is the weighted sum of the cells' answers.
  ShoeCell cell;
  PredictorOptions options;
  options.steps = cell.scenario.steps();
  options.relspeed_threshold = cell.scenario.relative_speed_threshold;
  options.early_exit = false;
  const CollisionPredictor predictor(*cell.transitions, cell.robot, cell.plan, options);
  std::mt19937_64 rng(51);
  std::uniform_real_distribution<double> px(1.0, 3.0), py(0.5, 2.5), v(-1.0, 1.0), t(0, 60);
  int nonzero = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const auto c = cell_state_of(*cell.transitions, px(rng), py(rng), v(rng), v(rng));
    const double t0 = t(rng);
    std::vector<std::pair<models::CellState, double>> spread;
    double bad = 0, truncation = 0;
    for (const auto& [dx, dy, w] :
         {std::tuple{0, 0, 0.5}, {1, 0, 0.2}, {0, -1, 0.2}, {1, 1, 0.1}}) {
      auto s = c;
      s.px += dx, s.py += dy;
      spread.emplace_back(s, w);
      const auto one = predictor.predict(s, t0);
      bad += w * one.bad, truncation += w * one.truncation;
    }
    const auto mixed = predictor.predict(spread, t0);
    EXPECT_NEAR(mixed.bad, bad, 1e-12) << trial;
    EXPECT_NEAR(mixed.truncation, truncation, 1e-12) << trial;
    nonzero += bad > 1e-6;
  }
  EXPECT_GE(nonzero, 2);
}

TEST(PredictorOnAbstraction, EqualsTheGeneralPathOnCoarserGrids) {
  // dv = 2 dx/dt: one A' leads to several (dp, V'), the last step goes successor by
  // successor. da = 2 dx/dt^2 with kv = 1: dp = V' still, successors sharing dp are summed
  // for the row sums.
  for (const auto& [kv, ka] : {std::pair{2, 2}, std::pair{1, 2}}) {
    ShoeCell cell(kv, ka);
    EXPECT_GE(compare_with_general_path(cell, 6, 12), 1) << kv << ", " << ka;
  }
}

/// The predictor with row sums against the same one going successor by successor.
void expect_same_as_successor_by_successor(const ShoeCell& cell, PredictorOptions options,
                                           const models::CellState& s, double t0) {
  options.row_sums = true;
  const auto rows =
      CollisionPredictor(*cell.transitions, cell.robot, cell.plan, options).predict(s, t0);
  options.row_sums = false;
  const auto each =
      CollisionPredictor(*cell.transitions, cell.robot, cell.plan, options).predict(s, t0);
  EXPECT_NEAR(rows.bad, each.bad, 1e-13);
  EXPECT_NEAR(rows.safe, each.safe, 1e-13);
  EXPECT_NEAR(rows.truncation, each.truncation, 1e-13);
  EXPECT_NEAR(rows.undecided, each.undecided, 1e-13);
  EXPECT_EQ(rows.halt, each.halt);
}

TEST(PredictorOnAbstraction, RowSumsEqualTheSuccessorBySuccessorSum) {
  ShoeCell cell;
  PredictorOptions options;
  options.steps = cell.scenario.steps();
  options.early_exit = false;
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> px(0.8, 3.2), py(0.4, 2.6), v(-1.2, 1.2), t(0, 60);
  // The scenario's threshold, a large one (many occupied cells are then slow) and none.
  for (const double threshold : {cell.scenario.relative_speed_threshold, 1.0, 0.0}) {
    options.relspeed_threshold = threshold;
    for (int trial = 0; trial < 40; ++trial)
      expect_same_as_successor_by_successor(
          cell, options, cell_state_of(*cell.transitions, px(rng), py(rng), v(rng), v(rng)),
          t(rng));
  }
}

/// The early exit against the full propagation over random states and times, at three
/// thresholds: same verdict, bounds nested, mass conserved. Counts halts and the predictions
/// that stopped early in the last two steps.
struct EarlyExitCounts {
  int halts = 0, skipped = 0, n = 0;
};
EarlyExitCounts compare_early_exit(const ShoeCell& cell, PredictorOptions options,
                                   std::uint64_t seed, int trials) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> px(0.8, 3.2), py(0.4, 2.6), v(-1.2, 1.2), t(0, 60);
  EarlyExitCounts c;
  for (const double theta : {0.001, 0.05, 0.5}) {
    options.halt_threshold = theta;
    options.early_exit = true;
    const CollisionPredictor early(*cell.transitions, cell.robot, cell.plan, options);
    options.early_exit = false;
    const CollisionPredictor full(*cell.transitions, cell.robot, cell.plan, options);
    for (int trial = 0; trial < trials; ++trial, ++c.n) {
      const auto s = cell_state_of(*cell.transitions, px(rng), py(rng), v(rng), v(rng));
      const double t0 = t(rng);
      const auto a = early.predict(s, t0), b = full.predict(s, t0);
      EXPECT_EQ(a.halt, b.halt) << theta << " " << trial;
      EXPECT_LE(a.bad, b.bad + 1e-14);
      EXPECT_LE(b.bad + b.truncation, a.upper() + 1e-14);
      EXPECT_NEAR(b.bad + b.safe + b.truncation, 1.0, 1e-12);
      c.halts += a.halt;
      c.skipped += a.stopped_early && a.steps_run == options.steps;  // stopped in the last two
    }
  }
  return c;
}

TEST(PredictorOnAbstraction, EarlyExitNeverChangesTheVerdict) {
  // The early exit on the real kernels: the last two steps best first (heaviest successors
  // first, the light ones never looked at once the verdict is known), at several thresholds.
  ShoeCell cell;
  PredictorOptions options;
  options.steps = cell.scenario.steps();
  options.relspeed_threshold = cell.scenario.relative_speed_threshold;
  const auto c = compare_early_exit(cell, options, 31, 150);
  EXPECT_GT(c.halts, c.n / 20);  // both verdicts are well represented
  EXPECT_LT(c.halts, c.n - c.n / 20);
  EXPECT_GT(c.skipped, 10);  // and the best-first pass did stop early
}

class EarlyExitAtTheAnswer : public ::testing::TestWithParam<std::size_t> {};

TEST_P(EarlyExitAtTheAnswer, IsRightJustAboveAndBelow) {
  // The hardest thresholds for the early exit: a hair above and below each state's own
  // bad + truncation, where any bound that is off by a little flips the verdict.
  ShoeCell cell;
  PredictorOptions options;
  options.steps = GetParam();
  options.relspeed_threshold = cell.scenario.relative_speed_threshold;
  options.early_exit = false;
  const CollisionPredictor full(*cell.transitions, cell.robot, cell.plan, options);
  options.early_exit = true;
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> px(1.0, 3.0), py(0.5, 2.5), v(-1.2, 1.2), t(0, 60);
  int tested = 0;
  for (int trial = 0; trial < 120 && tested < 40; ++trial) {
    const auto s = cell_state_of(*cell.transitions, px(rng), py(rng), v(rng), v(rng));
    const double t0 = t(rng);
    const auto b = full.predict(s, t0);
    const double answer = b.bad + b.truncation;
    if (answer < 1e-6 || answer > 0.999) continue;
    ++tested;
    options.halt_threshold = answer * (1 + 1e-9);
    const auto above =
        CollisionPredictor(*cell.transitions, cell.robot, cell.plan, options).predict(s, t0);
    EXPECT_FALSE(above.halt) << trial << " " << answer;
    options.halt_threshold = answer * (1 - 1e-9);
    const auto below =
        CollisionPredictor(*cell.transitions, cell.robot, cell.plan, options).predict(s, t0);
    EXPECT_TRUE(below.halt) << trial << " " << answer;
  }
  EXPECT_GE(tested, 20);
}

INSTANTIATE_TEST_SUITE_P(Horizons, EarlyExitAtTheAnswer, ::testing::Values(2u, 3u, 4u));

TEST(PredictorOnAbstraction, RowSumsLeaveOutAPersonMovingWithTheArm) {
  // Mid fast move, a person on the link moving exactly with it: the cells around are occupied
  // but slow, so the impact probability is below the occupancy alone (threshold 0), and the
  // row sums subtract exactly the slow cells.
  ShoeCell cell;
  const workcell::PlanSegment* fast = nullptr;
  for (const auto& seg : cell.plan.segments())
    if (seg.fast && seg.duration > 1.5) {
      fast = &seg;
      break;
    }
  ASSERT_NE(fast, nullptr);
  const double t0 = fast->start + fast->duration / 2;
  const auto pose = cell.plan.pose(t0);
  const auto rates = cell.plan.velocity(t0);
  const Eigen::Vector2d u(std::cos(pose.theta), std::sin(pose.theta)), n(-u.y(), u.x());
  const Eigen::Vector2d p = cell.robot.geometry().base + 0.8 * pose.rho * u;
  const Eigen::Vector2d v = 0.8 * (rates.rho * u + pose.rho * rates.theta * n);
  ASSERT_GT(v.norm(), 0.5) << v.norm();  // the arm does move fast there
  const auto s = cell_state_of(*cell.transitions, p.x(), p.y(), v.x(), v.y());
  PredictorOptions options;
  options.steps = cell.scenario.steps();
  options.early_exit = false;
  // Below the arm's 1.3 m/s there (a person standing in its way is bad), above what the 10 cm
  // cells' discretisation and one step of the person's acceleration add to the difference.
  options.relspeed_threshold = 0.9;
  const auto with_speed =
      CollisionPredictor(*cell.transitions, cell.robot, cell.plan, options).predict(s, t0);
  expect_same_as_successor_by_successor(cell, options, s, t0);
  options.relspeed_threshold = -1;  // every occupied cell is bad
  const auto occupancy =
      CollisionPredictor(*cell.transitions, cell.robot, cell.plan, options).predict(s, t0);
  EXPECT_LT(with_speed.bad, occupancy.bad - 0.01) << with_speed.bad << " " << occupancy.bad;
  EXPECT_GT(with_speed.bad, 0.01);  // the cells are occupied and some successors are fast
}

// What a GO commits to (issue 12): the plan until the next decision acts, then the brake, over
// m = 5 steps, swept occupancy, impact = a link point faster than 0.25 m/s at the contact.
TEST(PredictorOnAbstraction, EqualsTheGeneralPathForWhatAGoCommitsTo) {
  ShoeCell cell(1, 1, false);
  ASSERT_EQ(cell.scenario.steps(), 5u);
  EXPECT_GE(compare_with_general_path(cell, 5, 61), 2);
  EXPECT_GE(compare_with_general_path(cell, 3, 62, 3), 1);
  ShoeCell coarse(2, 2, false);
  EXPECT_GE(compare_with_general_path(coarse, 3, 63), 1);
}

TEST(PredictorOnAbstraction, EarlyExitNeverChangesTheVerdictOfAGo) {
  ShoeCell cell(1, 1, false);
  const auto c = compare_early_exit(cell, predictor_options(cell.scenario), 71, 60);
  EXPECT_GT(c.halts, c.n / 20);
  EXPECT_LT(c.halts, c.n - c.n / 20);
}

TEST(PredictorOnAbstraction, DroppingLightStatesNeverFlipsTheExactVerdict) {
  // Thresholds a hair above and below each state's exact bad + truncation, where a bound that
  // is off by a little flips the verdict; pruned runs at three floors must agree (and say
  // when they had to re-run exactly).
  ShoeCell cell(1, 1, false);
  PredictorOptions options = predictor_options(cell.scenario);
  options.early_exit = false;
  const CollisionPredictor exact(*cell.transitions, cell.robot, cell.plan, options);
  std::mt19937_64 rng(81);
  std::uniform_real_distribution<double> px(1.0, 3.0), py(0.5, 2.5), v(-1.2, 1.2), t(0, 60);
  int tested = 0, refined = 0, dropped = 0;
  for (int trial = 0; trial < 200 && tested < 25; ++trial) {
    const auto s = cell_state_of(*cell.transitions, px(rng), py(rng), v(rng), v(rng));
    double t0 = t(rng);
    while (!cell.plan.segment_at(t0 + 0.5).moving) t0 = t(rng);
    const auto e = exact.predict(s, t0);
    const double answer = e.bad + e.truncation;
    if (answer < 1e-6 || answer > 0.999) continue;
    ++tested;
    for (const double fraction : {0.01, 0.1, 0.5})
      for (const bool early : {false, true})
        for (const double theta : {answer * (1 + 1e-9), answer * (1 - 1e-9), 2 * answer}) {
          PredictorOptions o = options;
          o.drop_fraction = fraction;
          o.early_exit = early;
          o.halt_threshold = theta;
          const auto p =
              CollisionPredictor(*cell.transitions, cell.robot, cell.plan, o).predict(s, t0);
          EXPECT_EQ(p.halt, answer >= theta) << trial << " " << fraction << " " << theta;
          EXPECT_LE(p.bad, e.bad + 1e-14);
          EXPECT_GE(p.upper() + 1e-14, answer);
          refined += p.refined;
          dropped += p.dropped > 0;
        }
  }
  EXPECT_GE(tested, 15);
  EXPECT_GT(dropped, 20);  // the floors did drop states
  EXPECT_GT(refined, 5);   // and some verdicts needed the exact re-run
}

/// The first segment of `plan` after plan time `after` that satisfies `pred`.
template <class Pred>
const workcell::PlanSegment* find_segment(const workcell::Plan& plan, double after, Pred pred) {
  for (const auto& seg : plan.segments())
    if (seg.start >= after && pred(seg)) return &seg;
  return nullptr;
}

TEST(PredictorOnAbstraction, StandingStillByAStoppedArmIsGo) {
  ShoeCell cell(1, 1, false);
  const PredictorOptions options = predictor_options(cell.scenario);
  const CollisionPredictor predictor(*cell.transitions, cell.robot, cell.plan, options);
  // Mid "glue press" (10-15 s): the arm rests at the glue station for the whole horizon.
  const auto* press = find_segment(
      cell.plan, 0, [](const workcell::PlanSegment& s) { return !s.moving && s.duration >= 10; });
  ASSERT_NE(press, nullptr);
  const double t0 = press->start + 2;
  const auto q = cell.plan.pose(t0);
  const Eigen::Vector2d u(std::cos(q.theta), std::sin(q.theta));
  // On the link itself, and just beside it.
  for (const double side : {0.0, 0.3}) {
    const Eigen::Vector2d p =
        cell.robot.geometry().base + 0.7 * q.rho * u + side * Eigen::Vector2d(-u.y(), u.x());
    const auto s = cell_state_of(*cell.transitions, p.x(), p.y(), 0, 0);
    const auto r = predictor.predict(s, t0);
    EXPECT_FALSE(r.halt) << side << ": [" << r.bad << ", " << r.upper() << "]";
    EXPECT_EQ(r.bad, 0) << side;
  }
}

TEST(PredictorOnAbstraction, StandingWhereTheBrakingArmWillSweepIsHalt) {
  ShoeCell cell(1, 1, false);
  const PredictorOptions options = predictor_options(cell.scenario);
  const CollisionPredictor predictor(*cell.transitions, cell.robot, cell.plan, options);
  // 50 ms before the fast move conveyor (180°) -> laser_in (90°) starts: a GO lets it run
  // 0.43 s and then brake for 1 s, 0.88 s of the move's plan, about 55° of the turn. A person
  // standing still 35° into the turn, 1 m from the base, is swept through while braking.
  const auto* move = find_segment(cell.plan, 0, [](const workcell::PlanSegment& s) {
    return s.fast && s.from.theta > s.to.theta + 1;
  });
  ASSERT_NE(move, nullptr);
  const double t0 = move->start - 0.05;
  const double angle = move->from.theta - 35 * std::numbers::pi / 180;
  const Eigen::Vector2d p =
      cell.robot.geometry().base + 1.0 * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  const auto s = cell_state_of(*cell.transitions, p.x(), p.y(), 0, 0);
  const auto r = predictor.predict(s, t0);
  EXPECT_TRUE(r.halt) << "[" << r.bad << ", " << r.upper() << "]";
  EXPECT_GT(r.bad, 0.5);
  // Standing 85° away (30° beyond where the brake ends): the arm never gets there. Without
  // the in-step rule 0.52 m of arc less the inflation (0.31 m) clears it.
  auto far_point = [&](double deg) {
    const double far = move->from.theta - deg * std::numbers::pi / 180;
    const Eigen::Vector2d p2 =
        cell.robot.geometry().base + 1.0 * Eigen::Vector2d(std::cos(far), std::sin(far));
    return cell_state_of(*cell.transitions, p2.x(), p2.y(), 0, 0);
  };
  PredictorOptions cells_only = options;
  cells_only.in_step = false;
  const auto r2 = CollisionPredictor(*cell.transitions, cell.robot, cell.plan, cells_only)
                      .predict(far_point(85), t0);
  EXPECT_FALSE(r2.halt) << "[" << r2.bad << ", " << r2.upper() << "]";
  // The in-step rule widens a standing person's cell (at 10 cm by 2 cells: half a cell and
  // half a velocity cell ×Δt, 0.15 m per axis, and the bend), which the clearance left 85°
  // to 100° away does not absorb: the sweep's moving cells of the 4th step (the arm braking
  // through 132°..124°) reach cell (19, 22), two cells from the person's (21, 24) at 100°, so
  // a person staying there is bad at step 5 (P ≈ 0.92 from 85° to 100°, 0.04 at 105°).
  const auto r3 = predictor.predict(far_point(110), t0);
  EXPECT_FALSE(r3.halt) << "[" << r3.bad << ", " << r3.upper() << "]";
}

TEST(PredictorOnAbstraction, AFirstSightingIsJudgedAtEveryVelocity) {
  // No velocity yet: HALT iff, walking straight at up to 2.5 m/s, the person could touch the
  // arm while it moves within the horizon.
  ShoeCell cell(1, 1, false);
  const CollisionPredictor predictor(*cell.transitions, cell.robot, cell.plan,
                                     predictor_options(cell.scenario));
  const auto* move = find_segment(cell.plan, 0, [](const workcell::PlanSegment& s) {
    return s.fast && s.from.theta > s.to.theta + 1;
  });
  const auto* press = find_segment(
      cell.plan, 0, [](const workcell::PlanSegment& s) { return !s.moving && s.duration >= 10; });
  ASSERT_TRUE(move && press);
  const Eigen::Vector2d base = cell.robot.geometry().base;
  const workcell::RobotState before{move->start - 0.05, 1, false};
  // 3 m from the base (1.3 m from the inflated tip): reachable in 0.5 s at 2.5 m/s.
  EXPECT_TRUE(predictor.may_reach(base + Eigen::Vector2d(-3.0, 0), 2.5, before));
  // 10 m away: no.
  EXPECT_FALSE(predictor.may_reach(base + Eigen::Vector2d(-10.0, 0), 2.5, before));
  // Standing still (speed 0) far enough from the sweep: no.
  EXPECT_FALSE(predictor.may_reach(base + Eigen::Vector2d(0, -3.0), 0.0, before));
  // The arm rests through the whole horizon (mid glue press): nobody can be hit by it moving.
  const workcell::RobotState resting{press->start + 2, 1, false};
  EXPECT_FALSE(predictor.may_reach(base + Eigen::Vector2d(0.5, 0), 2.5, resting));
  // A halted robot at rest, resuming: it moves again within the horizon.
  const workcell::RobotState halted{move->start + 0.5, 0, true};
  EXPECT_TRUE(predictor.may_reach(base + Eigen::Vector2d(-2.0, 0.5), 2.5, halted));
}

}  // namespace
}  // namespace hrisk::workcell
