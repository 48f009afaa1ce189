#include "workcell/collision_predictor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "tests/support/check_text.hpp"
#include "tests/support/jitter_kernel.hpp"
#include "workcell/robot_environment.hpp"

namespace hrisk::workcell {
namespace {
using namespace hrisk::models;   // NOLINT: the DTMC types the cell is tested on
using namespace hrisk::checker;  // NOLINT

constexpr double pi = std::numbers::pi;

using testing::JitterKernel;

workcell::TaskProgram two_stations() {
  workcell::TaskProgram p;
  p.stations = {{"a", {0, 1.0}}, {"b", {pi / 2, 1.0}}};
  p.limits = {{pi / 2, pi}, {0.5, 1.0}};
  p.phases = {{workcell::Phase::Kind::dwell, "pick", 0, workcell::SpeedClass::slow, 1.0, 3.0},
              {workcell::Phase::Kind::move, "go", 1, workcell::SpeedClass::fast, 0, 0},
              {workcell::Phase::Kind::dwell, "work", 0, workcell::SpeedClass::slow, 2.0, 2.0},
              {workcell::Phase::Kind::move, "back", 0, workcell::SpeedClass::slow, 0, 0}};
  return p;
}

struct Cell {
  workcell::PlanarRobot robot{workcell::RobotGeometry{Eigen::Vector2d(0, 0), 0.1, 0.2, 1.5}, 0.2};
  workcell::Plan plan = workcell::realize(two_stations(), 7, 60);
  /// Start and duration of the first fast move.
  std::pair<double, double> fast_move() const {
    for (const auto& s : plan.segments())
      if (s.fast) return {s.start, s.duration};
    return {0, 0};
  }
};

TEST(CollisionPredictor, StandingStillFarAwayIsSafeAtStepZero) {
  Cell cell;
  JitterKernel kernel(0.1, 10);
  CollisionPredictor predictor(kernel, cell.robot, cell.plan, {});
  auto p = predictor.predict(cell_state_of(kernel, 5, 5, 0, 0), 0);
  EXPECT_EQ(p.bad, 0);
  EXPECT_EQ(p.safe, 1);
  EXPECT_FALSE(p.halt);
  EXPECT_EQ(p.steps_run, 0u);
  EXPECT_EQ(p.states_touched, 1u);
}

TEST(CollisionPredictor, HumanInTheFastPathHaltsBeforeTheHorizon) {
  Cell cell;
  JitterKernel kernel(0.02, 10);
  const auto [start, duration] = cell.fast_move();
  ASSERT_GT(duration, 0);
  // The link sweeps 0 -> 90 degrees; a person standing at 45 degrees, 0.9 m from the base, is
  // hit around the middle of the move: start predicting two steps before.
  const double t0 = start + duration / 2 - 2 * 0.33;
  CollisionPredictor predictor(kernel, cell.robot, cell.plan, {});
  auto p = predictor.predict(
      cell_state_of(kernel, 0.9 * std::cos(pi / 4), 0.9 * std::sin(pi / 4), 0, 0), t0);
  EXPECT_TRUE(p.halt);
  EXPECT_GT(p.bad, 0.8);
  EXPECT_LT(p.steps_run, 3u);
  EXPECT_EQ(p.decided_by, "threshold reached");
  // Without early exit: the same verdict, a final probability near 1, all steps run.
  auto options = predictor.options();
  options.early_exit = false;
  auto full =
      CollisionPredictor(kernel, cell.robot, cell.plan, options)
          .predict(cell_state_of(kernel, 0.9 * std::cos(pi / 4), 0.9 * std::sin(pi / 4), 0, 0), t0);
  EXPECT_TRUE(full.halt);
  EXPECT_GE(full.bad, p.bad);
  EXPECT_NEAR(full.bad + full.safe + full.truncation, 1.0, 1e-12);
}

TEST(CollisionPredictor, EarlyExitAndSafeAbsorptionNeverChangeTheAnswer) {
  Cell cell;
  JitterKernel kernel(0.08, 8);
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> pos(-1.8, 1.8), vel(-1.2, 1.2), time(0, 30);
  PredictorOptions fast, no_exit, plain;
  no_exit.early_exit = false;
  plain.early_exit = false;
  plain.safe_absorption = false;
  CollisionPredictor p_fast(kernel, cell.robot, cell.plan, fast);
  CollisionPredictor p_no_exit(kernel, cell.robot, cell.plan, no_exit);
  CollisionPredictor p_plain(kernel, cell.robot, cell.plan, plain);
  int halts = 0, early = 0;
  for (int i = 0; i < 400; ++i) {
    const auto s = cell_state_of(kernel, pos(rng), pos(rng), vel(rng), vel(rng));
    const double t0 = time(rng);
    auto a = p_fast.predict(s, t0), b = p_no_exit.predict(s, t0), c = p_plain.predict(s, t0);
    ASSERT_EQ(a.halt, b.halt) << i;
    EXPECT_LE(a.bad, b.bad + 1e-15);
    EXPECT_LE(b.bad, a.upper() + 1e-15);
    // Safe absorption drops only mass that can never become bad.
    EXPECT_NEAR(b.bad, c.bad, 1e-14) << i;
    EXPECT_NEAR(b.bad + b.safe + b.truncation, 1.0, 1e-12);
    EXPECT_LE(a.states_touched, c.states_touched);
    halts += a.halt;
    early += a.steps_run < 3;
  }
  EXPECT_GT(halts, 5);  // the sample covers both verdicts
  EXPECT_LT(halts, 395);
  EXPECT_GT(early, 100);
}

/// The general path on the same chain: the states reachable within m steps as an explicit
/// DTMC (variables x, y, vx, vy at cell centres), the robot plan as the environment, and
/// P=? [ F<=m "impact" ] through the property language and the checker.
TEST(CollisionPredictor, EqualsTheGeneralPathOnTheLocalDtmc) {
  Cell cell;
  JitterKernel kernel(0.1, 10);
  const std::size_t m = 3;
  const auto [start, duration] = cell.fast_move();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> pos(-0.3, 1.3), vel(-0.8, 0.8);
  for (int trial = 0; trial < 12; ++trial) {
    const auto s0 = cell_state_of(kernel, pos(rng), pos(rng), vel(rng), vel(rng));
    const double t0 = start + (trial % 4) * 0.3;
    // Breadth-first over (state, depth); horizon states absorb; truncation goes to a sink.
    std::map<std::tuple<int, int, int, int, int, int>, std::size_t> index;
    std::vector<models::CellState> states{s0};
    std::vector<std::size_t> depth{0};
    index[{s0.px, s0.py, s0.vx, s0.vy, s0.ax, s0.ay}] = 0;
    std::vector<std::vector<std::pair<std::size_t, double>>> rows;
    std::vector<double> sink_mass;
    for (std::size_t i = 0; i < states.size(); ++i) {
      rows.emplace_back();
      sink_mass.push_back(0);
      if (depth[i] == m) continue;
      double eps = 0;
      const auto s = states[i];
      const auto succ = kernel.successors(s.vx, s.vy, kernel.class_of(s.vx, s.vy, s.ax, s.ay), eps);
      sink_mass[i] = eps;
      for (const auto& a : succ) {
        models::CellState t{
            s.px + s.vx + a.ax, s.py + s.vy + a.ay, s.vx + a.ax, s.vy + a.ay, a.ax, a.ay};
        auto [it, fresh] = index.try_emplace({t.px, t.py, t.vx, t.vy, t.ax, t.ay}, states.size());
        if (fresh) {
          states.push_back(t);
          depth.push_back(depth[i] + 1);
        }
        rows[i].emplace_back(it->second, a.probability);
      }
    }
    const std::size_t n = states.size() + 1, sink = states.size();
    models::DtmcBuilder b(n);
    models::StateVariable x{"x", models::StateVariable::Type::real, {}}, y = x, vx = x, vy = x;
    y.name = "y";
    vx.name = "vx";
    vy.name = "vy";
    for (std::size_t i = 0; i < states.size(); ++i) {
      if (rows[i].empty() && sink_mass[i] == 0) b.add_transition(i, i, 1.0);
      for (auto [j, p] : rows[i]) b.add_transition(i, j, p);
      if (sink_mass[i] > 0) b.add_transition(i, sink, sink_mass[i]);
      x.values.push_back((states[i].px + 0.5) * kernel.dx());
      y.values.push_back((states[i].py + 0.5) * kernel.dx());
      vx.values.push_back(states[i].vx * kernel.dv());
      vy.values.push_back(states[i].vy * kernel.dv());
    }
    b.add_transition(sink, sink, 1.0);
    for (auto* v : {&x, &y, &vx, &vy}) v->values.push_back(1e6);  // far away: never occupied
    b.add_variable(x);
    b.add_variable(y);
    b.add_variable(vx);
    b.add_variable(vy);
    b.set_initial_states({0});
    std::vector<models::BuildProblem> problems;
    auto local = std::move(b).build({1e-9, true}, problems);
    ASSERT_TRUE(local) << problems.front().message;
    std::string error;
    workcell::HumanStates humans{x.values, y.values, vx.values, vy.values};
    workcell::RobotEnvironment env(cell.robot, workcell::RobotMotion::plan_only(cell.plan, t0),
                                   humans, {kernel.dx(), kernel.dt(), false, 0});
    auto general = testing::check_text(
        "label \"impact\" = occupied & relspeed > 0.25; P=? [ F<=3 \"impact\" ]", *local, &env);
    ASSERT_TRUE(general.error.empty()) << general.error;
    PredictorOptions options;
    options.early_exit = false;
    auto fast = CollisionPredictor(kernel, cell.robot, cell.plan, options).predict(s0, t0);
    EXPECT_NEAR(fast.bad, general.value, 1e-14) << trial;
  }
}

}  // namespace
}  // namespace hrisk::workcell

