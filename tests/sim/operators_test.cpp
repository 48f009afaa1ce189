#include "sim/operators.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>

#include <Eigen/Geometry>

#include "abstraction/load_trajectories.hpp"
#include "tests/sim/sim_test_support.hpp"
#include "tests/support/shared_data.hpp"

namespace hrisk::sim {
namespace {

TEST(Operators, ResamplingInterpolatesLinearly) {
  const std::vector<Eigen::Vector2d> in{{0, 0}, {0.4, 0.8}, {0.4, 1.6}};
  const auto out = resample_path(in, 0.4, 0.1);
  ASSERT_EQ(out.size(), 9u);
  EXPECT_NEAR(out[1].x(), 0.1, 1e-12);
  EXPECT_NEAR(out[1].y(), 0.2, 1e-12);
  EXPECT_NEAR(out[4].x(), 0.4, 1e-12);
  EXPECT_NEAR(out[6].y(), 1.2, 1e-12);
  EXPECT_NEAR(out[8].y(), 1.6, 1e-12);
  // 0.4 -> 0.33: samples at 0, 0.33, 0.66 (the last reachable time before 0.8).
  const auto coarse = resample_path(in, 0.4, 0.33);
  ASSERT_EQ(coarse.size(), 3u);
  EXPECT_NEAR(coarse[1].x(), 0.33, 1e-12);
  EXPECT_NEAR(coarse[2].y(), 0.8 + 0.8 * (0.66 - 0.4) / 0.4, 1e-12);
}

std::vector<SourcePath> straight_paths() {
  std::vector<SourcePath> paths;
  for (int n = 0; n < 3; ++n) {
    SourcePath p{"line#" + std::to_string(n), {}};
    for (int j = 0; j <= 30; ++j) p.points.emplace_back(0.2 * j, 0.05 * n * j);
    paths.push_back(p);
  }
  return paths;
}

TEST(Operators, SchedulesAreSeededAndStayInTheWorkspace) {
  const auto cell = testing::shoe_cell();
  const std::size_t steps = 3 * 3600 / 0.33;
  OperatorOptions options;
  const auto a = schedule_operators(straight_paths(), cell, steps, options, 5);
  const auto b = schedule_operators(straight_paths(), cell, steps, options, 5);
  const auto c = schedule_operators(straight_paths(), cell, steps, options, 6);
  ASSERT_EQ(a.size(), b.size());
  // 30 per hour over 3 hours: 90 expected (Poisson, sd ~9.5).
  EXPECT_GT(a.size(), 55u);
  EXPECT_LT(a.size(), 125u);
  bool differs = a.size() != c.size();
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].enter_step, b[i].enter_step);
    ASSERT_EQ(a[i].p.size(), b[i].p.size());
    for (std::size_t j = 0; j < a[i].p.size(); ++j) EXPECT_EQ(a[i].p[j], b[i].p[j]);
    if (i < c.size() && a[i].enter_step != c[i].enter_step) differs = true;
    EXPECT_LT(a[i].enter_step, steps);
    // Cut to the workspace at both ends; 0.2 m per step, as the source paths.
    EXPECT_TRUE(cell.workspace.contains(a[i].p.front().x(), a[i].p.front().y()));
    EXPECT_TRUE(cell.workspace.contains(a[i].p.back().x(), a[i].p.back().y()));
    for (std::size_t j = 1; j < a[i].p.size(); ++j)
      EXPECT_NEAR((a[i].p[j] - a[i].p[j - 1]).norm(), 0.212, 0.013);
  }
  EXPECT_TRUE(differs);
  // Anchored within 1.8 m of the base: some pass within the reach (1.4 m) of the robot.
  std::size_t crossing = 0;
  for (const auto& op : a) {
    double closest = 1e9;
    for (const auto& p : op.p) closest = std::min(closest, (p - cell.robot.base).norm());
    EXPECT_LT(closest, 1.8 + 1e-9);
    crossing += closest < 1.4;
  }
  EXPECT_GT(crossing, a.size() / 3);
}

/// The schedule as it was drawn before OperatorOptions::min_entry_distance existed (commit
/// d7d4bb5): one placement per arrival, dropped if it never enters the workspace. The same
/// random draws in the same order, so min_entry_distance = 0 must reproduce it exactly.
std::vector<Operator> schedule_without_entry_distance(const std::vector<SourcePath>& paths,
                                                      const workcell::Scenario& scenario,
                                                      std::size_t steps, double arrivals_per_hour,
                                                      double approach_radius, std::uint64_t seed) {
  std::vector<Operator> out;
  std::mt19937_64 rng(seed);
  auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  const double rate = arrivals_per_hour / 3600.0;
  const double day = static_cast<double>(steps) * scenario.dt;
  const auto& ws = scenario.workspace;
  const Eigen::Vector2d base = scenario.robot.base;
  for (double t = 0;;) {
    t += -std::log1p(-uniform()) / rate;
    if (t >= day) break;
    const SourcePath& path = paths[static_cast<std::size_t>(uniform() * paths.size())];
    const double angle = 2 * std::numbers::pi * uniform();
    Eigen::Vector2d anchor = base;
    for (int tries = 0; tries < 100; ++tries) {
      const double r = approach_radius * std::sqrt(uniform());
      const double phi = 2 * std::numbers::pi * uniform();
      anchor = base + r * Eigen::Vector2d(std::cos(phi), std::sin(phi));
      if (ws.contains(anchor.x(), anchor.y())) break;
    }
    const double half = path_length(path.points) / 2;
    std::size_t mid = 0;
    for (double walked = 0; mid + 1 < path.points.size(); ++mid) {
      walked += (path.points[mid + 1] - path.points[mid]).norm();
      if (walked >= half) break;
    }
    const Eigen::Rotation2Dd rotation(angle);
    std::vector<Eigen::Vector2d> placed;
    for (const auto& p : path.points) placed.push_back(anchor + rotation * (p - path.points[mid]));
    auto inside = [&](const Eigen::Vector2d& p) { return ws.contains(p.x(), p.y()); };
    const auto first = std::find_if(placed.begin(), placed.end(), inside);
    if (first == placed.end()) continue;
    const auto last = std::find_if(placed.rbegin(), placed.rend(), inside).base();
    Operator op;
    op.id = out.size();
    op.enter_step = static_cast<std::size_t>(std::ceil(t / scenario.dt));
    op.source = path.name;
    op.p.assign(first, last);
    if (op.p.size() < 2 || op.enter_step >= steps) continue;
    out.push_back(std::move(op));
  }
  return out;
}

