#include "workcell/robot_environment.hpp"

#include <stdexcept>

namespace hrisk::workcell {

RobotEnvironment::RobotEnvironment(PlanarRobot robot, RobotMotion motion, HumanStates humans,
                                   RobotEnvironmentOptions options)
    : robot_(std::move(robot)),
      motion_(std::move(motion)),
      humans_(std::move(humans)),
      options_(options) {
  const std::size_t n = humans_.x.size();
  if (humans_.y.size() != n || humans_.vx.size() != n || humans_.vy.size() != n)
    throw std::invalid_argument("RobotEnvironment: x, y, vx, vy differ in length");
  if (!(options_.dx > 0) || !(options_.dt > 0))
    throw std::invalid_argument("RobotEnvironment: dx and dt must be positive");
}

std::vector<models::AtomInfo> RobotEnvironment::atoms() const {
  return {{"occupied", true}, {"relspeed", false}, {"dist", false}, {"moving", true}};
}

StepCells step_cells(const PlanarRobot& robot, const RobotMotion& motion, std::size_t step,
                     const RobotEnvironmentOptions& options) {
  const double tau = static_cast<double>(step) * options.dt;
  if (options.swept)
    return swept_cells(robot, motion, tau, tau + options.dt, options.dx, options.sweep_tolerance,
                       options.robot_speed_threshold);
  return instant_cells(robot, motion, tau, options.dx, options.robot_speed_threshold);
}

StepCells RobotEnvironment::cells_at(std::size_t step) const {
  return step_cells(robot_, motion_, step, options_);
}

InStepWidening in_step_widening(const RobotEnvironmentOptions& options) {
  const double dv = options.velocity_cell > 0 ? options.velocity_cell : options.dx / options.dt;
  return in_step_widening(options.dx, dv, options.dt, options.human_max_acceleration);
}

CellSet RobotEnvironment::in_step_cells(std::size_t step) const {
  if (step == 0 || !in_step_on(options_)) return {};
  return dilated(cells_at(step - 1).moving, in_step_widening(options_).cells);
}

void RobotEnvironment::evaluate(std::size_t atom, std::size_t step,
                                std::span<double> values) const {
  const std::size_t n = humans_.size();
  if (values.size() != n)
    throw std::invalid_argument("RobotEnvironment::evaluate: " + std::to_string(values.size()) +
                                " values for " + std::to_string(n) + " states");
  const double tau = this->tau(step);
  switch (atom) {
    case occupied_atom:
    case moving_atom: {
      const StepCells c = cells_at(step);
      const CellSet& cells = atom == occupied_atom ? c.occupied : c.moving;
      const CellSet crossed = atom == moving_atom ? in_step_cells(step) : CellSet{};
      for (std::size_t s = 0; s < n; ++s) {
        const Cell p = cell_of(humans_.x[s], humans_.y[s], options_.dx);
        bool hit = cells.contains(p);
        if (!hit && !crossed.empty()) {
          const auto [a, b] =
              in_step_segment(p, {humans_.vx[s], humans_.vy[s]}, options_.dt, options_.dx);
          hit = segment_meets(crossed, a, b, options_.dx);
        }
        values[s] = hit ? 1 : 0;
      }
      return;
    }
    case relspeed_atom: {
      const JointState q = motion_.pose(tau);
      const JointRates qdot = motion_.velocity(tau);
      for (std::size_t s = 0; s < n; ++s) {
        const Eigen::Vector2d p(humans_.x[s], humans_.y[s]);
        const Eigen::Vector2d v_robot = robot_.nearest_point_velocity(q, qdot, p);
        values[s] = (Eigen::Vector2d(humans_.vx[s], humans_.vy[s]) - v_robot).norm();
      }
      return;
    }
    case dist_atom: {
      const JointState q = motion_.pose(tau);
      for (std::size_t s = 0; s < n; ++s)
        values[s] = robot_.clearance(q, Eigen::Vector2d(humans_.x[s], humans_.y[s]));
      return;
    }
    default: throw std::out_of_range("RobotEnvironment::evaluate: no atom " + std::to_string(atom));
  }
}

std::optional<HumanStates> human_states(const models::Dtmc& model, std::string& error,
                                        double position_scale, double velocity_scale) {
  HumanStates h;
  const std::pair<const char*, std::vector<double>*> wanted[] = {
      {"x", &h.x}, {"y", &h.y}, {"vx", &h.vx}, {"vy", &h.vy}};
  for (const auto& [name, out] : wanted) {
    const models::StateVariable* v = model.find_variable(name);
    if (v == nullptr) {
      error = std::string("the model has no variable '") + name +
              "': the robot environment needs x, y, vx, vy per state";
      return std::nullopt;
    }
    const double scale = (name[0] == 'v') ? velocity_scale : position_scale;
    out->reserve(v->values.size());
    for (double value : v->values) out->push_back(value * scale);
  }
  return h;
}

std::optional<RobotEnvironment> make_robot_environment(const Scenario& scenario, const Plan& plan,
                                                       double t0, const models::Dtmc& model,
                                                       std::string& error, double velocity_cell) {
  auto humans = human_states(model, error);
  if (!humans) return std::nullopt;
  RobotEnvironmentOptions options = environment_options(scenario);
  options.velocity_cell = velocity_cell;
  return RobotEnvironment(scenario.planar_robot(), scenario.motion(plan, t0), std::move(*humans),
                          options);
}

RobotEnvironmentOptions environment_options(const Scenario& scenario) {
  RobotEnvironmentOptions options;
  options.dx = scenario.dx;
  options.dt = scenario.dt;
  options.swept = scenario.swept_occupancy;
  options.sweep_tolerance = scenario.sweep_tolerance;
  options.robot_speed_threshold = scenario.robot_speed_threshold;
  options.in_step = scenario.in_step_motion;
  options.human_max_acceleration = scenario.human_max_acceleration;
  return options;
}

}  // namespace hrisk::workcell
