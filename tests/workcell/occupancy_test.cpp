// Occupancy is conservative: compared with a brute-force cell-by-cell distance check.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "workcell/occupancy.hpp"

namespace hrisk::workcell {
namespace {

constexpr double pi = std::numbers::pi;

// Distance from point p to the closed box [lo, hi].
double box_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& lo,
                    const Eigen::Vector2d& hi) {
  const double dx = std::max({lo.x() - p.x(), 0.0, p.x() - hi.x()});
  const double dy = std::max({lo.y() - p.y(), 0.0, p.y() - hi.y()});
  return std::hypot(dx, dy);
}

// Does the segment [a, b] meet the closed box? (Liang–Barsky clipping.)
bool segment_meets_box(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                       const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  double t0 = 0, t1 = 1;
  const Eigen::Vector2d d = b - a;
  for (int axis = 0; axis < 2; ++axis) {
    for (const auto& [p, q] :
         {std::pair{-d[axis], a[axis] - lo[axis]}, {d[axis], hi[axis] - a[axis]}}) {
      if (p == 0) {
        if (q < 0) return false;
      } else {
        const double r = q / p;
        if (p < 0)
          t0 = std::max(t0, r);
        else
          t1 = std::min(t1, r);
      }
    }
  }
  return t0 <= t1;
}

// Exact distance from the segment to the closed square of cell (i, j): 0 if they meet, else
// the least of endpoint-to-square and corner-to-segment distances.
double cell_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, int i, int j, double dx) {
  const Eigen::Vector2d lo(i * dx, j * dx), hi((i + 1) * dx, (j + 1) * dx);
  if (segment_meets_box(a, b, lo, hi)) return 0;
  double d = std::min(box_distance(a, lo, hi), box_distance(b, lo, hi));
  for (const Eigen::Vector2d& c :
       {lo, hi, Eigen::Vector2d(lo.x(), hi.y()), Eigen::Vector2d(hi.x(), lo.y())})
    d = std::min(d, segment_distance(c, a, b));
  return d;
}

TEST(Cells, Convention) {
  EXPECT_EQ(cell_of(0.0, 0.0, 0.05), (Cell{0, 0}));
  EXPECT_EQ(cell_of(0.049, 0.051, 0.05), (Cell{0, 1}));
  EXPECT_EQ(cell_of(-0.01, -0.06, 0.05), (Cell{-1, -2}));
  EXPECT_EQ(cell_of(0.1, 1.0, 0.5), (Cell{0, 2}));  // lower edges belong to the cell
  EXPECT_DOUBLE_EQ(cell_centre({2, -1}, 0.1).x(), 0.25);
  EXPECT_DOUBLE_EQ(cell_centre({2, -1}, 0.1).y(), -0.05);
}

TEST(CellSet, MergesRowsAndAnswersContains) {
  const CellSet s =
      CellSet::from_rows(-2, {{}, {{3, 5}, {0, 1}, {6, 7}}, {}, {{-4, -4}, {10, 12}}, {}});
  EXPECT_EQ(s.row_min(), -1);
  EXPECT_EQ(s.row_max(), 1);
  EXPECT_EQ(s.size(), 2u + 5 + 1 + 3);
  ASSERT_EQ(s.row(-1).size(), 2u);  // [0,1] and [3,7]: 3..5 and 6..7 are adjacent
  EXPECT_EQ(s.row(-1)[1].lo, 3);
  EXPECT_EQ(s.row(-1)[1].hi, 7);
  EXPECT_TRUE(s.contains(7, -1));
  EXPECT_FALSE(s.contains(2, -1));
  EXPECT_FALSE(s.contains(0, 0));
  EXPECT_TRUE(s.contains(-4, 1));
  EXPECT_TRUE(s.contains(11, 1));
  EXPECT_FALSE(s.contains(11, 2));
  EXPECT_FALSE(s.contains(11, -5));
  EXPECT_EQ(s.cells().size(), s.size());
  const CellSet u = s.united(CellSet::from_rows(1, {{{-3, 9}}}));
  EXPECT_EQ(u.row(1).size(), 1u);
  EXPECT_EQ(u.row(1)[0].lo, -4);
  EXPECT_EQ(u.row(1)[0].hi, 12);
  EXPECT_TRUE(CellSet().empty());
  EXPECT_FALSE(CellSet().contains(0, 0));
}

TEST(Occupancy, CapsuleByHand) {
  // A horizontal segment on a cell edge, radius 0 -> the two rows of touching cells.
  const CellSet s = capsule_cells({0.1, 0.2}, {0.3, 0.2}, 0, 0.1);
  EXPECT_EQ(s.row_min(), 1);
  EXPECT_EQ(s.row_max(), 2);
  for (int j : {1, 2}) {
    ASSERT_EQ(s.row(j).size(), 1u);
    EXPECT_EQ(s.row(j)[0].lo, 0);  // (0.1, 0.2) touches the corner of cell 0
    EXPECT_EQ(s.row(j)[0].hi, 3);
  }
  // A point with radius 0.5 around a cell centre: 3×3 cells of side 0.5.
  EXPECT_EQ(capsule_cells({0.25, 0.25}, {0.25, 0.25}, 0.49, 0.5).size(), 9u);
}

