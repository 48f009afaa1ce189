// The robot cell in Python (api/cell.hpp, api/monitor.hpp): load a cell, decide for the people
// the tracker sees (the one decision rule), run the monitor over a line stream, and the trace of
// a prediction (CollisionPredictor::trace) for pictures. Decisions release the GIL.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "api/cell.hpp"
#include "api/monitor.hpp"
#include "python/bindings.hpp"
#include "workcell/calibration.hpp"

namespace hrisk::python {

namespace {

/// A loaded cell as Python holds it: shared with the monitors made from it (which refer to it).
struct PyCell {
  std::shared_ptr<const Cell> cell;
  std::string scenario, abstraction;
  std::string calibration;  ///< the calibration table's path, empty without one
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
  // hrisk monitor's ranges (cli/cmd_monitor.cpp); memory and threads as hrisk abstract's.
  real_in("plan_duration", plan_duration, 1, 1e9);
  if (fast_share) real_in("fast_share", *fast_share, 0, 1);
  real_in("memory_limit", memory_limit, 0, 1e18);
  if (threads > max_threads)
    throw py::value_error(fmt::format(
        "threads: expected an integer in [0, {}] (0: all cores), got {}", max_threads, threads));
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
  return {std::shared_ptr<const Cell>(std::move(loaded.cell)), s, a, o.calibration.string()};
}

workcell::HumanState human_of(const std::vector<double>& v) {
  if (v.size() != 4 && v.size() != 6)
    throw py::value_error(fmt::format(
        "a person is (x, y, vx, vy) or (x, y, vx, vy, ax, ay) in m, m/s, m/s^2; got {} numbers",
        v.size()));
  return {v[0], v[1], v[2], v[3], v.size() == 6 ? v[4] : 0.0, v.size() == 6 ? v[5] : 0.0};
}

std::string type_name(const py::handle& x) {
  return py::str(py::type::handle_of(x).attr("__name__")).cast<std::string>();
}

/// A real number: a Python int or float, or a NumPy integer or floating scalar (numbers.Real;
/// not a bool, not a complex), as a double; nullopt for anything else.
std::optional<double> real_number(const py::handle& x) {
  if (PyBool_Check(x.ptr())) return std::nullopt;
  if (PyFloat_Check(x.ptr())) return PyFloat_AS_DOUBLE(x.ptr());
  // Never destroyed: a static's destructor would run after the interpreter is finalised.
  static const auto* real = new py::object(py::module_::import("numbers").attr("Real"));
  if (!py::isinstance(x, *real)) return std::nullopt;
  const double v = PyFloat_AsDouble(x.ptr());
  if (v == -1.0 && PyErr_Occurred()) throw py::error_already_set();  // an int beyond double
  return v;
}

/// The same, or TypeError naming `what`.
double real_of(const py::handle& x, const std::string& what) {
  if (auto v = real_number(x)) return *v;
  throw py::type_error(fmt::format("{}: expected a real number, got {}", what, type_name(x)));
}

/// `a` as a C-contiguous float64 array: only real integer or floating arrays (float16 and
/// float32 widen to float64 exactly; a wider float would round: refused); complex, bool, str,
/// object: TypeError.
py::array_t<double, py::array::c_style> real_array(const py::array& a, const std::string& what) {
  const char kind = a.dtype().kind();
  const bool real = kind == 'i' || kind == 'u' || (kind == 'f' && a.itemsize() <= 8);
  if (!real)
    throw py::type_error(fmt::format(
        "{}: expected an array of real numbers (integer or float64 and narrower), got dtype {}",
        what, py::str(a.dtype()).cast<std::string>()));
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
}

/// The numbers of one person's state: a sequence of real numbers or a 1-D real array.
std::vector<double> numbers_of(const py::handle& item, const std::string& what) {
  std::vector<double> v;
  if (py::isinstance<py::array>(item)) {
    const auto a = real_array(py::reinterpret_borrow<py::array>(item), what);
    if (a.ndim() != 1)
      throw py::value_error(
          fmt::format("{}: expected a 1-D array, got {} dimensions", what, a.ndim()));
    for (py::ssize_t i = 0; i < a.shape(0); ++i) v.push_back(a.at(i));
    return v;
  }
  if (py::isinstance<py::str>(item) || py::isinstance<py::bytes>(item) ||
      !py::isinstance<py::sequence>(item))
    throw py::type_error(fmt::format(
        "{}: expected (x, y, vx, vy[, ax, ay]) as real numbers, got {}", what, type_name(item)));
  std::size_t k = 0;
  for (const auto& x : item) {
    if (auto n = real_number(x))
      v.push_back(*n);
    else
      throw py::type_error(
          fmt::format("{}[{}]: expected a real number, got {}", what, k, type_name(x)));
    ++k;
  }
  return v;
}

/// The people of a decide() call: a sequence of hrisk.Person or of 4- or 6-tuples, or an N×4 or
/// N×6 array (ids "0", "1", ... by position, as Cell::decide gives them).
std::vector<PersonSeen> people_of(const py::handle& people) {
  std::vector<PersonSeen> out;
  if (py::isinstance<py::array>(people)) {
    const auto a = real_array(py::reinterpret_borrow<py::array>(people), "people");
    if (a.ndim() != 2 || (a.shape(1) != 4 && a.shape(1) != 6))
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
  if (py::isinstance<py::str>(people) || py::isinstance<py::bytes>(people) ||
      !py::isinstance<py::sequence>(people))
    throw py::type_error(
        fmt::format("people: expected a sequence of hrisk.Person or (x, y, vx, vy[, ax, ay]) "
                    "tuples, or an N x 4 or N x 6 array; got {}",
                    type_name(people)));
  for (const auto& item : people) {
    if (py::isinstance<PersonSeen>(item)) {
      out.push_back(item.cast<PersonSeen>());
    } else {
      PersonSeen p;
      p.state = human_of(numbers_of(item, fmt::format("people[{}]", out.size())));
      out.push_back(std::move(p));
    }
    if (out.back().id.empty()) out.back().id = std::to_string(out.size() - 1);
  }
  return out;
}

/// The robot of a decide() or trace() call: a hrisk.RobotState, or a plan time (a real number,
/// not a bool) for a robot running its plan.
RobotInput robot_of(const py::handle& robot) {
  if (py::isinstance<RobotInput>(robot)) return robot.cast<RobotInput>();
  if (auto t = real_number(robot)) {
    RobotInput r;
    r.plan_time = *t;
    return r;
  }
  throw py::type_error(
      fmt::format("robot: expected a hrisk.RobotState or a plan time (s, a real number), got {}",
                  type_name(robot)));
}

RobotInput make_robot(const py::handle& plan_time, const std::string& mode,
                      std::optional<double> rate,
                      std::optional<std::pair<double, double>> joint_speeds,
                      std::optional<Trajectory> trajectory) {
  RobotInput r;
  const auto m = workcell::robot_mode(mode);
  if (!m)
    throw py::value_error("mode: expected 'running', 'braking', 'held' or 'resuming', got '" +
                          mode + "'");
  r.mode = *m;
  r.plan_time = real_of(plan_time, "plan_time");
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

template <class T>
py::array_t<T> column(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

/// An N x 2 array (N may be 0: shape (0, 2)).
template <class T>
py::array_t<T> pairs(const std::vector<std::array<T, 2>>& v) {
  py::array_t<T> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{2}});
  auto m = a.template mutable_unchecked<2>();
  for (std::size_t k = 0; k < v.size(); ++k) {
    m(static_cast<py::ssize_t>(k), 0) = v[k][0];
    m(static_cast<py::ssize_t>(k), 1) = v[k][1];
  }
  return a;
}

/// The trace of one person's prediction (CollisionPredictor::trace) as NumPy arrays, after the
/// checks hrisk predict makes (a finite state inside the workspace) and the rule's checks of
/// the robot's state. Not a decision: no track checks, no calibration, no union bound.
py::dict trace(const PyCell& c, const py::handle& person, const py::handle& robot) {
  const std::vector<double> v = numbers_of(person, "person");
  const workcell::HumanState h = human_of(v);
  for (const double x : v)
    if (!std::isfinite(x))
      throw py::value_error(fmt::format(
          "person: expected finite numbers (x, y, vx, vy[, ax, ay]) in m, m/s, m/s^2, got ({})",
          fmt::join(v, ", ")));
  const auto& sc = c.cell->scenario;
  if (!sc.workspace.contains(h.x, h.y))
    throw py::value_error(fmt::format(
        "person: the human at ({}, {}) is outside the workspace [{}, {}] x [{}, {}] of {}", h.x,
        h.y, sc.workspace.x_min, sc.workspace.x_max, sc.workspace.y_min, sc.workspace.y_max,
        c.scenario));
  const RobotInput input = robot_of(robot);
  if (input.trajectory)
    throw py::value_error("trace: a committed trajectory is not supported here; give plan_time");
  workcell::PredictionTrace t;
  Decision robot_check;
  {
    py::gil_scoped_release release;
    // The rule's checks of the robot's state (plan time, rate, mode, joint speeds): the
    // decision for nobody seen is a HALT robot_state exactly when they fail.
    robot_check = c.cell->decide(std::span<const PersonSeen>{}, input);
    if (robot_check.reason != workcell::Reason::robot_state)
      t = c.cell->predictor->trace(h, workcell::robot_state(input));
  }
  if (robot_check.reason == workcell::Reason::robot_state)
    throw py::value_error("robot: " + robot_check.message);
  std::vector<std::int64_t> step, ci, cj;
  std::vector<double> mass, bad;
  for (std::size_t k = 0; k < t.steps.size(); ++k)
    for (const auto& x : t.steps[k]) {
      step.push_back(static_cast<std::int64_t>(k));
      ci.push_back(x.i);
      cj.push_back(x.j);
      mass.push_back(x.mass);
      bad.push_back(x.bad);
    }
  py::list robot_cells;
  for (const auto& set : t.robot_cells) {
    std::vector<std::array<std::int64_t, 2>> cells;
    for (const auto& cell : set.cells()) cells.push_back({cell.i, cell.j});
    robot_cells.append(pairs(cells));
  }
  std::vector<std::array<double, 2>> poses;
  for (const auto& q : t.poses) poses.push_back({q.theta, q.rho});
  py::dict d;
  d["step"] = column(step);
  d["i"] = column(ci);
  d["j"] = column(cj);
  d["mass"] = column(mass);
  d["bad"] = column(bad);
  d["robot_cells"] = robot_cells;
  d["poses"] = pairs(poses);
  d["dx"] = sc.dx;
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

/// Cell.monitor: hrisk monitor's options, checked as it checks them (cli/cmd_monitor.cpp).
PyMonitor make_monitor(const PyCell& c, double threshold, double max_age, double deadline_ms,
                       double tick_timeout, double tracker_sigma, double forget_after,
                       double forget_inside, double border) {
  MonitorOptions o;
  o.decision.threshold = real_in("threshold", threshold, 0, 1);
  o.decision.max_age = real_in("max_age", max_age, 0, 1e6);
  o.decision.deadline_ms = real_in("deadline_ms", deadline_ms, 0, 1e6);
  o.tick_timeout = real_in("tick_timeout", tick_timeout, -1, 1e6);
  o.decision.tracker_sigma = real_in("tracker_sigma", tracker_sigma, 0, 1);
  o.forget_after = real_in("forget_after", forget_after, 0, 1e6);
  o.forget_inside = real_in("forget_inside", forget_inside, 0, 1e6);
  o.border = real_in("border", border, 0, 1e3);
  if (c.cell->calibration)
    if (auto e = workcell::tracker_mismatch(*c.cell->calibration, c.calibration, tracker_sigma))
      raise(errors().load, {*e});
  return PyMonitor{c.cell, std::make_unique<Monitor>(*c.cell->rule, o)};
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
      .def(py::init([](const py::handle& state, const std::string& id, std::size_t samples,
                       double age, const std::string& problem) {
             return PersonSeen{id, human_of(numbers_of(state, "state")), samples, age, problem};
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
          "next_deadline",
          [](const PyMonitor& x) {
            py::gil_scoped_release release;  // feed() may hold the turn without the GIL
            const std::lock_guard lock(*x.turn);
            return x.monitor->next_deadline();
          },
          "when poll() next has something to do (the clock of `now`)")
      .def_static("clock", &Monitor::clock, "the steady clock in seconds");

  py::class_<PyCell>(m, "Cell", "A robot cell ready for prediction (hrisk.load_cell).")
      .def("decide", &decide, py::arg("people"), py::arg("robot"),
           "HALT or GO for `people` (hrisk.Person objects, (x, y, vx, vy[, ax, ay]) tuples, or "
           "an N x 4 or N x 6 array; tuples and rows are established tracks) with the robot in "
           "state `robot` (a hrisk.RobotState, or a plan time in s for a running robot; "
           "required). Fail-safe: what cannot be judged is a HALT with "
           "its reason.")
      .def(
          "watchdog",
          [](const PyCell& c, double silence) { return c.cell->rule->watchdog(silence); },
          py::arg("silence"), "The HALT for a tracker silent for `silence` s.")
      .def("monitor", &make_monitor, py::kw_only(), py::arg("threshold") = 0.0,
           py::arg("max_age") = 0.0, py::arg("deadline_ms") = 0.0, py::arg("tick_timeout") = 0.0,
           py::arg("tracker_sigma") = 0.0, py::arg("forget_after") = 0.0,
           py::arg("forget_inside") = 2.0, py::arg("border") = 0.5,
           "A monitor over this cell, with hrisk monitor's options and ranges (zeros: the "
           "scenario's theta, max age 1.5 dt, deadline dt, tick timeout dt/2; tick_timeout -1: "
           "never). Raises ValueError for a value hrisk monitor refuses, and hrisk.LoadError "
           "when the cell's calibration was made for another tracker_sigma.")
      .def("trace", &trace, py::arg("person"), py::arg("robot"),
           "Where one person's probability mass goes, step by step (the prediction run to the "
           "horizon; what hrisk predict --plot draws): a dict of step, i, j (int64), mass, bad "
           "(float64; per step and position cell i, j of dx), robot_cells (per step, an M x 2 "
           "int64 array of the cells where a state is bad), poses (float64, theta and rho per "
           "step, K x 2), dx and the prediction. Not a decision (no track checks, no "
           "calibration): use decide() for HALT or GO. Raises ValueError, as hrisk predict "
           "refuses them, for a state that is not finite or outside the workspace, and for a "
           "robot state the rule cannot judge; a state the predictor cannot represent gives "
           "empty arrays and the prediction's status.")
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
