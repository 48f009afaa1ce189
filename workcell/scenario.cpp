// Scenario files: YAML (yaml-cpp) -> Scenario, with every problem located by line and column.
#include "workcell/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include <yaml-cpp/depthguard.h>
#include <yaml-cpp/yaml.h>

#include "base/mapped_file.hpp"

namespace hrisk::workcell {

constexpr std::size_t kMaxHorizonSteps = 64;

std::size_t Scenario::steps() const {
  if (question == Question::plan) return horizon_steps(stop_time, dt, stop_time_tolerance);
  return horizon_steps(go_time() + stop_time, dt, 0);
}

RobotMotion Scenario::motion(const Plan& plan, double t0) const {
  return motion(plan, RobotState{t0, 1, false});
}

RobotMotion Scenario::motion(const Plan& plan, const RobotState& now) const {
  if (question == Question::plan) return RobotMotion::plan_only(plan, now.plan_time);
  return RobotMotion::go_then_brake(plan, now, go_timing());
}

double Scenario::resume_time() const {
  const RobotLimits fast = program.limits_of(SpeedClass::fast);
  return std::max(fast.theta.max_speed / fast.theta.max_accel,
                  fast.rho.max_speed / fast.rho.max_accel);
}

GoTiming Scenario::go_timing() const {
  return {decision_latency, go_time(), resume_time(), braking()};
}

std::size_t horizon_steps(double stop_time, double dt, double tolerance) {
  if (!(dt > 0) || !(stop_time > 0)) return 0;
  const double ratio = (stop_time - tolerance) / dt;
  // 0.99 / 0.33 = 3.0000000000000004 and 0.3 / 0.1 = 2.9999999999999996: both mean 3 steps.
  const double guarded = ratio - 1e-9 * std::max(1.0, std::abs(ratio));
  return static_cast<std::size_t>(std::max(0.0, std::ceil(guarded)));
}

namespace {

std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string join(const std::vector<std::string>& names, const std::string& sep = ", ") {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : sep) + n;
  return out;
}

// "; did you mean 'x'?" for a near miss, else "; expected one of: …" (`what` names the list).
std::string suggestion(const std::string& name, const std::vector<std::string>& known,
                       const std::string& what) {
  if (const auto best = nearest_name(name, known)) return "; did you mean '" + *best + "'?";
  return "; " + what + ": " + join(known);
}

std::string key_path(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

class Reader {
 public:
  Reader(std::string file, const std::string& text) : file_(std::move(file)) {
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      lines_.push_back(line);
    }
  }

  std::vector<ScenarioIssue> take_issues() { return std::move(issues_); }
  bool failed() const { return !issues_.empty(); }
  std::size_t issue_count() const { return issues_.size(); }

  void error(const YAML::Mark& mark, std::string message) {
    ScenarioIssue issue;
    issue.file = file_;
    issue.message = std::move(message);
    if (!mark.is_null() && mark.line >= 0) {
      issue.line = static_cast<std::size_t>(mark.line) + 1;
      if (static_cast<std::size_t>(mark.line) < lines_.size())
        issue.source_line = lines_[static_cast<std::size_t>(mark.line)];
      // yaml-cpp counts bytes; the formatter's columns are code points.
      issue.column =
          code_point_column(issue.source_line, static_cast<std::size_t>(mark.column) + 1);
    }
    issues_.push_back(std::move(issue));
  }

  // A mapping at `path`, with keys among `allowed`: reports others and duplicates.
  bool mapping(const YAML::Node& node, const std::string& path,
               const std::vector<std::string>& allowed) {
    if (!node.IsMap()) {
      error(node.Mark(), path.empty() ? "a scenario must be a mapping of keys"
                                      : "'" + path + "' must be a mapping");
      return false;
    }
    std::set<std::string> seen;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string key = it->first.Scalar();
      key_marks_.emplace(key_path(path, key), it->first.Mark());
      if (!seen.insert(key).second) {
        error(it->first.Mark(), "duplicate key '" + key + "'" + in(path));
        continue;
      }
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
        error(it->first.Mark(), (path.empty() ? "unknown top-level key '" + key + "'"
                                              : "unknown key '" + key + "' in '" + path + "'") +
                                    suggestion(key, allowed, "expected one of"));
    }
    return true;
  }

