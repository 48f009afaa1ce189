// The robot cell in Python (api/cell.hpp, api/monitor.hpp): load a cell, decide for the people
// the tracker sees (the one decision rule), run the monitor over a line stream, and the trace of
// a prediction (CollisionPredictor::trace) for pictures. Decisions release the GIL.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <array>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "api/cell.hpp"
#include "api/monitor.hpp"
#include "python/bindings.hpp"

namespace hrisk::python {

namespace {

/// A loaded cell as Python holds it: shared with the monitors made from it (which refer to it).
struct PyCell {
  std::shared_ptr<const Cell> cell;
  std::string scenario, abstraction;
};

/// A monitor and the cell it refers to (kept alive while the monitor is). The monitor is one
/// stream's: its calls run without the GIL, so two Python threads feeding it take turns.
struct PyMonitor {
  std::shared_ptr<const Cell> cell;
  std::unique_ptr<Monitor> monitor;
  std::unique_ptr<std::mutex> turn = std::make_unique<std::mutex>();
  std::size_t line = 0;
};

PyCell load(const py::handle& scenario, const py::handle& abstraction, std::uint64_t seed,
            double plan_duration, std::optional<double> fast_share,
            const std::optional<py::object>& calibration, double memory_limit, unsigned threads) {
  CellOptions o;
  o.seed = seed;
  o.plan_duration = plan_duration;
  o.fast_share = fast_share;
  o.memory_limit = memory_limit;
  o.threads = threads;
  if (calibration && !calibration->is_none()) o.calibration = path_text(*calibration);
  const std::string s = path_text(scenario), a = path_text(abstraction);
  LoadedCell loaded;
  {
    py::gil_scoped_release release;
    loaded = load_cell(s, a, o);
  }
  if (!loaded) {
    std::vector<std::string> messages;
    for (auto e : loaded.errors) {
      while (!e.empty() && e.back() == '\n') e.pop_back();
      messages.push_back(e);
    }
    std::vector<Diagnostic> errs;
    for (const auto& d : loaded.diagnostics)
      if (d.severity == Severity::error) errs.push_back(d);
    raise(errors().load, messages, errs);
  }
  return {std::shared_ptr<const Cell>(std::move(loaded.cell)), s, a};
}

workcell::HumanState human_of(const std::vector<double>& v) {
  if (v.size() != 4 && v.size() != 6)
    throw py::value_error(fmt::format(
        "a person is (x, y, vx, vy) or (x, y, vx, vy, ax, ay) in m, m/s, m/s^2; got {} numbers",
        v.size()));
  return {v[0], v[1], v[2], v[3], v.size() == 6 ? v[4] : 0.0, v.size() == 6 ? v[5] : 0.0};
}

/// The people of a decide() call: a sequence of hrisk.Person or of 4- or 6-tuples, or an N×4 or
/// N×6 array (ids "0", "1", ... by position, as Cell::decide gives them).
std::vector<PersonSeen> people_of(const py::handle& people) {
  std::vector<PersonSeen> out;
  if (py::isinstance<py::array>(people)) {
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(people);
    if (!a || a.ndim() != 2 || (a.shape(1) != 4 && a.shape(1) != 6))
      throw py::value_error("people: expected an N x 4 (x, y, vx, vy) or N x 6 array");
    const auto r = a.unchecked<2>();
    for (py::ssize_t i = 0; i < r.shape(0); ++i) {
      std::vector<double> v;
      for (py::ssize_t j = 0; j < r.shape(1); ++j) v.push_back(r(i, j));
      PersonSeen p;
      p.id = std::to_string(i);
      p.state = human_of(v);
      out.push_back(std::move(p));
    }
    return out;
  }
  for (const auto& item : people) {
    if (py::isinstance<PersonSeen>(item)) {
      out.push_back(item.cast<PersonSeen>());
    } else {
      PersonSeen p;
      p.state = human_of(item.cast<std::vector<double>>());
      out.push_back(std::move(p));
    }
    if (out.back().id.empty()) out.back().id = std::to_string(out.size() - 1);
  }
  return out;
}

RobotInput robot_of(const py::handle& robot) {
  if (robot.is_none()) return {};
  if (py::isinstance<RobotInput>(robot)) return robot.cast<RobotInput>();
  if (py::isinstance<py::float_>(robot) || py::isinstance<py::int_>(robot)) {
    RobotInput r;
    r.plan_time = robot.cast<double>();
    return r;
  }
  throw py::type_error("robot: expected a hrisk.RobotState or a plan time (s)");
}

RobotInput make_robot(double plan_time, const std::string& mode, std::optional<double> rate,
                      std::optional<std::pair<double, double>> joint_speeds,
                      std::optional<Trajectory> trajectory) {
  RobotInput r;
  const auto m = workcell::robot_mode(mode);
  if (!m)
    throw py::value_error("mode: expected 'running', 'braking', 'held' or 'resuming', got '" +
                          mode + "'");
  r.mode = *m;
  r.plan_time = plan_time;
  r.rate = rate.value_or(r.mode == RobotMode::held ? 0.0 : 1.0);
  if (joint_speeds)
    r.joint_speeds = workcell::JointRates{joint_speeds->first, joint_speeds->second};
  r.trajectory = std::move(trajectory);
  return r;
}

Decision decide(const PyCell& c, const py::handle& people, const py::handle& robot) {
  const std::vector<PersonSeen> seen = people_of(people);
  const RobotInput r = robot_of(robot);
  py::gil_scoped_release release;
  return c.cell->decide(seen, r);
}

/// The trace of one person's prediction (CollisionPredictor::trace) as NumPy arrays.
py::dict trace(const PyCell& c, const std::vector<double>& person, const py::handle& robot) {
  const workcell::HumanState h = human_of(person);
  const RobotInput input = robot_of(robot);
  if (input.trajectory)
    throw py::value_error("trace: a committed trajectory is not supported here; give plan_time");
  workcell::PredictionTrace t;
  {
    py::gil_scoped_release release;
    t = c.cell->predictor->trace(h, workcell::robot_state(input));
  }
  std::vector<int> step, ci, cj;
  std::vector<double> mass, bad;
  for (std::size_t k = 0; k < t.steps.size(); ++k)
    for (const auto& x : t.steps[k]) {
      step.push_back(static_cast<int>(k));
      ci.push_back(x.i);
      cj.push_back(x.j);
      mass.push_back(x.mass);
      bad.push_back(x.bad);
    }
  py::list robot_cells;
  for (const auto& set : t.robot_cells) {
    std::vector<std::array<int, 2>> cells;
    for (const auto& cell : set.cells()) cells.push_back({cell.i, cell.j});
    robot_cells.append(py::array(py::cast(cells)));
  }
  std::vector<std::array<double, 2>> poses;
  for (const auto& q : t.poses) poses.push_back({q.theta, q.rho});
  py::dict d;
  d["step"] = py::array(py::cast(step));
  d["i"] = py::array(py::cast(ci));
  d["j"] = py::array(py::cast(cj));
  d["mass"] = py::array(py::cast(mass));
  d["bad"] = py::array(py::cast(bad));
  d["robot_cells"] = robot_cells;
  d["poses"] = py::array(py::cast(poses));
  d["dx"] = c.cell->scenario.dx;
  d["prediction"] = t.prediction;
  return d;
}

py::dict arm(const PyCell& c, double plan_time) {
  const auto& plan = c.cell->plan;
  if (!(plan_time >= 0 && plan_time <= plan.duration()))
    throw py::value_error(
        fmt::format("plan_time {} s outside the plan [0, {}] s", plan_time, plan.duration()));
  const workcell::JointState q = plan.pose(plan_time);
  const auto link = c.cell->robot.link(q);
  py::dict d;
  d["theta"] = q.theta;
  d["rho"] = q.rho;
  d["base"] = std::pair{link.base.x(), link.base.y()};
  d["tip"] = std::pair{link.tip.x(), link.tip.y()};
  d["width"] = c.cell->robot.geometry().link_width;
  d["inflation"] = c.cell->robot.inflation();
  d["phase"] = plan.phase_name(plan_time);
  d["fast"] = plan.fast_at(plan_time);
  return d;
}

std::vector<TickDecision> feed(PyMonitor& m, const std::string& line, std::optional<double> now) {
  py::gil_scoped_release release;
  const std::lock_guard lock(*m.turn);
  const std::size_t n = ++m.line;
  return now ? m.monitor->feed(line, n, *now) : m.monitor->feed(line, n);
}

}  // namespace

void bind_cell(py::module_& m) {
  py::class_<Trajectory>(m, "Trajectory",
                         "A committed trajectory: joint positions q[i] = (theta rad, rho m) at "
                         "i*dt s from now, for a robot without a task program.")
      .def(py::init([](double dt, const std::vector<std::pair<double, double>>& q) {
             Trajectory t;
             t.dt = dt;
             for (const auto& [theta, rho] : q) t.q.push_back({theta, rho});
             return t;
           }),
           py::arg("dt"), py::arg("q"))
      .def_readonly("dt", &Trajectory::dt)
      .def_property_readonly("q",
                             [](const Trajectory& t) {
                               std::vector<std::pair<double, double>> q;
                               for (const auto& s : t.q) q.emplace_back(s.theta, s.rho);
                               return q;
                             })
      .def_property_readonly("duration", &Trajectory::duration);

  py::class_<RobotInput>(m, "RobotState",
                         "The robot's state as its drives report it at a decision: mode, where "
                         "it is on the task program, its rate along it, measured joint speeds, "
                         "or a committed trajectory instead of a plan time.")
      .def(py::init(&make_robot), py::arg("plan_time") = 0.0, py::arg("mode") = "running",
           py::arg("rate") = py::none(), py::arg("joint_speeds") = py::none(),
           py::arg("trajectory") = py::none(),
           "mode: 'running', 'braking', 'held' or 'resuming'; rate: its speed along the plan "
           "in [0, 1] (default 1, held 0); joint_speeds: (rad/s, m/s) measured")
      .def_property_readonly("mode", [](const RobotInput& r) { return to_string(r.mode); })
      .def_readonly("plan_time", &RobotInput::plan_time)
      .def_readonly("rate", &RobotInput::rate)
      .def_property_readonly("joint_speeds",
                             [](const RobotInput& r) -> std::optional<std::pair<double, double>> {
                               if (!r.joint_speeds) return std::nullopt;
                               return std::pair{r.joint_speeds->theta, r.joint_speeds->rho};
                             })
      .def_readonly("trajectory", &RobotInput::trajectory)
      .def("__repr__", [](const RobotInput& r) {
        return fmt::format("hrisk.RobotState(plan_time={}, mode='{}', rate={})", r.plan_time,
                           to_string(r.mode), r.rate);
      });

  py::class_<PersonSeen>(m, "Person", "One person as the tracker reports them at a decision.")
      .def(py::init([](const std::vector<double>& state, const std::string& id, std::size_t samples,
                       double age, const std::string& problem) {
             return PersonSeen{id, human_of(state), samples, age, problem};
           }),
           py::arg("state"), py::arg("id") = "", py::arg("samples") = 3, py::arg("age") = 0.0,
           py::arg("problem") = "",
           "state: (x, y, vx, vy[, ax, ay]) in m, m/s, m/s^2; samples: consecutive samples of "
           "the track (1: a first sighting, velocity unknown); age: s since its last sample; "
           "problem: the tracker's estimate is unusable (a HALT with this text)")
      .def_readonly("id", &PersonSeen::id)
      .def_property_readonly("state",
                             [](const PersonSeen& p) {
                               const auto& s = p.state;
                               return std::array<double, 6>{s.x, s.y, s.vx, s.vy, s.ax, s.ay};
                             })
      .def_readonly("samples", &PersonSeen::samples)
      .def_readonly("age", &PersonSeen::age)
      .def_readonly("problem", &PersonSeen::problem);

  py::class_<workcell::Prediction>(m, "Prediction",
                                   "One prediction: P(impact) lies in [bad, upper].")
      .def_readonly("bad", &workcell::Prediction::bad)
      .def_readonly("safe", &workcell::Prediction::safe)
      .def_readonly("truncation", &workcell::Prediction::truncation)
      .def_readonly("undecided", &workcell::Prediction::undecided)
      .def_readonly("dropped", &workcell::Prediction::dropped)
      .def_property_readonly("upper", &workcell::Prediction::upper)
      .def_readonly("halt", &workcell::Prediction::halt)
      .def_property_readonly("status",
                             [](const workcell::Prediction& p) { return to_string(p.status); })
      .def_readonly("decided_by", &workcell::Prediction::decided_by)
      .def_readonly("steps_run", &workcell::Prediction::steps_run)
      .def_readonly("states_touched", &workcell::Prediction::states_touched)
      .def_readonly("stopped_early", &workcell::Prediction::stopped_early)
      .def_readonly("refined", &workcell::Prediction::refined)
      .def("__repr__", [](const workcell::Prediction& p) {
        return fmt::format("<hrisk.Prediction [{}, {}] {}>", p.bad, p.upper(), p.decided_by);
      });

  py::class_<workcell::PersonDecision>(m, "PersonDecision", "The decision for one person.")
      .def_readonly("id", &workcell::PersonDecision::id)
      .def_readonly("halt", &workcell::PersonDecision::halt)
      .def_property_readonly("reason",
                             [](const workcell::PersonDecision& p) { return to_string(p.reason); })
      .def_readonly("detail", &workcell::PersonDecision::detail, "the reason in words")
      .def_readonly("lower", &workcell::PersonDecision::lower)
      .def_readonly("upper", &workcell::PersonDecision::upper)
      .def_readonly("model_upper", &workcell::PersonDecision::model_upper,
                    "with a calibration: the predictor's own upper bound")
      .def_readonly("prediction", &workcell::PersonDecision::prediction)
      .def_readonly("latency_ms", &workcell::PersonDecision::latency_ms);

  py::class_<Decision>(m, "Decision",
                       "HALT or GO for the people seen: the reason and the union bound "
                       "[lower, upper] of P(any of them is hit by the moving arm).")
      .def_readonly("halt", &Decision::halt)
      .def_property_readonly(
          "reason", [](const Decision& d) { return to_string(d.reason); },
          "'clear', 'held' (GO), 'impact_bound', 'outside_workspace', ...")
      .def_property_readonly("fail_safe",
                             [](const Decision& d) { return workcell::fail_safe(d.reason); })
      .def_readonly("message", &Decision::message, "why it halts (empty for GO)")
      .def_readonly("lower", &Decision::lower)
      .def_readonly("upper", &Decision::upper)
      .def_readonly("people", &Decision::people, "each person's decision, in the order given")
      .def_readonly("latency_ms", &Decision::latency_ms)
      .def("__repr__", [](const Decision& d) {
        return fmt::format("<hrisk.Decision {} ({}) [{}, {}]>", d.halt ? "HALT" : "GO",
                           to_string(d.reason), d.lower, d.upper);
      });

  py::class_<TrackDecision>(m, "TrackDecision", "A monitor's decision for one track.")
      .def_readonly("id", &TrackDecision::id)
      .def_readonly("halt", &TrackDecision::halt)
      .def_property_readonly("reason", [](const TrackDecision& t) { return to_string(t.code); })
      .def_property_readonly("message", [](const TrackDecision& t) { return t.reason; })
      .def_readonly("probability", &TrackDecision::probability)
      .def_readonly("model_upper", &TrackDecision::model_upper)
      .def_readonly("latency_ms", &TrackDecision::latency_ms);

  py::class_<TickDecision>(m, "TickDecision",
                           "A monitor's decision at one tick (or a failure, or the watchdog).")
      .def_readonly("t", &TickDecision::t)
      .def_readonly("halt", &TickDecision::halt)
      .def_property_readonly("reason", [](const TickDecision& t) { return to_string(t.code); })
      .def_property_readonly("message", [](const TickDecision& t) { return t.reason; })
      .def_readonly("lower", &TickDecision::lower)
      .def_readonly("upper", &TickDecision::upper)
      .def_readonly("tracks", &TickDecision::tracks)
      .def_readonly("plan_time", &TickDecision::plan_time)
      .def_property_readonly("robot_mode",
                             [](const TickDecision& t) -> std::optional<std::string> {
                               if (!t.robot_mode) return std::nullopt;
                               return std::string(to_string(*t.robot_mode));
                             })
      .def_readonly("latency_ms", &TickDecision::latency_ms)
      .def("json", &workcell::to_json_line, "the JSON line hrisk monitor prints")
      .def("__repr__", [](const TickDecision& d) {
        return fmt::format("<hrisk.TickDecision t={} {} ({})>", d.t, d.halt ? "HALT" : "GO",
                           to_string(d.code));
      });

  py::class_<PyMonitor>(m, "Monitor",
                        "hrisk monitor without the process: tracker samples, robot lines and "
                        "end-of-tick lines in, one decision per complete tick out.")
      .def("feed", &feed, py::arg("line"), py::arg("now") = py::none(),
           "One input line (CSV t,id,x,y or JSON; docs/json-output.md) received at `now` (s "
           "on a monotonic clock; default: the steady clock): the decisions it completes.")
      .def(
          "poll",
          [](PyMonitor& x, std::optional<double> now) {
            py::gil_scoped_release release;  // a tick decided by its timeout predicts
            const std::lock_guard lock(*x.turn);
            return x.monitor->poll(now.value_or(Monitor::clock()));
          },
          py::arg("now") = py::none(),
          "What is due at `now` without input: an open tick past its timeout, the watchdog.")
      .def(
          "finish",
          [](PyMonitor& x) {
            py::gil_scoped_release release;
            const std::lock_guard lock(*x.turn);
            return x.monitor->finish();
          },
          "Decides the open tick (at the end of the input), or None.")
      .def(
          "refuse",
          [](PyMonitor& x, std::string reason) {
            const std::lock_guard lock(*x.turn);
            return x.monitor->refuse(std::move(reason));
          },
          py::arg("reason"), "A HALT for an input failure the caller found.")
      .def_property_readonly(
          "next_deadline", [](const PyMonitor& x) { return x.monitor->next_deadline(); },
          "when poll() next has something to do (the clock of `now`)")
      .def_static("clock", &Monitor::clock, "the steady clock in seconds");

  py::class_<PyCell>(m, "Cell", "A robot cell ready for prediction (hrisk.load_cell).")
      .def("decide", &decide, py::arg("people"), py::arg("robot") = py::none(),
           "HALT or GO for `people` (hrisk.Person objects, (x, y, vx, vy[, ax, ay]) tuples, or "
           "an N x 4 or N x 6 array; tuples and rows are established tracks) with the robot in "
           "state `robot` (a hrisk.RobotState, or a plan time in s for a running robot; "
           "default: running at plan time 0). Fail-safe: what cannot be judged is a HALT with "
           "its reason.")
      .def(
          "watchdog",
          [](const PyCell& c, double silence) { return c.cell->rule->watchdog(silence); },
          py::arg("silence"), "The HALT for a tracker silent for `silence` s.")
      .def(
          "monitor",
          [](const PyCell& c, double threshold, double max_age, double deadline_ms,
             double tick_timeout) {
            MonitorOptions o;
            o.decision.threshold = threshold;
            o.decision.max_age = max_age;
            o.decision.deadline_ms = deadline_ms;
            o.tick_timeout = tick_timeout;
            return PyMonitor{c.cell, std::make_unique<Monitor>(*c.cell->rule, o)};
          },
          py::kw_only(), py::arg("threshold") = 0.0, py::arg("max_age") = 0.0,
          py::arg("deadline_ms") = 0.0, py::arg("tick_timeout") = 0.0,
          "A monitor over this cell (zeros: the scenario's theta, max age 1.5 dt, deadline dt, "
          "tick timeout dt/2; tick_timeout < 0: never).")
      .def("trace", &trace, py::arg("person"), py::arg("robot") = py::none(),
           "Where one person's probability mass goes, step by step (the prediction run to the "
           "horizon; what hrisk predict --plot draws): a dict of NumPy arrays step, i, j, "
           "mass, bad (per step and position cell i, j of dx), robot_cells (per step, the "
           "cells where a state is bad), poses (theta, rho per step) and the prediction.")
      .def("arm", &arm, py::arg("plan_time"),
           "The arm at a plan time: theta, rho, base, tip (m), width, inflation, phase, fast.")
      .def_property_readonly("dt", [](const PyCell& c) { return c.cell->scenario.dt; })
      .def_property_readonly("dx", [](const PyCell& c) { return c.cell->scenario.dx; })
      .def_property_readonly("steps", [](const PyCell& c) { return c.cell->scenario.steps(); })
      .def_property_readonly("threshold", [](const PyCell& c) { return c.cell->rule->threshold(); })
      .def_property_readonly("max_age", [](const PyCell& c) { return c.cell->rule->max_age(); })
      .def_property_readonly("plan_duration",
                             [](const PyCell& c) { return c.cell->plan.duration(); })
      .def_property_readonly(
          "workspace",
          [](const PyCell& c) {
            const auto& w = c.cell->scenario.workspace;
            return std::array<double, 4>{w.x_min, w.x_max, w.y_min, w.y_max};
          },
          "(x_min, x_max, y_min, y_max), m")
      .def_readonly("scenario", &PyCell::scenario)
      .def_readonly("abstraction", &PyCell::abstraction)
      .def("__repr__", [](const PyCell& c) {
        return fmt::format("<hrisk.Cell {} on {}>", c.scenario, c.abstraction);
      });

  m.def("load_cell", &load, py::arg("scenario"), py::arg("abstraction"), py::kw_only(),
        py::arg("seed") = 1, py::arg("plan_duration") = 8 * 3600.0,
        py::arg("fast_share") = py::none(), py::arg("calibration") = py::none(),
        py::arg("memory_limit") = 0.0, py::arg("threads") = 0,
        "Loads a scenario (.yaml) and its abstraction (.hra from hrisk abstract, or a motion "
        "model .json built on the scenario's grid), realises the plan (seed: its random "
        "dwells) and builds the predictor. Raises hrisk.LoadError with the located "
        "diagnostics.");
}

}  // namespace hrisk::python
