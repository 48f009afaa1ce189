// The online monitor (workcell/monitor.hpp): a line stream into ticks, each decided by the rule.
#include "workcell/monitor.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <exception>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace hrisk::workcell {

namespace {

/// The sample a parsed JSON object holds (one parse per line, whichever kind it is).
std::optional<TrackerSample> sample_of(const nlohmann::json& j, std::string& error) {
  TrackerSample p;
  for (const char* key : {"t", "x", "y"})
    if (!j.contains(key) || !j[key].is_number()) {
      error = fmt::format("expected a number for \"{}\"", key);
      return std::nullopt;
    }
  if (!j.contains("id") || !(j["id"].is_string() || j["id"].is_number_integer())) {
    error = "expected \"id\" (a string or an integer)";
    return std::nullopt;
  }
  p.t = j["t"].get<double>();
  p.x = j["x"].get<double>();
  p.y = j["y"].get<double>();
  p.id =
      j["id"].is_string() ? j["id"].get<std::string>() : std::to_string(j["id"].get<long long>());
  return p;
}

/// The line as a JSON object, or nullopt with `error`. A key twice in one object is refused
/// (JSON leaves it open; nlohmann keeps the last, so `"x": 1.29, ..., "x": 5.5` would move a
/// person away from the arm without a word).
std::optional<nlohmann::json> parse_object(std::string_view line, std::string& error) {
  std::vector<std::set<std::string>> keys;  // of the objects open at each depth
  std::string duplicate;
  const nlohmann::json::parser_callback_t check = [&](int, nlohmann::json::parse_event_t event,
                                                      nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) keys.emplace_back();
    if (event == Event::object_end && !keys.empty()) keys.pop_back();
    if (event == Event::key && !keys.empty() &&
        !keys.back().insert(parsed.get<std::string>()).second && duplicate.empty())
      duplicate = parsed.get<std::string>();
    return true;
  };
  auto j = nlohmann::json::parse(line.begin(), line.end(), check, false);
  if (j.is_discarded() || !j.is_object()) {
    error = "not a JSON object";
    return std::nullopt;
  }
  if (!duplicate.empty()) {
    error = fmt::format(
        "the key \"{}\" appears twice in one object (which one is meant is "
        "unknown)",
        duplicate);
    return std::nullopt;
  }
  return j;
}

std::optional<TrackerSample> parse_json_line(std::string_view line, std::string& error) {
  const auto j = parse_object(line, error);
  if (!j) return std::nullopt;
  return sample_of(*j, error);
}

std::optional<TrackerSample> parse_csv_line(std::string_view line, std::string& error) {
  TrackerSample p;
  std::string_view f[4];
  std::size_t fields = 0, start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    if (fields < 4) f[fields] = line.substr(start, comma - start);
    ++fields;
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (fields != 4) {
    error = fmt::format("expected 4 comma-separated fields t,id,x,y, found {}", fields);
    return std::nullopt;
  }
  auto num = [&](std::string_view s, double& v, const char* what) {
    auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || ptr != s.data() + s.size()) {
      error = fmt::format("expected a number for {}, found '{}'", what, s);
      return false;
    }
    return true;
  };
  if (!num(f[0], p.t, "t") || !num(f[2], p.x, "x") || !num(f[3], p.y, "y")) return std::nullopt;
  p.id = std::string(f[1]);
  return p;
}