  // The value of `key` in `map`; a missing required key is reported at the mapping.
  std::optional<YAML::Node> child(const YAML::Node& map, const std::string& key,
                                  const std::string& path, bool required = true) {
    const YAML::Node c = map[key];
    if (c.IsDefined() && !c.IsNull()) return c;
    if (required) {
      if (c.IsDefined())
        error(map_key_mark(map, key), "'" + key_path(path, key) + "' has no value");
      else
        error(path_mark(map, path), path.empty() ? "missing top-level key '" + key + "'"
                                                 : "missing key '" + key + "' in '" + path + "'");
    }
    return std::nullopt;
  }

  std::optional<double> number(const YAML::Node& node, const std::string& path) {
    if (node.IsScalar()) {
      try {
        const double v = node.as<double>();
        if (std::isfinite(v)) return v;
      } catch (const YAML::Exception&) {
      }
    }
    error(node.Mark(), "'" + path + "' must be a number" + got(node));
    return std::nullopt;
  }

  // A number: positive (> 0) or non-negative (≥ 0).
  std::optional<double> number(const YAML::Node& map, const std::string& key,
                               const std::string& path, bool required, char sign) {
    const auto c = child(map, key, path, required);
    if (!c) return std::nullopt;
    const std::string p = key_path(path, key);
    const auto v = number(*c, p);
    if (!v) return std::nullopt;
    if (sign == '+' && !(*v > 0)) {
      error(c->Mark(), "'" + p + "' must be positive, got " + number_text(*v));
      return std::nullopt;
    }
    if (sign == '0' && *v < 0) {
      error(c->Mark(), "'" + p + "' must not be negative, got " + number_text(*v));
      return std::nullopt;
    }
    return v;
  }

  // [min, max] with min < max (strict) or min ≤ max.
  std::optional<std::pair<double, double>> pair(const YAML::Node& node, const std::string& path,
                                                bool strict) {
    if (!node.IsSequence() || node.size() != 2) {
      error(node.Mark(), "'" + path + "' must be a pair [min, max]" + got(node));
      return std::nullopt;
    }
    const auto a = number(node[0], path + "[0]");
    const auto b = number(node[1], path + "[1]");
    if (!a || !b) return std::nullopt;
    if (strict ? !(*a < *b) : !(*a <= *b)) {
      error(node.Mark(), "'" + path + "' must have min " + (strict ? "<" : "<=") + " max, got [" +
                             number_text(*a) + ", " + number_text(*b) + "]");
      return std::nullopt;
    }
    return std::pair{*a, *b};
  }

  std::optional<std::string> text(const YAML::Node& node, const std::string& path) {
    if (node.IsScalar()) return node.Scalar();
    error(node.Mark(), "'" + path + "' must be a name" + got(node));
    return std::nullopt;
  }

 private:
  static std::string in(const std::string& path) {
    return path.empty() ? "" : " in '" + path + "'";
  }
  static std::string got(const YAML::Node& node) {
    if (node.IsScalar()) return ", got '" + node.Scalar() + "'";
    if (node.IsSequence()) return ", got a list";
    if (node.IsMap()) return ", got a mapping";
    return "";
  }
  static YAML::Mark map_key_mark(const YAML::Node& map, const std::string& key) {
    for (auto it = map.begin(); it != map.end(); ++it)
      if (it->first.Scalar() == key) return it->first.Mark();
    return map.Mark();
  }

  // Where the key naming `path` sits (so "missing key" points at `robot:`, not its first
  // child), else the mapping itself.
  YAML::Mark path_mark(const YAML::Node& map, const std::string& path) const {
    const auto it = key_marks_.find(path);
    return it != key_marks_.end() ? it->second : map.Mark();
  }

  std::string file_;
  std::map<std::string, YAML::Mark> key_marks_;
  std::vector<std::string> lines_;
  std::vector<ScenarioIssue> issues_;
};

constexpr double kDegree = std::numbers::pi / 180;

/// The largest station angle, degrees either way.
constexpr double kMaxStationDegrees = 360;
/// The longest a single move may take, s: a cycle whose move outlasts it never gets on.
constexpr double kMaxMoveSeconds = 3600;

/// Joint limits: positive, and at most `max_speed`, `max_accel` (in the file's units: degrees or
/// metres), beyond which no arm moves (1e300 parses).
void read_limits(Reader& r, const YAML::Node& node, const std::string& path, double unit,
                 JointLimits& out, double max_speed, double max_accel) {
  if (!r.mapping(node, path, {"speed", "accel"})) return;
  auto capped = [&](const char* key, double cap, double& field) {
    const auto v = r.number(node, key, path, true, '+');
    if (!v) return;
    if (*v > cap) {
      r.error(node[key].Mark(), "'" + path + "." + key + "' = " + number_text(*v) +
                                    " is beyond any arm's (at most " + number_text(cap) + ")");
      return;
    }
    field = *v * unit;
  };
  capped("speed", max_speed, out.max_speed);
  capped("accel", max_accel, out.max_accel);
}

