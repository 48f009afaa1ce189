// The decision latency after a tick's last sample (issue "One decision, as a controller runs
// it": ≤ 1 ms with 20 people at 5 cm): the shipped monitor over the bundled shoe cell at 5 cm,
// 20 people walking in the cell, one tick of samples fed, then the end-of-tick line timed —
// what follows the tracker's last sample until the decision is out (the estimation of every
// track, the rule, the union bound). Each iteration is a new tick of the same walk. Beside the
// mean, the counters give the tick latency's quantiles, in wall-clock time (p50_us, p99_us,
// max_us) and in the thread's CPU time (cpu_p50_us, cpu_p99_us: what a busy machine does not
// inflate).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "api/cell.hpp"

namespace {

double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}

/// The q-quantile (nearest rank) of `v`, which it sorts.
double quantile(std::vector<double>& v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
  return v[std::min(i, v.size() - 1)];
}

const hrisk::Cell& shoe_cell() {
  static const hrisk::LoadedCell loaded =
      hrisk::load_cell(HRISK_SOURCE_DIR "/examples/shoe-cell.yaml",
                       HRISK_SOURCE_DIR "/examples/motion-model-0.33.json");
  if (!loaded) throw std::runtime_error(loaded.errors.front());
  return *loaded.cell;
}

void BM_TickDecision(benchmark::State& state) {
  const hrisk::Cell& cell = shoe_cell();
  const auto people = static_cast<std::size_t>(state.range(0));
  const double dt = cell.scenario.dt;
  hrisk::MonitorOptions options;
  options.tick_timeout = -1;
  options.decision.deadline_ms = -1;
  hrisk::Monitor monitor(*cell.rule, options);
  // People on straight walks through the cell (0.4-1.4 m/s), 0.8-3 m from the base.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  struct Walker {
    double x, y, vx, vy;
  };
  std::vector<Walker> walkers;
  const auto base = cell.scenario.robot.base;
  for (std::size_t i = 0; i < people; ++i) {
    const double r = 0.8 + 2.2 * u(rng), a = 2 * M_PI * u(rng);
    const double s = 0.4 + u(rng), h = 2 * M_PI * u(rng);
    walkers.push_back(
        {base.x() + r * std::cos(a), base.y() + r * std::sin(a), s * std::cos(h), s * std::sin(h)});
  }
  std::size_t k = 0, halts = 0, ticks = 0;
  double plan_time = 0;
  std::vector<std::string> lines;
  std::vector<double> wall_us, cpu_us;
  for (auto _ : state) {
    state.PauseTiming();
    const double t = static_cast<double>(k) * dt;
    // A fresh walk every 40 ticks, so that the people stay in the cell.
    const double walked = static_cast<double>(k % 40) * dt;
    lines.clear();
    hrisk::workcell::RobotInput robot{hrisk::RobotMode::running, std::fmod(plan_time, 3000), 1, {}};
    lines.push_back(hrisk::workcell::robot_line(t, robot));
    for (std::size_t i = 0; i < people; ++i) {
      const auto& w = walkers[i];
      lines.push_back(hrisk::workcell::sample_line(
          {t, std::to_string(i + 1000 * (k / 40)), w.x + w.vx * walked, w.y + w.vy * walked}));
    }
    std::size_t ln = 0;
    for (const auto& l : lines) benchmark::DoNotOptimize(monitor.feed(l, ++ln, t));
    const std::string end = hrisk::workcell::end_line(t);
    state.ResumeTiming();
    const auto w0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_us();
    const auto d = monitor.feed(end, ++ln, t);
    const double c1 = thread_cpu_us();
    const auto w1 = std::chrono::steady_clock::now();
    state.PauseTiming();
    wall_us.push_back(std::chrono::duration<double, std::micro>(w1 - w0).count());
    cpu_us.push_back(c1 - c0);
    for (const auto& x : d) {
      halts += x.halt;
      ++ticks;
    }
    ++k;
    plan_time += dt;
    state.ResumeTiming();
  }
  state.counters["halt_share"] =
      ticks ? static_cast<double>(halts) / static_cast<double>(ticks) : 0;
  state.counters["p50_us"] = quantile(wall_us, 0.5);
  state.counters["p99_us"] = quantile(wall_us, 0.99);
  state.counters["max_us"] = wall_us.empty() ? 0 : wall_us.back();  // sorted by quantile()
  state.counters["cpu_p50_us"] = quantile(cpu_us, 0.5);
  state.counters["cpu_p99_us"] = quantile(cpu_us, 0.99);
}
BENCHMARK(BM_TickDecision)->Arg(1)->Arg(20)->Unit(benchmark::kMicrosecond)->Iterations(2000);

}  // namespace

BENCHMARK_MAIN();