/// A robot line's "trajectory": {"dt": s, "q": [[θ, ρ], ...]}. Only the form is checked here
/// (numbers, finite, dt > 0, at least two samples, at most kMaxTrajectorySamples); the robot's
/// limits and the horizon are the decision rule's.
std::optional<Trajectory> trajectory_of(const nlohmann::json& j, std::string& error) {
  constexpr const char* field = "\"robot\".\"trajectory\"";
  if (!j.is_object()) {
    error = fmt::format("expected an object {{\"dt\": s, \"q\": [[theta rad, rho m], ...]}} for {}",
                        field);
    return std::nullopt;
  }
  for (const auto& [key, value] : j.items())
    if (key != "dt" && key != "q") {
      error = fmt::format("unknown key \"{}\" in {} (expected \"dt\" and \"q\")", key, field);
      return std::nullopt;
    }
  Trajectory tr;
  if (!j.contains("dt") || !j["dt"].is_number()) {
    error = fmt::format("expected a number for {}.\"dt\" (s between samples)", field);
    return std::nullopt;
  }
  tr.dt = j["dt"].get<double>();
  if (!std::isfinite(tr.dt) || !(tr.dt > 0)) {
    error = fmt::format("{}.\"dt\" must be finite and positive, found {}", field, tr.dt);
    return std::nullopt;
  }
  if (!j.contains("q") || !j["q"].is_array()) {
    error = fmt::format("expected an array of samples [theta rad, rho m] for {}.\"q\"", field);
    return std::nullopt;
  }
  const auto& q = j["q"];
  if (q.size() < 2 || q.size() > kMaxTrajectorySamples) {
    error = fmt::format("{}.\"q\" has {} sample{}, expected 2 to {} (now and later)", field,
                        q.size(), q.size() == 1 ? "" : "s", kMaxTrajectorySamples);
    return std::nullopt;
  }
  tr.q.reserve(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    const auto& s = q[i];
    if (!s.is_array() || s.size() != 2 || !s[0].is_number() || !s[1].is_number()) {
      error = fmt::format("expected [theta rad, rho m] (two numbers) for {}.\"q\"[{}]", field, i);
      return std::nullopt;
    }
    const JointState joint{s[0].get<double>(), s[1].get<double>()};
    if (!std::isfinite(joint.theta) || !std::isfinite(joint.rho)) {
      error = fmt::format("{}.\"q\"[{}] must be finite", field, i);
      return std::nullopt;
    }
    tr.q.push_back(joint);
  }
  return tr;
}

std::optional<InputLine> parse_json_input(std::string_view line, std::string& error) {
  const auto parsed = parse_object(line, error);
  if (!parsed) return std::nullopt;
  const nlohmann::json& j = *parsed;
  // One line, one kind: a sample, a robot line or an end line. A line that mixes them would
  // lose its sample (a person beside the arm) to the other kind.
  const bool is_end = j.contains("end"), is_robot = j.contains("robot");
  const bool is_sample = j.contains("id") || j.contains("x") || j.contains("y");
  if (is_end + is_robot + is_sample > 1) {
    error = fmt::format(
        "a line is a sample (\"id\", \"x\", \"y\"), a robot line (\"robot\") or an end line "
        "(\"end\"), not {}",
        is_sample && is_end ? "a sample and an end line"
        : is_sample         ? "a sample and a robot line"
                            : "a robot line and an end line");
    return std::nullopt;
  }
  InputLine in;
  if (!j.contains("t") || !j["t"].is_number()) {
    error = "expected a number for \"t\"";
    return std::nullopt;
  }
  in.t = j["t"].get<double>();
  if (!std::isfinite(in.t)) {
    error = "t must be finite";
    return std::nullopt;
  }
  if (j.contains("end")) {
    if (!j["end"].is_boolean() || !j["end"].get<bool>()) {
      error = "expected \"end\": true (an end-of-tick line)";
      return std::nullopt;
    }
    in.kind = InputLine::Kind::end;
    return in;
  }
  if (j.contains("robot")) {
    const auto& r = j["robot"];
    if (!r.is_object()) {
      error = "expected an object for \"robot\"";
      return std::nullopt;
    }
    in.kind = InputLine::Kind::robot;
    in.robot.t = in.t;
    auto& robot = in.robot.robot;
    // A misspelt key ("rate_") would silently take the default: every key is known or refused.
    for (const auto& [key, value] : r.items())
      if (key != "mode" && key != "plan_time" && key != "trajectory" && key != "rate" &&
          key != "joint_speeds") {
        error = fmt::format(
            "unknown key \"{}\" in \"robot\" (expected mode, plan_time or trajectory, rate, "
            "joint_speeds)",
            key);
        return std::nullopt;
      }
    if (!r.contains("mode") || !r["mode"].is_string()) {
      error = "expected \"mode\" in \"robot\": running, braking, held or resuming";
      return std::nullopt;
    }
    const auto mode = robot_mode(r["mode"].get<std::string>());
    if (!mode) {
      error = fmt::format("unknown robot mode \"{}\" (expected running, braking, held or resuming)",
                          r["mode"].get<std::string>());
      return std::nullopt;
    }
    robot.mode = *mode;
    if (r.contains("trajectory")) {
      if (r.contains("plan_time")) {
        error =
            "\"plan_time\" and \"trajectory\" in \"robot\" exclude each other (a trajectory "
            "starts now)";
        return std::nullopt;
      }
      auto trajectory = trajectory_of(r["trajectory"], error);
      if (!trajectory) return std::nullopt;
      robot.trajectory = std::move(*trajectory);
      robot.plan_time = 0;
    } else {
      if (!r.contains("plan_time") || !r["plan_time"].is_number()) {
        error = "expected a number for \"plan_time\" in \"robot\" (or a \"trajectory\")";
        return std::nullopt;
      }
      robot.plan_time = r["plan_time"].get<double>();
    }
    if (r.contains("rate")) {
      if (!r["rate"].is_number()) {
        error = "expected a number for \"rate\" in \"robot\"";
        return std::nullopt;
      }
      robot.rate = r["rate"].get<double>();
    } else if (robot.mode == RobotMode::braking || robot.mode == RobotMode::resuming) {
      // Braking or resuming, the rate is the state: taking a default would judge another robot.
      error = fmt::format("expected a number for \"rate\" in \"robot\" (mode {} needs it)",
                          to_string(robot.mode));
      return std::nullopt;
    } else {
      robot.rate = robot.mode == RobotMode::running ? 1.0 : 0.0;
    }
    if (r.contains("joint_speeds")) {
      const auto& q = r["joint_speeds"];
      if (!q.is_array() || q.size() != 2 || !q[0].is_number() || !q[1].is_number()) {
        error = "expected \"joint_speeds\": [base rad/s, prismatic m/s]";
        return std::nullopt;
      }
      robot.joint_speeds = JointRates{q[0].get<double>(), q[1].get<double>()};
    }
    return in;
  }
  auto p = sample_of(j, error);
  if (!p) return std::nullopt;
  in.kind = InputLine::Kind::sample;
  in.sample = std::move(*p);
  return in;
}

}  // namespace