void read_robot(Reader& r, const YAML::Node& node, Scenario& s) {
  if (!r.mapping(node, "robot", {"base", "link_width", "reach", "limits"})) return;
  if (auto base = r.child(node, "base", "robot")) {
    if (!base->IsSequence() || base->size() != 2) {
      r.error(base->Mark(), "'robot.base' must be a point [x, y]");
    } else {
      auto x = r.number((*base)[0], "robot.base[0]");
      auto y = r.number((*base)[1], "robot.base[1]");
      if (x && y) s.robot.base = {*x, *y};
    }
  }
  if (auto w = r.number(node, "link_width", "robot", true, '0')) s.robot.link_width = *w;
  if (auto reach = r.child(node, "reach", "robot")) {
    if (auto p = r.pair(*reach, "robot.reach", false)) {
      if (p->first < 0)
        r.error(reach->Mark(), "'robot.reach' must not be negative, got [" + number_text(p->first) +
                                   ", " + number_text(p->second) + "]");
      s.robot.rho_min = p->first;
      s.robot.rho_max = p->second;
    }
  }
  if (auto limits = r.child(node, "limits", "robot")) {
    if (r.mapping(*limits, "robot.limits", {"theta", "rho"})) {
      if (auto t = r.child(*limits, "theta", "robot.limits"))
        read_limits(r, *t, "robot.limits.theta", kDegree, s.program.limits.theta, 3600, 1e5);
      if (auto p = r.child(*limits, "rho", "robot.limits"))
        read_limits(r, *p, "robot.limits.rho", 1.0, s.program.limits.rho, 20, 1000);
    }
  }
}

void read_phase(Reader& r, const YAML::Node& node, const std::string& path, Scenario& s,
                std::vector<YAML::Mark>& target_marks) {
  if (!node.IsMap()) {
    r.error(node.Mark(), "'" + path + "' must be a phase: {move: STATION} or {dwell: NAME}");
    return;
  }
  const bool is_move = node["move"].IsDefined(), is_dwell = node["dwell"].IsDefined();
  if (is_move == is_dwell) {
    r.error(node.Mark(), "'" + path + "' needs exactly one of 'move' or 'dwell'");
    return;
  }
  Phase phase;
  const TaskProgram& program = s.program;
  if (is_move) {
    if (!r.mapping(node, path, {"move", "speed", "name"})) return;
    phase.kind = Phase::Kind::move;
    auto target = r.child(node, "move", path);
    if (!target) return;
    auto name = r.text(*target, path + ".move");
    if (!name) return;
    if (auto index = program.find_station(*name)) {
      phase.target = *index;
    } else {
      std::vector<std::string> names;
      for (const auto& st : program.stations) names.push_back(st.name);
      r.error(target->Mark(),
              "unknown station '" + *name + "'" + suggestion(*name, names, "the stations are"));
      return;
    }
    phase.name = "to " + *name;
    if (auto label = r.child(node, "name", path, false))
      if (auto n = r.text(*label, path + ".name")) phase.name = *n;
    if (auto speed = r.child(node, "speed", path, false)) {
      const std::string word = speed->IsScalar() ? speed->Scalar() : "";
      if (word == "fast") {
        phase.speed = SpeedClass::fast;
      } else if (word != "slow") {
        r.error(speed->Mark(), "'" + path + ".speed' must be 'slow' or 'fast'" +
                                   (speed->IsScalar() ? ", got '" + word + "'" : ""));
        return;
      }
    }
    target_marks.push_back(target->Mark());
  } else {
    if (!r.mapping(node, path, {"dwell", "duration"})) return;
    auto label = r.child(node, "dwell", path);
    if (!label) return;
    auto name = r.text(*label, path + ".dwell");
    if (!name) return;
    phase.name = *name;
    auto duration = r.child(node, "duration", path);
    if (!duration) return;
    const std::string p = path + ".duration";
    if (duration->IsSequence()) {
      auto range = r.pair(*duration, p, false);
      if (!range) return;
      if (range->first < 0) {
        r.error(duration->Mark(), "'" + p + "' must not be negative, got [" +
                                      number_text(range->first) + ", " +
                                      number_text(range->second) + "]");
        return;
      }
      phase.min_duration = range->first;
      phase.max_duration = range->second;
    } else {
      auto v = r.number(node, "duration", path, true, '0');
      if (!v) return;
      phase.min_duration = phase.max_duration = *v;
    }
  }
  s.program.phases.push_back(phase);
}

