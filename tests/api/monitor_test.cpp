// The monitor as a library (api/monitor.hpp): the fail-safe rules on a stream of samples, as data,
// without a process — on the synthetic jitter kernel and a one-link robot.
#include "api/monitor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>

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
  workcell::DecisionRule rule{kernel, predictor, scenario, plan};
};

/// Feeds lines; returns every decision.
std::vector<TickDecision> run(Monitor& m, const std::vector<std::string>& lines) {
  std::vector<TickDecision> out;
  std::size_t ln = 0;
  // One wall time for every line: the tick timer and the watchdog never fire, whatever the
  // machine's load (they have tests of their own, on a stated clock).
  for (const auto& l : lines)
    for (auto& d : m.feed(l, ++ln, 0.0)) out.push_back(std::move(d));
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
  Monitor m(cell.rule);
  const auto d = run(m, {"t,id,x,y", "0,1,2.5,2.5", "0.33,1,2.5,2.5", "0.66,1,2.5,2.5"});
  ASSERT_EQ(d.size(), 3u);
  EXPECT_TRUE(d[0].halt);
  EXPECT_EQ(d[0].code, workcell::Reason::unknown_velocity);
  EXPECT_EQ(d[0].reason,
            "person 1: new track: walking at up to 3.03 m/s it could reach the moving arm");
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
  Monitor m(cell.rule);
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
  Monitor m(cell.rule);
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

/// Feeds lines at the wall times `at` (s); returns every decision, with poll() between.
std::vector<TickDecision> run_at(Monitor& m,
                                 const std::vector<std::pair<double, std::string>>& lines) {
  std::vector<TickDecision> out;
  std::size_t ln = 0;
  for (const auto& [now, l] : lines)
    for (auto& d : m.feed(l, ++ln, now)) out.push_back(std::move(d));
  return out;
}

TEST(LibraryMonitor, AnEndLineDecidesItsTickAtOnce) {
  Cell cell;
  Monitor m(cell.rule);
  const auto d = run_at(m, {{0.00, "0,1,2.5,2.5"},
                            {0.01, R"({"t": 0, "end": true})"},
                            {0.33, "0.33,1,2.5,2.5"},
                            {0.34, R"({"t": 0.33, "end": true})"}});
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].t, 0);
  EXPECT_EQ(d[1].t, 0.33);
  EXPECT_FALSE(d[1].halt) << d[1].reason;
  // A line for a tick already decided is late: HALT.
  const auto late = m.feed("0.33,2,1,1", 5, 0.35);
  ASSERT_EQ(late.size(), 1u);
  EXPECT_TRUE(late[0].halt);
  EXPECT_EQ(late[0].code, workcell::Reason::bad_input);
  EXPECT_EQ(late[0].reason, "late line at line 5 for the tick at t = 0.33, already decided");
}

TEST(LibraryMonitor, TheTickTimerAndTheWatchdogNeedNoInput) {
  Cell cell;
  Monitor m(cell.rule);  // tick timeout dt/2 = 0.165 s, max age 1.5 dt = 0.495 s
  EXPECT_TRUE(run_at(m, {{10.0, "0,1,2.5,2.5"}}).empty());
  EXPECT_TRUE(m.poll(10.1).empty());
  EXPECT_NEAR(m.next_deadline(), 10.165, 1e-9);
  const auto timed = m.poll(10.2);
  ASSERT_EQ(timed.size(), 1u);
  EXPECT_EQ(timed[0].t, 0);
  EXPECT_TRUE(timed[0].plan_time);  // a tick's decision, not a failure
  // Silence: the watchdog halts max age after the last complete tick, then once per max age.
  EXPECT_TRUE(m.poll(10.6).empty());
  const auto dog = m.poll(10.7);
  ASSERT_EQ(dog.size(), 1u);
  EXPECT_TRUE(dog[0].halt);
  EXPECT_EQ(dog[0].code, workcell::Reason::watchdog);
  EXPECT_EQ(dog[0].reason, "no complete tick for 0.500 s (max age 0.495 s)");
  EXPECT_TRUE(m.poll(11.0).empty());
  EXPECT_EQ(m.poll(11.2).size(), 1u);
}

