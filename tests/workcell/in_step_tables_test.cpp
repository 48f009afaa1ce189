// The in-step rule from tables (PredictorOptions::in_step_tables): the segment test by the
// precomputed rows of each velocity cell's segment, moved by P, gives segment_meets' answer;
// and the predictions are the ones of the segment-by-segment reference, field for field.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "tests/support/shoe_cell.hpp"
#include "workcell/collision_predictor.hpp"
#include "workcell/occupancy.hpp"
#include "workcell/robot_environment.hpp"

namespace hrisk::workcell {
namespace {

/// segment_meets as it was written when the in-step rule came (commit e99587f), kept as the
/// reference for its refactoring into segment_rows.
bool reference_segment_meets(const CellSet& cells, const Eigen::Vector2d& a,
                             const Eigen::Vector2d& b, double dx) {
  if (cells.empty()) return false;
  constexpr double guard = 1e-9;
  const double y_lo = std::min(a.y(), b.y()) - guard, y_hi = std::max(a.y(), b.y()) + guard;
  const int j0 = std::max(static_cast<int>(std::ceil(y_lo / dx - 1)), cells.row_min());
  const int j1 = std::min(static_cast<int>(std::floor(y_hi / dx)), cells.row_max());
  const double x_lo = std::min(a.x(), b.x()) - guard, x_hi = std::max(a.x(), b.x()) + guard;
  const double ddy = b.y() - a.y();
  for (int j = j0; j <= j1; ++j) {
    const auto row = cells.row(j);
    if (row.empty()) continue;
    double lo = x_lo, hi = x_hi;
    if (ddy != 0) {
      double t0 = (j * dx - guard - a.y()) / ddy, t1 = ((j + 1) * dx + guard - a.y()) / ddy;
      if (t0 > t1) std::swap(t0, t1);
      t0 = std::max(t0, 0.0), t1 = std::min(t1, 1.0);
      const double xa = a.x() + t0 * (b.x() - a.x()), xb = a.x() + t1 * (b.x() - a.x());
      lo = std::max(x_lo, std::min(xa, xb) - guard), hi = std::min(x_hi, std::max(xa, xb) + guard);
    }
    const int i0 = static_cast<int>(std::ceil(lo / dx - 1)),
              i1 = static_cast<int>(std::floor(hi / dx));
    for (const auto& iv : row)
      if (iv.lo <= i1 && iv.hi >= i0) return true;
  }
  return false;
}

/// A random blob of cells around (cx, cy): a few capsules, as a sweep looks.
CellSet random_cells(std::mt19937_64& rng, double dx, double cx, double cy) {
  std::uniform_real_distribution<double> u(-1, 1);
  CellSet out;
  for (int i = 0; i < 3; ++i)
    out = out.united(capsule_cells({cx + 0.5 * u(rng), cy + 0.5 * u(rng)},
                                   {cx + 0.5 * u(rng), cy + 0.5 * u(rng)}, 0.1 + 0.1 * u(rng), dx));
  return dilated(out, 2);
}

TEST(InStepTables, SegmentMeetsIsTheReferenceAndItsRows) {
  std::mt19937_64 rng(24);
  std::uniform_real_distribution<double> u(0, 1);
  int met = 0;
  for (const double dx : {0.02, 0.05, 0.10}) {
    const double dv = dx / 0.33;
    for (int set = 0; set < 40; ++set) {
      const double cx = 40 * u(rng), cy = 40 * u(rng);
      const CellSet cells = random_cells(rng, dx, cx, cy);
      for (int s = 0; s < 2000; ++s) {
        // Cell-centre segments as the in-step rule makes them, and arbitrary ones.
        const Cell p = cell_of(cx + 3 * (u(rng) - 0.5), cy + 3 * (u(rng) - 0.5), dx);
        const int vx = static_cast<int>(std::floor(80 * u(rng))) - 40;
        const int vy = static_cast<int>(std::floor(80 * u(rng))) - 40;
        auto [a, b] = in_step_segment(p, {vx * dv, vy * dv}, 0.33, dx);
        if (s % 4 == 3)
          a = {cx + 2 * (u(rng) - 0.5), cy + 2 * (u(rng) - 0.5)},
          b = {cx + 2 * (u(rng) - 0.5), cy + 2 * (u(rng) - 0.5)};
        const bool want = reference_segment_meets(cells, a, b, dx);
        ASSERT_EQ(segment_meets(cells, a, b, dx), want);
        bool in_rows = false;
        for (const auto& r : segment_rows(a, b, dx))
          for (int i = r.lo; i <= r.hi && !in_rows; ++i) in_rows = cells.contains(i, r.j);
        ASSERT_EQ(in_rows, want);
        met += want;
      }
    }
  }
  EXPECT_GT(met, 10000);
}

TEST(InStepTables, EverySegmentShapeMovesExactlyWithItsCell) {
  // What CollisionPredictor::Tables relies on: on the paper's grid and on coarser velocity
  // cells, every velocity cell's segment is certain (the same rows at a quarter and at four
  // times the guard), and its rows at P are the rows at 0 moved by P, far out too.
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> cell(-30000, 30000);
  for (const double dx : {0.02, 0.05, 0.10})
    for (const double factor : {1.0, 2.0}) {
      const double dt = 0.33, dv = factor * dx / dt;
      const int nv = static_cast<int>(std::ceil(2.5 / dv)) + 1;
      for (int vx = -nv; vx <= nv; ++vx)
        for (int vy = -nv; vy <= nv; ++vy) {
          const Eigen::Vector2d v(vx * dv, vy * dv);
          const auto [a, b] = in_step_segment({0, 0}, v, dt, dx);
          const auto rows = segment_rows(a, b, dx);
          ASSERT_EQ(rows, segment_rows(a, b, dx, 0.25e-9)) << dx << " " << vx << " " << vy;
          ASSERT_EQ(rows, segment_rows(a, b, dx, 4e-9)) << dx << " " << vx << " " << vy;
          for (const auto& r : rows) ASSERT_LE(r.lo, r.hi);
          for (int s = 0; s < 8; ++s) {
            const Cell p{s == 0 ? 32000 : cell(rng), s == 0 ? -32000 : cell(rng)};
            const auto [pa, pb] = in_step_segment(p, v, dt, dx);
            auto moved = rows;
            for (auto& r : moved) r = {r.j + p.j, r.lo + p.i, r.hi + p.i};
            ASSERT_EQ(segment_rows(pa, pb, dx), moved) << dx << " " << vx << " " << vy;
          }
        }
    }
}

/// Random states near the arm at random plan times and robot states: the predictions with the
/// tables and with the segment-by-segment reference are the same, field for field.
void expect_same_predictions(const testing::ShoeCell& cell, bool early_exit, int states,
                             std::uint64_t seed) {
  PredictorOptions fast = predictor_options(cell.scenario);
  ASSERT_TRUE(fast.in_step && fast.swept);
  fast.early_exit = early_exit;
  PredictorOptions reference = fast;
  reference.in_step_tables = false;
  const CollisionPredictor with(*cell.transitions, cell.robot, cell.plan, fast);
  const CollisionPredictor without(with, reference);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const Eigen::Vector2d base = cell.robot.geometry().base;
  int bad = 0, halts = 0;
  for (int i = 0; i < states; ++i) {
    const double r = 0.2 + 2.0 * u(rng), phi = 6.283185307179586 * u(rng);
    const double speed = 2.2 * u(rng), heading = 6.283185307179586 * u(rng);
    const HumanState h{base.x() + r * std::cos(phi), base.y() + r * std::sin(phi),
                       speed * std::cos(heading),    speed * std::sin(heading),
                       2 * (u(rng) - 0.5),           2 * (u(rng) - 0.5)};
    const RobotState robot{u(rng) * (cell.plan.duration() - 10), i % 3 == 0 ? 0.6 : 1.0,
                           i % 3 == 1};
    const Prediction a = with.predict(h, robot), b = without.predict(h, robot);
    SCOPED_TRACE("state " + std::to_string(i));
    ASSERT_EQ(a.status, b.status);
    EXPECT_EQ(a.bad, b.bad);
    EXPECT_EQ(a.safe, b.safe);
    EXPECT_EQ(a.truncation, b.truncation);
    EXPECT_EQ(a.undecided, b.undecided);
    EXPECT_EQ(a.dropped, b.dropped);
    EXPECT_EQ(a.halt, b.halt);
    EXPECT_EQ(a.decided_by, b.decided_by);
    EXPECT_EQ(a.steps_run, b.steps_run);
    EXPECT_EQ(a.states_touched, b.states_touched);
    EXPECT_EQ(a.stopped_early, b.stopped_early);
    bad += a.bad > 0;
    halts += a.halt;
  }
  // The population must exercise the rule: many states with some bad mass, some halts.
  EXPECT_GT(bad, states / 10);
  EXPECT_GT(halts, states / 50);
}

TEST(InStepTables, PredictionsEqualTheSegmentBySegmentReferenceAt10cm) {
  const testing::ShoeCell cell(1, 1, false);
  expect_same_predictions(cell, true, 3000, 1);
  expect_same_predictions(cell, false, 1000, 2);
}

TEST(InStepTables, PredictionsEqualTheSegmentBySegmentReferenceAt5cm) {
  const testing::ShoeCell cell(1, 1, false, 0.05);
  expect_same_predictions(cell, true, 3000, 3);
  expect_same_predictions(cell, false, 300, 4);
}

TEST(InStepTables, PredictionsEqualTheSegmentBySegmentReferenceOnCoarseVelocityCells) {
  // dv = 2 dx / dt: the successors' dp differ from V', the last step goes successor by
  // successor and the segments start between cells.
  const testing::ShoeCell cell(2, 1, false);
  expect_same_predictions(cell, true, 2000, 5);
  expect_same_predictions(cell, false, 500, 6);
}

}  // namespace
}  // namespace hrisk::workcell
