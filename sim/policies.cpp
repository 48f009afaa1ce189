#include "sim/policies.hpp"

#include <chrono>
#include <stdexcept>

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

PredictorPolicy::PredictorPolicy(const models::CellTransitions& transitions,
                                 const workcell::PlanarRobot& robot, const workcell::Plan& plan,
                                 workcell::PredictorOptions options)
    : transitions_(transitions), predictor_(transitions, robot, plan, options) {}

std::string PredictorPolicy::name() const { return fmt::format("hrisk@{:g}", threshold()); }

bool PredictorPolicy::halt(std::span<const TrackedHuman> humans, const RobotView& robot) {
  bool halt = false;
  // Every human is predicted (not only until the first halt), so that the latencies describe
  // each prediction the cell would make.
  for (const auto& h : humans) {
    const auto start = std::chrono::steady_clock::now();
    const workcell::RobotState state{robot.plan_time, robot.rate, robot.halting};
    Decision d{.step = robot.step, .operator_id = h.id, .robot = state};
    if (h.samples < 2) {
      // No velocity yet: the worst case over every speed the abstraction knows.
      d.no_velocity = true;
      d.halt = predictor_.may_reach(h.p, transitions_.velocity_radius() * transitions_.dv(), state);
      d.upper = d.halt ? 1 : 0;
    } else {
      try {
        const auto s = workcell::cell_state_of(transitions_, h.p.x(), h.p.y(), h.v.x(), h.v.y(),
                                               h.a.x(), h.a.y());
        const auto p = predictor_.predict(s, state);
        d.bad = p.bad;
        d.upper = p.upper();
        d.halt = p.halt;
      } catch (const std::out_of_range&) {
        ++fail_safe_;  // a state the abstraction cannot represent: never GO
        d.fail_safe = true;
      }
    }
    decisions_.push_back(d);
    const bool this_halt = d.halt;
    const auto stop = std::chrono::steady_clock::now();
    latencies_us_.push_back(
        static_cast<float>(std::chrono::duration<double, std::micro>(stop - start).count()));
    halt = halt || this_halt;
  }
  return halt;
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