// `reach_known`: the robot's reach was read, so stations can be held against it.
void read_task(Reader& r, const YAML::Node& node, Scenario& s, bool reach_known) {
  if (!r.mapping(node, "task", {"stations", "start", "speed_classes", "cycle"})) return;
  const std::size_t issues_before = r.issue_count();
  if (auto stations = r.child(node, "stations", "task")) {
    if (stations->IsMap()) {
      std::set<std::string> seen;
      for (auto it = stations->begin(); it != stations->end(); ++it) {
        const std::string name = it->first.Scalar();
        const std::string path = "task.stations." + name;
        if (!seen.insert(name).second) {
          r.error(it->first.Mark(), "duplicate station '" + name + "'");
          continue;
        }
        const YAML::Node st = it->second;
        if (!r.mapping(st, path, {"theta", "rho"})) continue;
        auto theta = r.child(st, "theta", path);
        auto rho = r.number(st, "rho", path, true, '0');
        std::optional<double> theta_deg;
        if (theta) theta_deg = r.number(*theta, path + ".theta");
        if (!theta_deg || !rho) continue;
        // A base joint turns within a turn either way: an angle beyond it is a typo (1e300°
        // parses, and the move to it would never end).
        if (std::abs(*theta_deg) > kMaxStationDegrees) {
          r.error(theta->Mark(), "'" + path + ".theta' = " + number_text(*theta_deg) +
                                     " degrees is outside [-" + number_text(kMaxStationDegrees) +
                                     ", " + number_text(kMaxStationDegrees) + "]");
          continue;
        }
        if (reach_known && (*rho < s.robot.rho_min || *rho > s.robot.rho_max))
          r.error(st["rho"].Mark(),
                  "'" + path + ".rho' = " + number_text(*rho) + " is outside the robot's reach [" +
                      number_text(s.robot.rho_min) + ", " + number_text(s.robot.rho_max) + "]");
        s.program.stations.push_back({name, {*theta_deg * kDegree, *rho}});
      }
      if (stations->size() == 0) r.error(stations->Mark(), "'task.stations' is empty");
    } else {
      r.error(stations->Mark(), "'task.stations' must map station names to {theta, rho}");
    }
  }
  if (auto start = r.child(node, "start", "task")) {
    if (auto name = r.text(*start, "task.start")) {
      if (auto index = s.program.find_station(*name)) {
        s.program.start = *index;
      } else {
        std::vector<std::string> names;
        for (const auto& st : s.program.stations) names.push_back(st.name);
        r.error(start->Mark(),
                "unknown station '" + *name + "'" + suggestion(*name, names, "the stations are"));
      }
    }
  }
  if (auto classes = r.child(node, "speed_classes", "task", false)) {
    if (r.mapping(*classes, "task.speed_classes", {"slow", "fast"})) {
      for (const char* cls : {"slow", "fast"}) {
        const std::string path = std::string("task.speed_classes.") + cls;
        auto c = r.child(*classes, cls, "task.speed_classes", false);
        if (!c || !r.mapping(*c, path, {"speed", "accel"})) continue;
        SpeedScale& scale = std::string(cls) == "fast" ? s.program.fast : s.program.slow;
        if (auto v = r.number(*c, "speed", path, false, '+')) scale.speed = *v;
        if (auto v = r.number(*c, "accel", path, false, '+')) scale.accel = *v;
      }
    }
  }
  if (r.issue_count() > issues_before) return;  // phases name stations: fix those first
  auto cycle = r.child(node, "cycle", "task");
  if (!cycle) return;
  if (!cycle->IsSequence()) {
    r.error(cycle->Mark(), "'task.cycle' must be a list of phases");
    return;
  }
  if (cycle->size() == 0) {
    r.error(cycle->Mark(), "'task.cycle' must hold at least one phase");
    return;
  }
  std::vector<YAML::Mark> target_marks;
  for (std::size_t i = 0; i < cycle->size(); ++i)
    read_phase(r, (*cycle)[i], "task.cycle[" + std::to_string(i) + "]", s, target_marks);
  if (r.issue_count() > issues_before) return;
  std::size_t at = s.program.start;
  for (std::size_t i = 0, move = 0; i < s.program.phases.size(); ++i) {
    const auto& phase = s.program.phases[i];
    if (phase.kind != Phase::Kind::move) continue;
    // Every move must end: its fastest synchronised profile under the speed class's limits.
    const double seconds =
        move_profile(s.program.stations[at].q, s.program.stations[phase.target].q,
                     s.program.limits_of(phase.speed))
            .duration();
    if (!(seconds <= kMaxMoveSeconds))
      r.error(target_marks.at(move), "the move from '" + s.program.stations[at].name + "' to '" +
                                         s.program.stations[phase.target].name + "' takes " +
                                         number_text(seconds) + " s at the " +
                                         (phase.speed == SpeedClass::fast ? "fast" : "slow") +
                                         " limits; at most " + number_text(kMaxMoveSeconds) +
                                         " s are supported (check the stations and the limits)");
    ++move;
    at = phase.target;
  }
  if (r.issue_count() > issues_before) return;
  at = s.program.start;
  for (const auto& phase : s.program.phases)
    if (phase.kind == Phase::Kind::move) at = phase.target;
  if (at != s.program.start)
    r.error(target_marks.back(),
            "the cycle ends at station '" + s.program.stations[at].name + "' but starts at '" +
                s.program.stations[s.program.start].name + "'; add a move back to '" +
                s.program.stations[s.program.start].name + "'");
}

