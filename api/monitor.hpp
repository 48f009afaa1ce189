#pragma once
// The online monitor as a library: tracker samples in, one HALT/GO decision per tick out, with
// the fail-safe rules (DESIGN.md §4) — anything doubtful is HALT with a reason, never GO. What
// `hrisk monitor` runs, without a process, a file or a line on stderr: a controller links it.

#include <array>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "workcell/collision_predictor.hpp"
#include "workcell/scenario.hpp"
#include "workcell/task_program.hpp"

namespace hrisk {

/// One tracker sample: time (s), track id, position (m).
struct TrackerSample {
  double t = 0;
  std::string id;
  double x = 0, y = 0;
};

/// One input line: CSV `t,id,x,y` or a JSON object {"t":…, "id":…, "x":…, "y":…} (id a string
/// or an integer). nullopt with `error` set ("expected 4 comma-separated fields …") otherwise;
/// t, x and y must be finite. Never throws.
std::optional<TrackerSample> parse_tracker_line(std::string_view line, std::string& error) noexcept;

struct MonitorOptions {
  double deadline_ms = 0;   ///< a prediction slower than this halts (0: dt)
  double max_age = 0;       ///< s, a track not updated for this long halts (0: 1.5 dt)
  double forget_after = 1;  ///< s, forget a track unseen this long near the border
  double border = 0.5;      ///< m, width of the workspace's border band
};

/// The decision for one track at a tick.
struct TrackDecision {
  std::string id;
  bool halt = false;
  std::string reason;                                ///< why it halts (empty: GO)
  std::optional<std::array<double, 2>> probability;  ///< impact bounds, when predicted
  std::optional<double> latency_ms;                  ///< the prediction's time, when predicted
};

/// The decision at one tick: HALT when any track halts or the tick's input was bad.
struct TickDecision {
  double t = 0;
  bool halt = false;
  std::string reason;  ///< the first halting track's reason, or the input failure
  std::vector<TrackDecision> tracks;
  /// The robot's plan time at the tick; nullopt for a failure decided before the tick ended
  /// (a bad line, time going backwards).
  std::optional<double> plan_time;
};

/// Feeds samples tick by tick (a tick is one timestamp): when a sample of a later time arrives,
/// the previous tick is decided. Velocities and accelerations come from finite differences of
/// a track's last three samples (eq. 1). Not thread-safe (one stream); the predictor may be
/// shared with other monitors.
class Monitor {
 public:
  /// Keeps references to `predictor` and `scenario` (dt, workspace, halt threshold).
  Monitor(const workcell::CollisionPredictor& predictor, const workcell::Scenario& scenario,
          MonitorOptions options = {});

  /// One input line (number `line_number`, for the messages); the decisions it completes
  /// (none, one, or a failure HALT). Blank lines and a CSV header on line 1 are skipped.
  /// Never throws: an exception inside is a HALT with its message.
  std::vector<TickDecision> feed(std::string_view line, std::size_t line_number) noexcept;
  /// One parsed sample.
  std::vector<TickDecision> feed(const TrackerSample& sample) noexcept;
  /// Decides the last tick (at the end of the input).
  std::optional<TickDecision> finish() noexcept;

 private:
  struct Track {
    std::vector<TrackerSample> samples;  // at most 3, oldest first
    double last_seen = 0;
  };
  TickDecision failure(std::string reason);
  TickDecision decide();
  TrackDecision decide_track(const std::string& id, const Track& track, double t,
                             double plan_time) const;
  void add(const TrackerSample& sample);

  const workcell::CollisionPredictor& predictor_;
  const workcell::Scenario& scenario_;
  MonitorOptions options_;
  workcell::PlanClock clock_;
  double deadline_ms_ = 0, max_age_ = 0;
  std::optional<double> tick_;
  std::optional<std::string> tainted_;
  std::map<std::string, Track> tracks_;
};

}  // namespace hrisk