TEST(LibraryMonitor, TwoSamplesUnderOneIdInATickHaltAndTheTrackStartsAnew) {
  Cell cell;
  Monitor m(cell.rule);
  // Person 1 far away twice, then one of "them" beside the arm under the same id.
  const auto d = run(
      m, {"0,1,2.5,2.5", "0.33,1,2.5,2.5", "0.66,1,2.5,2.5", "0.66,1,0.5,0.2", "0.99,1,2.5,2.5"});
  ASSERT_EQ(d.size(), 4u);
  EXPECT_FALSE(d[1].halt) << d[1].reason;
  EXPECT_TRUE(d[2].halt);
  EXPECT_EQ(d[2].code, workcell::Reason::bad_track);
  EXPECT_EQ(d[2].reason, "person 1: two samples under one id in the tick at t = 0.66");
  // Which sample was this person's is unknown: the next is a first sighting, not differenced
  // against either.
  EXPECT_FALSE(d[3].tracks.at(0).latency_ms);
}

TEST(LibraryMonitor, AGapLongerThanTheMaxAgeStartsANewTrack) {
  Cell cell;
  MonitorOptions options;
  options.forget_after = 100;
  Monitor m(cell.rule, options);
  // Still at (2.5, 2.5), then gone for 1 s, then back 1 m further on: no velocity is differenced
  // across the gap (3 m/s would be), the track starts anew.
  const auto d = run(
      m, {"0,1,2.5,2.5", "0.33,1,2.5,2.5", "0.66,1,2.5,2.5", "1.66,1,2.5,1.5", "1.99,1,2.5,1.5"});
  ASSERT_EQ(d.size(), 5u);
  EXPECT_FALSE(d[2].halt) << d[2].reason;
  EXPECT_EQ(d[3].code, workcell::Reason::unknown_velocity);  // a first sighting again
  EXPECT_FALSE(d[3].tracks.at(0).latency_ms);
  EXPECT_FALSE(d[4].halt) << d[4].reason;
  ASSERT_TRUE(d[4].tracks.at(0).probability);
}

TEST(LibraryMonitor, RobotLinesGiveTheRobotsStateAndEveryTickNeedsOne) {
  Cell cell;
  Monitor m(cell.rule);
  const auto d = run(m, {R"({"t": 1e9, "robot": {"mode": "running", "plan_time": 2, "rate": 1}})",
                         "1e9,1,2.5,2.5", R"({"t": 1e9, "end": true})", "1000000000.33,1,2.5,2.5",
                         R"({"t": 1000000000.33, "end": true})",
                         R"({"t": 1000000000.66, "robot": {"mode": "sleeping", "plan_time": 2}})"});
  ASSERT_EQ(d.size(), 3u);
  ASSERT_TRUE(d[0].plan_time);
  EXPECT_EQ(*d[0].plan_time, 2);  // epoch timestamps: the plan time is the robot's
  EXPECT_EQ(d[0].robot_mode, workcell::RobotMode::running);
  EXPECT_TRUE(d[1].halt);
  EXPECT_EQ(d[1].code, workcell::Reason::robot_state);
  EXPECT_EQ(d[1].reason, "no robot line for the tick at t = 1000000000.33");
  EXPECT_EQ(d[2].code, workcell::Reason::bad_input);
  EXPECT_EQ(d[2].reason,
            "bad input at line 6: unknown robot mode \"sleeping\" (expected running, braking, "
            "held or resuming)");
}

TEST(LibraryMonitor, WithoutRobotLinesThePlanStartsAtTheFirstTick) {
  Cell cell;
  Monitor m(cell.rule);
  const auto d = run(m, {"1766390400,1,2.5,2.5", "1766390400.33,1,2.5,2.5"});
  ASSERT_EQ(d.size(), 2u);
  ASSERT_TRUE(d[1].plan_time);
  // Epoch seconds, not a plan time beyond the plan: 0 at the first tick, and no further at the
  // second while the first tick's HALT held the robot (the plan is delayed, not skipped).
  EXPECT_EQ(*d[0].plan_time, 0);
  EXPECT_EQ(*d[1].plan_time, 0);
  EXPECT_NE(d[1].code, workcell::Reason::cannot_predict) << d[1].reason;
}

