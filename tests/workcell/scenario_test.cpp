// Scenario files: the bundled example, the horizon rule, and every error path with its text.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "workcell/scenario.hpp"

namespace hrisk::workcell {
namespace {

constexpr double pi = std::numbers::pi;

const std::string minimal = R"(workspace:
  x: [0, 4]
  y: [0, 3]
grid:
  dx: 0.05
  dt: 0.25
stop_time: 1.0
human:
  radius: 0.3
thresholds:
  relative_speed: 0.2
  halt_probability: 0.01
robot:
  base: [2, 1.5]
  link_width: 0.1
  reach: [0.2, 1.2]
  limits:
    theta: {speed: 90, accel: 180}
    rho: {speed: 0.5, accel: 1}
task:
  stations:
    home: {theta: 0, rho: 0.5}
    work: {theta: 90, rho: 1.0}
  start: home
  cycle:
    - dwell: pick
      duration: [1, 2]
    - move: work
      speed: fast
    - dwell: weld
      duration: 3
    - move: home
)";

// The minimal file with `from` replaced by `to` (which must occur once).
std::string edited(const std::string& from, const std::string& to) {
  const auto at = minimal.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(minimal.find(from, at + 1), std::string::npos) << from;
  std::string s = minimal;
  return s.replace(at, from.size(), to);
}

// All issues, formatted.
std::string errors(const std::string& text) {
  const ScenarioResult r = parse_scenario(text, "cell.yaml");
  EXPECT_EQ(r.scenario.has_value(), r.issues.empty());
  std::string out;
  for (const auto& issue : r.issues) out += format(issue);
  return out;
}

TEST(HorizonSteps, CeilingWithFloatingPointGuard) {
  EXPECT_EQ(horizon_steps(1.0, 0.33), 4u);        // 3.03 steps: ceil is 4
  EXPECT_EQ(horizon_steps(1.0, 0.33, 0.01), 3u);  // 0.99 / 0.33 = 3.0000000000000004
  EXPECT_EQ(horizon_steps(0.3, 0.1), 3u);         // 2.9999999999999996
  EXPECT_EQ(horizon_steps(0.7, 0.1), 7u);         // 6.999999999999999
  EXPECT_EQ(horizon_steps(1.0, 0.25), 4u);
  EXPECT_EQ(horizon_steps(1.0, 0.3), 4u);
  EXPECT_EQ(horizon_steps(0.1, 1.0), 1u);
  EXPECT_EQ(horizon_steps(0, 1.0), 0u);
}

TEST(Scenario, MinimalFileLoads) {
  const ScenarioResult r = parse_scenario(minimal, "cell.yaml");
  ASSERT_TRUE(r.scenario) << errors(minimal);
  const Scenario& s = *r.scenario;
  EXPECT_EQ(s.workspace.x_max, 4);
  EXPECT_EQ(s.workspace.y_max, 3);
  EXPECT_EQ(s.dx, 0.05);
  // The defaults: what a GO commits to, (0.25 + 0 + 1) / 0.25 = 5 steps, swept, robot speed.
  EXPECT_EQ(s.question, Question::go_commitment);
  EXPECT_EQ(s.decision_latency, 0);
  EXPECT_EQ(s.go_time(), 0.25);
  EXPECT_EQ(s.steps(), 5u);
  EXPECT_EQ(s.human_radius, 0.3);
  EXPECT_EQ(s.relative_speed_threshold, 0.2);
  EXPECT_EQ(s.impact_rule, ImpactRule::robot_speed);
  EXPECT_EQ(s.robot_speed_threshold, 0.25);
  EXPECT_EQ(s.impact_threshold(), 0.25);
  EXPECT_EQ(s.halt_threshold, 0.01);
  EXPECT_TRUE(s.swept_occupancy);
  EXPECT_EQ(s.braking().rate(0.5), 0.5);  // linear by default
  EXPECT_EQ(s.robot.base.x(), 2);
  EXPECT_EQ(s.robot.link_width, 0.1);
  EXPECT_EQ(s.robot.rho_max, 1.2);
  EXPECT_DOUBLE_EQ(s.program.limits.theta.max_speed, pi / 2);
  EXPECT_DOUBLE_EQ(s.program.limits.theta.max_accel, pi);
  EXPECT_EQ(s.program.limits.rho.max_accel, 1);
  EXPECT_EQ(s.program.slow.speed, 0.25);  // default speed classes
  EXPECT_EQ(s.program.fast.speed, 1);
  ASSERT_EQ(s.program.stations.size(), 2u);
  EXPECT_EQ(s.program.stations[1].name, "work");
  EXPECT_DOUBLE_EQ(s.program.stations[1].q.theta, pi / 2);
  ASSERT_EQ(s.program.phases.size(), 4u);
  EXPECT_EQ(s.program.phases[0].kind, Phase::Kind::dwell);
  EXPECT_EQ(s.program.phases[0].min_duration, 1);
  EXPECT_EQ(s.program.phases[0].max_duration, 2);
  EXPECT_EQ(s.program.phases[1].name, "to work");
  EXPECT_EQ(s.program.phases[1].target, 1u);
  EXPECT_EQ(s.program.phases[1].speed, SpeedClass::fast);
  EXPECT_EQ(s.program.phases[2].min_duration, 3);
  EXPECT_EQ(s.program.phases[2].max_duration, 3);
  EXPECT_EQ(s.program.phases[3].speed, SpeedClass::slow);
}

TEST(Scenario, BundledShoeCell) {
  const ScenarioResult r = load_scenario(HRISK_SOURCE_DIR "/examples/shoe-cell.yaml");
  ASSERT_TRUE(r.scenario) << (r.issues.empty() ? "" : format(r.issues[0]));
  const Scenario& s = *r.scenario;
  EXPECT_EQ(s.name, "shoe-cell");
  EXPECT_EQ(s.dt, 0.33);
  EXPECT_EQ(s.stop_time, 1.0);
  EXPECT_EQ(s.dx, 0.05);
  EXPECT_EQ(s.decision_latency, 0.1);
  EXPECT_EQ(s.steps(), 5u);  // ceil((0.33 + 0.1 + 1) / 0.33) = ceil(4.33)
  EXPECT_EQ(s.question, Question::go_commitment);
  EXPECT_EQ(s.impact_rule, ImpactRule::robot_speed);
  EXPECT_TRUE(s.swept_occupancy);
  // The tracker sees every policy's range: reach 1.4 m + a 2.3 m sensor range around the base.
  EXPECT_LE(s.workspace.x_min, s.robot.base.x() - 3.7);
  EXPECT_GE(s.workspace.x_max, s.robot.base.x() + 3.7);
  EXPECT_LE(s.workspace.y_min, s.robot.base.y() - 3.7);
  EXPECT_GE(s.workspace.y_max, s.robot.base.y() + 3.7);
  EXPECT_EQ(s.program.stations.size(), 4u);
  EXPECT_EQ(s.human_radius, 0.25);
  EXPECT_EQ(s.relative_speed_threshold, 0.25);
  EXPECT_EQ(s.halt_threshold, 0.05);
  EXPECT_EQ(s.program.stations[s.program.start].name, "conveyor");
  EXPECT_EQ(s.program.phases[3].name, "roughing pass");
}

// examples/collision.pctl restates the shoe cell's m, relative speed and halt threshold.
TEST(Scenario, CollisionPropertiesMatchTheShoeCell) {
  const ScenarioResult r = load_scenario(HRISK_SOURCE_DIR "/examples/shoe-cell.yaml");
  ASSERT_TRUE(r.scenario);
  std::ifstream in(HRISK_SOURCE_DIR "/examples/collision.pctl");
  std::stringstream text;
  text << in.rdbuf();
  const std::string pctl = text.str();
  EXPECT_NE(pctl.find("const int    m         = " + std::to_string(r.scenario->steps()) + ";"),
            std::string::npos);
  EXPECT_NE(pctl.find("const double v_rel_max = 0.25;"), std::string::npos);
  EXPECT_NE(pctl.find("\"halt\": P>=0.05 [ F<=m \"impact\" ]"), std::string::npos);
  EXPECT_EQ(r.scenario->relative_speed_threshold, 0.25);
  EXPECT_EQ(r.scenario->halt_threshold, 0.05);
}

TEST(Scenario, OptionalKeys) {
  const auto r =
      parse_scenario(edited("stop_time: 1.0\n",
                            "name: test cell\nstop_time: 1.0\nstop_time_tolerance: 0.05\n"
                            "prediction: {question: plan}\n"
                            "occupancy: {swept: yes, sweep_tolerance: 0.01}\n") +
                         "  speed_classes:\n    slow: {speed: 0.5}\n",
                     "cell.yaml");
  ASSERT_TRUE(r.scenario);
  EXPECT_EQ(r.scenario->name, "test cell");
  EXPECT_EQ(r.scenario->stop_time_tolerance, 0.05);
  EXPECT_EQ(r.scenario->steps(), 4u);  // 0.95 / 0.25 = 3.8
  EXPECT_TRUE(r.scenario->swept_occupancy);
  EXPECT_EQ(r.scenario->sweep_tolerance, 0.01);
  EXPECT_EQ(r.scenario->program.slow.speed, 0.5);
  EXPECT_EQ(r.scenario->program.slow.accel, 0.25);
}

// Values that parse but mean nothing (issue "Nothing fails unsafe"): a station at 1e300°, joint
// limits beyond any arm, a move that would never end — each a located error, never a cell whose
// modelled arm stands still while its plan says "fast".
TEST(ScenarioErrors, ValuesThatParseButMeanNothing) {
  auto first_line = [](const std::string& e) { return e.substr(0, e.find('\n')); };
  EXPECT_EQ(
      first_line(errors(edited("work: {theta: 90, rho: 1.0}", "work: {theta: 1e300, rho: 1.0}"))),
      "cell.yaml:23:19: error: 'task.stations.work.theta' = 1e+300 degrees is outside "
      "[-360, 360]");
  EXPECT_EQ(first_line(errors(
                edited("theta: {speed: 90, accel: 180}", "theta: {speed: 1e9, accel: 180}"))),
            "cell.yaml:18:20: error: 'robot.limits.theta.speed' = 1e+09 is beyond any arm's (at "
            "most 3600)");
  EXPECT_EQ(
      first_line(errors(edited("rho: {speed: 0.5, accel: 1}", "rho: {speed: 0.5, accel: 1e6}"))),
      "cell.yaml:19:30: error: 'robot.limits.rho.accel' = 1e+06 is beyond any arm's (at "
      "most 1000)");
  // Slow enough limits make the quarter turn to 'work' take longer than an hour.
  const std::string crawl =
      errors(edited("theta: {speed: 90, accel: 180}", "theta: {speed: 0.001, accel: 0.001}"));
  EXPECT_NE(crawl.find("error: the move from 'home' to 'work' takes"), std::string::npos) << crawl;
  EXPECT_NE(crawl.find("at most 3600 s are supported"), std::string::npos) << crawl;
  // At the edges of the ranges: accepted.
  EXPECT_EQ(errors(edited("work: {theta: 90, rho: 1.0}", "work: {theta: -360, rho: 1.0}")), "");
}

// A threshold at or above the fastest a contact can be makes every contact harmless: the
// robot-speed rule never sees an impact, every prediction is P = 0 and GO beside the arm
// (robot_speed: 3 on a 2.25 m/s arm). The arm's top speed is its tip at full reach with both
// joints at their limits: hypot(1.2 m * 90 deg/s, 0.5 m/s) = 1.95014 m/s here.
TEST(ScenarioErrors, ThresholdsThatNoContactReaches) {
  EXPECT_EQ(errors(edited("relative_speed: 0.2", "relative_speed: 0.2\n  robot_speed: 3")),
            "cell.yaml:12:16: error: 'thresholds.robot_speed' = 3 m/s is at or above the arm's "
            "top speed, 1.95014 m/s (its tip at full reach, 1.2 m, at the fastest speed class's "
            "joint limits): no contact would count as an impact; expected a speed below 1.95014 "
            "m/s\n"
            "    robot_speed: 3\n"
            "                 ^\n");
  auto first_line = [](const std::string& e) { return e.substr(0, e.find('\n')); };
  EXPECT_EQ(first_line(errors(edited("relative_speed: 0.2", "relative_speed: 1e9"))),
            "cell.yaml:11:19: error: 'thresholds.relative_speed' = 1e+09 m/s is at or above the "
            "arm's top speed, 1.95014 m/s (its tip at full reach, 1.2 m, at the fastest speed "
            "class's joint limits) plus a sprinting person's (12.5 m/s): no contact would count "
            "as an impact; expected a speed below 14.4501 m/s");
  // The default robot_speed (0.25 m/s) on an arm that never moves that fast: at 'thresholds'.
  EXPECT_EQ(first_line(errors(edited("theta: {speed: 90, accel: 180}\n    rho: {speed: 0.5,",
                                     "theta: {speed: 5, accel: 180}\n    rho: {speed: 0.05,"))),
            "cell.yaml:10:1: error: 'thresholds.robot_speed' = 0.25 m/s (the default) is at or "
            "above the arm's top speed, 0.116044 m/s (its tip at full reach, 1.2 m, at the "
            "fastest speed class's joint limits): no contact would count as an impact; expected "
            "a speed below 0.116044 m/s");
  // The fastest speed class sets the top speed: twice the limits, twice the speed.
  EXPECT_EQ(errors(edited("relative_speed: 0.2", "relative_speed: 0.2\n  robot_speed: 3") +
                   "  speed_classes:\n    fast: {speed: 2, accel: 1}\n"),
            "");
  // Just below the top speeds: accepted.
  EXPECT_EQ(errors(edited("relative_speed: 0.2", "relative_speed: 14.45\n  robot_speed: 1.95")),
            "");
  EXPECT_NE(errors(edited("relative_speed: 0.2", "relative_speed: 0.2\n  robot_speed: 1.9502")),
            "");
}

// 100k nested '[' gave only "invalid YAML: bad file" (yaml-cpp's depth guard, at the end of the
// file): nesting beyond any scenario's is refused at the bracket that goes too deep.
TEST(ScenarioErrors, NestingDeeperThanAnyScenarioIsLocated) {
  auto first_line = [](const std::string& e) { return e.substr(0, e.find('\n')); };
  const std::string deep =
      "error: lists and mappings nested deeper than 64 levels; a scenario nests a few (is it the "
      "right file?)";
  EXPECT_EQ(first_line(errors(minimal + "deep: " + std::string(100000, '['))),
            "cell.yaml:33:71: " + deep);
  std::string maps = "deep: ";
  for (int i = 0; i < 20000; ++i) maps += "{a: ";
  EXPECT_EQ(first_line(errors(minimal + maps)), "cell.yaml:33:263: " + deep);
  // Over lines, behind a comment and a quoted scalar: the 65th opening bracket, where it is.
  std::string spread = "deep:\n  # [[[[ not nesting\n  - ['[[[[', \"[[ \\\" [[\",\n";
  for (int i = 0; i < 70; ++i) spread += "    [\n";
  EXPECT_EQ(first_line(errors(minimal + spread)), "cell.yaml:99:5: " + deep);
  // Brackets inside plain scalars, quotes and comments open nothing.
  EXPECT_EQ(errors(edited("  radius: 0.3\n", "  radius: 0.3 # " + std::string(100, '[') + "\n") +
                   "name: a" + std::string(100, '[') + "\n"),
            "");
  EXPECT_EQ(errors(minimal + "name: '" + std::string(100, '[') + "'\n"), "");
  // Block style nested as deep: yaml-cpp's own limit (499 levels), at the key that reaches it.
  std::string block = "deep:\n";
  for (int i = 1; i < 600; ++i) block += std::string(i, ' ') + "k:\n";
  EXPECT_EQ(first_line(errors(minimal + block)), "cell.yaml:531:501: " + deep);  // level 499
}

TEST(ScenarioErrors, UnknownKeys) {
  EXPECT_EQ(errors(edited("link_width: 0.1", "link_widht: 0.1")),
            "cell.yaml:15:3: error: unknown key 'link_widht' in 'robot'; did you mean "
            "'link_width'?\n"
            "    link_widht: 0.1\n"
            "    ^\n"
            "cell.yaml:13:1: error: missing key 'link_width' in 'robot'\n"
            "  robot:\n"
            "  ^\n");
  EXPECT_EQ(errors("colour: blue\n" + minimal),
            "cell.yaml:1:1: error: unknown top-level key 'colour'; expected one of: name, "
            "workspace, grid, stop_time, stop_time_tolerance, decision_latency, braking, "
            "prediction, human, thresholds, occupancy, robot, task\n"
            "  colour: blue\n"
            "  ^\n");
  EXPECT_EQ(errors(edited("  dt: 0.25\n", "  dt: 0.25\n  dt: 0.5\n")),
            "cell.yaml:7:3: error: duplicate key 'dt' in 'grid'\n"
            "    dt: 0.5\n"
            "    ^\n");
}

TEST(ScenarioErrors, MissingKeysAndTypes) {
  EXPECT_EQ(errors(edited("  dt: 0.25\n", "")),
            "cell.yaml:4:1: error: missing key 'dt' in 'grid'\n"
            "  grid:\n"
            "  ^\n");
  EXPECT_EQ(errors(edited("stop_time: 1.0\n", "")),
            "cell.yaml:1:1: error: missing top-level key 'stop_time'\n"
            "  workspace:\n"
            "  ^\n");
  EXPECT_EQ(errors(edited("dx: 0.05", "dx: fine")),
            "cell.yaml:5:7: error: 'grid.dx' must be a number, got 'fine'\n"
            "    dx: fine\n"
            "        ^\n");
  EXPECT_EQ(errors(edited("x: [0, 4]", "x: 4")),
            "cell.yaml:2:6: error: 'workspace.x' must be a pair [min, max], got '4'\n"
            "    x: 4\n"
            "       ^\n");
  EXPECT_EQ(errors(edited("human:\n  radius: 0.3\n", "human: 0.3\n")),
            "cell.yaml:8:8: error: 'human' must be a mapping\n"
            "  human: 0.3\n"
            "         ^\n");
  EXPECT_EQ(errors(edited("  cycle:\n", "  cycles:\n")),
            "cell.yaml:25:3: error: unknown key 'cycles' in 'task'; did you mean 'cycle'?\n"
            "    cycles:\n"
            "    ^\n"
            "cell.yaml:20:1: error: missing key 'cycle' in 'task'\n"
            "  task:\n"
            "  ^\n");
  EXPECT_EQ(errors(edited("  cycle:\n", "  cycle: {}\n  old_cycle:\n")),
            "cell.yaml:26:3: error: unknown key 'old_cycle' in 'task'; expected one of: "
            "stations, start, speed_classes, cycle\n"
            "    old_cycle:\n"
            "    ^\n"
            "cell.yaml:25:10: error: 'task.cycle' must be a list of phases\n"
            "    cycle: {}\n"
            "           ^\n");
  EXPECT_EQ(errors(edited("base: [2, 1.5]", "base: [2]")),
            "cell.yaml:14:9: error: 'robot.base' must be a point [x, y]\n"
            "    base: [2]\n"
            "          ^\n");
  EXPECT_EQ(errors("- just\n- a list\n"),
            "cell.yaml:1:1: error: a scenario must be a mapping of keys\n"
            "  - just\n"
            "  ^\n");
}

TEST(ScenarioErrors, ValuesOutOfRange) {
  EXPECT_EQ(errors(edited("link_width: 0.1", "link_width: -0.1")),
            "cell.yaml:15:15: error: 'robot.link_width' must not be negative, got -0.1\n"
            "    link_width: -0.1\n"
            "                ^\n");
  EXPECT_EQ(errors(edited("stop_time: 1.0", "stop_time: 0")),
            "cell.yaml:7:12: error: 'stop_time' must be positive, got 0\n"
            "  stop_time: 0\n"
            "             ^\n");
  EXPECT_EQ(errors(edited("dx: 0.05", "dx: -0.05")),
            "cell.yaml:5:7: error: 'grid.dx' must be positive, got -0.05\n"
            "    dx: -0.05\n"
            "        ^\n");
  EXPECT_EQ(errors(edited("radius: 0.3", "radius: -1")),
            "cell.yaml:9:11: error: 'human.radius' must not be negative, got -1\n"
            "    radius: -1\n"
            "            ^\n");
  EXPECT_EQ(errors(edited("halt_probability: 0.01", "halt_probability: 1.5")),
            "cell.yaml:12:21: error: 'thresholds.halt_probability' must be in (0, 1], got 1.5\n"
            "    halt_probability: 1.5\n"
            "                      ^\n");
  EXPECT_EQ(errors(edited("y: [0, 3]", "y: [3, 0]")),
            "cell.yaml:3:6: error: 'workspace.y' must have min < max, got [3, 0]\n"
            "    y: [3, 0]\n"
            "       ^\n");
  EXPECT_EQ(errors(edited("speed: 90", "speed: 0")),
            "cell.yaml:18:20: error: 'robot.limits.theta.speed' must be positive, got 0\n"
            "      theta: {speed: 0, accel: 180}\n"
            "                     ^\n");
  EXPECT_EQ(errors(edited("stop_time: 1.0\n", "stop_time: 1.0\nstop_time_tolerance: 1.0\n")),
            "cell.yaml:8:22: error: 'stop_time_tolerance' must be smaller than 'stop_time', got 1\n"
            "  stop_time_tolerance: 1.0\n"
            "                       ^\n");
  EXPECT_EQ(errors(edited("base: [2, 1.5]", "base: [5, 1.5]")),
            "cell.yaml:14:9: error: the robot base (5, 1.5) lies outside the workspace\n"
            "    base: [5, 1.5]\n"
            "          ^\n");
  EXPECT_EQ(errors(edited("reach: [0.2, 1.2]", "reach: [-0.2, 1.2]")),
            "cell.yaml:16:10: error: 'robot.reach' must not be negative, got [-0.2, 1.2]\n"
            "    reach: [-0.2, 1.2]\n"
            "           ^\n");
  EXPECT_EQ(errors(edited("stop_time: 1.0\n", "stop_time: 1.0\noccupancy: {swept: maybe}\n")),
            "cell.yaml:8:20: error: 'occupancy.swept' must be true or false\n"
            "  occupancy: {swept: maybe}\n"
            "                     ^\n");
}

TEST(ScenarioErrors, StationsAndPhases) {
  EXPECT_EQ(errors(edited("move: work", "move: wrk")),
            "cell.yaml:28:13: error: unknown station 'wrk'; did you mean 'work'?\n"
            "      - move: wrk\n"
            "              ^\n");
  EXPECT_EQ(errors(edited("start: home", "start: conveyor")),
            "cell.yaml:24:10: error: unknown station 'conveyor'; the stations are: home, work\n"
            "    start: conveyor\n"
            "           ^\n");
  EXPECT_EQ(errors(edited("{theta: 90, rho: 1.0}", "{theta: 90, rho: 1.5}")),
            "cell.yaml:23:28: error: 'task.stations.work.rho' = 1.5 is outside the robot's "
            "reach [0.2, 1.2]\n"
            "      work: {theta: 90, rho: 1.5}\n"
            "                             ^\n");
  EXPECT_EQ(errors(edited("    home: {theta: 0, rho: 0.5}\n",
                          "    home: {theta: 0, rho: 0.5}\n    home: {theta: 1, rho: 0.5}\n")),
            "cell.yaml:23:5: error: duplicate station 'home'\n"
            "      home: {theta: 1, rho: 0.5}\n"
            "      ^\n");
  EXPECT_EQ(errors(edited("      speed: fast", "      speed: quick")),
            "cell.yaml:29:14: error: 'task.cycle[1].speed' must be 'slow' or 'fast', got 'quick'\n"
            "        speed: quick\n"
            "               ^\n");
  EXPECT_EQ(errors(edited("duration: [1, 2]", "duration: [2, 1]")),
            "cell.yaml:27:17: error: 'task.cycle[0].duration' must have min <= max, got [2, 1]\n"
            "        duration: [2, 1]\n"
            "                  ^\n");
  EXPECT_EQ(errors(edited("duration: 3", "duration: -3")),
            "cell.yaml:31:17: error: 'task.cycle[2].duration' must not be negative, got -3\n"
            "        duration: -3\n"
            "                  ^\n");
  EXPECT_EQ(errors(edited("    - dwell: weld\n", "    - dwell: weld\n      move: home\n")),
            "cell.yaml:30:7: error: 'task.cycle[2]' needs exactly one of 'move' or 'dwell'\n"
            "      - dwell: weld\n"
            "        ^\n");
  EXPECT_EQ(errors(edited("      duration: 3\n", "      duration: 3\n      speed: slow\n")),
            "cell.yaml:32:7: error: unknown key 'speed' in 'task.cycle[2]'; expected one of: "
            "dwell, duration\n"
            "        speed: slow\n"
            "        ^\n");
  EXPECT_EQ(errors(edited("    - move: home\n", "")),
            "cell.yaml:28:13: error: the cycle ends at station 'work' but starts at 'home'; add "
            "a move back to 'home'\n"
            "      - move: work\n"
            "              ^\n");
  EXPECT_EQ(errors(edited("      speed: fast\n", "      speed: fast\n      duration: 2\n")),
            "cell.yaml:30:7: error: unknown key 'duration' in 'task.cycle[1]'; expected one of: "
            "move, speed, name\n"
            "        duration: 2\n"
            "        ^\n");
}

TEST(ScenarioErrors, SyntaxAndFiles) {
  EXPECT_EQ(errors(edited("x: [0, 4]", "x: [0, 4")),
            "cell.yaml:3:4: error: invalid YAML: end of sequence flow not found\n"
            "    y: [0, 3]\n"
            "     ^\n");
  EXPECT_EQ(errors(""), "cell.yaml: error: a scenario must be a mapping of keys\n");
  // A broken reach does not make every station "outside the reach".
  EXPECT_EQ(errors(edited("reach: [0.2, 1.2]", "reach: [1.2, 0.2]")),
            "cell.yaml:16:10: error: 'robot.reach' must have min <= max, got [1.2, 0.2]\n"
            "    reach: [1.2, 0.2]\n"
            "           ^\n");
  const ScenarioResult missing = load_scenario("/nonexistent/cell.yaml");
  ASSERT_EQ(missing.issues.size(), 1u);
  EXPECT_EQ(format(missing.issues[0]), "/nonexistent/cell.yaml: error: cannot open the file\n");
  // A device is refused at once (it was read until memory ran out), a file above 16 MiB too.
  const ScenarioResult zero = load_scenario("/dev/zero");
  ASSERT_EQ(zero.issues.size(), 1u);
  EXPECT_EQ(format(zero.issues[0]),
            "/dev/zero: error: not a regular file or a pipe (a character device)\n");
  const auto big = std::filesystem::temp_directory_path() / "hrisk-h5-big-cell.yaml";
  std::ofstream(big) << "grid: {dx: 0.05}\n";
  std::filesystem::resize_file(big, (std::size_t{16} << 20) + 1);  // sparse: no disk
  const ScenarioResult huge = load_scenario(big);
  std::filesystem::remove(big);
  ASSERT_EQ(huge.issues.size(), 1u);
  EXPECT_EQ(format(huge.issues[0]),
            big.string() +
                ": error: the file holds more than 16 MiB, the limit for this input; is it the "
                "right file?\n");
  // Several independent errors are all reported.
  const ScenarioResult many =
      parse_scenario(edited("dx: 0.05", "dx: 0") + "extra: 1\n", "cell.yaml");
  EXPECT_EQ(many.issues.size(), 2u);
}

}  // namespace
}  // namespace hrisk::workcell

