// The one decision rule (workcell/decide.hpp).
#include "workcell/decide.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <utility>

#include <fmt/format.h>

namespace hrisk::workcell {

const char* to_string(RobotMode mode) {
  switch (mode) {
    case RobotMode::running: return "running";
    case RobotMode::braking: return "braking";
    case RobotMode::held: return "held";
    case RobotMode::resuming: return "resuming";
  }
  return "?";
}

std::optional<RobotMode> robot_mode(std::string_view name) {
  for (auto m : {RobotMode::running, RobotMode::braking, RobotMode::held, RobotMode::resuming})
    if (name == to_string(m)) return m;
  return std::nullopt;
}

const char* to_string(Reason reason) {
  switch (reason) {
    case Reason::clear: return "clear";
    case Reason::held: return "held";
    case Reason::impact_bound: return "impact_bound";
    case Reason::unknown_velocity: return "unknown_velocity";
    case Reason::outside_workspace: return "outside_workspace";
    case Reason::cannot_predict: return "cannot_predict";
    case Reason::invalid_prediction: return "invalid_prediction";
    case Reason::bad_track: return "bad_track";
    case Reason::stale_track: return "stale_track";
    case Reason::deadline_overrun: return "deadline_overrun";
    case Reason::bad_input: return "bad_input";
    case Reason::robot_state: return "robot_state";
    case Reason::watchdog: return "watchdog";
    case Reason::internal_error: return "internal_error";
  }
  return "?";
}

bool fail_safe(Reason reason) {
  return reason != Reason::clear && reason != Reason::held && reason != Reason::impact_bound &&
         reason != Reason::unknown_velocity;
}

RobotState robot_state(const RobotInput& input) {
  switch (input.mode) {
    case RobotMode::braking: return {input.plan_time, input.rate, true};
    case RobotMode::held: return {input.plan_time, 0, true};
    case RobotMode::running:
    case RobotMode::resuming: break;
  }
  return {input.plan_time, input.rate, false};
}

namespace {

PredictorOptions at_threshold(const CollisionPredictor& p, double theta, bool early_exit) {
  PredictorOptions o = p.options();
  o.halt_threshold = theta;
  o.early_exit = early_exit;
  return o;
}

/// The rule's predictor options: early exit at θ, or (exact bounds) to the horizon, unpruned.
PredictorOptions rule_options(const CollisionPredictor& p, double theta, bool exact) {
  PredictorOptions o = at_threshold(p, theta, !exact);
  if (exact) o.drop_fraction = 0;
  return o;
}

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

/// Whether the prediction's numbers form a probability interval: every mass finite and in
/// [0, 1] (up to rounding), bad ≤ upper ≤ 1. A prediction that does not is never a GO (a
/// poisoned abstraction, a bug).
std::optional<std::string> invalid(const Prediction& p) {
  constexpr double slack = 1e-9;
  for (const double m : {p.bad, p.safe, p.truncation, p.undecided, p.dropped})
    if (!std::isfinite(m) || m < -slack || m > 1 + slack)
      return fmt::format(
          "the prediction is not a probability interval (bad {}, truncation {}, "
          "undecided {}, dropped {}, safe {})",
          p.bad, p.truncation, p.undecided, p.dropped, p.safe);
  if (p.upper() > 1 + slack || p.bad + p.safe + p.truncation + p.undecided + p.dropped > 1 + 1e-6)
    return fmt::format(
        "the prediction's masses sum to more than 1 (bad {}, truncation {}, "
        "undecided {}, dropped {}, safe {})",
        p.bad, p.truncation, p.undecided, p.dropped, p.safe);
  return std::nullopt;
}

/// The bound a decision uses: the prediction's upper bound, or everything not proven safe if
/// that is more — so that mass a kernel lost (within the loader's tolerance) or a rounding
/// deficit counts as possibly bad, never as gone.
double upper_of(const Prediction& p) { return std::min(1.0, std::max(p.upper(), 1.0 - p.safe)); }

}  // namespace

DecisionRule::DecisionRule(const models::CellTransitions& transitions,
                           const CollisionPredictor& predictor, const Scenario& scenario,
                           const Plan& plan, DecisionOptions options)
    : transitions_(transitions),
      scenario_(scenario),
      plan_(plan),
      threshold_(options.threshold > 0 ? options.threshold : scenario.halt_threshold),
      max_age_(options.max_age > 0 ? options.max_age : 1.5 * scenario.dt),
      deadline_ms_(options.deadline_ms != 0 ? options.deadline_ms : 1000 * scenario.dt),
      first_sighting_speed_(options.first_sighting_speed > 0
                                ? options.first_sighting_speed
                                : transitions.velocity_radius() * transitions.dv()),
      joint_tolerance_(options.joint_speed_tolerance),
      calibration_(std::move(options.calibration)),
      exact_bounds_(options.exact_bounds),
      tracker_sigma_(options.tracker_sigma),
      model_threshold_(calibration_ ? calibration_->model_threshold(threshold_) : threshold_),
      // (A calibration whose lowest bound reaches θ leaves the predictor nothing to decide:
      // judge() halts without it; the predictor keeps θ.)
      early_(predictor,
             rule_options(predictor, model_threshold_ > 0 ? model_threshold_ : threshold_,
                          exact_bounds_)) {}

Decision DecisionRule::halt_for(Reason reason, std::string message) {
  Decision d;
  d.halt = true;
  d.reason = reason;
  d.message = std::move(message);
  d.lower = 0;
  d.upper = 1;
  return d;
}

Decision DecisionRule::watchdog(double silence) const {
  return halt_for(Reason::watchdog,
                  fmt::format("no complete tick for {:.3f} s (max age {} s)", silence, max_age_));
}

std::optional<std::string> DecisionRule::trajectory_problem(const Trajectory& tr) const {
  if (!std::isfinite(tr.dt) || !(tr.dt > 0))
    return fmt::format("the trajectory's sample spacing dt = {} s is not finite and positive",
                       tr.dt);
  const std::size_t n = tr.q.size();
  if (n < 2)
    return fmt::format("the trajectory has {} sample{}; it needs at least 2 (now and later)", n,
                       n == 1 ? "" : "s");
  if (n > kMaxTrajectorySamples)
    return fmt::format("the trajectory has {} samples, more than the {} supported", n,
                       kMaxTrajectorySamples);
  const RobotGeometry& g = scenario_.robot;
  // The fastest the scenario lets a joint move: its limits under the faster speed class.
  const TaskProgram& p = scenario_.program;
  const double scale = std::max({1.0, p.fast.speed, p.slow.speed});
  const double theta_max = scale * p.limits.theta.max_speed;
  const double rho_max = scale * p.limits.rho.max_speed;
  constexpr double slack = 1e-9;  // rounding of samples taken from a motion within the limits
  constexpr double two_pi = 6.283185307179586;
  for (std::size_t i = 0; i < n; ++i) {
    const JointState& q = tr.q[i];
    if (!std::isfinite(q.theta) || !std::isfinite(q.rho))
      return fmt::format("trajectory q[{}] = ({}, {}) is not finite", i, q.theta, q.rho);
    if (q.rho < g.rho_min - slack || q.rho > g.rho_max + slack)
      return fmt::format("trajectory q[{}]: rho = {} m is outside the robot's reach [{}, {}] m", i,
                         q.rho, g.rho_min, g.rho_max);
    if (std::abs(q.theta) > two_pi + slack)
      return fmt::format(
          "trajectory q[{}]: theta = {} rad is outside [-2 pi, 2 pi] (360 degrees either way, as "
          "the scenario's stations)",
          i, q.theta);
    if (i == 0) continue;
    const JointState& prev = tr.q[i - 1];
    const double theta_speed = std::abs(q.theta - prev.theta) / tr.dt;
    const double rho_speed = std::abs(q.rho - prev.rho) / tr.dt;
    if (theta_speed > theta_max * (1 + slack))
      return fmt::format(
          "trajectory q[{}] -> q[{}]: the base joint would turn at {} rad/s, beyond the robot's "
          "{} rad/s",
          i - 1, i, theta_speed, theta_max);
    if (rho_speed > rho_max * (1 + slack))
      return fmt::format(
          "trajectory q[{}] -> q[{}]: the prismatic joint would move at {} m/s, beyond the "
          "robot's {} m/s",
          i - 1, i, rho_speed, rho_max);
  }
  return std::nullopt;
}

std::optional<std::string> DecisionRule::robot_problem(const RobotInput& r,
                                                       std::optional<Plan>& committed) const {
  if (!std::isfinite(r.plan_time) || !std::isfinite(r.rate))
    return "the robot's plan time or rate is not a finite number";
  if (r.rate < 0 || r.rate > 1)
    return fmt::format("the robot's rate {} is outside [0, 1] (a fraction of the plan's speed)",
                       r.rate);
  // Held is at rest: a held robot that reports a speed along its plan contradicts itself, and
  // GO beside it would rest on the mode alone.
  if (r.mode == RobotMode::held && r.rate != 0)
    return fmt::format("a held robot is at rest: its rate must be 0 (found {})", r.rate);
  if (r.trajectory) {
    if (r.plan_time != 0)
      return fmt::format(
          "plan time {} s given with a trajectory (the trajectory starts now: plan time 0)",
          r.plan_time);
    if (auto why = trajectory_problem(*r.trajectory)) return why;
    committed = from_samples(*r.trajectory, scenario_.robot_speed_threshold);
    // What the prediction reads of it, from this state: the rest after the last sample is
    // never assumed (held: nothing is predicted).
    if (r.mode != RobotMode::held) {
      const double read = early_.plan_read(robot_state(r));
      const double covered = r.trajectory->duration();
      if (!(read <= covered * (1 + 1e-12)))
        return fmt::format(
            "the trajectory covers {} s ({} samples {} s apart), less than the {:.6g} s of it "
            "a prediction reads from this state",
            covered, r.trajectory->q.size(), r.trajectory->dt, read);
    }
  } else if (r.plan_time < 0 || r.plan_time > plan_.duration()) {
    return fmt::format("plan time {} s outside the plan [0, {}] s", r.plan_time, plan_.duration());
  }
  if (!r.joint_speeds) return std::nullopt;
  const auto& q = *r.joint_speeds;
  if (!std::isfinite(q.theta) || !std::isfinite(q.rho))
    return "a measured joint speed is not a finite number";
  // What the predictor assumes the robot does now: the plan's (or trajectory's) rates scaled
  // by the rate (held: nothing). A robot measured faster is not the robot being judged.
  const JointRates planned = committed ? committed->velocity(0) : plan_.velocity(r.plan_time);
  const double scale = r.mode == RobotMode::held ? 0.0 : r.rate;
  const double tol = joint_tolerance_;
  if (std::abs(q.theta) > scale * std::abs(planned.theta) + tol ||
      std::abs(q.rho) > scale * std::abs(planned.rho) + tol)
    return committed ? fmt::format(
                           "measured joint speeds ({}, {}) exceed what the robot's state allows "
                           "({}, {}) + {} ({} on its trajectory's first interval)",
                           q.theta, q.rho, scale * std::abs(planned.theta),
                           scale * std::abs(planned.rho), tol, to_string(r.mode))
                     : fmt::format(
                           "measured joint speeds ({}, {}) exceed what the robot's state allows "
                           "({}, {}) + {} ({} at plan time {} s)",
                           q.theta, q.rho, scale * std::abs(planned.theta),
                           scale * std::abs(planned.rho), tol, to_string(r.mode), r.plan_time);
  return std::nullopt;
}

Prediction DecisionRule::predict_person(const CollisionPredictor& predictor, const HumanState& h,
                                        const RobotState& state) const {
  if (tracker_sigma_ == 0) return predictor.predict(h, state);
  for (const double c : {h.x, h.y, h.vx, h.vy, h.ax, h.ay})
    if (!std::isfinite(c)) return predictor.predict(h, state);  // which says why it refuses
  return predictor.predict(noisy_start(transitions_, h, tracker_sigma_, scenario_.dt), state);
}

PersonDecision DecisionRule::judge(const PersonSeen& person, const RobotState& state,
                                   const RobotInput& robot) const {
  PersonDecision d;
  d.id = person.id;
  const auto& h = person.state;
  const auto& ws = scenario_.workspace;
  auto halt = [&](Reason r, std::string why) {
    d.halt = true;
    d.reason = r;
    d.detail = std::move(why);
    return d;
  };
  if (!person.problem.empty()) return halt(Reason::bad_track, person.problem);
  if (!std::isfinite(person.age) || person.age > max_age_)
    return halt(Reason::stale_track,
                fmt::format("stale track: last seen {:.3f} s ago", person.age));
  if (!std::isfinite(h.x) || !std::isfinite(h.y))
    return halt(Reason::cannot_predict, "a position is not a finite number");
  if (!ws.contains(h.x, h.y))
    return halt(Reason::outside_workspace,
                fmt::format("outside the workspace at ({}, {})", h.x, h.y));
  if (robot.mode == RobotMode::held) {
    // The arm is held at rest by another device: nothing this GO allows can move it. The GO
    // holds while the hold lasts; a release is reported as `resuming` and judged then.
    d.halt = false;
    d.reason = Reason::held;
    d.lower = 0;
    d.upper = 0;
    return d;
  }
  if (!std::isfinite(tracker_sigma_) || tracker_sigma_ < 0)
    return halt(Reason::cannot_predict,
                fmt::format("the tracker's noise sigma = {} m is not a finite number >= 0",
                            tracker_sigma_));
  const auto start = std::chrono::steady_clock::now();
  if (person.samples < 2 || person.age > 0) {
    // No velocity yet, or not seen at this tick (the last state is `age` old): the worst case
    // over every velocity up to the speed bound, from where they were `age` ago.
    // A noisy position: the person may be up to 4 sigma from it (reached by walking that
    // much longer at the speed bound).
    const bool reach = early_.may_reach(Eigen::Vector2d(h.x, h.y), first_sighting_speed_, state,
                                        person.age + 4 * tracker_sigma_ / first_sighting_speed_);
    d.latency_ms = ms_since(start);
    if (reach)
      return halt(Reason::unknown_velocity,
                  person.samples < 2
                      ? fmt::format("new track: walking at up to {:.3g} m/s it could reach the "
                                    "moving arm",
                                    first_sighting_speed_)
                      : fmt::format("not seen at this tick (last {:.3f} s ago): walking at up to "
                                    "{:.3g} m/s since, it could reach the moving arm",
                                    person.age, first_sighting_speed_));
    d.halt = false;
    d.reason = Reason::clear;
    d.lower = 0;
    d.upper = 0;
    return d;
  }
  if (calibration_ && calibration_->tracker_sigma != tracker_sigma_)
    return halt(Reason::cannot_predict,
                fmt::format("the calibration was made for a tracker noise of {} m, the rule "
                            "assumes {} m: its bins say nothing about these bounds",
                            calibration_->tracker_sigma, tracker_sigma_));
  if (!(model_threshold_ > 0))
    return halt(Reason::impact_bound,
                fmt::format("impact probability may reach {}: the calibration's least bound is "
                            "{:.3g} (too few calibration decisions for this threshold)",
                            threshold_, calibration_ ? calibration_->bound(0) : 1.0));
  d.prediction = predict_person(early_, h, state);
  d.latency_ms = ms_since(start);
  const Prediction& p = *d.prediction;
  if (p.status != PredictionStatus::ok)
    return halt(Reason::cannot_predict,
                fmt::format("cannot predict this state ({}, {}) m at ({}, {}) m/s: {}", h.x, h.y,
                            h.vx, h.vy, p.decided_by));
  if (auto why = invalid(p)) return halt(Reason::invalid_prediction, *why);
  d.lower = std::max(0.0, p.bad);
  d.upper = upper_of(p);
  if (calibration_) {
    d.model_upper = d.upper;
    d.upper = calibration_->bound(*d.model_upper);
  }
  if (p.halt || *d.upper >= threshold_)
    return halt(Reason::impact_bound,
                calibration_ ? fmt::format("impact probability may reach {} (bounds [{:.3g}, "
                                           "{:.3g}], calibrated from the model's {:.3g})",
                                           threshold_, *d.lower, *d.upper, *d.model_upper)
                             : fmt::format("impact probability may reach {} (bounds [{:.3g}, "
                                           "{:.3g}])",
                                           threshold_, *d.lower, *d.upper));
  d.halt = false;
  d.reason = Reason::clear;
  return d;
}

Decision DecisionRule::decide(std::span<const PersonSeen> people,
                              const RobotInput& robot) const noexcept {
  const auto start = std::chrono::steady_clock::now();
  try {
    std::optional<Plan> committed;  // the trajectory's plan, for this decision
    if (auto why = robot_problem(robot, committed)) {
      Decision d = halt_for(Reason::robot_state, *why);
      d.latency_ms = ms_since(start);
      return d;
    }
    RobotState state = robot_state(robot);
    if (committed) state.trajectory = &*committed;
    Decision d;
    d.people.reserve(people.size());
    for (const auto& person : people) d.people.push_back(judge(person, state, robot));
    auto sums = [&] {
      double lower = 0, upper = 0;
      for (const auto& p : d.people) {
        lower = std::max(lower, p.lower.value_or(0));
        upper += p.upper.value_or(1);
      }
      return std::pair{lower, std::min(1.0, upper)};
    };
    auto [lower, upper] = sums();
    // The union bound: each GO person's early exit stopped as soon as *their* bound fell below
    // θ. When the sum reaches θ, each in turn is run again against what the others leave of θ,
    // θ_i = θ − Σ_{j≠i} upper_j: its early exit then stops as soon as the sum is known to stay
    // below θ ("cannot reach threshold"), or once it is known to reach it.
    const bool any_halt = std::any_of(d.people.begin(), d.people.end(),
                                      [](const PersonDecision& p) { return p.halt; });
    for (std::size_t i = 0; !any_halt && upper >= threshold_ && i < d.people.size(); ++i) {
      auto& p = d.people[i];
      if (!p.prediction || !p.prediction->stopped_early) continue;
      const double others = upper - *p.upper;
      const double room = threshold_ - others;
      if (!(room > 0)) break;  // the others alone reach θ
      // The predictor's threshold for it: the model bound whose calibrated bound reaches room.
      const double model_room = calibration_ ? calibration_->model_threshold(room) : room;
      if (!(model_room > 0)) continue;  // no model bound is small enough
      const auto t = std::chrono::steady_clock::now();
      const CollisionPredictor against(early_, at_threshold(early_, model_room, true));
      const Prediction q = predict_person(against, people[i].state, state);
      p.latency_ms += ms_since(t);
      if (q.status != PredictionStatus::ok || invalid(q)) continue;  // keep the looser bound
      const double model_upper = upper_of(q);
      const double bound = calibration_ ? calibration_->bound(model_upper) : model_upper;
      if (bound > *p.upper) continue;  // never loosen
      p.prediction = q;
      p.lower = std::max(*p.lower, q.bad);
      p.upper = bound;
      if (calibration_) p.model_upper = model_upper;
      std::tie(lower, upper) = sums();
    }
    d.lower = lower;
    d.upper = upper;
    d.halt = false;
    d.reason = robot.mode == RobotMode::held && !people.empty() ? Reason::held : Reason::clear;
    for (std::size_t i = 0; i < d.people.size(); ++i) {
      const auto& p = d.people[i];
      if (!p.halt) continue;
      // The first fail-safe reason wins over a bound: it says what cannot be judged.
      if (!d.halt || (fail_safe(p.reason) && !fail_safe(d.reason))) {
        d.reason = p.reason;
        d.message = fmt::format("person {}: {}", p.id.empty() ? std::to_string(i) : p.id, p.detail);
      }
      d.halt = true;
    }
    if (!d.halt && d.upper >= threshold_) {
      d.halt = true;
      d.reason = Reason::impact_bound;
      d.message = fmt::format(
          "the {} people together: the probability that any is hit may reach {} (union bound "
          "{:.3g})",
          d.people.size(), threshold_, d.upper);
    }
    d.latency_ms = ms_since(start);
    if (deadline_ms_ > 0 && d.latency_ms > deadline_ms_ && !(d.halt && fail_safe(d.reason))) {
      d.halt = true;
      d.reason = Reason::deadline_overrun;
      d.message = fmt::format("deadline overrun: {:.3f} ms > {} ms", d.latency_ms, deadline_ms_);
    }
    return d;
  } catch (const std::exception& e) {
    Decision d = halt_for(Reason::internal_error, fmt::format("cannot decide: {}", e.what()));
    d.latency_ms = ms_since(start);
    return d;
  } catch (...) {
    return halt_for(Reason::internal_error, "cannot decide: unknown exception");
  }
}

}  // namespace hrisk::workcell