// braking: {profile: [[u, r], ...]}: from (0, 1) to (1, 0), u increasing, r not increasing.
void read_braking(Reader& r, const YAML::Node& node, Scenario& s) {
  if (!r.mapping(node, "braking", {"profile"})) return;
  const auto prof = r.child(node, "profile", "braking");
  if (!prof) return;
  if (!prof->IsSequence() || prof->size() < 2) {
    r.error(prof->Mark(),
            "'braking.profile' must be a list of at least two [time fraction, "
            "speed fraction] points, from [0, 1] to [1, 0]");
    return;
  }
  std::vector<std::pair<double, double>> points;
  for (std::size_t i = 0; i < prof->size(); ++i) {
    const std::string path = "braking.profile[" + std::to_string(i) + "]";
    const YAML::Node p = (*prof)[i];
    if (!p.IsSequence() || p.size() != 2) {
      r.error(p.Mark(), "'" + path + "' must be a pair [time fraction, speed fraction]");
      return;
    }
    const auto u = r.number(p[0], path + "[0]");
    const auto v = r.number(p[1], path + "[1]");
    if (!u || !v) return;
    if (*u < 0 || *u > 1 || *v < 0 || *v > 1) {
      r.error(p.Mark(), "'" + path + "' must have both fractions in [0, 1], got [" +
                            number_text(*u) + ", " + number_text(*v) + "]");
      return;
    }
    if (!points.empty() && (!(*u > points.back().first) || *v > points.back().second)) {
      r.error(p.Mark(), "'" + path +
                            "': the time fraction must increase and the speed "
                            "fraction must not (a brake does not speed up)");
      return;
    }
    points.emplace_back(*u, *v);
  }
  if (points.front() != std::pair{0.0, 1.0} || points.back() != std::pair{1.0, 0.0}) {
    r.error(prof->Mark(),
            "'braking.profile' must start at [0, 1] (full speed when the halt "
            "acts) and end at [1, 0] (at rest after stop_time)");
    return;
  }
  s.braking_profile = std::move(points);
}

// A name among `choices`; returns its index.
std::optional<std::size_t> read_choice(Reader& r, const YAML::Node& map, const std::string& key,
                                       const std::string& path,
                                       const std::vector<std::string>& choices) {
  const auto c = r.child(map, key, path, false);
  if (!c) return std::nullopt;
  const auto name = r.text(*c, key_path(path, key));
  if (!name) return std::nullopt;
  for (std::size_t i = 0; i < choices.size(); ++i)
    if (*name == choices[i]) return i;
  r.error(c->Mark(), "'" + key_path(path, key) + "' must be " + join(choices, " or ") + ", got '" +
                         *name + "'" + suggestion(*name, choices, "expected one of"));
  return std::nullopt;
}