// The real-time path cannot throw: every state it cannot represent is a HALT with a status.
namespace hrisk::workcell {
namespace {
using namespace hrisk::models;   // NOLINT: the DTMC types the cell is tested on
using namespace hrisk::checker;  // NOLINT

static_assert(noexcept(std::declval<const CollisionPredictor&>().predict(
    std::declval<const models::CellState&>(), 0.0)));
static_assert(noexcept(std::declval<const CollisionPredictor&>().predict(
    std::declval<const HumanState&>(), std::declval<const workcell::RobotState&>())));

void expect_cannot_predict(const Prediction& p, PredictionStatus status, const std::string& words) {
  EXPECT_EQ(p.status, status) << to_string(p.status) << ": " << p.decided_by;
  EXPECT_TRUE(p.halt);
  EXPECT_EQ(p.bad, 0);
  EXPECT_EQ(p.upper(), 1);  // nothing known: the bounds [0, 1]
  EXPECT_NE(p.decided_by.find(words), std::string::npos) << p.decided_by;
}

TEST(CollisionPredictorStatus, StatesItCannotRepresentAreHaltsWithTheReason) {
  Cell cell;
  JitterKernel kernel(0.1, 10);  // |V| <= 10 cells of 0.1 / 0.33 m/s: 3.03 m/s per axis
  CollisionPredictor predictor(kernel, cell.robot, cell.plan, {});
  const workcell::RobotState at_start{1.0, 1, false};
  using S = PredictionStatus;
  // A tracker jump: 20 m/s. It used to throw out of the propagation's packing.
  expect_cannot_predict(predictor.predict(HumanState{1, 1, 20, 0}, at_start),
                        S::outside_velocity_range, "beyond the abstraction's range of ±3.03");
  expect_cannot_predict(predictor.predict(models::CellState{0, 0, 11, 0, 0, 0}, 1.0),
                        S::outside_velocity_range, "velocity (3.3");
  expect_cannot_predict(predictor.predict(HumanState{1e9, 1, 0, 0}, at_start), S::outside_grid,
                        "beyond the predictor's grid");
  expect_cannot_predict(predictor.predict(HumanState{1, 1, std::nan(""), 0}, at_start),
                        S::not_finite, "not a finite number");
  expect_cannot_predict(
      predictor.predict(HumanState{1, 1, 0, 0, 0, std::numeric_limits<double>::infinity()},
                        at_start),
      S::not_finite, "not a finite number");
  const HumanState still{3, 3, 0, 0};
  expect_cannot_predict(predictor.predict(still, workcell::RobotState{-1, 1, false}),
                        S::beyond_plan, "outside the plan");
  expect_cannot_predict(predictor.predict(still, workcell::RobotState{1e12, 1, false}),
                        S::beyond_plan, "outside the plan");
  expect_cannot_predict(predictor.predict(still, workcell::RobotState{std::nan(""), 1, false}),
                        S::not_finite, "plan time");
  const auto cs = cell_state_of(kernel, 3, 3, 0, 0);
  expect_cannot_predict(predictor.predict({{cs, 0.7}, {cs, 0.7}}, 1.0), S::bad_distribution,
                        "summing to 1.4");
  expect_cannot_predict(predictor.predict({{cs, -0.5}, {cs, 1.0}}, 1.0), S::bad_distribution,
                        "negative");
  expect_cannot_predict(predictor.predict({{cs, std::nan("")}}, 1.0), S::not_finite, "weight");
  expect_cannot_predict(predictor.predict(std::vector<std::pair<models::CellState, double>>{}, 1.0),
                        S::bad_distribution, "no start state");
  // The edges of what it can represent are still predicted.
  const auto edge = predictor.predict(models::CellState{30, 30, 10, -10, 0, 0}, 1.0);
  EXPECT_EQ(edge.status, S::ok);
  EXPECT_EQ(predictor.predict(still, workcell::RobotState{cell.plan.duration(), 1, false}).status,
            S::ok);
  EXPECT_STREQ(to_string(S::outside_velocity_range), "outside the velocity range");
  // A committed trajectory must cover what the prediction reads: (m + 1)·dt of it here (the
  // plan question at full speed); the rest after its last sample is never assumed.
  const double read = predictor.plan_read(at_start);
  EXPECT_DOUBLE_EQ(read, predictor.horizon());
  workcell::Trajectory tr{0.01, {}};
  const int n = static_cast<int>(std::lround(read / tr.dt));  // n·dt = read: just covering
  for (int i = 0; i < n; ++i) tr.q.push_back(cell.plan.pose(1.0 + i * tr.dt));  // 10 ms short
  const workcell::Plan short_of = workcell::from_samples(tr, 0.25);
  expect_cannot_predict(predictor.predict(still, workcell::RobotState{0, 1, false, &short_of}),
                        S::beyond_plan, "the trajectory covers");
  tr.q.push_back(cell.plan.pose(1.0 + static_cast<double>(tr.q.size()) * tr.dt));
  const workcell::Plan covering = workcell::from_samples(tr, 0.25);
  EXPECT_EQ(predictor.predict(still, workcell::RobotState{0, 1, false, &covering}).status, S::ok);
  expect_cannot_predict(predictor.predict(still, workcell::RobotState{0.05, 1, false, &covering}),
                        S::beyond_plan, "the trajectory covers");
}

// Work that follows from the inputs is bounded: a prediction that would classify more states
// than the budget stops with a status (a horizon of 11 steps on the shoe cell's 5 cm grid
// used to take 30 s and 1 GB without a word).
TEST(CollisionPredictorStatus, APredictionOverItsBudgetIsAHaltWithTheReason) {
  Cell cell;
  JitterKernel kernel(0.1, 10);
  PredictorOptions options;
  options.steps = 6;
  options.early_exit = false;
  const auto start = cell_state_of(kernel, 0.9, 0.4, 0.3, 0.3);
  const auto full = CollisionPredictor(kernel, cell.robot, cell.plan, options).predict(start, 1.0);
  ASSERT_EQ(full.status, PredictionStatus::ok) << full.decided_by;
  ASSERT_GT(full.states_touched, 100u);
  options.max_work = full.states_touched / 2;
  const auto capped =
      CollisionPredictor(kernel, cell.robot, cell.plan, options).predict(start, 1.0);
  expect_cannot_predict(capped, PredictionStatus::over_budget, "more than");
  EXPECT_NE(capped.decided_by.find("over its 6 steps"), std::string::npos) << capped.decided_by;
  options.max_work = full.states_touched;  // exactly enough
  EXPECT_EQ(CollisionPredictor(kernel, cell.robot, cell.plan, options).predict(start, 1.0).bad,
            full.bad);
}

TEST(CollisionPredictorStatus, CellStateOfSaturatesInsteadOfOverflowing) {
  JitterKernel kernel(0.1, 10);
  const auto s = cell_state_of(kernel, 1e300, -1e300, std::nan(""), 1e20, -1e20, 0);
  EXPECT_EQ(s.px, 1 << 30);
  EXPECT_EQ(s.py, -(1 << 30));
  EXPECT_EQ(s.vx, 1 << 30);
  EXPECT_EQ(s.vy, 1 << 30);
  EXPECT_EQ(s.ax, -(1 << 30));
  EXPECT_EQ(s.ay, 0);
}

// A tracker's estimate with noise (DecisionOptions::tracker_sigma): the start distribution is
// the error's law pushed onto the grid. Its moments are the error model's (mean the estimate,
// velocity variance 2σ²/h², position–velocity covariance +σ²/h: the last sample's error is in
// both), up to the cells' rounding.
TEST(NoisyStart, IsTheTrackersErrorOnTheGridWithItsCorrelation) {
  JitterKernel kernel(0.05, 12);  // dx 0.1 m, dv = dx / dt
  const double dx = kernel.dx(), dv = kernel.dv(), h = 0.33, sigma = 0.08;
  const HumanState est{1.234, -0.56, 0.41, -0.2, 0, 0};
  const auto point = noisy_start(kernel, est, 0, h);
  ASSERT_EQ(point.size(), 1u);
  EXPECT_EQ(point[0].first, cell_state_of(kernel, est.x, est.y, est.vx, est.vy));
  EXPECT_EQ(point[0].second, 1.0);

  const auto start = noisy_start(kernel, est, sigma, h);
  ASSERT_GT(start.size(), 9u);
  double total = 0, mx = 0, mvx = 0, mvy = 0;
  for (const auto& [c, w] : start) {
    EXPECT_GT(w, 0);
    total += w;
    mx += w * (c.px + 0.5) * dx;
    mvx += w * c.vx * dv;
    mvy += w * c.vy * dv;
  }
  EXPECT_NEAR(total, 1, 1e-12);
  EXPECT_NEAR(mx, est.x, dx / 2);
  EXPECT_NEAR(mvx, est.vx, dv / 2);
  EXPECT_NEAR(mvy, est.vy, dv / 2);
  double var_v = 0, cov = 0;
  for (const auto& [c, w] : start) {
    var_v += w * (c.vx * dv - mvx) * (c.vx * dv - mvx);
    cov += w * ((c.px + 0.5) * dx - mx) * (c.vx * dv - mvx);
  }
  const double sv = std::sqrt(2.0) * sigma / h;  // 0.34 m/s against dv = 0.30
  EXPECT_NEAR(std::sqrt(var_v), sv, 0.5 * dv) << var_v;
  EXPECT_GT(cov, 0.25 * sigma * sigma / h) << cov;  // the same error moves both the same way
  // Distinct cells: equal cells are merged.
  for (std::size_t i = 0; i < start.size(); ++i)
    for (std::size_t j = i + 1; j < start.size(); ++j)
      EXPECT_FALSE(start[i].first == start[j].first);
}

TEST(NoisyStart, StaysInTheVelocityRangeAndLeavesARefusedPointAsItIs) {
  JitterKernel kernel(0.05, 4);
  const double top = 4 * kernel.dv();
  const auto edge = noisy_start(kernel, {1, 1, top, -top, 0, 0}, 0.1, 0.33);
  ASSERT_GT(edge.size(), 1u);
  for (const auto& [c, w] : edge) {
    EXPECT_LE(std::abs(c.vx), 4);
    EXPECT_LE(std::abs(c.vy), 4);
  }
  // Beyond the range already: the point, which predict() refuses with its status.
  const auto beyond = noisy_start(kernel, {1, 1, 3 * top, 0, 0, 0}, 0.1, 0.33);
  ASSERT_EQ(beyond.size(), 1u);
  Cell cell;
  CollisionPredictor predictor(kernel, cell.robot, cell.plan, {});
  EXPECT_EQ(predictor.predict(beyond, 0).status, PredictionStatus::outside_velocity_range);
  EXPECT_EQ(predictor.predict(edge, 0).status, PredictionStatus::ok);
  // Not numbers: never the point as if there were no noise, never a cell of a NaN.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const auto& [sigma, spacing] :
       {std::pair{nan, 0.33}, {inf, 0.33}, {-0.1, 0.33}, {0.1, 0.0}, {0.1, nan}}) {
    const auto none = noisy_start(kernel, {1, 1, 0, 0, 0, 0}, sigma, spacing);
    EXPECT_TRUE(none.empty()) << sigma << " " << spacing;
    EXPECT_EQ(predictor.predict(none, 0).status, PredictionStatus::bad_distribution);
  }
  const auto refused = noisy_start(kernel, {nan, 1, 0, 0, 0, 0}, 0.1, 0.33);
  ASSERT_EQ(refused.size(), 1u);
  EXPECT_NE(predictor.predict(refused, 0).status, PredictionStatus::ok);
}

}  // namespace
}  // namespace hrisk::workcell