// A poisoned abstraction (probabilities NaN, above 1, or summing past 1) reaches the predictor
// only if a loader lets it through (the .hra meaning checks refuse such files); the rule checks
// every prediction before it is used: nothing but a probability interval is ever a GO.
TEST(DecisionRuleInvariant, APredictionThatIsNotAProbabilityIntervalNeverGoes) {
  for (const double q : {std::nan(""), -0.5, 0.3}) {
    Cell cell;
    const testing::JitterKernel poisoned{q, 10};
    const workcell::CollisionPredictor predictor{poisoned, cell.robot, cell.plan, {}};
    const workcell::DecisionRule rule{poisoned, predictor, cell.scenario, cell.plan};
    std::size_t invalid = 0, decisions = 0;
    for (double t = 0; t < 12; t += 0.25)
      for (double x = -2.0; x <= 2.0; x += 0.5)
        for (double y = -2.0; y <= 2.0; y += 0.5) {
          const workcell::PersonSeen person{"p", {x, y, 0.3, -0.3}, 3, 0, {}};
          const auto d = rule.decide({&person, 1}, {workcell::RobotMode::running, t, 1, {}});
          ++decisions;
          invalid += d.reason == workcell::Reason::invalid_prediction;
          if (d.halt) continue;
          // A GO: every number a probability, the interval the right way round, below θ.
          ASSERT_TRUE(std::isfinite(d.lower) && std::isfinite(d.upper)) << q;
          EXPECT_LE(0, d.lower);
          EXPECT_LE(d.lower, d.upper);
          EXPECT_LT(d.upper, rule.threshold());
          ASSERT_EQ(d.people.size(), 1u);
          if (const auto& p = d.people[0].prediction) {
            for (const double m : {p->bad, p->safe, p->truncation, p->undecided, p->dropped})
              EXPECT_TRUE(std::isfinite(m) && m >= -1e-9 && m <= 1 + 1e-9) << q << " " << m;
          }
        }
    EXPECT_GT(decisions, 1000u);
    EXPECT_GT(invalid, 0u) << "q = " << q << ": the poisoned kernel was never used";
  }
}

TEST(LibraryMonitor, ATrackNotSeenAtATickIsJudgedFromWhereItCouldBeByNow) {
  Cell cell;
  Monitor m(cell.rule);
  // Person 1 still at (2.5, 2.5), person 2 far away keeps the ticks going; at t = 0.99 the
  // tracker misses person 1 (a dropout): their last state is a tick old, so the worst case over
  // every velocity from there, with that tick's head start — not the old state as if current.
  const auto d = run(m, {"0,1,2.5,2.5", "0,2,-2.8,-2.8", "0.33,1,2.5,2.5", "0.33,2,-2.8,-2.8",
                         "0.66,1,2.5,2.5", "0.66,2,-2.8,-2.8", "0.99,2,-2.8,-2.8"});
  ASSERT_EQ(d.size(), 4u);
  ASSERT_EQ(d[3].tracks.size(), 2u);
  const auto& one = d[3].tracks[0];
  EXPECT_EQ(one.id, "1");
  EXPECT_FALSE(one.latency_ms);  // no prediction from the stale state
  // Walking at up to 3.03 m/s for 0.33 s + the horizon, (2.5, 2.5) is within the arm's reach.
  EXPECT_TRUE(one.halt);
  EXPECT_EQ(one.code, workcell::Reason::unknown_velocity);
  EXPECT_NE(one.reason.find("not seen at this tick (last 0.330 s ago)"), std::string::npos)
      << one.reason;
}

TEST(LibraryMonitor, AClockGlitchHaltsThenTheMonitorResyncs) {
  Cell cell;
  Monitor m(cell.rule);
  // One sample 10^6 s ahead (a clock glitch), then the stream goes on as before: every line
  // on the old time base halts until three ticks have followed each other on it, then the
  // monitor starts over (a first sighting again).
  const auto d = run(
      m, {"0,1,2.5,2.5", "0.33,1,2.5,2.5", "1000000,1,2.5,2.5", "0.66,1,2.5,2.5", "0.99,1,2.5,2.5",
          "1.32,1,2.5,2.5", "1.65,1,2.5,2.5", "1.98,1,2.5,2.5", "2.31,1,2.5,2.5"});
  ASSERT_EQ(d.size(), 8u);
  EXPECT_EQ(d[1].t, 0.33);
  for (std::size_t k = 2; k < 5; ++k) {
    EXPECT_TRUE(d[k].halt);
    EXPECT_EQ(d[k].code, workcell::Reason::bad_input);
    EXPECT_NE(d[k].reason.find("time went backwards"), std::string::npos) << d[k].reason;
  }
  EXPECT_EQ(d[5].t, 1.65);  // the new time base: a new track, judged by the first-sighting rule
  EXPECT_FALSE(d[5].tracks.at(0).latency_ms);
  EXPECT_EQ(d[6].t, 1.98);
  EXPECT_FALSE(d[6].halt) << d[6].reason;
  EXPECT_TRUE(d[6].tracks.at(0).latency_ms);
}