void expect_same_operators(const std::vector<Operator>& a, const std::vector<Operator>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_EQ(a[i].enter_step, b[i].enter_step);
    EXPECT_EQ(a[i].source, b[i].source);
    ASSERT_EQ(a[i].p.size(), b[i].p.size()) << "operator " << i;
    for (std::size_t j = 0; j < a[i].p.size(); ++j) EXPECT_EQ(a[i].p[j], b[i].p[j]);
  }
}

TEST(Operators, MinEntryDistanceKeepsFirstSightingsAwayFromTheBase) {
  const auto cell = testing::shoe_cell();
  const std::size_t steps = 3 * 3600 / 0.33;
  const auto paths = straight_paths();  // 6-6.1 m long, anchored at their middle
  const Eigen::Vector2d base = cell.robot.base;
  auto first_distance = [&](const Operator& op) { return (op.p.front() - base).norm(); };

  // 0 (the default): the schedule of the code before the option, draw for draw.
  OperatorOptions unset;
  OperatorOptions zero;
  zero.min_entry_distance = 0;
  // Also on a view beside the arm, beyond the anchors' disc: there many placements never enter
  // the view, the arrival is dropped, and no extra placement may be drawn for it.
  auto beside = cell;
  beside.workspace = {base.x() + 2.5, base.x() + 8.0, base.y() - 3.0, base.y() + 3.0};
  for (const workcell::Scenario* c : std::array<const workcell::Scenario*, 2>{&cell, &beside}) {
    for (const std::uint64_t seed : {1u, 5u, 17u}) {
      const auto a = schedule_operators(paths, *c, steps, unset, seed);
      const auto b = schedule_operators(paths, *c, steps, zero, seed);
      EXPECT_GT(a.size(), c == &cell ? 55u : 5u);
      if (c == &beside) {
        EXPECT_LT(a.size(), 70u);  // some arrivals were dropped
      }
      expect_same_operators(a, b);
      expect_same_operators(
          a, schedule_without_entry_distance(paths, *c, steps, unset.arrivals_per_hour,
                                             unset.approach_radius, seed));
    }
  }
  // ... in which some people are first seen close to the arm (else the option tests nothing).
  const auto anywhere = schedule_operators(paths, cell, steps, unset, 5);
  const double d = 3.5;  // m; the paths' first samples lie 1.2-4.85 m from the base
  std::size_t close = 0;
  for (const auto& op : anywhere) close += first_distance(op) < d;
  EXPECT_GT(close, anywhere.size() / 4);

  OperatorOptions far;
  far.min_entry_distance = d;
  const auto a = schedule_operators(paths, cell, steps, far, 5);
  const auto again = schedule_operators(paths, cell, steps, far, 5);
  expect_same_operators(a, again);
  // Redrawn placements, not dropped arrivals: about as many operators (90 expected).
  EXPECT_GT(a.size(), 55u);
  EXPECT_LT(a.size(), 125u);
  std::size_t crossing = 0;
  for (const auto& op : a) {
    EXPECT_GE(first_distance(op), d) << "operator " << op.id;
    EXPECT_TRUE(cell.workspace.contains(op.p.front().x(), op.p.front().y()));
    EXPECT_LT(op.enter_step, steps);
    double closest = 1e9;
    for (const auto& p : op.p) closest = std::min(closest, (p - base).norm());
    crossing += closest < 1.4;
  }
  // They still walk into the robot's reach after being seen.
  EXPECT_GT(crossing, a.size() / 3);
  // An entry distance no placement can meet (beyond every path's first sample): nobody.
  OperatorOptions impossible;
  impossible.min_entry_distance = 20;
  EXPECT_TRUE(schedule_operators(paths, cell, steps, impossible, 5).empty());
}

TEST(Operators, RecordedEthUcyTracksArePlacedInTheCell) {
  const std::string file = HRISK_SHARED_DIR "/data/ethucy/biwi_hotel.txt";
  HRISK_NEEDS_SHARED(file, "ETH/UCY data");
  auto loaded = abstraction::load_trajectories({file}, {});
  ASSERT_TRUE(loaded.errors.empty());
  const auto paths = recorded_paths(loaded.set.tracks, loaded.set.dt, 0.33, 2.0);
  ASSERT_GT(paths.size(), 50u);
  for (const auto& p : paths) EXPECT_GE(path_length(p.points), 2.0);
  const auto cell = testing::shoe_cell();
  const auto ops = schedule_operators(paths, cell, 3600 / 0.33, {}, 1);
  EXPECT_GT(ops.size(), 10u);
}

}  // namespace
}  // namespace hrisk::sim