/// Sizes that parse but are absurd against each other: what memory or time follows from them
/// (cells of the grid, the occupancy of an inflated link, the sweep's samples) is bounded here,
/// where they enter, with the field that sets them.
void check_sizes(Reader& r, const YAML::Node& root, const Scenario& s) {
  const auto& ws = s.workspace;
  const double across = std::max(ws.x_max - ws.x_min, ws.y_max - ws.y_min);
  const double far =
      std::max({std::abs(ws.x_min), std::abs(ws.x_max), std::abs(ws.y_min), std::abs(ws.y_max)});
  // The predictor packs position cells in 16 bits (±32767) and its successors move from there.
  constexpr double kMaxCells = 16384;
  if (far / s.dx > kMaxCells)
    r.error(root["grid"]["dx"].Mark(),
            "the workspace reaches " + number_text(far) + " m from the origin, " +
                number_text(std::ceil(far / s.dx)) + " cells of dx = " + number_text(s.dx) +
                " m; at most " + number_text(kMaxCells) +
                " cells per axis from the origin are supported (raise dx or move the origin)");
  if (s.human_radius > across)
    r.error(root["human"]["radius"].Mark(), "'human.radius' of " + number_text(s.human_radius) +
                                                " m is larger than the workspace (" +
                                                number_text(across) + " m across)");
  if (s.robot.link_width > across)
    r.error(root["robot"]["link_width"].Mark(),
            "'robot.link_width' of " + number_text(s.robot.link_width) +
                " m is larger than the workspace (" + number_text(across) + " m across)");
  if (s.robot.rho_max > 2 * across)
    r.error(root["robot"]["reach"].Mark(), "'robot.reach' of " + number_text(s.robot.rho_max) +
                                               " m is more than twice the workspace (" +
                                               number_text(across) + " m across)");
  // The swept occupancy samples each step every `tolerance` of the link's travel.
  if (s.sweep_tolerance > 0 && s.sweep_tolerance < 0.01 * s.dx)
    r.error(root["occupancy"]["sweep_tolerance"].Mark(),
            "'occupancy.sweep_tolerance' of " + number_text(s.sweep_tolerance) +
                " m is below dx / 100 = " + number_text(0.01 * s.dx) +
                " m (the sweep would sample the link's path that finely)");
}

/// m/s: the fastest a person runs (a sprinter's top speed is about 12.4 m/s), for the
/// relative-speed threshold, which the scenario cannot hold against the abstraction's speeds.
constexpr double kFastestPerson = 12.5;

/// Thresholds that parse but mean nothing: one at or above the fastest any contact can be makes
/// every contact harmless, so no prediction would ever halt (robot_speed: 3 on a 2.25 m/s arm).
void check_thresholds(Reader& r, const YAML::Node& root, const Scenario& s) {
  // The fastest point of the link is its tip at full reach, both joints at the fastest speed
  // class's limits (point_velocity: the tangential and the radial part are orthogonal).
  const TaskProgram& p = s.program;
  const double scale = std::max(p.fast.speed, p.slow.speed);
  const double omega = scale * p.limits.theta.max_speed, rho_dot = scale * p.limits.rho.max_speed;
  const double top = std::hypot(s.robot.rho_max * omega, rho_dot);
  const YAML::Node th = root["thresholds"];
  auto mark = [&](const char* key) {
    if (th[key].IsDefined()) return th[key].Mark();
    for (auto it = root.begin(); it != root.end(); ++it)  // a default: at 'thresholds:'
      if (it->first.Scalar() == "thresholds") return it->first.Mark();
    return th.Mark();
  };
  auto given = [&](const char* key, double v) {
    return number_text(v) + " m/s" + (th[key].IsDefined() ? "" : " (the default)");
  };
  const std::string arm = "the arm's top speed, " + number_text(top) +
                          " m/s (its tip at full reach, " + number_text(s.robot.rho_max) +
                          " m, at the fastest speed class's joint limits)";
  if (s.robot_speed_threshold >= top)
    r.error(mark("robot_speed"),
            "'thresholds.robot_speed' = " + given("robot_speed", s.robot_speed_threshold) +
                " is at or above " + arm +
                ": no contact would count as an impact; expected a speed below " +
                number_text(top) + " m/s");
  if (s.relative_speed_threshold >= top + kFastestPerson)
    r.error(mark("relative_speed"),
            "'thresholds.relative_speed' = " + given("relative_speed", s.relative_speed_threshold) +
                " is at or above " + arm + " plus a sprinting person's (" +
                number_text(kFastestPerson) +
                " m/s): no contact would count as an impact; expected a speed below " +
                number_text(top + kFastestPerson) + " m/s");
}

