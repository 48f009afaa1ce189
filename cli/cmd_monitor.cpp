// hrisk monitor: the online loop. Tracker samples in (stdin), one HALT/GO decision per tick
// out (stdout, JSON lines). Fail-safe: anything doubtful is HALT with a reason, never GO.
#include <charconv>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/cell_setup.hpp"
#include "cli/cli_options.hpp"
#include "cli/commands.hpp"

namespace hrisk::cli {

namespace {

struct MonitorCommand {
  std::string scenario, abstraction;
  std::uint64_t seed = 1;
  double deadline_ms = 0;   // 0: dt
  double max_age = 0;       // s, 0: 1.5 dt
  double forget_after = 1;  // s
  double border = 0.5;      // m
  double plan_duration = 8 * 3600;
};

struct Sample {
  double t = 0, x = 0, y = 0;
};

/// The last samples of one track, for the finite differences of eq. 1.
struct Track {
  std::vector<Sample> samples;  // at most 3, oldest first
  double last_seen = 0;
};

/// One input line: CSV `t,id,x,y` or a JSON object {"t":…, "id":…, "x":…, "y":…}.
struct Parsed {
  double t = 0;
  std::string id;
  double x = 0, y = 0;
};

std::optional<Parsed> parse_line(const std::string& line, std::string& error) {
  Parsed p;
  if (!line.empty() && line.front() == '{') {
    auto j = nlohmann::json::parse(line, nullptr, false);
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
  } else {
    std::vector<std::string> f;
    std::size_t start = 0;
    while (true) {
      auto comma = line.find(',', start);
      f.push_back(line.substr(start, comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    if (f.size() != 4) {
      error = fmt::format("expected 4 comma-separated fields t,id,x,y, found {}", f.size());
      return std::nullopt;
    }
    auto num = [&](const std::string& s, double& v, const char* what) {
      auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
      if (ec != std::errc() || ptr != s.data() + s.size()) {
        error = fmt::format("expected a number for {}, found '{}'", what, s);
        return false;
      }
      return true;
    };
    if (!num(f[0], p.t, "t") || !num(f[2], p.x, "x") || !num(f[3], p.y, "y")) return std::nullopt;
    p.id = f[1];
  }
  if (!std::isfinite(p.t) || !std::isfinite(p.x) || !std::isfinite(p.y)) {
    error = "t, x and y must be finite (found NaN or infinity)";
    return std::nullopt;
  }
  return p;
}

class Monitor {
 public:
  Monitor(const MonitorCommand& o, CellSetup& cell) : o_(o), cell_(cell), clock_(0) {
    const double dt = cell.scenario.dt;
    deadline_ms_ = o.deadline_ms > 0 ? o.deadline_ms : 1000 * dt;
    max_age_ = o.max_age > 0 ? o.max_age : 1.5 * dt;
  }

  /// Feeds one input line (line number `ln`).
  void feed(const std::string& raw, std::size_t ln) {
    std::string line = raw;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) return;
    if (ln == 1 && line.rfind("t,", 0) == 0) return;  // CSV header
    std::string error;
    auto p = parse_line(line, error);
    if (!p) {
      // Which tick the bad sample belonged to is unknown: halt now.
      emit_failure(fmt::format("bad input at line {}: {}", ln, error));
      return;
    }
    if (tick_ && p->t < *tick_) {
      emit_failure(fmt::format("time went backwards at line {}: {} after {}", ln, p->t, *tick_));
      return;
    }
    if (tick_ && p->t > *tick_) decide();
    tick_ = p->t;
    auto& track = tracks_[p->id];
    if (!track.samples.empty() && track.samples.back().t == p->t) {
      track.samples.back() = {p->t, p->x, p->y};  // a repeated sample replaces the previous one
    } else {
      track.samples.push_back({p->t, p->x, p->y});
      if (track.samples.size() > 3) track.samples.erase(track.samples.begin());
    }
    track.last_seen = p->t;
  }

  /// Decides the last tick (at end of input).
  void finish() {
    if (tick_) decide();
  }

 private:
  void emit_failure(const std::string& reason) {
    nlohmann::ordered_json j;
    j["t"] = tick_ ? *tick_ : 0.0;
    j["decision"] = "HALT";
    j["reason"] = reason;
    j["tracks"] = nlohmann::ordered_json::array();
    std::cout << j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << std::endl;
    clock_.halt(tick_.value_or(0));
    tainted_ = reason;  // the tick being collected halts too: its data may be incomplete
  }

  void decide() {
    const double t = *tick_;
    const double dt = cell_.scenario.dt;
    const auto& ws = cell_.scenario.workspace;
    nlohmann::ordered_json j;
    j["t"] = t;
    auto& list = j["tracks"] = nlohmann::ordered_json::array();
    bool halt = false;
    std::string reason;
    const double plan_time = clock_.plan_time(t);
    for (auto it = tracks_.begin(); it != tracks_.end();) {
      auto& [id, track] = *it;
      nlohmann::ordered_json tj{{"id", id}};
      const auto& last = track.samples.back();
      const double age = t - track.last_seen;
      const bool near_border = last.x - ws.x_min < o_.border || ws.x_max - last.x < o_.border ||
                               last.y - ws.y_min < o_.border || ws.y_max - last.y < o_.border;
      std::string why;
      if (age > 0) {
        // Not seen at this tick. Leaving through the border is normal; vanishing inside is not.
        if (age > o_.forget_after && near_border) {
          it = tracks_.erase(it);
          continue;
        }
        if (age > max_age_) why = fmt::format("stale track: last seen {:.3f} s ago", age);
      }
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
        if (std::abs(h1 - dt) > 0.25 * dt)
          why = fmt::format("sample spacing {:.3f} s does not match dt = {} s", h1, dt);
        else {
          // The real-time path never ends the loop: a state the predictor cannot represent
          // (e.g. a tracker jump implying a speed beyond the abstraction's grid) is a HALT
          // with its reason.
          try {
            const auto start = std::chrono::steady_clock::now();
            const auto cs =
                checker::cell_state_of(*cell_.transitions, last.x, last.y, vx, vy, ax, ay);
            const auto p = cell_.predictor->predict(cs, plan_time);
            const double ms =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                    .count();
            tj["probability"] = {p.bad, p.upper()};
            tj["latency_ms"] = ms;
            if (ms > deadline_ms_)
              why = fmt::format("deadline overrun: {:.3f} ms > {} ms", ms, deadline_ms_);
            else if (p.halt)
              why = fmt::format("impact probability may reach {}", cell_.scenario.halt_threshold);
          } catch (const std::exception& e) {
            why = fmt::format("cannot predict this state ({}, {}) m at ({}, {}) m/s: {}", last.x,
                              last.y, vx, vy, e.what());
          }
          tj["verdict"] = why.empty() ? "GO" : "HALT";
        }
      }
      if (!why.empty()) {
        tj["verdict"] = "HALT";
        tj["reason"] = why;
        halt = true;
        if (reason.empty()) reason = fmt::format("track {}: {}", id, why);
      }
      list.push_back(tj);
      ++it;
    }
    if (tainted_) {
      halt = true;
      reason = "bad input during this tick: " + *tainted_;
      tainted_.reset();
    }
    j["decision"] = halt ? "HALT" : "GO";
    if (halt) j["reason"] = reason;
    j["plan_time"] = plan_time;
    std::cout << j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << std::endl;
    // The robot obeys: while halted its plan is delayed, not skipped.
    if (halt)
      clock_.halt(t);
    else
      clock_.resume(t);
  }

  const MonitorCommand& o_;
  CellSetup& cell_;
  models::PlanClock clock_;
  double deadline_ms_ = 0, max_age_ = 0;
  std::optional<double> tick_;
  std::optional<std::string> tainted_;
  std::map<std::string, Track> tracks_;
};

int run_monitor(const MonitorCommand& o) {
  auto cell = load_cell(o.scenario, o.abstraction, o.seed, o.plan_duration);
  if (!cell) return 1;
  Monitor monitor(o, *cell);
  std::string line;
  std::size_t ln = 0;
  while (std::getline(std::cin, line)) monitor.feed(line, ++ln);
  monitor.finish();
  return 0;
}

}  // namespace

void register_monitor(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "monitor",
      "Online loop: tracker samples (t,id,x,y) on stdin, one HALT/GO per tick on stdout");
  auto o = std::make_shared<MonitorCommand>();
  cmd->add_option("--scenario", o->scenario, "scenario file (.yaml)")->required();
  cmd->add_option("--abstraction", o->abstraction, "abstraction file (.hra)")->required();
  cmd->add_option("--seed", o->seed, "seed of the plan's random dwell times (default 1)")
      ->check(seed());
  cmd->add_option("--deadline-ms", o->deadline_ms,
                  "a prediction slower than this halts, ms (default 0: dt)")
      ->check(real_in(0, 1e6));
  cmd->add_option("--max-age", o->max_age,
                  "a track not updated for this long halts, s (default 0: 1.5 dt)")
      ->check(real_in(0, 1e6));
  cmd->add_option("--forget-after", o->forget_after,
                  "forget a track unseen this long near the workspace border, s (default 1)")
      ->check(real_in(0, 1e6));
  cmd->add_option("--border", o->border, "width of the border band, m (default 0.5)")
      ->check(real_in(0, 1e3));
  cmd->callback([o, &exit_code] { exit_code = run_monitor(*o); });
}

}  // namespace hrisk::cli