// brute ⊆ ours (conservative) and ours ⊆ {cells within radius + 1e-6} (tight), over random
// segments, radii and grid sizes.
TEST(Occupancy, MatchesBruteForceOverRandomPoses) {
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(0, 1);
  std::size_t checked = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const double dx = std::array{0.02, 0.05, 0.1, 0.37}[trial % 4];
    const Eigen::Vector2d a(4 * u(rng) - 2, 4 * u(rng) - 2);
    const double theta = 2 * pi * u(rng), rho = trial % 10 == 0 ? 0 : 1.5 * u(rng);
    const Eigen::Vector2d b = a + rho * Eigen::Vector2d(std::cos(theta), std::sin(theta));
    const double r = trial % 7 == 0 ? 0 : 0.4 * u(rng);
    const CellSet ours = capsule_cells(a, b, r, dx);
    const int i0 = static_cast<int>(std::floor((std::min(a.x(), b.x()) - r) / dx)) - 3;
    const int i1 = static_cast<int>(std::floor((std::max(a.x(), b.x()) + r) / dx)) + 3;
    const int j0 = static_cast<int>(std::floor((std::min(a.y(), b.y()) - r) / dx)) - 3;
    const int j1 = static_cast<int>(std::floor((std::max(a.y(), b.y()) + r) / dx)) + 3;
    std::size_t brute = 0;
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        const double d = cell_distance(a, b, i, j, dx);
        if (d <= r) {
          ++brute;
          ASSERT_TRUE(ours.contains(i, j))
              << "missed cell (" << i << ", " << j << ") trial " << trial;
        }
        if (ours.contains(i, j)) {
          ASSERT_LE(d, r + 1e-6) << "extra cell (" << i << ", " << j << ") trial " << trial;
        }
        ++checked;
      }
    }
    EXPECT_GE(ours.size(), brute);
    EXPECT_LE(ours.size(), brute + 2) << "trial " << trial;  // only exact ties may differ
    // Nothing outside the scanned box.
    for (const Cell& c : ours.cells()) {
      ASSERT_GE(c.i, i0);
      ASSERT_LE(c.i, i1);
      ASSERT_GE(c.j, j0);
      ASSERT_LE(c.j, j1);
    }
  }
  EXPECT_GT(checked, 100000u);
}

TEST(Occupancy, RobotPoseIsInflatedByWidthAndHumanRadius) {
  const PlanarRobot robot({{1.0, 1.0}, 0.1, 0, 2}, 0.2);  // inflation 0.25
  const CellSet s = occupancy(robot, {0, 1.0}, 0.05);
  const LinkSegment l = robot.link({0, 1.0});
  for (int j = 0; j < 60; ++j)
    for (int i = 0; i < 60; ++i) {
      // Grid-aligned values put some cells exactly at 0.25: those may go either way.
      const double d = cell_distance(l.base, l.tip, i, j, 0.05);
      if (d <= 0.25) {
        EXPECT_TRUE(s.contains(i, j)) << i << "," << j;
      }
      if (d > 0.25 + 1e-9) {
        EXPECT_FALSE(s.contains(i, j)) << i << "," << j;
      }
    }
}

TaskProgram swinging_arm() {
  TaskProgram p;
  p.stations = {{"left", {pi, 1.0}}, {"right", {0, 0.6}}};
  p.limits = {{pi, 2 * pi}, {0.5, 1.0}};
  p.phases = {Phase{Phase::Kind::move, "sweep", 1, SpeedClass::fast, 0, 0},
              Phase{Phase::Kind::move, "back", 0, SpeedClass::fast, 0, 0}};
  return p;
}

// Every instantaneous pose within the step, sampled finely, is inside the swept cells.
TEST(Occupancy, SweptCoversEveryPoseOfTheInterval) {
  const PlanarRobot robot({{2.0, 2.0}, 0.1, 0, 2}, 0.2);
  const Plan plan = realize(swinging_arm(), 1, 10);
  const double dx = 0.05, dt = 0.33;
  for (double t0 = 0; t0 < 3; t0 += 0.17) {
    const CellSet swept = swept_occupancy(robot, plan, t0, t0 + dt, dx);
    const CellSet at_start = occupancy(robot, plan.pose(t0), dx);
    for (const Cell& c : at_start.cells()) ASSERT_TRUE(swept.contains(c));
    for (int k = 0; k <= 200; ++k) {
      const double t = t0 + dt * k / 200;
      const LinkSegment l = robot.link(plan.pose(t));
      for (const Cell& c : capsule_cells(l.base, l.tip, robot.inflation(), dx).cells())
        ASSERT_TRUE(swept.contains(c)) << "t0 " << t0 << " t " << t;
    }
    // And not much more: at most the cells within inflation + 2Δx of some pose.
    std::size_t far = 0;
    for (const Cell& c : swept.cells()) {
      double best = 1e9;
      for (int k = 0; k <= 200; ++k) {
        const LinkSegment l = robot.link(plan.pose(t0 + dt * k / 200));
        best = std::min(best, cell_distance(l.base, l.tip, c.i, c.j, dx));
      }
      if (best > robot.inflation() + 0.5 * dx) ++far;
    }
    EXPECT_EQ(far, 0u) << t0;
  }
  // At rest, the sweep is the pose.
  const CellSet rest = swept_occupancy(robot, plan, -2, -1, dx);
  EXPECT_EQ(rest.size(), occupancy(robot, plan.pose(-2), dx).size());
}

}  // namespace
}  // namespace hrisk::workcell
