// hrisk monitor: the online loop. Tracker samples in (stdin), one HALT/GO decision per tick
// out (stdout, JSON lines). Fail-safe: anything doubtful is HALT with a reason, never GO.
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <iostream>
#include <optional>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "api/monitor.hpp"
#include "cli/cell_setup.hpp"
#include "cli/cli_options.hpp"
#include "cli/commands.hpp"
#include "workcell/calibration.hpp"

namespace hrisk::cli {

namespace {

struct MonitorCommand {
  std::string scenario, abstraction;
  std::string calibration;   // --calibration FILE
  double tracker_sigma = 0;  // m
  std::uint64_t seed = 1;
  double threshold = 0;      // 0: the scenario's
  double deadline_ms = 0;    // 0: dt
  double max_age = 0;        // s, 0: 1.5 dt
  double forget_after = 0;   // s
  double forget_inside = 2;  // s
  double border = 0.5;       // m
  double tick_timeout = 0;   // s, 0: dt / 2, < 0: off
  double plan_duration = 8 * 3600;
  std::optional<double> fast_share;
};

/// One decision as a JSON line; false when stdout failed (a full device, a closed pipe).
bool print(const TickDecision& d) {
  std::cout << to_json_line(d) << std::endl;
  return static_cast<bool>(std::cout);
}

/// Reads stdin line by line without blocking past the monitor's next deadline, so that a
/// silent tracker still gets its tick decided (tick timer) and the watchdog's HALT printed.
/// Returns the exit code: 0 at the end of the input, 1 on a read error (after a HALT) or when
/// stdout fails.
int loop(Monitor& monitor) {
  constexpr std::size_t max_line = 1 << 20;  // 1 MiB: a tracker line is ~100 bytes
  std::string buffer, line;
  std::size_t ln = 0;
  bool skipping = false;  // inside a line beyond max_line
  char chunk[65536];
  auto emit = [&](const std::vector<TickDecision>& ds) {
    for (const auto& d : ds)
      if (!print(d)) return false;
    return true;
  };
  auto fail = [&](const std::string& why) {
    // The stream is broken: HALT now, with the reason, and say so.
    print(monitor.refuse(why));
    std::cerr << "hrisk monitor: " << why << "\n";
    return 1;
  };
  while (true) {
    const double now = Monitor::clock();
    if (!emit(monitor.poll(now))) return 1;
    const double wait_s = std::max(0.0, monitor.next_deadline() - Monitor::clock());
    pollfd fd{STDIN_FILENO, POLLIN, 0};
    const int timeout_ms = static_cast<int>(std::min(60000.0, std::ceil(wait_s * 1000)));
    const int ready = ::poll(&fd, 1, timeout_ms);
    if (ready < 0) {
      if (errno == EINTR) continue;
      return fail(fmt::format("cannot poll stdin: {}", std::strerror(errno)));
    }
    if (ready == 0) continue;  // a deadline: poll() above
    const ssize_t n = ::read(STDIN_FILENO, chunk, sizeof chunk);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      return fail(fmt::format("cannot read stdin: {}", std::strerror(errno)));
    }
    if (n == 0) break;  // end of input
    // Every line of this read arrived now, however long deciding the ones before it takes: a
    // slow decision must not cut the next tick short by its timer.
    const double received = Monitor::clock();
    std::size_t start = 0;
    const std::string_view data(chunk, static_cast<std::size_t>(n));
    while (start < data.size()) {
      const auto nl = data.find('\n', start);
      const auto piece = data.substr(start, nl == std::string_view::npos ? nl : nl - start);
      if (!skipping) buffer.append(piece);
      if (buffer.size() > max_line && !skipping) {
        skipping = true;
        buffer.clear();
        if (!print(monitor.refuse(
                fmt::format("bad input at line {}: longer than {} bytes", ln + 1, max_line))))
          return 1;
      }
      if (nl == std::string_view::npos) break;
      ++ln;
      if (!skipping && !emit(monitor.feed(buffer, ln, received))) return 1;
      skipping = false;
      buffer.clear();
      start = nl + 1;
    }
  }
  if (!buffer.empty() && !emit(monitor.feed(buffer, ++ln, Monitor::clock()))) return 1;
  if (auto d = monitor.finish())
    if (!print(*d)) return 1;
  return 0;
}

int run_monitor(const MonitorCommand& o) {
  CellOptions cell_options;
  cell_options.seed = o.seed;
  cell_options.plan_duration = o.plan_duration;
  cell_options.calibration = o.calibration;
  cell_options.fast_share = o.fast_share;
  auto cell = load_cell(o.scenario, o.abstraction, cell_options);
  if (!cell) return 1;
  if (cell->calibration)
    if (auto e = workcell::tracker_mismatch(*cell->calibration, o.calibration, o.tracker_sigma)) {
      std::cerr << *e << "\n";
      return 1;
    }
  MonitorOptions options;
  options.decision.threshold = o.threshold;
  options.decision.max_age = o.max_age;
  options.decision.deadline_ms = o.deadline_ms;
  options.decision.tracker_sigma = o.tracker_sigma;
  options.forget_after = o.forget_after;
  options.forget_inside = o.forget_inside;
  options.border = o.border;
  options.tick_timeout = o.tick_timeout;
  Monitor monitor(*cell->rule, options);
  const int rc = loop(monitor);
  std::cout.flush();
  if (!std::cout) {
    std::cerr << "hrisk monitor: cannot write the decisions to stdout\n";
    return 1;
  }
  return rc;
}

}  // namespace

