// The monitor against id games (issue "Nothing fails unsafe", item 9): the input is not text but
// a program of tracker events — a new tick (a gap of one to four periods, or time going back), a
// sample of one of four ids at a position chosen by the input, the same id again in the tick,
// a robot line of any mode and rate, an end-of-tick line — turned into the monitor's lines and
// fed to one Monitor over the synthetic cell of fuzz_monitor.cpp. A finding: an exception
// escaping, a sanitizer report, a failure that is not a HALT, a GO that is not a probability
// interval below θ, or a GO for a tick in which an id was seen twice or whose robot line gave a
// rate outside [0, 1].
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <numbers>
#include <set>
#include <string>

#include "tests/support/jitter_kernel.hpp"
#include "workcell/monitor.hpp"

namespace {

namespace wc = hrisk::workcell;

struct Cell {
  Cell() {
    constexpr double pi = std::numbers::pi;
    scenario.workspace = {-3, 3, -3, 3};
    scenario.dt = 0.33;
    scenario.dx = 0.1;
    wc::TaskProgram program;
    program.stations = {{"a", {0, 1.0}}, {"b", {pi / 2, 1.0}}};
    program.limits = {{pi / 2, pi}, {0.5, 1.0}};
    program.phases = {{wc::Phase::Kind::dwell, "pick", 0, wc::SpeedClass::slow, 1.0, 3.0},
                      {wc::Phase::Kind::move, "go", 1, wc::SpeedClass::fast, 0, 0},
                      {wc::Phase::Kind::move, "back", 0, wc::SpeedClass::slow, 0, 0}};
    plan = wc::realize(program, 7, 3600);
  }
  wc::Scenario scenario;
  wc::Plan plan;
  wc::PlanarRobot robot{wc::RobotGeometry{Eigen::Vector2d(0, 0), 0.1, 0.2, 1.5}, 0.2};
  hrisk::testing::JitterKernel kernel{0.1, 10};
  wc::CollisionPredictor predictor{kernel, robot, plan, {}};
  wc::DecisionRule rule{kernel, predictor, scenario, plan};
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const Cell cell;
  wc::MonitorOptions options;
  options.tick_timeout = -1;  // ticks end by their lines only: the run is deterministic
  wc::Monitor monitor(cell.rule, options);
  double t = 100, now = 0;
  std::map<double, std::set<std::string>> ids;  // ids sampled in each tick
  std::map<double, bool> doubtful;              // ticks that must not be a GO
  std::size_t ln = 0;
  auto check = [&](const std::vector<wc::TickDecision>& ds) {
    for (const auto& d : ds) {
      if (!d.plan_time && !d.halt) std::abort();  // a failure is always a HALT
      if (d.plan_time && doubtful[d.t] && !d.halt) std::abort();
      if (!d.halt && (!std::isfinite(d.lower) || !std::isfinite(d.upper) || d.lower < 0 ||
                      d.lower > d.upper || d.upper >= cell.rule.threshold()))
        std::abort();  // a GO is a probability interval below θ
    }
  };
  auto sample = [&](double at, const std::string& id) {
    if (!ids[at].insert(id).second) doubtful[at] = true;  // the same id twice in the tick
  };
  for (std::size_t i = 0; i + 2 < size; i += 3) {
    const std::uint8_t op = data[i] % 8, a = data[i + 1], b = data[i + 2];
    now += 0.01;
    std::string line;
    switch (op) {
      case 0:  // a later tick (1-4 periods on), or time going back
        t += a % 5 == 4 ? -0.33 : 0.33 * (1 + a % 4);
        continue;
      case 1:
      case 2:
      case 3: {  // a sample of one of four ids
        const std::string id = std::to_string(a % 4);
        const double x = -3 + 6 * (b / 255.0), y = -3 + 6 * ((a >> 2) / 63.0);
        sample(t, id);
        line = wc::sample_line({t, id, x, y});
        break;
      }
      case 4: {  // a robot line: any mode, a rate in [-0.5, 1.5]
        const wc::RobotMode mode = static_cast<wc::RobotMode>(a % 4);
        const double rate = -0.5 + 2.0 * (b / 255.0), plan_time = (a * 7) % 200;
        if (rate < 0 || rate > 1) doubtful[t] = true;  // the rule must refuse it
        line = wc::robot_line(t, {mode, plan_time, rate, std::nullopt});
        break;
      }
      case 5:  // the end of the tick
        line = wc::end_line(t);
        break;
      case 6:  // a garbled line: a HALT at once (checked below: every failure is one)
        line = std::string(1, static_cast<char>(a)) + std::to_string(b);
        break;
      default: {  // a CSV sample, of this tick or of the one before (a late line)
        const double at = a % 3 == 0 ? t - 0.33 : t;
        sample(at, std::to_string(b % 4));
        char text[64];  // the shortest form that reads back as `at`, so the tick is the same
        const auto end = std::to_chars(text, text + sizeof text, at).ptr;
        line = std::string(text, end) + "," + std::to_string(b % 4) + ",0.5,0.5";
        break;
      }
    }
    check(monitor.feed(line, ++ln, now));
  }
  (void)monitor.finish();
  return 0;
}