std::optional<TrackerSample> parse_tracker_line(std::string_view line,
                                                std::string& error) noexcept {
  try {
    if (line.starts_with("\xEF\xBB\xBF")) {
      error = "a UTF-8 byte-order mark (BOM) at the start of the line: send plain UTF-8 lines";
      return std::nullopt;
    }
    auto p = !line.empty() && line.front() == '{' ? parse_json_line(line, error)
                                                  : parse_csv_line(line, error);
    if (p && (!std::isfinite(p->t) || !std::isfinite(p->x) || !std::isfinite(p->y))) {
      error = "t, x and y must be finite (found NaN or infinity)";
      return std::nullopt;
    }
    return p;
  } catch (const std::exception& e) {
    error = fmt::format("cannot read the line: {}", e.what());
  } catch (...) {
    error = "cannot read the line";
  }
  return std::nullopt;
}

std::optional<InputLine> parse_input_line(std::string_view line, std::string& error) noexcept {
  try {
    if (line.starts_with("\xEF\xBB\xBF")) {
      error = "a UTF-8 byte-order mark (BOM) at the start of the line: send plain UTF-8 lines";
      return std::nullopt;
    }
    if (!line.empty() && line.front() == '{') {
      auto in = parse_json_input(line, error);
      if (in && in->kind == InputLine::Kind::sample) {
        const auto& p = in->sample;
        if (!std::isfinite(p.t) || !std::isfinite(p.x) || !std::isfinite(p.y)) {
          error = "t, x and y must be finite (found NaN or infinity)";
          return std::nullopt;
        }
        in->t = p.t;
      }
      return in;
    }
    auto p = parse_tracker_line(line, error);
    if (!p) return std::nullopt;
    InputLine in;
    in.t = p->t;
    in.sample = std::move(*p);
    return in;
  } catch (const std::exception& e) {
    error = fmt::format("cannot read the line: {}", e.what());
  } catch (...) {
    error = "cannot read the line";
  }
  return std::nullopt;
}

std::string robot_line(double t, const RobotInput& robot) {
  nlohmann::ordered_json r{{"mode", to_string(robot.mode)}};
  if (robot.trajectory) {
    auto q = nlohmann::ordered_json::array();
    for (const auto& s : robot.trajectory->q) q.push_back({s.theta, s.rho});
    r["trajectory"] = {{"dt", robot.trajectory->dt}, {"q", std::move(q)}};
  } else {
    r["plan_time"] = robot.plan_time;
  }
  r["rate"] = robot.rate;
  if (robot.joint_speeds) r["joint_speeds"] = {robot.joint_speeds->theta, robot.joint_speeds->rho};
  nlohmann::ordered_json j{{"t", t}, {"robot", std::move(r)}};
  return j.dump();
}

