// Feeds the monitor's line input (api/monitor.hpp): every input is a stream of tracker lines
// (CSV `t,id,x,y` or JSON objects) given to one Monitor over a synthetic abstraction (the
// jitter kernel of the tests) and a one-link robot, then finish(). Any exception escaping
// (feed and finish are noexcept: it would terminate), a sanitizer report, or a GO decided at a
// tick whose input was bad is a finding.
#include <cstdint>
#include <cstdlib>
#include <numbers>
#include <string>
#include <string_view>

#include "api/monitor.hpp"
#include "fuzz/fuzz_support.hpp"
#include "tests/support/jitter_kernel.hpp"

namespace {

struct Cell {
  Cell() {
    constexpr double pi = std::numbers::pi;
    scenario.workspace = {-3, 3, -3, 3};
    scenario.dt = 0.33;
    scenario.dx = 0.1;
    hrisk::workcell::TaskProgram program;
    program.stations = {{"a", {0, 1.0}}, {"b", {pi / 2, 1.0}}};
    program.limits = {{pi / 2, pi}, {0.5, 1.0}};
    program.phases = {
        {hrisk::workcell::Phase::Kind::dwell, "pick", 0, hrisk::workcell::SpeedClass::slow, 1.0,
         3.0},
        {hrisk::workcell::Phase::Kind::move, "go", 1, hrisk::workcell::SpeedClass::fast, 0, 0},
        {hrisk::workcell::Phase::Kind::move, "back", 0, hrisk::workcell::SpeedClass::slow, 0, 0}};
    plan = hrisk::workcell::realize(program, 7, 3600);
  }
  hrisk::workcell::Scenario scenario;
  hrisk::workcell::Plan plan;
  hrisk::workcell::PlanarRobot robot{
      hrisk::workcell::RobotGeometry{Eigen::Vector2d(0, 0), 0.1, 0.2, 1.5}, 0.2};
  hrisk::testing::JitterKernel kernel{0.1, 10};
  hrisk::workcell::CollisionPredictor predictor{kernel, robot, plan, {}};
  hrisk::workcell::DecisionRule rule{kernel, predictor, scenario, plan};
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const Cell cell;
  const std::string_view text = hrisk::fuzz::as_text(data, size);
  hrisk::Monitor monitor(cell.rule);
  std::size_t line_number = 0, start = 0;
  while (start <= text.size()) {
    const auto end = std::min(text.find('\n', start), text.size());
    const std::string_view line = text.substr(start, end - start);
    std::string error;
    const bool bad = !hrisk::parse_tracker_line(line, error).has_value();
    for (const auto& d : monitor.feed(line, ++line_number))
      if (bad && !d.plan_time && !d.halt) std::abort();  // a bad line must halt
    start = end + 1;
  }
  (void)monitor.finish();
  return 0;
}