// Second hostile pass: a person beside the arm is never forgotten by a jump of the time stamps.
TEST(LibraryMonitor, AJumpOfTheTimeStampsDoesNotForgetAPersonInside) {
  Cell cell;
  Monitor m(cell.rule);
  // Person 1 stands inside, person 2 keeps the ticks going; then the stamps jump 100 s ahead
  // without person 1. Unseen for 99 s but for one tick only: stale, HALT — not forgotten
  // until forget_inside (2 s) has passed in ticks decided without them (7 of 0.33 s).
  std::vector<std::string> lines{"0,1,1,1",      "0,2,-2,-2",  "0.33,1,1,1",
                                 "0.33,2,-2,-2", "0.66,1,1,1", "0.66,2,-2,-2"};
  for (int k = 0; k < 9; ++k) lines.push_back(fmt::format("{},2,-2,-2", 100 + 0.33 * k));
  const auto d = run(m, lines);
  ASSERT_EQ(d.size(), 12u);
  for (std::size_t k = 3; k < 9; ++k) {
    ASSERT_EQ(d[k].tracks.size(), 2u) << k;
    EXPECT_TRUE(d[k].halt) << k;
    EXPECT_EQ(d[k].tracks[0].id, "1");
    EXPECT_EQ(d[k].tracks[0].code, workcell::Reason::stale_track) << d[k].tracks[0].reason;
  }
  EXPECT_EQ(d[9].tracks.size(), 1u);  // the 7th tick without them (2.31 s): forgotten
}

TEST(LibraryMonitor, APersonInsideOutlastsAResyncToANewTimeBase) {
  Cell cell;
  Monitor m(cell.rule);
  // The stream restarts at t = 0 after 500 s (a tracker restart) without person 1: three
  // lines halt as backwards, then the monitor takes the new base — and person 1, last seen
  // inside, still halts there (bad_track: not seen since the change) until forgotten on it.
  std::vector<std::string> lines{"500,1,1,1", "500,2,-2,-2", "500.33,1,1,1", "500.33,2,-2,-2"};
  for (int k = 0; k < 12; ++k) lines.push_back(fmt::format("{},2,-2,-2", 0.33 * k));
  const auto d = run(m, lines);
  std::size_t carried = 0, after = 0;
  bool forgotten = false;
  for (const auto& x : d) {
    if (x.t >= 400 || x.code == workcell::Reason::bad_input) continue;
    ++after;
    const bool has_one = !x.tracks.empty() && x.tracks[0].id == "1";
    if (!has_one) {
      forgotten = true;
      continue;
    }
    EXPECT_FALSE(forgotten) << "person 1 came back at t = " << x.t;
    EXPECT_TRUE(x.halt) << x.t;
    EXPECT_EQ(x.tracks[0].code, workcell::Reason::bad_track) << x.tracks[0].reason;
    EXPECT_NE(x.tracks[0].reason.find("last seen before the time base changed"), std::string::npos)
        << x.tracks[0].reason;
    ++carried;
  }
  EXPECT_GE(after, 8u);
  EXPECT_GE(carried, 7u);  // forget_inside in ticks of the new base
  EXPECT_TRUE(forgotten);
}