std::string end_line(double t) {
  nlohmann::ordered_json j{{"t", t}, {"end", true}};
  return j.dump();
}

std::string sample_line(const TrackerSample& p) {
  nlohmann::ordered_json j{{"t", p.t}, {"id", p.id}, {"x", p.x}, {"y", p.y}};
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string to_json_line(const TickDecision& d) {
  nlohmann::ordered_json j;
  j["t"] = d.t;
  auto tracks = nlohmann::ordered_json::array();
  for (const auto& tr : d.tracks) {
    nlohmann::ordered_json tj{{"id", tr.id}};
    if (tr.probability) tj["probability"] = {(*tr.probability)[0], (*tr.probability)[1]};
    if (tr.model_upper) tj["model_upper"] = *tr.model_upper;
    if (tr.latency_ms) tj["latency_ms"] = *tr.latency_ms;
    tj["verdict"] = tr.halt ? "HALT" : "GO";
    if (tr.halt) {
      tj["code"] = to_string(tr.code);
      tj["reason"] = tr.reason;
    }
    tracks.push_back(std::move(tj));
  }
  // A failure decided outside a tick lists no tracks, after its reason.
  if (d.plan_time) j["tracks"] = std::move(tracks);
  j["decision"] = d.halt ? "HALT" : "GO";
  j["code"] = to_string(d.code);
  if (d.halt) j["reason"] = d.reason;
  j["bound"] = {d.lower, d.upper};
  if (d.plan_time) {
    j["plan_time"] = *d.plan_time;
    if (d.robot_mode) j["robot_mode"] = to_string(*d.robot_mode);
    j["latency_ms"] = d.latency_ms;
  } else {
    j["tracks"] = std::move(tracks);
  }
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

namespace {

/// Whether `o` asks for nothing but the defaults (then the given rule serves as it is).
bool same_rule_options(const DecisionOptions& o) {
  const DecisionOptions d;
  return o.threshold == d.threshold && o.max_age == d.max_age && o.deadline_ms == d.deadline_ms &&
         o.first_sighting_speed == d.first_sighting_speed &&
         o.joint_speed_tolerance == d.joint_speed_tolerance && !o.calibration && !o.exact_bounds;
}

}  // namespace

Monitor::Monitor(const DecisionRule& rule, MonitorOptions options)
    : rule_(&rule), options_(options) {
  if (!same_rule_options(options.decision)) {
    own_rule_.emplace(rule.with(options.decision));  // rule() prefers it: copies stay valid
  }
  const double dt = this->rule().scenario().dt;
  tick_timeout_ = options.tick_timeout == 0 ? 0.5 * dt : options.tick_timeout;
  // The plan's cycles start and end at the same pose: after the last whole one the plan may
  // start over without a jump.
  // Only cycles that leave a whole horizon of plan after their end count: a prediction just
  // before the wrap must see the next cycle's first moves, not the plan's end at rest.
  const auto& segments = this->rule().plan().segments();
  const auto& sc = this->rule().scenario();
  const double margin = static_cast<double>(sc.steps() + 2) * dt + sc.stop_time;
  std::size_t last_phase = 0;
  for (const auto& seg : segments) last_phase = std::max(last_phase, seg.phase);
  for (const auto& seg : segments)
    if (seg.phase == last_phase && seg.end() <= this->rule().plan().duration() - margin)
      plan_wrap_ = std::max(plan_wrap_, seg.end());
}

void Monitor::restart(double t) {
  // A person inside the workspace does not vanish with the old time base: their track is kept,
  // halting, until they are seen on the new one or forgotten there (forget_inside, counted in
  // the new base's ticks). Tracks in the border band go, as a track leaving the view does.
  const auto& ws = rule().scenario().workspace;
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    auto& track = it->second;
    const auto& last = track.samples.back();
    const bool near_border =
        last.x - ws.x_min < options_.border || ws.x_max - last.x < options_.border ||
        last.y - ws.y_min < options_.border || ws.y_max - last.y < options_.border;
    if (near_border) {
      it = tracks_.erase(it);
      continue;
    }
    track.carried = true;
    track.carried_since = t;
    track.restart = true;  // its samples are on the old time base: no differencing across
    track.unseen_ticks = 0;
    track.problem.clear();
    ++it;
  }
  tick_.reset();
  decided_.reset();
  opened_at_.reset();
  tainted_.reset();
  robot_.reset();
  resync_last_.reset();
  resync_ticks_ = 0;
  // The plan goes on from where it was, on the new time base.
  if (clock_) clock_.emplace(t - last_plan_time_);
}

double Monitor::clock() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::vector<TickDecision> Monitor::feed(std::string_view line, std::size_t ln) noexcept {
  return feed(line, ln, clock());
}

std::vector<TickDecision> Monitor::feed(std::string_view line, std::size_t ln,
                                        double now) noexcept {
  try {
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.find_first_not_of(" \t") == std::string_view::npos) return poll(now);
    if (ln == 1 && line.starts_with("t,")) return poll(now);  // CSV header
    std::string error;
    auto in = parse_input_line(line, error);
    if (!in) {
      // Which tick the bad line belonged to is unknown: halt now.
      auto out = poll(now);
      out.push_back(
          failure(Reason::bad_input, fmt::format("bad input at line {}: {}", ln, error), now));
      return out;
    }
    return feed(*in, now, ln);
  } catch (const std::exception& e) {
    return {failure(Reason::internal_error,
                    fmt::format("internal error at line {}: {}", ln, e.what()), now)};
  } catch (...) {
    return {failure(Reason::internal_error, fmt::format("internal error at line {}", ln), now)};
  }
}

