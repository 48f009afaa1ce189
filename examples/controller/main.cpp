// A controller-style consumer of an installed hrisk: each tracker period it reports the robot's
// state and the tracker's samples to a monitor over the bundled shoe cell, ends the tick, and
// acts on the decision (a HALT starts braking, a GO lets a halted robot resume); a watchdog on
// its own clock would halt on a silent tracker. A person walks from the far corner to a spot
// the arm sweeps, stays there for 15 s, and walks back, while the robot works.
//   cmake -S examples/controller -B build-controller -DCMAKE_PREFIX_PATH=/path/to/prefix
//   cmake --build build-controller && build-controller/controller    # from the project root
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "api/work_cell.hpp"

int main() {
  const char* abstraction =
      std::filesystem::exists("shoe-5cm.hra") ? "shoe-5cm.hra" : "examples/motion-model-0.33.json";
  auto loaded = hrisk::WorkCell::load("examples/shoe-cell.yaml", abstraction);
  for (const auto& w : loaded.warnings) std::fprintf(stderr, "%s\n", w.c_str());
  if (!loaded) {
    for (const auto& e : loaded.errors) std::fprintf(stderr, "%s\n", e.c_str());
    return 1;
  }
  const hrisk::WorkCell& cell = *loaded.cell;
  hrisk::Monitor monitor = cell.monitor();
  const double dt = cell.dt(), stop_time = 1.0, resume_time = 0.5;

  // The robot as its drives would report it: where it is on its program, how fast it goes.
  hrisk::workcell::RobotInput robot{hrisk::workcell::RobotMode::running, 0.0, 1.0, {}};
  std::size_t halts = 0, gos = 0;
  for (int k = 0; k < 75; ++k) {
    const double t = k * dt;  // the tracker's clock (the controller's own would do)
    // The person: from (6, 5) to (1.29, 2.21) beside the base at (2, 1.5) in 15 ticks, 45 ticks
    // there, 15 back.
    const double u = k < 15 ? k / 15.0 : k < 60 ? 1.0 : std::max(0.0, (75 - k) / 15.0);
    const double x = 6.0 - 4.71 * u, y = 5.0 - 2.79 * u;
    hrisk::InputLine line;
    line.t = t;
    line.kind = hrisk::InputLine::Kind::robot;
    line.robot = {t, robot};
    (void)monitor.feed(line, t);
    line.kind = hrisk::InputLine::Kind::sample;
    line.sample = {t, "worker", x, y};
    (void)monitor.feed(line, t);
    line.kind = hrisk::InputLine::Kind::end;
    std::optional<hrisk::TickDecision> decided;
    for (auto& d : monitor.feed(line, t)) decided = std::move(d);
    if (!decided) return 1;
    const bool halt = decided->halt;
    (halt ? halts : gos) += 1;
    std::printf("t=%5.2f  worker (%.2f, %.2f)  robot %-8s rate %.2f plan %.2f s  ->  %s%s%s\n", t,
                x, y, hrisk::workcell::to_string(robot.mode), robot.rate, robot.plan_time,
                halt ? "HALT" : "GO", halt ? ": " : "", decided->reason.c_str());
    // Act on it over the next period: brake on a HALT, resume on a GO.
    using Mode = hrisk::workcell::RobotMode;
    const double rate0 = robot.rate;
    if (halt) {
      robot.rate = std::max(0.0, robot.rate - dt / stop_time);
      robot.mode = Mode::braking;
    } else if (robot.mode != Mode::running) {
      robot.rate = std::min(1.0, robot.rate + dt / resume_time);
      robot.mode = robot.rate >= 1.0 ? Mode::running : Mode::resuming;
    }
    robot.plan_time += 0.5 * (rate0 + robot.rate) * dt;
  }
  std::printf("%zu HALT, %zu GO\n", halts, gos);
  return halts > 0 && gos > 0 ? 0 : 2;
}
