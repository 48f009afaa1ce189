// The predictor as a library (api/cell.hpp): the bundled cell loaded in-process, decisions as
// data, errors as data, and concurrent predictions.
#include "api/cell.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "api/work_cell.hpp"
#include "tests/support/temp_dir.hpp"
#include "workcell/calibration.hpp"

namespace hrisk {
namespace {

const std::string kExamples = std::string(HRISK_SOURCE_DIR) + "/examples/";

/// The bundled shoe cell at 5 cm, its abstraction built from the motion model (0.7 s).
const Cell& shoe_cell() {
  static const LoadedCell loaded =
      load_cell(kExamples + "shoe-cell.yaml", kExamples + "motion-model-0.33.json");
  EXPECT_TRUE(loaded) << (loaded.errors.empty() ? "" : loaded.errors.front());
  return *loaded.cell;
}

TEST(CellApi, FarAwayIsGoOnTheFastArmIsHaltAndEveryPersonCounts) {
  const Cell& cell = shoe_cell();
  const workcell::HumanState far{0.3, 2.8, 0, 0};
  const auto go = cell.decide({far}, 0);
  EXPECT_FALSE(go.halt) << go.message;
  EXPECT_EQ(go.reason, Reason::clear);
  EXPECT_TRUE(go.message.empty());
  ASSERT_EQ(go.people.size(), 1u);
  EXPECT_LT(go.upper, 0.05);
  // On the arc the link sweeps while the fast move runs (plan seed 1: t = 3.5 s), as
  // tests/cli/predict_monitor_test.cpp's predict does.
  const workcell::HumanState near{1.29, 2.21, 0, 0};
  const auto halt = cell.decide({far, near}, 3.5);
  EXPECT_TRUE(halt.halt);
  EXPECT_EQ(halt.reason, Reason::impact_bound);
  EXPECT_EQ(halt.message.rfind("person 1: impact probability may reach 0.05", 0), 0u)
      << halt.message;
  EXPECT_GT(halt.lower, 0.5);
  EXPECT_EQ(halt.people.size(), 2u);
  EXPECT_FALSE(cell.decide({}, 3.5).halt);  // nobody seen
}

TEST(CellApi, WhatItCannotPredictIsAHaltWithTheReason) {
  const Cell& cell = shoe_cell();
  const auto outside = cell.decide({{50, 50, 0, 0}}, 1);
  EXPECT_TRUE(outside.halt);
  EXPECT_EQ(outside.message, "person 0: outside the workspace at (50, 50)");
  ASSERT_EQ(outside.people.size(), 1u);
  EXPECT_EQ(outside.reason, Reason::outside_workspace);
  EXPECT_EQ(outside.people[0].reason, Reason::outside_workspace);
  const auto jump = cell.decide({{1, 1, 20, 0}}, 1);
  EXPECT_TRUE(jump.halt);
  EXPECT_NE(jump.message.find("beyond the abstraction's range"), std::string::npos) << jump.message;
  EXPECT_EQ(jump.upper, 1);
  const auto nan = cell.decide({{1, 1, std::nan(""), 0}}, 1);
  EXPECT_TRUE(nan.halt);
  EXPECT_NE(nan.message.find("not a finite number"), std::string::npos) << nan.message;
  const auto late = cell.decide({{0.3, 2.8, 0, 0}}, 1e9);
  EXPECT_TRUE(late.halt);
  EXPECT_NE(late.message.find("outside the plan"), std::string::npos) << late.message;
}

TEST(CellApi, ConcurrentDecisionsEqualSequentialOnes) {
  const Cell& cell = shoe_cell();
  std::vector<workcell::HumanState> people;
  for (int i = 0; i < 40; ++i) people.push_back({0.2 + 0.07 * i, 0.5 + 0.05 * i, 0.3, -0.2});
  std::vector<double> expected;
  for (const auto& p : people) expected.push_back(cell.decide({p}, 3.0).upper);
  std::vector<double> got(people.size());
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (std::size_t i = static_cast<std::size_t>(t); i < people.size(); i += 4)
        got[i] = cell.decide({people[i]}, 3.0).upper;
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(got, expected);
}

TEST(CellApi, TheMonitorRunsOverTheCell) {
  const Cell& cell = shoe_cell();
  Monitor m = cell.monitor();
  std::size_t n = 0;
  std::vector<TickDecision> d;
  for (const char* line : {"0,1,0.3,2.8", "0.33,1,0.3,2.8", "0.66,1,0.3,2.8"})
    for (auto& x : m.feed(line, ++n, 0.0)) d.push_back(std::move(x));  // one wall time
  if (auto last = m.finish()) d.push_back(std::move(*last));
  ASSERT_EQ(d.size(), 3u);
  // Velocity not known yet: walking at up to the abstraction's top speed from (0.3, 2.8) they
  // could not reach the moving arm within the horizon (the first-sighting rule), so GO.
  EXPECT_FALSE(d[0].halt) << d[0].reason;
  EXPECT_FALSE(d[0].tracks.at(0).latency_ms);  // decided without a prediction
  EXPECT_FALSE(d[2].halt) << d[2].reason;
  EXPECT_TRUE(d[2].tracks.at(0).latency_ms);
}

TEST(CellApi, TheRobotsStateDecides) {
  const Cell& cell = shoe_cell();
  // Beside the arc the link sweeps in the fast move from t = 3.5 s (plan seed 1).
  const PersonSeen person{"7", {1.29, 2.21, 0, 0}, 3, 0, {}};
  const auto running = cell.decide({&person, 1}, {RobotMode::running, 3.5, 1, std::nullopt});
  EXPECT_TRUE(running.halt);
  EXPECT_EQ(running.reason, Reason::impact_bound);
  // Held at rest by another device, and staying so: nothing this GO allows can move it.
  const auto held = cell.decide({&person, 1}, {RobotMode::held, 3.5, 0, std::nullopt});
  EXPECT_FALSE(held.halt) << held.message;
  EXPECT_EQ(held.reason, Reason::held);
  EXPECT_EQ(held.upper, 0);
  // Released and ramping up from rest into the fast move: HALT.
  const auto resuming = cell.decide({&person, 1}, {RobotMode::resuming, 3.5, 0, std::nullopt});
  EXPECT_TRUE(resuming.halt) << resuming.message;
  EXPECT_EQ(resuming.reason, Reason::impact_bound);
  // A robot whose drives say it moves while it is reported held is not the robot judged.
  const auto moving =
      cell.decide({&person, 1}, {RobotMode::held, 3.5, 0, workcell::JointRates{0.5, 0}});
  EXPECT_TRUE(moving.halt);
  EXPECT_EQ(moving.reason, Reason::robot_state);
  EXPECT_NE(moving.message.find("measured joint speeds"), std::string::npos) << moving.message;
  // So is one reported held at full rate (second hostile pass: GO beside the fast arm).
  const auto held_at_speed = cell.decide({&person, 1}, {RobotMode::held, 3.5, 1, std::nullopt});
  EXPECT_TRUE(held_at_speed.halt);
  EXPECT_EQ(held_at_speed.reason, Reason::robot_state);
  EXPECT_EQ(held_at_speed.message, "a held robot is at rest: its rate must be 0 (found 1)");
  const auto bad_rate = cell.decide({&person, 1}, {RobotMode::running, 3.5, 1.5, std::nullopt});
  EXPECT_TRUE(bad_rate.halt);
  EXPECT_EQ(bad_rate.reason, Reason::robot_state);
  EXPECT_EQ(bad_rate.message,
            "the robot's rate 1.5 is outside [0, 1] (a fraction of the plan's speed)");
  const auto nan = cell.decide({&person, 1}, {RobotMode::running, std::nan(""), 1, std::nullopt});
  EXPECT_TRUE(nan.halt);
  EXPECT_EQ(nan.reason, Reason::robot_state);
}

/// The plan's own motion from plan time t0, sampled every h s: the trajectory a controller
/// would commit to if it ran the plan itself, covering `seconds` (at least what a prediction
/// reads).
workcell::Trajectory sampled_plan(const Cell& cell, double t0, double h, double seconds) {
  workcell::Trajectory tr;
  tr.dt = h;
  const auto n = static_cast<int>(std::ceil(seconds / h));
  for (int i = 0; i <= n; ++i) tr.q.push_back(cell.plan.pose(t0 + h * i));
  return tr;
}

RobotInput on(workcell::Trajectory tr, RobotMode mode = RobotMode::running, double rate = 1) {
  RobotInput r;
  r.mode = mode;
  r.rate = rate;
  r.trajectory = std::move(tr);
  return r;
}

struct Agreement {
  std::size_t decisions = 0, plan_halts = 0, trajectory_halts = 0;
  std::size_t only_plan = 0, only_trajectory = 0;  ///< HALTs of one input but not the other
};

/// Decides the same people on one cycle of the plan twice, from the plan time and from the
/// plan's motion sampled every 5 ms as a trajectory.
Agreement plan_against_trajectory(const Cell& cell) {
  Agreement a;
  const double read = cell.predictor->plan_read({0, 1, false});
  for (double t0 = 0; t0 < 29; t0 += 0.75) {
    const RobotInput traj = on(sampled_plan(cell, t0, 0.005, read + 0.01));
    for (double x = 0.3; x <= 3.8; x += 0.35)
      for (double y = -0.2; y <= 3.3; y += 0.35)
        for (const auto& [vx, vy] : {std::pair{0.0, 0.0}, {0.6, -0.4}}) {
          const PersonSeen person{"p", {x, y, vx, vy}, 3, 0, {}};
          const auto plan = cell.decide({&person, 1}, {RobotMode::running, t0, 1, std::nullopt});
          const auto followed = cell.decide({&person, 1}, traj);
          EXPECT_TRUE(followed.reason == Reason::clear || followed.reason == Reason::impact_bound)
              << followed.message;
          ++a.decisions;
          a.plan_halts += plan.halt;
          a.trajectory_halts += followed.halt;
          a.only_plan += plan.halt && !followed.halt;
          a.only_trajectory += followed.halt && !plan.halt;
          if (followed.halt && !plan.halt)
            ADD_FAILURE() << "t0 " << t0 << " at (" << x << ", " << y << ") v (" << vx << ", " << vy
                          << "): the trajectory halts (" << followed.message << "), the plan goes ["
                          << plan.upper << "]";
        }
  }
  std::cout << a.decisions << " decisions: " << a.plan_halts << " HALT from the plan time, "
            << a.trajectory_halts << " from the trajectory; " << a.only_plan
            << " only from the plan, " << a.only_trajectory << " only from the trajectory\n";
  return a;
}

TEST(CellApi, APlanSampledFinelyAsATrajectoryDecidesAsThePlan) {
  const Cell& cell = shoe_cell();
  // GO for 0.43 s at full speed, then 1 s of linear braking: 0.93 s of path.
  EXPECT_NEAR(cell.predictor->plan_read({0, 1, false}), 0.43 + 0.5, 1e-12);
  {
    // Occupancy at the step instants: the robot's pose and velocity there are the plan's, up
    // to the interpolation (a·h²/8 = 5e-6 rad, a·h = 8e-3 rad/s at h = 5 ms).
    workcell::Scenario instant = cell.scenario;
    instant.swept_occupancy = false;
    const Cell other(instant, cell.abstraction, cell.plan);
    const Agreement a = plan_against_trajectory(other);
    EXPECT_EQ(a.only_plan, 0u);
    EXPECT_GT(a.plan_halts, 100u);
    EXPECT_LT(a.plan_halts, a.decisions - 100);
  }
  // Swept occupancy (the shipped cell): the plan bounds a link point's speed over a step by
  // its move's peak speed (PlanSegment's profile), the trajectory by each 5 ms interval's, so
  // the trajectory's moving cells are tighter where a move ramps up or down (measured: 568
  // HALTs from the plan time, 529 from the trajectory, 39 only from the plan — a person beside
  // a move that is still ending or starting — and none only from the trajectory).
  const Agreement a = plan_against_trajectory(cell);
  EXPECT_EQ(a.only_trajectory, 0u);
  EXPECT_GT(a.trajectory_halts, 400u);
  EXPECT_LE(a.only_plan, a.plan_halts / 10);
}

/// The arm held at its pose at plan time t0, then swung at 0.9 of the base joint's top speed
/// (π/2 rad/s) by `direction` (+1: counter-clockwise), sampled every 10 ms over 1.5 s.
workcell::Trajectory swing(const Cell& cell, double t0, double direction) {
  workcell::Trajectory tr;
  tr.dt = 0.01;
  const workcell::JointState q0 = cell.plan.pose(t0);
  for (int i = 0; i <= 150; ++i)
    tr.q.push_back({q0.theta + direction * 0.9 * (std::numbers::pi / 2) * tr.dt * i, q0.rho});
  return tr;
}

TEST(CellApi, TheCommittedTrajectoryIsTheMotionJudged) {
  const Cell& cell = shoe_cell();
  // Beside the arc from the conveyor (θ = 180°) towards the laser (90°), 1 m from the base.
  const PersonSeen person{"7", {1.29, 2.21, 0, 0}, 3, 0, {}};
  // At t = 1 s the plan dwells at the conveyor for 2.3 s more: GO. A trajectory that swings
  // the arm towards the person now: HALT.
  const auto dwelling = cell.decide({&person, 1}, {RobotMode::running, 1, 1, std::nullopt});
  EXPECT_FALSE(dwelling.halt) << dwelling.message;
  const auto towards = cell.decide({&person, 1}, on(swing(cell, 1, -1)));
  EXPECT_TRUE(towards.halt);
  EXPECT_EQ(towards.reason, Reason::impact_bound) << towards.message;
  // At t = 3.5 s the plan's fast move sweeps the arc: HALT. A trajectory that swings the arm
  // away from the person, or holds it where it is: GO.
  const auto sweeping = cell.decide({&person, 1}, {RobotMode::running, 3.5, 1, std::nullopt});
  EXPECT_TRUE(sweeping.halt);
  const auto away = cell.decide({&person, 1}, on(swing(cell, 3.5, +1)));
  EXPECT_FALSE(away.halt) << away.message;
  EXPECT_EQ(away.reason, Reason::clear);
  const auto still = cell.decide({&person, 1}, on(swing(cell, 3.5, 0)));
  EXPECT_FALSE(still.halt) << still.message;
  // The mode acts on it as on the plan: held at rest stays GO, resuming along it halts.
  const auto held = cell.decide({&person, 1}, on(swing(cell, 1, -1), RobotMode::held, 0));
  EXPECT_FALSE(held.halt) << held.message;
  EXPECT_EQ(held.reason, Reason::held);
  const auto resuming = cell.decide({&person, 1}, on(swing(cell, 1, -1), RobotMode::resuming, 0));
  EXPECT_TRUE(resuming.halt) << resuming.message;
  // A new track beside it: the first-sighting rule runs on the trajectory too.
  const PersonSeen first{"8", {1.29, 2.21, 0, 0}, 1, 0, {}};
  EXPECT_EQ(cell.decide({&first, 1}, on(swing(cell, 1, -1))).reason, Reason::unknown_velocity);
  EXPECT_FALSE(cell.decide({&first, 1}, on(swing(cell, 1, 0))).halt);
}

TEST(CellApi, AMalformedTrajectoryIsAHaltWithWhatIsWrong) {
  const Cell& cell = shoe_cell();
  const PersonSeen far{"1", {-2.5, -3, 0, 0}, 3, 0, {}};
  const workcell::Trajectory good = swing(cell, 1, 0);
  ASSERT_FALSE(cell.decide({&far, 1}, on(good)).halt);
  const auto refused = [&](const RobotInput& robot, const std::string& message) {
    for (const auto& people :
         {std::span<const PersonSeen>(&far, 1), std::span<const PersonSeen>()}) {
      const auto d = cell.decide(people, robot);
      EXPECT_TRUE(d.halt);
      EXPECT_EQ(d.reason, Reason::robot_state);
      EXPECT_EQ(d.message, message);
      EXPECT_EQ(d.upper, 1);
    }
  };
  auto with = [&](auto change) {
    workcell::Trajectory t = good;
    change(t);
    return on(std::move(t));
  };
  refused(with([](auto& t) { t.dt = 0; }),
          "the trajectory's sample spacing dt = 0 s is not finite and positive");
  refused(with([](auto& t) { t.dt = -0.01; }),
          "the trajectory's sample spacing dt = -0.01 s is not finite and positive");
  refused(with([](auto& t) { t.dt = std::nan(""); }),
          "the trajectory's sample spacing dt = nan s is not finite and positive");
  refused(with([](auto& t) { t.q.resize(1); }),
          "the trajectory has 1 sample; it needs at least 2 (now and later)");
  refused(with([](auto& t) { t.q.clear(); }),
          "the trajectory has 0 samples; it needs at least 2 (now and later)");
  refused(with([](auto& t) { t.q[3].theta = std::nan(""); }),
          "trajectory q[3] = (nan, 1.2) is not finite");
  refused(with([](auto& t) { t.q[3].rho = std::numeric_limits<double>::infinity(); }),
          "trajectory q[3] = (3.141592653589793, inf) is not finite");
  // 0.5 s of samples where a prediction reads 0.93 s (GO for 0.43 s, then braking): the
  // predictor never assumes the robot at rest after the last sample.
  refused(with([](auto& t) { t.q.resize(51); }),
          "the trajectory covers 0.5 s (51 samples 0.01 s apart), less than the 0.93 s of it a "
          "prediction reads from this state");
  refused(with([](auto& t) { t.q[2].rho = 1.5; }),
          "trajectory q[2]: rho = 1.5 m is outside the robot's reach [0.3, 1.4] m");
  refused(with([](auto& t) { t.q[0].rho = 0.2; }),
          "trajectory q[0]: rho = 0.2 m is outside the robot's reach [0.3, 1.4] m");
  refused(with([](auto& t) {
            for (auto& q : t.q) q.theta = 7;
          }),
          "trajectory q[0]: theta = 7 rad is outside [-2 pi, 2 pi] (360 degrees either way, as "
          "the scenario's stations)");
  // 90°/s and 0.5 m/s are the shoe cell's joint limits (its fast class).
  refused(with([](auto& t) { t.q[5].theta += 0.02; }),
          "trajectory q[4] -> q[5]: the base joint would turn at 2.0000000000000018 rad/s, "
          "beyond the robot's 1.5707963267948966 rad/s");
  refused(with([](auto& t) { t.q[5].rho -= 0.01; }),
          "trajectory q[4] -> q[5]: the prismatic joint would move at 1.0000000000000009 m/s, "
          "beyond the robot's 0.5 m/s");
  refused(with([](auto& t) { t.q.assign(workcell::kMaxTrajectorySamples + 1, t.q[0]); }),
          "the trajectory has 10001 samples, more than the 10000 supported");
  RobotInput at = on(good);
  at.plan_time = 3.5;
  refused(at, "plan time 3.5 s given with a trajectory (the trajectory starts now: plan time 0)");
  at = on(good);
  at.rate = std::nan("");
  refused(at, "the robot's plan time or rate is not a finite number");
  // Measured joint speeds are held against the trajectory's first interval.
  at = on(good);
  at.joint_speeds = workcell::JointRates{0.5, 0};
  refused(at,
          "measured joint speeds (0.5, 0) exceed what the robot's state allows (0, 0) + 0.05 "
          "(running on its trajectory's first interval)");
  at = on(swing(cell, 1, -1));
  at.joint_speeds = workcell::JointRates{-1.4, 0};
  EXPECT_NE(cell.decide({&far, 1}, at).reason, Reason::robot_state);
  // Held: nothing is predicted, so a short trajectory does not matter; a malformed one does.
  RobotInput held = on(good, RobotMode::held, 0);
  held.trajectory->q.resize(2);
  EXPECT_EQ(cell.decide({&far, 1}, held).reason, Reason::held);
  held.trajectory->q[1].rho = 2;
  EXPECT_EQ(cell.decide({&far, 1}, held).reason, Reason::robot_state);
}

/// Feeds `lines` (numbered from 1) at one wall time; every decision, the open tick's last.
std::vector<TickDecision> feed_all(Monitor& m, const std::vector<std::string>& lines) {
  std::vector<TickDecision> out;
  std::size_t n = 0;
  for (const auto& line : lines)
    for (auto& d : m.feed(line, ++n, 0.0)) out.push_back(std::move(d));
  if (auto last = m.finish()) out.push_back(std::move(*last));
  return out;
}

/// Three ticks of a person standing at (1.29, 2.21), each with the robot line `robot`.
std::vector<std::string> three_ticks(const std::string& robot) {
  std::vector<std::string> lines;
  for (const char* t : {"0", "0.33", "0.66"}) {
    lines.push_back(fmt::format(R"({{"t": {}, "robot": {}}})", t, robot));
    lines.push_back(fmt::format("{},7,1.29,2.21", t));
    lines.push_back(fmt::format(R"({{"t": {}, "end": true}})", t));
  }
  return lines;
}

TEST(CellApi, TheMonitorReadsTheCommittedTrajectoryFromRobotLines) {
  const Cell& cell = shoe_cell();
  const PersonSeen person{"7", {1.29, 2.21, 0, 0}, 3, 0, {}};
  for (const double direction : {-1.0, +1.0}) {
    const RobotInput robot = on(swing(cell, 1, direction));
    // The robot line as the library writes it reads back to the same trajectory, bit for bit.
    const std::string line = workcell::robot_line(0.66, robot);
    std::string error;
    const auto parsed = workcell::parse_input_line(line, error);
    ASSERT_TRUE(parsed) << error;
    ASSERT_EQ(parsed->kind, workcell::InputLine::Kind::robot);
    ASSERT_TRUE(parsed->robot.robot.trajectory);
    EXPECT_EQ(parsed->robot.robot.trajectory->dt, robot.trajectory->dt);
    ASSERT_EQ(parsed->robot.robot.trajectory->q.size(), robot.trajectory->q.size());
    for (std::size_t i = 0; i < robot.trajectory->q.size(); ++i) {
      EXPECT_EQ(parsed->robot.robot.trajectory->q[i].theta, robot.trajectory->q[i].theta);
      EXPECT_EQ(parsed->robot.robot.trajectory->q[i].rho, robot.trajectory->q[i].rho);
    }
    EXPECT_EQ(line.find("plan_time"), std::string::npos) << line;
    // Three ticks: the third (velocity and acceleration known, zero) is the API's decision.
    const std::string json =
        line.substr(line.find("\"robot\":") + 8, line.size() - 1 - (line.find("\"robot\":") + 8));
    Monitor m = cell.monitor();
    const auto d = feed_all(m, three_ticks(json));
    ASSERT_EQ(d.size(), 3u);
    const auto api = cell.decide({&person, 1}, robot);
    EXPECT_EQ(d[2].halt, api.halt) << d[2].reason;
    EXPECT_EQ(d[2].code, api.reason);
    EXPECT_EQ(d[2].lower, api.lower);
    EXPECT_EQ(d[2].upper, api.upper);
    EXPECT_EQ(d[2].halt, direction < 0);  // towards the person: HALT; away: GO
    ASSERT_TRUE(d[2].plan_time);
    EXPECT_EQ(*d[2].plan_time, 0);  // on the trajectory: now
    EXPECT_EQ(d[2].robot_mode, RobotMode::running);
    // The first tick is a first sighting, judged against the trajectory too (the arm moves
    // either way: a person running at it could reach it).
    const PersonSeen first{"7", {1.29, 2.21, 0, 0}, 1, 0, {}};
    EXPECT_EQ(d[0].code, cell.decide({&first, 1}, robot).reason) << d[0].reason;
    EXPECT_EQ(d[0].code, Reason::unknown_velocity) << d[0].reason;
  }
}

TEST(CellApi, TheMonitorLocatesAMalformedTrajectoryByLineAndField) {
  const Cell& cell = shoe_cell();
  const auto first = [&](const std::string& trajectory) {
    Monitor m = cell.monitor();
    return feed_all(m, three_ticks(R"({"mode": "running", "trajectory": )" + trajectory + "}"));
  };
  const auto bad_input = [&](const std::string& trajectory, const std::string& message) {
    const auto d = first(trajectory);
    ASSERT_FALSE(d.empty());
    for (const auto& x : d) EXPECT_TRUE(x.halt) << trajectory;
    EXPECT_EQ(d[0].code, Reason::bad_input) << trajectory;
    EXPECT_EQ(d[0].reason, "bad input at line 1: " + message);
  };
  const std::string ok_q = "[[3.14, 1.2], [3.14, 1.2], [3.14, 1.2]]";
  bad_input(R"({"dt": 0, "q": )" + ok_q + "}",
            R"("robot"."trajectory"."dt" must be finite and positive, found 0)");
  bad_input(R"({"dt": -0.5, "q": )" + ok_q + "}",
            R"("robot"."trajectory"."dt" must be finite and positive, found -0.5)");
  // JSON has no NaN or infinity, and a number beyond a double's range does not parse.
  bad_input(R"({"dt": 1e400, "q": )" + ok_q + "}", "not a JSON object");
  bad_input(R"({"dt": "0.1", "q": )" + ok_q + "}",
            R"(expected a number for "robot"."trajectory"."dt" (s between samples))");
  bad_input(R"({"q": )" + ok_q + "}",
            R"(expected a number for "robot"."trajectory"."dt" (s between samples))");
  bad_input(R"({"dt": 0.1, "q": [[3.14, 1.2]]})",
            R"("robot"."trajectory"."q" has 1 sample, expected 2 to 10000 (now and later))");
  bad_input(R"({"dt": 0.1, "q": {"0": [3.14, 1.2]}})",
            R"(expected an array of samples [theta rad, rho m] for "robot"."trajectory"."q")");
  bad_input(R"({"dt": 0.1, "q": [[3.14, 1.2], [3.14, 1.2], [3.14, "1.2"]]})",
            R"(expected [theta rad, rho m] (two numbers) for "robot"."trajectory"."q"[2])");
  bad_input(R"({"dt": 0.1, "q": [[3.14, 1.2], [3.14, 1.2, 0]]})",
            R"(expected [theta rad, rho m] (two numbers) for "robot"."trajectory"."q"[1])");
  bad_input(R"({"dt": 0.1, "q": [[3.14, 1.2], [1e400, 1.2]]})", "not a JSON object");
  bad_input(R"({"dt": 0.1, "q": )" + ok_q + R"(, "t0": 2})",
            R"(unknown key "t0" in "robot"."trajectory" (expected "dt" and "q"))");
  bad_input(
      "[0.1]",
      R"(expected an object {"dt": s, "q": [[theta rad, rho m], ...]} for "robot"."trajectory")");
  bad_input(R"({"dt": 0.1, "q": [[NaN, 1.2], [3.14, 1.2]]})", "not a JSON object");
  {
    Monitor m = cell.monitor();
    const auto d = feed_all(
        m, three_ticks(R"({"mode": "running", "plan_time": 1, "trajectory": {"dt": 0.1, "q": )" +
                       ok_q + "}}"));
    ASSERT_FALSE(d.empty());
    EXPECT_EQ(d[0].reason,
              R"(bad input at line 1: "plan_time" and "trajectory" in "robot" exclude each )"
              R"(other (a trajectory starts now))");
  }
  // Well formed, but not a trajectory this robot can follow or this prediction can use: the
  // rule's robot_state, with the robot line's number.
  const auto robot_state = [&](const std::string& trajectory, const std::string& message) {
    const auto d = first(trajectory);
    ASSERT_EQ(d.size(), 3u);
    for (const auto& x : d) {
      EXPECT_TRUE(x.halt);
      EXPECT_EQ(x.code, Reason::robot_state) << x.reason;
    }
    EXPECT_EQ(d[0].reason, "robot line 1: " + message);
    EXPECT_EQ(d[2].reason, "robot line 7: " + message);
  };
  robot_state(R"({"dt": 0.1, "q": [[3.14, 1.2], [3.14, 1.5], [3.14, 1.2]]})",
              "trajectory q[1]: rho = 1.5 m is outside the robot's reach [0.3, 1.4] m");
  robot_state(R"({"dt": 0.1, "q": )" + ok_q + "}",
              "the trajectory covers 0.2 s (3 samples 0.1 s apart), less than the 0.93 s of it a "
              "prediction reads from this state");
  std::string long_q = "[3.14, 1.2]";
  for (int i = 0; i < 10; ++i) long_q += ", [3.14, 1.2]";
  robot_state(R"({"dt": 0.1, "q": [)" + long_q + R"(, [3.5, 1.2]]})",
              "trajectory q[10] -> q[11]: the base joint would turn at 3.5999999999999988 rad/s, "
              "beyond the robot's 1.5707963267948966 rad/s");
}

TEST(WorkCellApi, TakesTheCommittedTrajectoryAsAValue) {
  auto loaded = WorkCell::load(kExamples + "shoe-cell.yaml", kExamples + "motion-model-0.33.json");
  ASSERT_TRUE(loaded) << (loaded.errors.empty() ? "" : loaded.errors.front());
  const WorkCell& cell = *loaded.cell;
  const PersonSeen person{"7", {1.29, 2.21, 0, 0}, 3, 0, {}};
  // The arm at the conveyor (θ = π, ρ = 1.2), swung towards the person or held there.
  workcell::Trajectory towards{0.01, {}}, still{0.01, {}};
  for (int i = 0; i <= 150; ++i) {
    towards.q.push_back({std::numbers::pi - 1.4 * 0.01 * i, 1.2});
    still.q.push_back({std::numbers::pi, 1.2});
  }
  RobotInput robot;
  robot.trajectory = towards;
  const auto halt = cell.decide({&person, 1}, robot);
  EXPECT_TRUE(halt.halt);
  EXPECT_EQ(halt.reason, Reason::impact_bound) << halt.message;
  robot.trajectory = still;
  EXPECT_FALSE(cell.decide({&person, 1}, robot).halt);
  robot.trajectory->q[7].rho = std::nan("");
  const auto nan = cell.decide({&person, 1}, robot);
  EXPECT_TRUE(nan.halt);
  EXPECT_EQ(nan.reason, Reason::robot_state);
  EXPECT_EQ(nan.message, "trajectory q[7] = (3.141592653589793, nan) is not finite");
}

TEST(CellApi, SeveralPeopleShareOneBound) {
  const Cell& cell = shoe_cell();
  const double theta = cell.scenario.halt_threshold;
  // Run to the horizon (no early exit), a person's impact probability lies in [bad, upper].
  workcell::PredictorOptions o = cell.predictor->options();
  o.early_exit = false;
  const workcell::CollisionPredictor exact(*cell.predictor, o);
  // A person whose probability is at least θ/2 (bad ≥ 0.5θ; 0.6θ, say) and below θ: alone a
  // GO; two of them may together reach θ (the union bound is at least 2·bad ≥ θ), so HALT — the
  // bound over the people, not the largest of them. The scan starts near the arc the link
  // sweeps at t = 3 s (x ≥ 1.2, y ≥ 1.5), where such places are.
  std::optional<PersonSeen> found;
  for (double x = 1.2; x < 3.0 && !found; x += 0.05)
    for (double y = 1.5; y < 3.0 && !found; y += 0.05) {
      const PersonSeen p{"a", {x, y, 0.5, 0.5}, 3, 0, {}};
      const workcell::RobotState at{3.0, 1, false};
      // The cell's own predictor (early exit) first, to skip the places that cannot qualify:
      // bad ≤ the true probability ≤ upper on any stop, so upper < θ/2 or bad ≥ θ rules it out.
      const auto fast = cell.predictor->predict(p.state, at);
      if (fast.status != workcell::PredictionStatus::ok || fast.upper() < 0.5 * theta ||
          fast.bad >= theta)
        continue;
      const auto q = exact.predict(p.state, at);
      if (q.status == workcell::PredictionStatus::ok && q.bad >= 0.5 * theta &&
          q.upper() < 0.95 * theta)
        found = p;
    }
  ASSERT_TRUE(found) << "no person with a probability in [θ/2, θ) on the scan";
  const RobotInput robot{RobotMode::running, 3.0, 1, std::nullopt};
  const auto one = cell.decide({&*found, 1}, robot);
  EXPECT_FALSE(one.halt) << one.message;
  EXPECT_LT(one.upper, theta);
  const PersonSeen two[] = {*found, {"b", found->state, 3, 0, {}}};
  const auto both = cell.decide(two, robot);
  EXPECT_TRUE(both.halt) << both.message;
  EXPECT_EQ(both.reason, Reason::impact_bound);
  EXPECT_GE(both.upper, theta);
  ASSERT_EQ(both.people.size(), 2u);
  EXPECT_FALSE(both.people[0].halt);  // neither alone halts: together they do
  EXPECT_FALSE(both.people[1].halt);
  EXPECT_NE(both.message.find("the 2 people together"), std::string::npos) << both.message;
}

/// A calibration for `cell` whose bins all hold `decisions` GO decisions without an impact.
workcell::Calibration calibration_of(const Cell& cell, std::size_t decisions) {
  workcell::Calibration c;
  c.abstraction_checksum = workcell::abstraction_checksum(cell.abstraction);
  c.bins = workcell::calibration_bins();
  for (auto& b : c.bins) b.decisions = decisions;
  workcell::set_bounds(c.bins, c.confidence);
  return c;
}

TEST(CellApi, ACalibrationRaisesTheBoundsThatDecide) {
  const Cell& cell = shoe_cell();
  const double theta = cell.scenario.halt_threshold;  // 0.05
  // 4.5 m from the base, beyond the arm's reach and a horizon's walk: the model is sure.
  const PersonSeen far{"far", {6, 5, 0, 0}, 3, 0, {}};
  const RobotInput robot{RobotMode::running, 3.5, 1, std::nullopt};
  const auto raw = cell.decide({&far, 1}, robot);
  ASSERT_FALSE(raw.halt) << raw.message;
  ASSERT_LT(raw.upper, 1e-6);
  workcell::DecisionOptions o;
  // 10^6 decisions a bin without an impact: the calibration claims 4.9e-6, more than the model.
  o.calibration = std::make_shared<const workcell::Calibration>(calibration_of(cell, 1000000));
  const auto rich = cell.rule->with(o).decide({&far, 1}, robot);
  EXPECT_FALSE(rich.halt) << rich.message;
  ASSERT_EQ(rich.people.size(), 1u);
  EXPECT_DOUBLE_EQ(*rich.people[0].upper, o.calibration->bins[0].bound);
  EXPECT_DOUBLE_EQ(*rich.people[0].model_upper, *raw.people[0].upper);
  EXPECT_DOUBLE_EQ(rich.upper, o.calibration->bins[0].bound);
  // 50 a bin: it can claim no less than 0.094 — at θ = 0.05 everybody seen halts.
  o.calibration = std::make_shared<const workcell::Calibration>(calibration_of(cell, 50));
  ASSERT_GT(o.calibration->bins[0].bound, theta);
  const auto poor = cell.rule->with(o).decide({&far, 1}, robot);
  EXPECT_TRUE(poor.halt);
  EXPECT_EQ(poor.reason, Reason::impact_bound);
  EXPECT_NE(poor.message.find("the calibration's least bound is 0.094"), std::string::npos)
      << poor.message;
  EXPECT_FALSE(cell.rule->with(o).decide({}, robot).halt);  // nobody seen
  // 190 a bin (0.026 each): one person GO, two together reach θ by the union bound.
  o.calibration = std::make_shared<const workcell::Calibration>(calibration_of(cell, 190));
  const double each = o.calibration->bins[0].bound;
  ASSERT_LT(each, theta);
  ASSERT_GE(2 * each, theta);
  const auto rule = cell.rule->with(o);
  EXPECT_FALSE(rule.decide({&far, 1}, robot).halt);
  const PersonSeen two[] = {far, {"far2", {6, 5.5, 0, 0}, 3, 0, {}}};
  const auto both = rule.decide(two, robot);
  EXPECT_TRUE(both.halt);
  EXPECT_NE(both.message.find("the 2 people together"), std::string::npos) << both.message;
  // Other settings keep the calibration (a --threshold never drops it).
  workcell::DecisionOptions other;
  other.threshold = 0.04;
  EXPECT_EQ(rule.with(other).calibration(), o.calibration);
}

// What a calibration run bins: every prediction to the horizon, unpruned — the same verdicts,
// and a bound the early exit's never undercuts (so online a decision's bin claims at least what
// its exact bound's bin says).
TEST(CellApi, ExactBoundsDecideAsTheEarlyExitWithBoundsBelowIts) {
  const Cell& cell = shoe_cell();
  // No deadline on either rule: it compares verdicts and bounds, and the slower exact run
  // overruns dt under a sanitizer (a deadline HALT, CI's ASan stage, 2026-12-22).
  workcell::DecisionOptions o;
  o.deadline_ms = -1;
  const auto early = cell.rule->with(o);
  o.exact_bounds = true;
  const auto exact = cell.rule->with(o);
  EXPECT_TRUE(exact.exact_bounds());
  EXPECT_FALSE(early.exact_bounds());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> px(0.5, 3.5), py(0.2, 3.0), v(-1.2, 1.2), t(0, 40);
  int tested = 0, looser = 0;
  for (int k = 0; k < 30; ++k) {
    const PersonSeen p{"p", {px(rng), py(rng), v(rng), v(rng)}, 3, 0, {}};
    const RobotInput robot{RobotMode::running, t(rng), 1, std::nullopt};
    const auto a = early.decide({&p, 1}, robot);
    const auto b = exact.decide({&p, 1}, robot);
    ASSERT_EQ(a.halt, b.halt) << k << ": " << a.message << " / " << b.message;
    if (!a.people[0].upper || !b.people[0].upper) continue;
    ++tested;
    EXPECT_LE(*b.people[0].upper, *a.people[0].upper + 1e-12) << k;
    looser += *b.people[0].upper < *a.people[0].upper - 1e-12;
    ASSERT_TRUE(b.people[0].prediction);
    EXPECT_FALSE(b.people[0].prediction->stopped_early);
    EXPECT_EQ(b.people[0].prediction->dropped, 0);
  }
  EXPECT_GE(tested, 20);
  EXPECT_GT(looser, 3);  // the early exit's bounds are looser, not the same numbers
}

// A tracker with noise (DecisionOptions::tracker_sigma): the prediction starts from the cells
// the estimate's error allows, so a person walking past whose point estimate is nearly safe is
// judged on where the noise says they may be; a first sighting reaches 4 sigma further; a
// sigma that is not a number is a HALT.
TEST(CellApi, ATrackersNoiseSpreadsThePredictionsStart) {
  const Cell& cell = shoe_cell();
  workcell::DecisionOptions o;
  o.deadline_ms = -1;
  o.threshold = 1e-4;
  const auto ideal = cell.rule->with(o);
  o.tracker_sigma = 0.05;
  const auto noisy = cell.rule->with(o);
  EXPECT_EQ(noisy.tracker_sigma(), 0.05);
  // 3 m out at 0.3 m/s (5 cm of noise per sample: the differenced velocity is uncertain by
  // 0.21 m/s); tests/cli's PredictAndMonitorTakeTheTrackersNoise shows the bound it moves.
  const PersonSeen walker{"w", {3, 3, 0.3, 0}, 3, 0, {}};
  const RobotInput robot{RobotMode::running, 3, 1, std::nullopt};
  const auto a = ideal.decide({&walker, 1}, robot), b = noisy.decide({&walker, 1}, robot);
  ASSERT_TRUE(a.people[0].upper && b.people[0].upper) << a.message << " / " << b.message;
  EXPECT_FALSE(a.halt);
  EXPECT_NE(*a.people[0].upper, *b.people[0].upper);
  // The decision's bound is the spread's: the rule's predictor from noisy_start gives the same.
  const workcell::CollisionPredictor at_theta(*cell.predictor, [&] {
    auto p = cell.predictor->options();
    p.halt_threshold = 1e-4;
    return p;
  }());
  const auto direct = at_theta.predict(
      workcell::noisy_start(*cell.transitions, walker.state, 0.05, cell.scenario.dt),
      workcell::robot_state(robot));
  ASSERT_EQ(direct.status, workcell::PredictionStatus::ok) << direct.decided_by;
  EXPECT_EQ(b.halt, direct.halt);
  EXPECT_NEAR(*b.people[0].upper, std::min(1.0, std::max(direct.upper(), 1 - direct.safe)), 1e-9);

  // First sightings: walk out from the arm to the first place the ideal tracker's rule lets
  // go; with 0.05 m of noise that place can still be reached.
  // (The fast move of plan seed 1 at 3.5 s, as in PredictFarAwayIsGoAndNearTheFastArmIsHalt.)
  const RobotInput moving{RobotMode::running, 3.5, 1, std::nullopt};
  std::optional<double> first_go;
  for (double y = 2.0; y < 7.5 && !first_go; y += 0.01) {  // out from the base (2, 1.5)
    const PersonSeen seen{"new", {2.0, y, 0, 0}, 1, 0, {}};
    const auto d = ideal.decide({&seen, 1}, moving);
    if (!d.halt)
      first_go = y;
    else
      ASSERT_EQ(d.reason, Reason::unknown_velocity) << y << ": " << d.message;
  }
  ASSERT_TRUE(first_go);
  ASSERT_GT(*first_go, 2.1);
  const PersonSeen edge{"new", {2.0, *first_go, 0, 0}, 1, 0, {}};
  const auto e = noisy.decide({&edge, 1}, moving);
  EXPECT_TRUE(e.halt) << *first_go;
  EXPECT_EQ(e.reason, Reason::unknown_velocity) << e.message;

  // A calibration made with another tracker noise: its bins were counted on other bounds.
  {
    workcell::DecisionOptions with_table;
    with_table.deadline_ms = -1;
    with_table.tracker_sigma = 0.05;
    with_table.calibration =
        std::make_shared<const workcell::Calibration>(calibration_of(cell, 200));
    ASSERT_EQ(with_table.calibration->tracker_sigma, 0);
    const auto d = cell.rule->with(with_table).decide({&walker, 1}, robot);
    EXPECT_TRUE(d.halt);
    EXPECT_EQ(d.reason, Reason::cannot_predict);
    EXPECT_NE(d.message.find("the calibration was made for a tracker noise of 0 m, the rule "
                             "assumes 0.05 m"),
              std::string::npos)
        << d.message;
  }
  for (const double bad :
       {-0.01, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    o.tracker_sigma = bad;
    const auto d = cell.rule->with(o).decide({&walker, 1}, robot);
    EXPECT_TRUE(d.halt);
    EXPECT_EQ(d.reason, Reason::cannot_predict);
    EXPECT_NE(d.message.find("the tracker's noise sigma"), std::string::npos) << d.message;
  }
}

TEST(CellApi, LoadsACalibrationMadeForItsAbstractionOnly) {
  const Cell& cell = shoe_cell();
  hrisk::testing::TempDir dir;
  workcell::Calibration c = calibration_of(cell, 200);
  const auto good = dir.write("good.json", workcell::calibration_json(c));
  CellOptions options;
  options.calibration = good;
  const auto loaded =
      load_cell(kExamples + "shoe-cell.yaml", kExamples + "motion-model-0.33.json", options);
  ASSERT_TRUE(loaded) << (loaded.errors.empty() ? "" : loaded.errors.front());
  ASSERT_TRUE(loaded.cell->calibration);
  EXPECT_EQ(loaded.cell->rule->calibration(), loaded.cell->calibration);
  const auto d = loaded.cell->decide({{6, 5, 0, 0}}, 3.5);
  EXPECT_DOUBLE_EQ(d.upper, c.bins[0].bound);
  // A table of another abstraction (model, grid or version) is refused.
  c.abstraction_checksum ^= 1;
  const auto other_path = dir.write("other.json", workcell::calibration_json(c));
  const auto other =
      workcell::load_calibration_for(other_path.string(), cell.abstraction, "shoe.hra");
  EXPECT_FALSE(other.calibration);
  EXPECT_EQ(other.error.rfind(other_path.string() +
                                  ": error: $.abstraction_checksum: the table was made with the "
                                  "abstraction ",
                              0),
            0u)
      << other.error;
  EXPECT_NE(other.error.find("not with shoe.hra"), std::string::npos) << other.error;
  EXPECT_NE(other.error.find("hrisk simulate --write-calibration"), std::string::npos);
  // Through load_cell: an error as data, no cell.
  options.calibration = other_path;
  const auto refused =
      load_cell(kExamples + "shoe-cell.yaml", kExamples + "motion-model-0.33.json", options);
  EXPECT_FALSE(refused);
  ASSERT_EQ(refused.errors.size(), 1u);
  EXPECT_NE(refused.errors[0].find("$.abstraction_checksum"), std::string::npos);
}

TEST(CellApi, ErrorsComeBackAsData) {
  hrisk::testing::TempDir dir;
  const auto missing = load_cell(dir.path() / "none.yaml", kExamples + "motion-model-0.33.json");
  EXPECT_FALSE(missing);
  ASSERT_EQ(missing.errors.size(), 1u);
  EXPECT_NE(missing.errors[0].find("cannot open the file"), std::string::npos) << missing.errors[0];
  ASSERT_EQ(missing.diagnostics.size(), 1u);  // the same, as data
  EXPECT_EQ(missing.diagnostics[0].message, "cannot open the file");
  EXPECT_EQ(missing.diagnostics[0].file, (dir.path() / "none.yaml").string());
  const auto bad_model = load_cell(kExamples + "shoe-cell.yaml", dir.write("m.json", "{"));
  EXPECT_FALSE(bad_model);
  ASSERT_FALSE(bad_model.errors.empty());
  EXPECT_NE(bad_model.errors[0].find("m.json"), std::string::npos) << bad_model.errors[0];
  const auto bad_hra = load_cell(kExamples + "shoe-cell.yaml", dir.write("x.hra", "nonsense"));
  EXPECT_FALSE(bad_hra);
  ASSERT_FALSE(bad_hra.errors.empty());
  EXPECT_NE(bad_hra.errors[0].find("x.hra"), std::string::npos) << bad_hra.errors[0];
  ASSERT_EQ(bad_hra.diagnostics.size(), 1u);
  EXPECT_EQ(bad_hra.diagnostics[0].severity, Severity::error);
  EXPECT_EQ(bad_hra.diagnostics[0].file, (dir.path() / "x.hra").string());
  // Built from a model fitted at another dt: a warning, not an error.
  const auto other_dt = load_cell(kExamples + "shoe-cell.yaml", kExamples + "motion-model.json");
  EXPECT_TRUE(other_dt);
  ASSERT_EQ(other_dt.warnings.size(), 1u);
  EXPECT_NE(other_dt.warnings[0].find("was fitted at dt = 0.4 s"), std::string::npos)
      << other_dt.warnings[0];
}

}  // namespace
}  // namespace hrisk