std::vector<TickDecision> Monitor::open(double t, double now) {
  std::vector<TickDecision> out;
  if (tick_ && t > *tick_) out.push_back(decide(now));
  if (!tick_) {
    tick_ = t;
    opened_at_ = now;
  }
  return out;
}

std::vector<TickDecision> Monitor::feed(const InputLine& in, double now) noexcept {
  return feed(in, now, 0);
}

std::vector<TickDecision> Monitor::feed(const InputLine& in, double now, std::size_t ln) noexcept {
  try {
    auto out = poll(now);
    const std::string at = ln > 0 ? fmt::format(" at line {}", ln) : std::string();
    if (!std::isfinite(in.t)) {
      out.push_back(failure(Reason::bad_input, fmt::format("t must be finite{}", at), now));
      return out;
    }
    const bool backwards = (tick_ && in.t < *tick_) || (!tick_ && decided_ && in.t < *decided_);
    if (backwards) {
      // A new time base? It is taken once resync_ticks ticks have followed each other on it.
      if (!resync_last_ || in.t < *resync_last_) {
        resync_last_ = in.t;
        resync_ticks_ = 0;
      } else if (in.t > *resync_last_) {
        resync_last_ = in.t;
        ++resync_ticks_;
      }
      // The open tick (on the old time base) is not decided: its data is suspect.
      if (options_.resync_ticks > 0 && resync_ticks_ >= options_.resync_ticks) restart(in.t);
    } else if (!(resync_last_ && in.t == *resync_last_)) {
      resync_last_.reset();
      resync_ticks_ = 0;
    }
    if ((tick_ && in.t < *tick_) || (!tick_ && decided_ && in.t < *decided_)) {
      out.push_back(failure(
          Reason::bad_input,
          fmt::format("time went backwards{}: {} after {}", at, in.t, tick_ ? *tick_ : *decided_),
          now));
      return out;
    }
    if (!tick_ && decided_ && in.t == *decided_) {
      out.push_back(failure(
          Reason::bad_input,
          fmt::format("late line{} for the tick at t = {}, already decided", at, in.t), now));
      return out;
    }
    for (auto& d : open(in.t, now)) out.push_back(std::move(d));
    switch (in.kind) {
      case InputLine::Kind::sample: add(in.sample); break;
      case InputLine::Kind::robot:
        robot_lines_ = true;
        if (robot_) tainted_ = fmt::format("two robot lines for tick {}", in.t);
        robot_ = in.robot.robot;
        robot_line_ = ln;
        break;
      case InputLine::Kind::end: out.push_back(decide(now)); break;
    }
    return out;
  } catch (const std::exception& e) {
    return {failure(Reason::internal_error, fmt::format("internal error: {}", e.what()), now)};
  } catch (...) {
    return {failure(Reason::internal_error, "internal error", now)};
  }
}