void read_scenario(Reader& r, const YAML::Node& root, Scenario& s) {
  if (!r.mapping(
          root, "",
          {"name", "workspace", "grid", "stop_time", "stop_time_tolerance", "decision_latency",
           "braking", "prediction", "human", "thresholds", "occupancy", "robot", "task"}))
    return;
  if (auto name = r.child(root, "name", "", false))
    if (auto n = r.text(*name, "name")) s.name = *n;
  if (auto ws = r.child(root, "workspace", "")) {
    if (r.mapping(*ws, "workspace", {"x", "y"})) {
      if (auto x = r.child(*ws, "x", "workspace"))
        if (auto p = r.pair(*x, "workspace.x", true))
          std::tie(s.workspace.x_min, s.workspace.x_max) = *p;
      if (auto y = r.child(*ws, "y", "workspace"))
        if (auto p = r.pair(*y, "workspace.y", true))
          std::tie(s.workspace.y_min, s.workspace.y_max) = *p;
    }
  }
  if (auto grid = r.child(root, "grid", "")) {
    if (r.mapping(*grid, "grid", {"dx", "dt"})) {
      if (auto v = r.number(*grid, "dx", "grid", true, '+')) s.dx = *v;
      if (auto v = r.number(*grid, "dt", "grid", true, '+')) s.dt = *v;
    }
  }
  if (auto v = r.number(root, "stop_time", "", true, '+')) s.stop_time = *v;
  if (auto v = r.number(root, "stop_time_tolerance", "", false, '0')) {
    s.stop_time_tolerance = *v;
    if (!(*v < s.stop_time))
      r.error(root["stop_time_tolerance"].Mark(),
              "'stop_time_tolerance' must be smaller than 'stop_time', got " + number_text(*v));
  }
  if (auto v = r.number(root, "decision_latency", "", false, '0')) s.decision_latency = *v;
  if (auto b = r.child(root, "braking", "", false)) read_braking(r, *b, s);
  if (auto pr = r.child(root, "prediction", "", false)) {
    if (r.mapping(*pr, "prediction", {"question"}))
      if (auto q = read_choice(r, *pr, "question", "prediction", {"go_commitment", "plan"}))
        s.question = *q == 0 ? Question::go_commitment : Question::plan;
  }
  if (auto human = r.child(root, "human", "")) {
    if (r.mapping(*human, "human", {"radius", "max_acceleration"})) {
      if (auto v = r.number(*human, "radius", "human", true, '0')) s.human_radius = *v;
      if (auto v = r.number(*human, "max_acceleration", "human", false, '0'))
        s.human_max_acceleration = *v;
    }
  }
  if (auto th = r.child(root, "thresholds", "")) {
    if (r.mapping(*th, "thresholds",
                  {"relative_speed", "robot_speed", "impact", "halt_probability"})) {
      if (auto v = r.number(*th, "robot_speed", "thresholds", false, '0'))
        s.robot_speed_threshold = *v;
      if (auto rule =
              read_choice(r, *th, "impact", "thresholds", {"robot_speed", "relative_speed"}))
        s.impact_rule = *rule == 0 ? ImpactRule::robot_speed : ImpactRule::relative_speed;
      if (auto v = r.number(*th, "relative_speed", "thresholds", true, '0'))
        s.relative_speed_threshold = *v;
      if (auto v = r.number(*th, "halt_probability", "thresholds", true, '+')) {
        if (*v > 1)
          r.error((*th)["halt_probability"].Mark(),
                  "'thresholds.halt_probability' must be in (0, 1], got " + number_text(*v));
        s.halt_threshold = *v;
      }
    }
  }
  if (auto occ = r.child(root, "occupancy", "", false)) {
    if (r.mapping(*occ, "occupancy", {"swept", "sweep_tolerance", "in_step"})) {
      for (const auto& [key, flag] :
           {std::pair{"swept", &s.swept_occupancy}, {"in_step", &s.in_step_motion}}) {
        if (auto sw = r.child(*occ, key, "occupancy", false)) {
          bool value = false;
          if (sw->IsScalar() && YAML::convert<bool>::decode(*sw, value))
            *flag = value;
          else
            r.error(sw->Mark(), std::string("'occupancy.") + key + "' must be true or false");
        }
      }
      if (auto v = r.number(*occ, "sweep_tolerance", "occupancy", false, '+'))
        s.sweep_tolerance = *v;
    }
  }
  const std::size_t before_robot = r.issue_count();
  const auto robot = r.child(root, "robot", "");
  if (robot) read_robot(r, *robot, s);
  const bool robot_ok = robot && r.issue_count() == before_robot;
  if (!r.failed() && !s.workspace.contains(s.robot.base.x(), s.robot.base.y()))
    r.error(root["robot"]["base"].Mark(), "the robot base (" + number_text(s.robot.base.x()) +
                                              ", " + number_text(s.robot.base.y()) +
                                              ") lies outside the workspace");
  if (auto task = r.child(root, "task", "")) read_task(r, *task, s, robot_ok);
  if (!r.failed()) check_sizes(r, root, s);
  if (!r.failed()) check_thresholds(r, root, s);
  // The horizon sizes the predictor's tables and every prediction: bound it where it enters.
  if (!r.failed() && s.steps() > kMaxHorizonSteps)
    r.error(root["stop_time"].Mark(),
            "the prediction horizon would be " + number_text(static_cast<double>(s.steps())) +
                " steps of dt = " + number_text(s.dt) + " s (" +
                (s.question == Question::plan
                     ? std::string("stop_time / dt")
                     : std::string("(dt + decision_latency + stop_time) / dt")) +
                "); at most " + std::to_string(kMaxHorizonSteps) + " are supported");
}

