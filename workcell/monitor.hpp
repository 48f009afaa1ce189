#pragma once
// The online monitor: tracker samples and the robot's state in, one HALT/GO
// decision per complete tick out, and a watchdog — what `hrisk monitor` runs, without a process,
// a file or a line on stderr: a controller links it. Every decision is DecisionRule's;
// the monitor only turns a stream into ticks (samples, identities, finite differences, the
// robot's state) and keeps time. Anything doubtful is HALT with a reason, never GO.

#include <array>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "workcell/decide.hpp"
#include "workcell/scenario.hpp"
#include "workcell/task_program.hpp"

namespace hrisk::workcell {

/// One tracker sample: time (s), track id, position (m).
struct TrackerSample {
  double t = 0;
  std::string id;
  double x = 0, y = 0;
};

/// One robot line: the robot's state at tick t.
struct RobotSample {
  double t = 0;
  RobotInput robot;
};

/// One input line, parsed: a tracker sample (CSV `t,id,x,y` or JSON {"t", "id", "x", "y"}), a
/// robot line (JSON {"t": …, "robot": {"mode": …, "plan_time": …, "rate": …,
/// "joint_speeds": [θ̇, ρ̇]}}, or instead of "plan_time" a committed trajectory
/// "trajectory": {"dt": s, "q": [[θ rad, ρ m], …]}) or an end-of-tick line (JSON {"t": …,
/// "end": true}).
struct InputLine {
  enum class Kind { sample, robot, end } kind = Kind::sample;
  TrackerSample sample;  ///< kind sample
  RobotSample robot;     ///< kind robot
  double t = 0;          ///< every kind
};

/// One tracker line: CSV `t,id,x,y` or a JSON object {"t":…, "id":…, "x":…, "y":…} (id a string
/// or an integer). nullopt with `error` set ("expected 4 comma-separated fields …") otherwise;
/// t, x and y must be finite. Never throws.
std::optional<TrackerSample> parse_tracker_line(std::string_view line, std::string& error) noexcept;
/// Any input line (InputLine). nullopt with `error` set otherwise. Never throws.
std::optional<InputLine> parse_input_line(std::string_view line, std::string& error) noexcept;
/// The monitor's input lines for a tick: a robot line, then the end of the tick
/// ({"t": …, "robot": {…}} and {"t": …, "end": true}), and a tracker sample as JSON.
std::string robot_line(double t, const RobotInput& robot);
std::string end_line(double t);
std::string sample_line(const TrackerSample& sample);

struct MonitorOptions {
  /// The decision rule's settings: θ (0: the scenario's), max age (0: 1.5 dt), deadline (0: dt).
  DecisionOptions decision;
  /// s, forget a track unseen this long whose last sample lay in the border band (0: at the
  /// first tick without it: leaving the workspace is normal).
  double forget_after = 0;
  /// s, forget a track unseen this long inside the workspace: it halts as stale until then
  /// (a person the tracker lost beside the arm), then a new sighting is a new track.
  double forget_inside = 2;
  double border = 0.5;  ///< m, width of the workspace's border band
  /// s of wall-clock time after a tick's first line when the tick is decided without an
  /// end-of-tick line (0: dt / 2; < 0: never, only by an end line or a later tick's line).
  double tick_timeout = 0;
  /// After time went backwards (a clock glitch, a tracker restart), every line halts until this
  /// many ticks have followed each other on the new time base; then the monitor starts over on
  /// it (tracks anew; without robot lines the plan time continues where it was).
  std::size_t resync_ticks = 3;
};

/// The decision for one track at a tick.
struct TrackDecision {
  std::string id;
  bool halt = false;
  Reason code = Reason::clear;
  std::string reason;                                ///< why it halts (empty: GO)
  std::optional<std::array<double, 2>> probability;  ///< impact bounds, when predicted
  /// The predictor's own upper bound, when a calibration raised it (PersonDecision).
  std::optional<double> model_upper;
  std::optional<double> latency_ms;  ///< the prediction's time, when predicted
};

/// The decision at one tick (or a failure, or the watchdog).
struct TickDecision {
  double t = 0;
  bool halt = true;
  Reason code = Reason::internal_error;
  std::string reason;  ///< the first halting track's reason, or the input failure
  /// P(any person seen is hit): the union bound [lower, upper] (DecisionRule).
  double lower = 0, upper = 1;
  std::vector<TrackDecision> tracks;
  /// The robot's plan time at the tick; nullopt for a failure decided outside a tick (a bad
  /// line, time going backwards, the watchdog).
  std::optional<double> plan_time;
  std::optional<RobotMode> robot_mode;  ///< from the tick's robot line, when given
  double latency_ms = 0;                ///< the decision's time
};

/// One decision as a JSON line, without the newline (the schema docs/json-output.md gives).
std::string to_json_line(const TickDecision& decision);

/// Turns a line stream into ticks and decides each one when it is complete: at its end-of-tick
/// line, at the first line of a later tick, or `tick_timeout` of wall-clock time after its first
/// line. Velocities and accelerations are finite differences of a track's last three samples
/// over their real spacings (eq. 1); a track unseen for longer than the max age starts anew.
/// Without robot lines the robot is taken to run the scenario's plan from the first tick's time,
/// delayed while the monitor halts it (the plan clock), starting the plan over after its last
/// whole cycle (a shift longer than the plan does not end in a HALT); with them, every tick
/// needs one. The
/// watchdog: no complete tick for the max age of wall-clock time is a HALT, reported by poll()
/// without further input. Not thread-safe (one stream); the rule may be shared.
class Monitor {
 public:
  /// Keeps a reference to `rule` (its cell must outlive the monitor); builds its own rule when
  /// options.decision asks for another θ, max age or deadline.
  explicit Monitor(const DecisionRule& rule, MonitorOptions options = {});

