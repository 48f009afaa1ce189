#include "sim/policies.hpp"

#include <chrono>
#include <memory>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

namespace hrisk::sim {

double speed_towards(const workcell::PlanarRobot& robot, const workcell::JointState& q,
                     const workcell::JointRates& qdot, const Eigen::Vector2d& p) {
  const double lambda = robot.nearest_fraction(q, p);
  const Eigen::Vector2d point = robot.point(q, lambda);
  const Eigen::Vector2d towards = p - point;
  const double d = towards.norm();
  if (d <= 0) return robot.point_velocity(q, qdot, lambda).norm();
  return robot.point_velocity(q, qdot, lambda).dot(towards / d);
}

namespace {

workcell::DecisionOptions simulated(double theta,
                                    std::shared_ptr<const workcell::Calibration> calibration,
                                    bool exact_bounds, double tracker_sigma) {
  workcell::DecisionOptions o;
  o.threshold = theta;
  o.calibration = std::move(calibration);
  o.exact_bounds = exact_bounds;
  o.tracker_sigma = tracker_sigma;
  // The simulated day does not halt on this machine's timing: its latencies are reported
  // apart (latencies_us), and a replay on the monitor decides the same ticks.
  o.deadline_ms = -1;
  return o;
}

workcell::MonitorOptions replayed() {
  workcell::MonitorOptions o;
  o.tick_timeout = -1;  // every tick ends with its end line
  return o;
}

}  // namespace

PredictorPolicy::PredictorPolicy(const models::CellTransitions& transitions,
                                 const workcell::PlanarRobot& robot, const workcell::Plan& plan,
                                 const workcell::Scenario& scenario,
                                 workcell::PredictorOptions options,
                                 std::shared_ptr<const workcell::Calibration> calibration,
                                 bool exact_bounds, double tracker_sigma)
    : predictor_(transitions, robot, plan, options),
      rule_(transitions, predictor_, scenario, plan,
            simulated(options.halt_threshold, std::move(calibration), exact_bounds, tracker_sigma)),
      monitor_(rule_, replayed()) {}

std::string PredictorPolicy::name() const { return fmt::format("hrisk@{:g}", threshold()); }

bool PredictorPolicy::halt(std::span<const TrackedHuman> humans, const RobotView& robot) {
  const double dt = rule_.scenario().dt;
  const double t = static_cast<double>(robot.step) * dt;  // the simulated wall clock
  workcell::RobotInput input;
  input.mode = robot.halting            ? workcell::RobotMode::braking
               : robot.rate < 1 - 1e-12 ? workcell::RobotMode::resuming
                                        : workcell::RobotMode::running;
  input.plan_time = robot.plan_time;
  input.rate = robot.rate;
  std::vector<std::string> lines;
  lines.reserve(humans.size() + 2);
  lines.push_back(workcell::robot_line(t, input));
  for (const auto& h : humans)
    lines.push_back(workcell::sample_line({t, std::to_string(h.id), h.p.x(), h.p.y()}));
  lines.push_back(workcell::end_line(t));
  std::optional<workcell::TickDecision> decided;
  for (const auto& line : lines) {
    if (stream_) *stream_ << line << '\n';
    for (auto& d : monitor_.feed(line, 0, t)) {
      if (decisions_out_) *decisions_out_ << workcell::to_json_line(d) << '\n';
      // A failure before the end line (none is expected: the lines are the simulation's own)
      // halts the tick as well.
      if (!decided || d.halt) decided = std::move(d);
    }
  }
  if (!decided) throw std::logic_error("PredictorPolicy: the monitor decided nothing");
  const workcell::RobotState state = workcell::robot_state(input);
  for (const auto& tr : decided->tracks) {
    Decision d{.step = robot.step, .robot = state};
    d.operator_id = static_cast<std::size_t>(std::stoull(tr.id));
    d.halt = tr.halt;
    d.fail_safe = tr.halt && workcell::fail_safe(tr.code);
    d.no_velocity = !tr.latency_ms;
    if (tr.probability) {
      d.bad = (*tr.probability)[0];
      d.upper = (*tr.probability)[1];
      d.model_upper = tr.model_upper.value_or(d.upper);
    }
    if (tr.latency_ms) latencies_us_.push_back(static_cast<float>(1000 * *tr.latency_ms));
    decisions_.push_back(d);
  }
  ticks_.push_back(
      {robot.step, decided->lower, decided->upper, decided->halt, decided->tracks.size()});
  if (decided->halt && workcell::fail_safe(decided->code)) ++fail_safe_;
  return decided->halt;
}

bool ProximityPolicy::halt(std::span<const TrackedHuman> humans, const RobotView& robot) {
  for (const auto& h : humans)
    if (robot_.clearance(robot.q, h.p) < range_) return true;
  return false;
}

bool SsmPolicy::halt(std::span<const TrackedHuman> humans, const RobotView& robot) {
  for (const auto& h : humans) {
    SsmParameters p = parameters_;
    if (measured_) p.human_speed = h.v.norm();
    const double v_r = speed_towards(robot_, robot.q, robot.planned_rates, h.p);
    if (robot_.clearance(robot.q, h.p) < protective_separation_distance(p, v_r)) return true;
  }
  return false;
}

}  // namespace hrisk::sim