namespace hrisk::workcell {
namespace {

TEST(Scenario, BrakeLatencyQuestionAndImpactRule) {
  const auto r = parse_scenario(
      edited("stop_time: 1.0\n",
             "stop_time: 1.0\ndecision_latency: 0.3\nbraking: {profile: [[0, 1], [0.5, 0.2], "
             "[1, 0]]}\nprediction: {question: go_commitment}\n"),
      "cell.yaml");
  ASSERT_TRUE(r.scenario) << errors(minimal);
  const Scenario& s = *r.scenario;
  EXPECT_EQ(s.go_time(), 0.55);
  EXPECT_EQ(s.steps(), 7u);  // (0.25 + 0.3 + 1) / 0.25 = 6.2
  ASSERT_EQ(s.braking_profile.size(), 3u);
  EXPECT_DOUBLE_EQ(s.braking().rate(0.25), 0.6);
  const auto plan = parse_scenario(edited("stop_time: 1.0\n",
                                          "stop_time: 1.0\nprediction: "
                                          "{question: plan}\n"),
                                   "cell.yaml");
  ASSERT_TRUE(plan.scenario);
  EXPECT_EQ(plan.scenario->steps(), 4u);
  const Plan rest;
  EXPECT_FALSE(plan.scenario->motion(rest, 0).braking());
  EXPECT_TRUE(s.motion(rest, 0).braking());
  const auto rel =
      parse_scenario(edited("relative_speed: 0.2",
                            "relative_speed: 0.2\n  impact: relative_speed\n  robot_speed: 0.1"),
                     "cell.yaml");
  ASSERT_TRUE(rel.scenario);
  EXPECT_EQ(rel.scenario->impact_rule, ImpactRule::relative_speed);
  EXPECT_EQ(rel.scenario->robot_speed_threshold, 0.1);
  EXPECT_EQ(rel.scenario->impact_threshold(), 0.2);
}

// Values that parse but are absurd against each other, bounded where they enter: a person the
// size of a continent used to give GO with P = [0, 0] (the inflated link wrapped around int).
TEST(ScenarioErrors, SizesThatCannotBeRepresented) {
  EXPECT_EQ(errors(edited("radius: 0.3", "radius: 1e9")),
            "cell.yaml:9:11: error: 'human.radius' of 1e+09 m is larger than the workspace (4 m "
            "across)\n"
            "    radius: 1e9\n"
            "            ^\n");
  EXPECT_EQ(errors(edited("link_width: 0.1", "link_width: 50")),
            "cell.yaml:15:15: error: 'robot.link_width' of 50 m is larger than the workspace (4 m "
            "across)\n"
            "    link_width: 50\n"
            "                ^\n");
  EXPECT_EQ(errors(edited("reach: [0.2, 1.2]", "reach: [0.2, 1e6]")),
            "cell.yaml:16:10: error: 'robot.reach' of 1e+06 m is more than twice the workspace (4 "
            "m across)\n"
            "    reach: [0.2, 1e6]\n"
            "           ^\n");
  EXPECT_EQ(errors(edited("dx: 0.05", "dx: 1e-6")),
            "cell.yaml:5:7: error: the workspace reaches 4 m from the origin, 4e+06 cells of dx = "
            "1e-06 m; at most 16384 cells per axis from the origin are supported (raise dx or "
            "move the origin)\n"
            "    dx: 1e-6\n"
            "        ^\n");
  EXPECT_EQ(errors(edited("stop_time: 1.0\n",
                          "stop_time: 1.0\noccupancy: {swept: true, "
                          "sweep_tolerance: 1e-300}\n")),
            "cell.yaml:8:43: error: 'occupancy.sweep_tolerance' of 1e-300 m is below dx / 100 = "
            "0.0005 m (the sweep would sample the link's path that finely)\n"
            "  occupancy: {swept: true, sweep_tolerance: 1e-300}\n"
            "                                            ^\n");
}

TEST(ScenarioErrors, BrakeLatencyQuestionAndImpactRule) {
  EXPECT_EQ(errors(edited("stop_time: 1.0\n", "stop_time: 1.0\ndecision_latency: -0.1\n")),
            "cell.yaml:8:19: error: 'decision_latency' must not be negative, got -0.1\n"
            "  decision_latency: -0.1\n"
            "                    ^\n");
  EXPECT_EQ(errors(edited("stop_time: 1.0\n", "stop_time: 1.0\nprediction: {question: plna}\n")),
            "cell.yaml:8:24: error: 'prediction.question' must be go_commitment or plan, got "
            "'plna'; did you mean 'plan'?\n"
            "  prediction: {question: plna}\n"
            "                         ^\n");
  EXPECT_EQ(errors(edited("relative_speed: 0.2", "relative_speed: 0.2\n  impact: fast")),
            "cell.yaml:12:11: error: 'thresholds.impact' must be robot_speed or relative_speed, "
            "got 'fast'; expected one of: robot_speed, relative_speed\n"
            "    impact: fast\n"
            "            ^\n");
  EXPECT_EQ(errors(edited("stop_time: 1.0\n", "stop_time: 1e9\n")),
            "cell.yaml:7:12: error: the prediction horizon would be 4e+09 steps of dt = 0.25 s "
            "((dt + decision_latency + stop_time) / dt); at most 64 are supported\n"
            "  stop_time: 1e9\n"
            "             ^\n");
  EXPECT_EQ(errors(edited("stop_time: 1.0\n", "stop_time: 1.0\ndecision_latency: 20\n")),
            "cell.yaml:7:12: error: the prediction horizon would be 85 steps of dt = 0.25 s "
            "((dt + decision_latency + stop_time) / dt); at most 64 are supported\n"
            "  stop_time: 1.0\n"
            "             ^\n");
  const std::string brake = "stop_time: 1.0\nbraking: {profile: ";
  EXPECT_EQ(errors(edited("stop_time: 1.0\n", brake + "[[0, 1], [1, 0.5]]}\n")),
            "cell.yaml:8:20: error: 'braking.profile' must start at [0, 1] (full speed when the "
            "halt acts) and end at [1, 0] (at rest after stop_time)\n"
            "  braking: {profile: [[0, 1], [1, 0.5]]}\n"
            "                     ^\n");
  EXPECT_EQ(
      errors(edited("stop_time: 1.0\n", brake + "[[0, 1], [0.5, 0.2], [0.4, 0.1], [1, 0]]}\n")),
      "cell.yaml:8:41: error: 'braking.profile[2]': the time fraction must increase and "
      "the speed fraction must not (a brake does not speed up)\n"
      "  braking: {profile: [[0, 1], [0.5, 0.2], [0.4, 0.1], [1, 0]]}\n"
      "                                          ^\n");
  EXPECT_EQ(errors(edited("stop_time: 1.0\n", brake + "[[0, 1], [0.5, 1.2], [1, 0]]}\n")),
            "cell.yaml:8:29: error: 'braking.profile[1]' must have both fractions in [0, 1], got "
            "[0.5, 1.2]\n"
            "  braking: {profile: [[0, 1], [0.5, 1.2], [1, 0]]}\n"
            "                              ^\n");
  EXPECT_EQ(errors(edited("stop_time: 1.0\n", brake + "[[0, 1]]}\n")),
            "cell.yaml:8:20: error: 'braking.profile' must be a list of at least two [time "
            "fraction, speed fraction] points, from [0, 1] to [1, 0]\n"
            "  braking: {profile: [[0, 1]]}\n"
            "                     ^\n");
}

}  // namespace
}  // namespace hrisk::workcell