  /// One input line (number `line_number`, for the messages), received at `now` (s on a
  /// monotonic clock, the same for every call); the decisions it completes. Blank lines and a
  /// CSV header on line 1 are skipped. Never throws: an exception inside is a HALT.
  std::vector<TickDecision> feed(std::string_view line, std::size_t line_number,
                                 double now) noexcept;
  /// The same at the steady clock's now.
  std::vector<TickDecision> feed(std::string_view line, std::size_t line_number) noexcept;
  /// One parsed line.
  std::vector<TickDecision> feed(const InputLine& line, double now) noexcept;
  /// What is due at `now` without input: the open tick once its timeout passed, the watchdog.
  std::vector<TickDecision> poll(double now) noexcept;
  /// When poll() next has something to do (same clock as `now`).
  double next_deadline() const;
  /// A HALT for an input failure the caller found (a read error, a line too long); the open
  /// tick halts too.
  TickDecision refuse(std::string reason) noexcept;
  /// Decides the open tick (at the end of the input).
  std::optional<TickDecision> finish() noexcept;
  /// The steady clock in seconds (the clock feed() without `now` uses).
  static double clock();

  const DecisionRule& rule() const { return own_rule_ ? *own_rule_ : *rule_; }

 private:
  struct Track {
    std::vector<TrackerSample> samples;  // at most 3, oldest first
    double last_seen = 0;
    std::string problem;   // of this tick (a duplicate id)
    bool restart = false;  // the next sample starts the track anew (its last one is ambiguous)
    std::size_t unseen_ticks = 0;  // decided ticks in a row without a sample of it
    /// Kept across a change of time base (restart()) from the new base's time `carried_since`:
    /// it halts until seen again on the new base or forgotten there.
    bool carried = false;
    double carried_since = 0;
  };
  TickDecision failure(Reason code, std::string reason, double now);
  TickDecision decide(double now);
  void add(const TrackerSample& sample);
  std::vector<TickDecision> open(double t, double now);
  void restart(double t);
  std::vector<TickDecision> feed(const InputLine& line, double now, std::size_t ln) noexcept;

  std::optional<DecisionRule> own_rule_;
  const DecisionRule* rule_;
  MonitorOptions options_;
  double tick_timeout_ = 0;
  std::optional<PlanClock> clock_;       // without robot lines, from the first tick
  std::optional<double> tick_;           // the open tick's time
  std::optional<double> decided_;        // the last decided tick's time
  std::optional<double> opened_at_;      // wall time of the open tick's first line
  std::optional<double> last_complete_;  // wall time of the last complete tick (watchdog)
  std::optional<double> watchdog_at_;    // wall time the watchdog last reported
  std::optional<std::string> tainted_;
  bool robot_lines_ = false;         // the stream gives the robot's state
  std::optional<RobotInput> robot_;  // the open tick's
  std::size_t robot_line_ = 0;       // its line number (0: not known)
  std::map<std::string, Track> tracks_;
  std::optional<double> resync_last_;  // the newest tick time seen on a time base gone back
  std::size_t resync_ticks_ = 0;       // ticks that followed each other on it
  double last_plan_time_ = 0;          // of the last decided tick
  double plan_wrap_ = 0;  // without robot lines: the end of the plan's last whole cycle (0: none)
};

}  // namespace hrisk::workcell