void register_monitor(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "monitor",
      "Online loop: tracker samples (t,id,x,y) on stdin, one HALT/GO per tick on stdout");
  auto o = std::make_shared<MonitorCommand>();
  cmd->add_option("--scenario", o->scenario, "scenario file (.yaml)")->required();
  cmd->add_option("--abstraction", o->abstraction, "abstraction file (.hra)")->required();
  cmd->add_option("--calibration", o->calibration,
                  "a calibration table of the abstraction (hrisk simulate --write-calibration): "
                  "decide on the calibrated bounds (docs/prediction.md)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--seed", o->seed, "seed of the plan's random dwell times (default 1)")
      ->check(seed());
  cmd->add_option("--plan-duration", o->plan_duration,
                  "s of the task program realised, without robot lines the longest shift (default "
                  "28800)")
      ->check(real_in(1, 1e9));
  cmd->add_option("--fast-share", o->fast_share,
                  "scale the program's dwells to this fast share first, as hrisk simulate "
                  "--fast-share does (default: the program as it is)")
      ->check(real_in(0, 1));
  cmd->add_option("--threshold", o->threshold,
                  "halt when the impact probability may reach this (default: the scenario's)")
      ->check(real_in(0, 1));
  cmd->add_option(
         "--tick-timeout", o->tick_timeout,
         "decide a tick this long (wall clock, s) after its first line when no end-of-tick "
         "line or later tick comes (default 0: dt/2; -1: never)")
      ->check(real_in(-1, 1e6));
  cmd->add_option("--tracker-sigma", o->tracker_sigma,
                  "m: the tracker's position noise per sample and axis (Gaussian): each "
                  "prediction starts from the cells the estimate's error allows (default 0: "
                  "the point)")
      ->check(real_in(0, 1));
  cmd->add_option("--deadline-ms", o->deadline_ms,
                  "a prediction slower than this halts, ms (default 0: dt)")
      ->check(real_in(0, 1e6));
  cmd->add_option(
         "--max-age", o->max_age,
         "a track not updated for this long halts, and so does a stream without a complete tick "
         "for this long of wall-clock time (the watchdog), s (default 0: 1.5 dt)")
      ->check(real_in(0, 1e6));
  cmd->add_option("--forget-after", o->forget_after,
                  "forget a track unseen this long whose last sample was in the border band, s "
                  "(default 0: at "
                  "once)")
      ->check(real_in(0, 1e6));
  cmd->add_option("--forget-inside", o->forget_inside,
                  "forget a track unseen this long inside the workspace (it halts as stale until "
                  "then), s (default 2)")
      ->check(real_in(0, 1e6));
  cmd->add_option("--border", o->border, "width of the border band, m (default 0.5)")
      ->check(real_in(0, 1e3));
  cmd->callback([o, &exit_code] { exit_code = run_monitor(*o); });
}

}  // namespace hrisk::cli
