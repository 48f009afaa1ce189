// The monitor as a library (api/monitor.hpp): the fail-safe rules on a stream of samples, as data,
// without a process — on the synthetic jitter kernel and a one-link robot.
#include "api/monitor.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>
#include <string>

#include "tests/support/jitter_kernel.hpp"

namespace hrisk {
namespace {

constexpr double pi = std::numbers::pi;

struct Cell {
  Cell() {
    scenario.workspace = {-3, 3, -3, 3};
    scenario.dt = 0.33;
    scenario.dx = 0.1;
    program.stations = {{"a", {0, 1.0}}, {"b", {pi / 2, 1.0}}};
    program.limits = {{pi / 2, pi}, {0.5, 1.0}};
    program.phases = {
        {workcell::Phase::Kind::dwell, "pick", 0, workcell::SpeedClass::slow, 1.0, 3.0},
        {workcell::Phase::Kind::move, "go", 1, workcell::SpeedClass::fast, 0, 0},
        {workcell::Phase::Kind::dwell, "work", 0, workcell::SpeedClass::slow, 2.0, 2.0},
        {workcell::Phase::Kind::move, "back", 0, workcell::SpeedClass::slow, 0, 0}};
    plan = workcell::realize(program, 7, 600);
  }
  workcell::Scenario scenario;
  workcell::TaskProgram program;
  workcell::Plan plan;
  workcell::PlanarRobot robot{workcell::RobotGeometry{Eigen::Vector2d(0, 0), 0.1, 0.2, 1.5}, 0.2};
  testing::JitterKernel kernel{0.1, 10};
  workcell::CollisionPredictor predictor{kernel, robot, plan, {}};
};

/// Feeds lines; returns every decision.
std::vector<TickDecision> run(Monitor& m, const std::vector<std::string>& lines) {
  std::vector<TickDecision> out;
  std::size_t ln = 0;
  for (const auto& l : lines)
    for (auto& d : m.feed(l, ++ln)) out.push_back(std::move(d));
  if (auto d = m.finish()) out.push_back(std::move(*d));
  return out;
}

TEST(TrackerLine, CsvAndJsonAndTheirErrors) {
  std::string error;
  auto p = parse_tracker_line("0.33,7,1.5,-2", error);
  ASSERT_TRUE(p) << error;
  EXPECT_EQ(p->t, 0.33);
  EXPECT_EQ(p->id, "7");
  EXPECT_EQ(p->x, 1.5);
  EXPECT_EQ(p->y, -2);
  p = parse_tracker_line(R"({"t": 1, "id": 12, "x": 0.5, "y": 0.25})", error);
  ASSERT_TRUE(p) << error;
  EXPECT_EQ(p->id, "12");
  EXPECT_FALSE(parse_tracker_line("1,2,3", error));
  EXPECT_EQ(error, "expected 4 comma-separated fields t,id,x,y, found 3");
  EXPECT_FALSE(parse_tracker_line("1,a,x,3", error));
  EXPECT_EQ(error, "expected a number for x, found 'x'");
  EXPECT_FALSE(parse_tracker_line("1,a,inf,3", error));
  EXPECT_EQ(error, "t, x and y must be finite (found NaN or infinity)");
  EXPECT_FALSE(parse_tracker_line(R"({"t": 1, "x": 0.5, "y": 0.25})", error));
  EXPECT_EQ(error, "expected \"id\" (a string or an integer)");
  EXPECT_FALSE(parse_tracker_line("{[", error));
  EXPECT_EQ(error, "not a JSON object");
}

TEST(LibraryMonitor, GoesForAStillPersonFarAwayAndHaltsOnANewTrack) {
  Cell cell;
  Monitor m(cell.predictor, cell.scenario);
  const auto d = run(m, {"t,id,x,y", "0,1,2.5,2.5", "0.33,1,2.5,2.5", "0.66,1,2.5,2.5"});
  ASSERT_EQ(d.size(), 3u);
  EXPECT_TRUE(d[0].halt);
  EXPECT_EQ(d[0].reason, "track 1: new track: velocity not known yet");
  for (std::size_t k = 1; k < 3; ++k) {
    EXPECT_FALSE(d[k].halt) << d[k].reason;
    ASSERT_EQ(d[k].tracks.size(), 1u);
    ASSERT_TRUE(d[k].tracks[0].probability);
    EXPECT_TRUE(d[k].tracks[0].latency_ms);
    EXPECT_TRUE(d[k].plan_time);
  }
}

TEST(LibraryMonitor, ATrackerJumpIsAHaltWithTheStatusAndTheLoopGoesOn) {
  Cell cell;
  Monitor m(cell.predictor, cell.scenario);
  // 0.1 m per tick, then 6.8 m in one tick (20 m/s: an ID swap), then still again.
  const auto d = run(m, {"0,1,-2.0,1.0", "0.33,1,-1.9,1.0", "0.66,1,-1.8,1.0", "0.99,1,2.5,1.0",
                         "1.32,1,2.5,1.0", "1.65,1,2.5,1.0", "1.98,1,2.5,1.0"});
  ASSERT_EQ(d.size(), 7u);
  EXPECT_TRUE(d[3].halt);
  EXPECT_NE(d[3].reason.find("cannot predict this state"), std::string::npos) << d[3].reason;
  EXPECT_NE(d[3].reason.find("beyond the abstraction's range"), std::string::npos) << d[3].reason;
  EXPECT_FALSE(d[6].halt) << d[6].reason;  // the loop went on and recovered
}

TEST(LibraryMonitor, BadLinesHaltAndTaintTheirTick) {
  Cell cell;
  Monitor m(cell.predictor, cell.scenario);
  const auto d = run(m, {"0,1,2.5,2.5", "0.33,1,2.5,2.5", "garbage", "0.66,1,2.5,2.5",
                         "0.1,1,2.5,2.5", "0.99,1,2.5,2.5"});
  // tick 0, then the failure, tick 0.33 (tainted), the backwards failure, tick 0.66 (tainted)
  // and the last tick.
  ASSERT_EQ(d.size(), 6u);
  EXPECT_EQ(d[1].reason,
            "bad input at line 3: expected 4 comma-separated fields t,id,x,y, found 1");
  EXPECT_FALSE(d[1].plan_time);
  EXPECT_TRUE(d[2].halt);
  EXPECT_NE(d[2].reason.find("bad input during this tick"), std::string::npos);
  EXPECT_EQ(d[3].reason, "time went backwards at line 5: 0.1 after 0.66");
  EXPECT_FALSE(d[5].halt) << d[5].reason;
}

TEST(LibraryMonitor, RandomBytesNeverThrowAndNeverGo) {
  Cell cell;
  Monitor m(cell.predictor, cell.scenario);
  std::mt19937 rng(11);
  std::size_t decisions = 0;
  for (int i = 0; i < 2000; ++i) {
    std::string line;
    for (int k = rng() % 40; k > 0; --k) line += static_cast<char>(rng() % 256);
    for (const auto& d : m.feed(line, static_cast<std::size_t>(i) + 1)) {
      ++decisions;
      if (!d.plan_time) {
        EXPECT_TRUE(d.halt);
      }
    }
  }
  EXPECT_GT(decisions, 0u);
}

}  // namespace
}  // namespace hrisk