void Monitor::add(const TrackerSample& p) {
  auto& track = tracks_[p.id];
  if (!track.samples.empty() && track.samples.back().t == p.t) {
    // Two samples under one id in one tick: two people the tracker mixed up, or one seen
    // twice. Neither can be told apart here: the tick halts.
    track.problem = fmt::format("two samples under one id in the tick at t = {}", p.t);
    track.restart = true;  // which of the two was this person is unknown: no differencing on it
    return;
  }
  if (track.restart) {
    track.samples.clear();
    track.restart = false;
  }
  track.carried = false;
  // A track unseen for longer than the max age starts anew: no differencing across the gap.
  if (!track.samples.empty() && p.t - track.samples.back().t > rule().max_age())
    track.samples.clear();
  track.samples.push_back(p);
  if (track.samples.size() > 3) track.samples.erase(track.samples.begin());
  track.last_seen = p.t;
}

std::vector<TickDecision> Monitor::poll(double now) noexcept {
  std::vector<TickDecision> out;
  try {
    if (!last_complete_) last_complete_ = now;
    if (tick_ && tick_timeout_ > 0 && opened_at_ && now - *opened_at_ >= tick_timeout_)
      out.push_back(decide(now));
    const double max_age = rule().max_age();
    const double silence = now - *last_complete_;
    if (silence >= max_age && (!watchdog_at_ || now - *watchdog_at_ >= max_age)) {
      TickDecision d;
      const auto w = rule().watchdog(silence);
      d.t = decided_.value_or(tick_.value_or(0));
      d.halt = true;
      d.code = w.reason;
      d.reason = w.message;
      d.lower = 0;
      d.upper = 1;
      if (clock_) clock_->halt(d.t);
      watchdog_at_ = now;
      out.push_back(std::move(d));
    }
  } catch (const std::exception& e) {
    out.push_back(
        failure(Reason::internal_error, fmt::format("internal error: {}", e.what()), now));
  } catch (...) {
    out.push_back(failure(Reason::internal_error, "internal error", now));
  }
  return out;
}

double Monitor::next_deadline() const {
  const double max_age = rule().max_age();
  double next = last_complete_ ? *last_complete_ + max_age : clock() + max_age;
  if (watchdog_at_) next = std::max(next, *watchdog_at_ + max_age);
  if (tick_ && tick_timeout_ > 0 && opened_at_) next = std::min(next, *opened_at_ + tick_timeout_);
  return next;
}

std::optional<TickDecision> Monitor::finish() noexcept {
  try {
    if (tick_) return decide(clock());
    return std::nullopt;
  } catch (const std::exception& e) {
    return failure(Reason::internal_error, fmt::format("internal error: {}", e.what()), clock());
  } catch (...) {
    return failure(Reason::internal_error, "internal error", clock());
  }
}

TickDecision Monitor::refuse(std::string reason) noexcept {
  try {
    return failure(Reason::bad_input, std::move(reason), clock());
  } catch (...) {
    TickDecision d;  // no memory for the message: still a HALT
    return d;
  }
}

TickDecision Monitor::failure(Reason code, std::string reason, double) {
  TickDecision d;
  d.t = tick_ ? *tick_ : decided_.value_or(0);
  d.halt = true;
  d.code = code;
  d.reason = reason;
  if (clock_) clock_->halt(d.t);
  tainted_ = std::move(reason);  // the tick being collected halts too: its data may be incomplete
  return d;
}