/// Lists and mappings nested deeper than this are refused: a scenario nests four levels at most
/// (braking.profile), and yaml-cpp throws at 499 levels with only "bad file" to say.
constexpr int kMaxNesting = 64;

/// Where the flow collections ('[', '{') of `text` first nest deeper than kMaxNesting, or
/// null: found before yaml-cpp, whose error for it says neither what nor (in flow style)
/// where. Quoted scalars and comments are skipped; a bracket inside a plain scalar (`a[1]`)
/// opens nothing.
std::optional<YAML::Mark> too_deep(const std::string& text) {
  int depth = 0, line = 0;
  std::size_t line_start = 0;
  char before = '\n';  // the last character that is not a blank, '\n' at a line's start
  auto next_line = [&](std::size_t i) {
    ++line;
    line_start = i + 1;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      next_line(i);
      before = '\n';
      continue;
    }
    if (c == ' ' || c == '\t') continue;
    const bool value_start = before == '\n' || before == '[' || before == '{' || before == ',' ||
                             before == ':' || before == '-' || before == '?';
    if (c == '#' && (before == '\n' || text[i - 1] == ' ' || text[i - 1] == '\t')) {
      while (i + 1 < text.size() && text[i + 1] != '\n') ++i;  // a comment, to the line's end
      continue;
    }
    if ((c == '"' || c == '\'') && value_start) {  // a quoted scalar, to its closing quote
      for (++i; i < text.size(); ++i) {
        if (text[i] == '\n') {
          next_line(i);
        } else if (c == '"' && text[i] == '\\') {
          ++i;
        } else if (text[i] == c) {
          if (c == '\'' && i + 1 < text.size() && text[i + 1] == '\'') {
            ++i;  // '' inside single quotes
            continue;
          }
          break;
        }
      }
      before = c;
      continue;
    }
    const bool opens = (c == '[' || c == '{') && value_start;
    if (opens && ++depth > kMaxNesting) {
      YAML::Mark at;
      at.pos = static_cast<int>(i);
      at.line = line;
      at.column = static_cast<int>(i - line_start);
      return at;
    }
    if ((c == ']' || c == '}') && depth > 0) --depth;
    before = opens || (c != '[' && c != '{') ? c : 'a';  // `a[[`: all part of one scalar
  }
  return std::nullopt;
}

}  // namespace

ScenarioResult parse_scenario(const std::string& text, const std::string& file) {
  Reader reader(file, text);
  ScenarioResult result;
  YAML::Node root;
  const std::string deep = "lists and mappings nested deeper than " + std::to_string(kMaxNesting) +
                           " levels; a scenario nests a few (is it the right file?)";
  if (const auto mark = too_deep(text)) {
    reader.error(*mark, deep);
    result.issues = reader.take_issues();
    return result;
  }
  try {
    root = YAML::Load(text);
  } catch (const YAML::DeepRecursion& e) {
    // Block style (indentation) nested ~500 levels: yaml-cpp's limit; its mark is near.
    reader.error(e.mark, deep);
    result.issues = reader.take_issues();
    return result;
  } catch (const YAML::ParserException& e) {
    reader.error(e.mark, "invalid YAML: " + e.msg);
    result.issues = reader.take_issues();
    return result;
  }
  Scenario s;
  read_scenario(reader, root, s);
  result.issues = reader.take_issues();
  if (result.issues.empty()) result.scenario = std::move(s);
  return result;
}

ScenarioResult load_scenario(const std::filesystem::path& path) {
  // A scenario is a few kilobytes; 16 MiB is far beyond any, and refuses /dev/zero at once
  // (devices are refused by MappedFile, a pipe stops at the cap).
  constexpr std::size_t kMaxScenarioBytes = std::size_t{16} << 20;
  base::MappedFile file;
  if (auto err =
          file.open(path, base::MappedFile::Access::sequential, {.max_bytes = kMaxScenarioBytes})) {
    ScenarioResult result;
    result.issues.push_back(
        {.message = err->starts_with("cannot open") ? "cannot open the file" : *err,
         .file = path.string()});
    return result;
  }
  return parse_scenario(std::string(file.text()), path.string());
}

}  // namespace hrisk::workcell
