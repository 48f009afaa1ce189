// The online monitor's fail-safe rules (api/monitor.hpp).
#include "api/monitor.hpp"

#include <charconv>
#include <chrono>
#include <cmath>
#include <exception>
#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace hrisk {

namespace {

std::optional<TrackerSample> parse_json_line(std::string_view line, std::string& error) {
  TrackerSample p;
  const auto j = nlohmann::json::parse(line.begin(), line.end(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    error = "not a JSON object";
    return std::nullopt;
  }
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

}  // namespace

std::optional<TrackerSample> parse_tracker_line(std::string_view line,
                                                std::string& error) noexcept {
  try {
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

Monitor::Monitor(const workcell::CollisionPredictor& predictor, const workcell::Scenario& scenario,
                 MonitorOptions options)
    : predictor_(predictor), scenario_(scenario), options_(options), clock_(0) {
  const double dt = scenario.dt;
  deadline_ms_ = options.deadline_ms > 0 ? options.deadline_ms : 1000 * dt;
  max_age_ = options.max_age > 0 ? options.max_age : 1.5 * dt;
}

std::vector<TickDecision> Monitor::feed(std::string_view line, std::size_t ln) noexcept {
  try {
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.find_first_not_of(" \t") == std::string_view::npos) return {};
    if (ln == 1 && line.starts_with("t,")) return {};  // CSV header
    std::string error;
    auto p = parse_tracker_line(line, error);
    // Which tick the bad sample belonged to is unknown: halt now.
    if (!p) return {failure(fmt::format("bad input at line {}: {}", ln, error))};
    if (tick_ && p->t < *tick_)
      return {
          failure(fmt::format("time went backwards at line {}: {} after {}", ln, p->t, *tick_))};
    return feed(*p);
  } catch (const std::exception& e) {
    return {failure(fmt::format("internal error at line {}: {}", ln, e.what()))};
  } catch (...) {
    return {failure(fmt::format("internal error at line {}", ln))};
  }
}

std::vector<TickDecision> Monitor::feed(const TrackerSample& p) noexcept {
  try {
    if (!std::isfinite(p.t) || !std::isfinite(p.x) || !std::isfinite(p.y))
      return {failure("t, x and y must be finite (found NaN or infinity)")};
    if (tick_ && p.t < *tick_)
      return {failure(fmt::format("time went backwards: {} after {}", p.t, *tick_))};
    std::vector<TickDecision> out;
    if (tick_ && p.t > *tick_) out.push_back(decide());
    tick_ = p.t;
    add(p);
    return out;
  } catch (const std::exception& e) {
    return {failure(fmt::format("internal error: {}", e.what()))};
  } catch (...) {
    return {failure("internal error")};
  }
}

void Monitor::add(const TrackerSample& p) {
  auto& track = tracks_[p.id];
  if (!track.samples.empty() && track.samples.back().t == p.t) {
    track.samples.back() = p;  // a repeated sample replaces the previous one
  } else {
    track.samples.push_back(p);
    if (track.samples.size() > 3) track.samples.erase(track.samples.begin());
  }
  track.last_seen = p.t;
}

std::optional<TickDecision> Monitor::finish() noexcept {
  try {
    if (tick_) return decide();
    return std::nullopt;
  } catch (const std::exception& e) {
    return failure(fmt::format("internal error: {}", e.what()));
  } catch (...) {
    return failure("internal error");
  }
}

TickDecision Monitor::failure(std::string reason) {
  TickDecision d;
  d.t = tick_ ? *tick_ : 0.0;
  d.halt = true;
  d.reason = reason;
  clock_.halt(tick_.value_or(0));
  tainted_ = std::move(reason);  // the tick being collected halts too: its data may be incomplete
  return d;
}

TrackDecision Monitor::decide_track(const std::string& id, const Track& track, double t,
                                    double plan_time) const {
  const double dt = scenario_.dt;
  const auto& ws = scenario_.workspace;
  TrackDecision d;
  d.id = id;
  const auto& last = track.samples.back();
  const double age = t - track.last_seen;
  std::string& why = d.reason;
  if (age > max_age_) why = fmt::format("stale track: last seen {:.3f} s ago", age);
  if (why.empty() && !ws.contains(last.x, last.y))
    why = fmt::format("outside the workspace at ({}, {})", last.x, last.y);
  if (why.empty() && track.samples.size() < 2) why = "new track: velocity not known yet";
  if (why.empty()) {
    const auto& s = track.samples;
    const std::size_t n = s.size();
    const double h1 = s[n - 1].t - s[n - 2].t;
    const double vx = (s[n - 1].x - s[n - 2].x) / h1, vy = (s[n - 1].y - s[n - 2].y) / h1;
    double ax = 0, ay = 0;
    if (n == 3) {
      const double h0 = s[1].t - s[0].t;
      ax = (vx - (s[1].x - s[0].x) / h0) / h1;
      ay = (vy - (s[1].y - s[0].y) / h0) / h1;
    }
    if (std::abs(h1 - dt) > 0.25 * dt) {
      why = fmt::format("sample spacing {:.3f} s does not match dt = {} s", h1, dt);
    } else {
      // predict() does not throw: a state it cannot represent (e.g. a tracker jump implying a
      // speed beyond the abstraction's grid) comes back as a status, a HALT with its reason.
      const auto start = std::chrono::steady_clock::now();
      const auto p = predictor_.predict(workcell::HumanState{last.x, last.y, vx, vy, ax, ay},
                                        workcell::RobotState{plan_time, 1, false});
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count();
      d.probability = {p.bad, p.upper()};
      d.latency_ms = ms;
      if (p.status != workcell::PredictionStatus::ok)
        why = fmt::format("cannot predict this state ({}, {}) m at ({}, {}) m/s: {}", last.x,
                          last.y, vx, vy, p.decided_by);
      else if (ms > deadline_ms_)
        why = fmt::format("deadline overrun: {:.3f} ms > {} ms", ms, deadline_ms_);
      else if (p.halt)
        why = fmt::format("impact probability may reach {}", scenario_.halt_threshold);
    }
  }
  d.halt = !why.empty();
  return d;
}

TickDecision Monitor::decide() {
  const double t = *tick_;
  const auto& ws = scenario_.workspace;
  TickDecision out;
  out.t = t;
  const double plan_time = clock_.plan_time(t);
  for (auto it = tracks_.begin(); it != tracks_.end();) {
    const auto& [id, track] = *it;
    const auto& last = track.samples.back();
    const bool near_border =
        last.x - ws.x_min < options_.border || ws.x_max - last.x < options_.border ||
        last.y - ws.y_min < options_.border || ws.y_max - last.y < options_.border;
    // Not seen at this tick: leaving through the border is normal; vanishing inside is not.
    if (t - track.last_seen > options_.forget_after && near_border) {
      it = tracks_.erase(it);
      continue;
    }
    TrackDecision d = decide_track(id, track, t, plan_time);
    if (d.halt && !out.halt) {
      out.halt = true;
      out.reason = fmt::format("track {}: {}", id, d.reason);
    }
    out.tracks.push_back(std::move(d));
    ++it;
  }
  if (tainted_) {
    out.halt = true;
    out.reason = "bad input during this tick: " + *tainted_;
    tainted_.reset();
  }
  out.plan_time = plan_time;
  // The robot obeys: while halted its plan is delayed, not skipped.
  if (out.halt)
    clock_.halt(t);
  else
    clock_.resume(t);
  return out;
}

}  // namespace hrisk