TickDecision Monitor::decide(double now) {
  const double t = *tick_;
  const auto& ws = rule().scenario().workspace;
  const double dt = rule().scenario().dt;
  std::vector<PersonSeen> people;
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    auto& [id, track] = *it;
    const auto& last = track.samples.back();
    const bool near_border =
        last.x - ws.x_min < options_.border || ws.x_max - last.x < options_.border ||
        last.y - ws.y_min < options_.border || ws.y_max - last.y < options_.border;
    // Not seen at this tick: leaving through the border is normal; vanishing inside is not, and
    // halts (stale) until forget_inside has passed *and* as many ticks have been decided without
    // it — a jump of the time stamps (a clock glitch) does not forget a person beside the arm.
    const double unseen = t - (track.carried ? track.carried_since : track.last_seen);
    const bool seen_now = !track.carried && unseen <= 0;
    track.unseen_ticks = seen_now ? 0 : track.unseen_ticks + 1;
    const auto ticks_needed =
        static_cast<std::size_t>(std::max(1.0, std::ceil(options_.forget_inside / dt - 1e-9)));
    if (!seen_now && ((near_border && unseen > options_.forget_after) ||
                      (unseen > options_.forget_inside && track.unseen_ticks >= ticks_needed))) {
      it = tracks_.erase(it);
      continue;
    }
    PersonSeen p;
    p.id = id;
    p.age = track.carried ? 0.0 : t - track.last_seen;
    p.problem = std::move(track.problem);
    track.problem.clear();
    if (track.carried && p.problem.empty())
      p.problem = fmt::format(
          "last seen before the time base changed (a clock glitch or a tracker restart) at {} "
          "and not seen since",
          track.carried_since);
    const auto& s = track.samples;
    const std::size_t n = s.size();
    p.samples = n;
    p.state.x = last.x;
    p.state.y = last.y;
    if (n >= 2 && p.problem.empty()) {
      const double h1 = s[n - 1].t - s[n - 2].t;
      p.state.vx = (s[n - 1].x - s[n - 2].x) / h1;
      p.state.vy = (s[n - 1].y - s[n - 2].y) / h1;
      if (std::abs(h1 - dt) > 0.25 * dt)
        p.problem = fmt::format("sample spacing {:.3f} s does not match dt = {} s", h1, dt);
      if (n == 3) {
        // Each difference quotient is the velocity at its interval's midpoint: the midpoints
        // lie (h0 + h1) / 2 apart.
        const double h0 = s[1].t - s[0].t;
        if (std::abs(h0 - dt) > 0.25 * dt) {
          p.samples = 2;  // the older spacing is off: no acceleration from it
        } else {
          const double span = 0.5 * (h0 + h1);
          p.state.ax = (p.state.vx - (s[1].x - s[0].x) / h0) / span;
          p.state.ay = (p.state.vy - (s[1].y - s[0].y) / h0) / span;
        }
      }
    }
    people.push_back(std::move(p));
    ++it;
  }
  RobotInput robot;
  std::optional<std::string> robot_missing;
  if (robot_lines_) {
    if (robot_)
      robot = *robot_;
    else
      robot_missing = fmt::format("no robot line for the tick at t = {}", t);
  } else {
    if (!clock_) clock_.emplace(t);  // the plan starts at the first tick: any time base works
    robot.mode = RobotMode::running;
    robot.plan_time = clock_->plan_time(t);
    if (plan_wrap_ > 0 && robot.plan_time >= plan_wrap_)
      robot.plan_time = std::fmod(robot.plan_time, plan_wrap_);
    robot.rate = 1;
  }
  const Decision d = robot_missing ? DecisionRule::halt_for(Reason::robot_state, *robot_missing)
                                   : rule().decide(people, robot);
  TickDecision out;
  out.t = t;
  out.halt = d.halt;
  out.code = d.reason;
  out.reason = d.message;
  // The rule refused the robot line's state (a trajectory beyond the robot's reach, ...): say
  // which line.
  if (d.reason == Reason::robot_state && robot_ && robot_line_ > 0)
    out.reason = fmt::format("robot line {}: {}", robot_line_, d.message);
  out.lower = d.lower;
  out.upper = d.upper;
  out.latency_ms = d.latency_ms;
  for (const auto& p : d.people) {
    TrackDecision tr;
    tr.id = p.id;
    tr.halt = p.halt;
    tr.code = p.reason;
    tr.reason = p.detail;
    if (p.lower && p.upper) tr.probability = std::array<double, 2>{*p.lower, *p.upper};
    tr.model_upper = p.model_upper;
    if (p.prediction) tr.latency_ms = p.latency_ms;
    out.tracks.push_back(std::move(tr));
  }
  if (tainted_) {
    out.halt = true;
    out.code = Reason::bad_input;
    out.reason = "bad input during this tick: " + *tainted_;
    tainted_.reset();
  }
  out.plan_time = robot.plan_time;
  last_plan_time_ = robot.plan_time;
  if (robot_lines_ && robot_) out.robot_mode = robot_->mode;
  // Without robot lines the robot obeys: while halted its plan is delayed, not skipped.
  if (clock_) {
    if (out.halt)
      clock_->halt(t);
    else
      clock_->resume(t);
  }
  decided_ = t;
  tick_.reset();
  opened_at_.reset();
  robot_.reset();
  last_complete_ = now;
  watchdog_at_.reset();
  return out;
}

}  // namespace hrisk::workcell