TEST(InputLine, OneKindALineAndEveryKeyOnce) {
  std::string error;
  // The last of two "x" would move a person away from the arm: refused.
  EXPECT_FALSE(parse_input_line(R"({"t":0,"id":"7","x":1.29,"y":2.21,"x":5.5})", error));
  EXPECT_EQ(error, "the key \"x\" appears twice in one object (which one is meant is unknown)");
  EXPECT_FALSE(parse_tracker_line(R"({"t":0,"id":"7","x":1.29,"y":2.21,"x":5.5})", error));
  EXPECT_EQ(error, "the key \"x\" appears twice in one object (which one is meant is unknown)");
  EXPECT_FALSE(parse_input_line(
      R"({"t":0,"robot":{"mode":"running","plan_time":3.5,"rate":0,"mode":"held"}})", error));
  EXPECT_EQ(error, "the key \"mode\" appears twice in one object (which one is meant is unknown)");
  // The same key in two objects is fine.
  EXPECT_TRUE(parse_input_line(
      R"({"t":0,"robot":{"mode":"running","plan_time":3.5,"joint_speeds":[0,0]},"x_note":{"t":1}})",
      error))
      << error;
  // A sample that also says "end" or "robot" would be lost to the other kind.
  EXPECT_FALSE(parse_input_line(R"({"t":0,"id":"7","x":1.29,"y":2.21,"end":true})", error));
  EXPECT_EQ(error,
            "a line is a sample (\"id\", \"x\", \"y\"), a robot line (\"robot\") or an end "
            "line (\"end\"), not a sample and an end line");
  EXPECT_FALSE(parse_input_line(
      R"({"t":0,"id":"7","x":1.29,"y":2.21,"robot":{"mode":"running","plan_time":3.5}})", error));
  EXPECT_NE(error.find("not a sample and a robot line"), std::string::npos) << error;
  EXPECT_FALSE(
      parse_input_line(R"({"t":0,"end":true,"robot":{"mode":"held","plan_time":1}})", error));
  EXPECT_NE(error.find("not a robot line and an end line"), std::string::npos) << error;
  // A misspelt robot key would take a default ("rate_": the robot judged at rest): refused; so
  // is a braking or resuming robot without its rate.
  EXPECT_FALSE(
      parse_input_line(R"({"t":0,"robot":{"mode":"braking","plan_time":3.5,"rate_":0.9}})", error));
  EXPECT_EQ(error,
            "unknown key \"rate_\" in \"robot\" (expected mode, plan_time or trajectory, rate, "
            "joint_speeds)");
  EXPECT_FALSE(parse_input_line(R"({"t":0,"robot":{"mode":"braking","plan_time":3.5}})", error));
  EXPECT_EQ(error, "expected a number for \"rate\" in \"robot\" (mode braking needs it)");
  EXPECT_FALSE(parse_input_line(R"({"t":0,"robot":{"mode":"resuming","plan_time":3.5}})", error));
  EXPECT_EQ(error, "expected a number for \"rate\" in \"robot\" (mode resuming needs it)");
  EXPECT_TRUE(parse_input_line(R"({"t":0,"robot":{"mode":"held","plan_time":3.5}})", error))
      << error;  // held: at rest, rate 0
  // A byte-order mark says so (not "expected a number for t").
  EXPECT_FALSE(
      parse_input_line("\xEF\xBB\xBF"
                       "0,1,2.5,2.5",
                       error));
  EXPECT_EQ(error,
            "a UTF-8 byte-order mark (BOM) at the start of the line: send plain UTF-8 lines");
  EXPECT_FALSE(parse_tracker_line("\xEF\xBB\xBF{\"t\":0,\"id\":1,\"x\":0,\"y\":0}", error));
  EXPECT_NE(error.find("byte-order mark"), std::string::npos);
  // Through the monitor: a HALT that names the line.
  Cell cell;
  Monitor m(cell.rule);
  const auto d = run(m, {R"({"t":0,"id":"7","x":1,"y":1,"x":2.9})"});
  ASSERT_FALSE(d.empty());
  EXPECT_TRUE(d[0].halt);
  EXPECT_EQ(d[0].code, workcell::Reason::bad_input);
  EXPECT_EQ(d[0].reason.rfind("bad input at line 1: the key \"x\" appears twice", 0), 0u)
      << d[0].reason;
}

TEST(LibraryMonitor, AShiftLongerThanThePlanDoesNotEndInAHalt) {
  Cell cell;  // a plan of 600 s
  Monitor m(cell.rule);
  const auto d = run(m, {"0,1,2.5,2.5", "0.33,1,2.5,2.5", "0.66,1,2.5,2.5", "5000,1,2.5,2.5",
                         "5000.33,1,2.5,2.5", "5000.66,1,2.5,2.5"});
  ASSERT_EQ(d.size(), 6u);
  ASSERT_TRUE(d[5].plan_time);
  EXPECT_LT(*d[5].plan_time, cell.plan.duration());  // the plan started over
  EXPECT_NE(d[5].code, workcell::Reason::robot_state) << d[5].reason;
  EXPECT_FALSE(d[5].halt) << d[5].reason;
}

TEST(LibraryMonitor, RandomBytesNeverThrowAndNeverGo) {
  Cell cell;
  Monitor m(cell.rule);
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
