// Latency of one collision prediction (p50, p99, max) over 10,000 human states taken from
// the real ETH/UCY trajectories, placed around the bundled shoe cell, for each abstraction
// found (Δx = 10, 5, 2 cm), with and without early exit; and the backward all-states method
// (bounded until on the exported local DTMC) on a subset.
//
// Make the abstractions first (the bench does not build them):
//   for dx in 0.10 0.05 0.02; do build/cli/hrisk abstract examples/motion-model.json
//     --dx $dx --dt 0.33 --out /tmp/hrisk-bench/shoe-$dx.hra; done   (one command line)
//   build/bench/hrisk_bench_predictor
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <tuple>

#include "abstraction/abstraction_file.hpp"
#include "abstraction/kernel_transitions.hpp"
#include "abstraction/load_trajectories.hpp"
#include "abstraction/local_dtmc.hpp"
#include "checker/bounded_until.hpp"
#include "workcell/collision_predictor.hpp"
#include "workcell/robot_environment.hpp"
#include "workcell/scenario.hpp"

namespace {

struct HumanSample {
  double x, y, vx, vy, ax, ay, t0;
};

/// States from the ETH/UCY tracks: finite differences (eq. 1) at the data's 0.4 s, each track
/// rotated randomly and moved so that it passes through a random point of the 4 m x 3 m
/// around the robot's base (the shoe cell's tracker view before it grew to 10 m x 10 m: the
/// same population as the earlier figures, and the hard one, people near the arm).
std::vector<HumanSample> human_samples(const hrisk::workcell::Scenario& scenario,
                                       double plan_duration) {
  hrisk::workcell::Scenario sc = scenario;
  sc.workspace = {sc.robot.base.x() - 2.0, sc.robot.base.x() + 2.0, sc.robot.base.y() - 1.5,
                  sc.robot.base.y() + 1.5};
  const auto dir = std::filesystem::path(HRISK_SHARED_DIR) / "data" / "ethucy";
  std::vector<std::string> files;
  if (std::filesystem::exists(dir))
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.path().extension() == ".txt") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  auto loaded = hrisk::abstraction::load_trajectories(files, {});
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> angle(0, 6.283185307179586), u(0, 1);
  std::vector<HumanSample> out;
  // Each track is placed several times (new rotation and position) until there are 10,000
  // states inside the workspace.
  for (int pass = 0; pass < 8 && out.size() < 10000; ++pass)
    for (const auto& track : loaded.set.tracks) {
      if (track.samples.size() < 3) continue;
      const double c = std::cos(angle(rng)), s = std::sin(angle(rng));
      const double mx = track.samples.front().x, my = track.samples.front().y;
      const double tx = sc.workspace.x_min + u(rng) * (sc.workspace.x_max - sc.workspace.x_min);
      const double ty = sc.workspace.y_min + u(rng) * (sc.workspace.y_max - sc.workspace.y_min);
      const double dt = loaded.set.dt;
      for (std::size_t k = 2; k < track.samples.size(); ++k) {
        auto pos = [&](std::size_t i) {
          const double x = track.samples[i].x - mx, y = track.samples[i].y - my;
          return std::pair{tx + c * x - s * y, ty + s * x + c * y};
        };
        auto [x0, y0] = pos(k - 2);
        auto [x1, y1] = pos(k - 1);
        auto [x2, y2] = pos(k);
        if (!sc.workspace.contains(x2, y2)) continue;
        const double vx = (x2 - x1) / dt, vy = (y2 - y1) / dt;
        out.push_back({x2, y2, vx, vy, (vx - (x1 - x0) / dt) / dt, (vy - (y1 - y0) / dt) / dt,
                       u(rng) * plan_duration});
      }
    }
  std::shuffle(out.begin(), out.end(), rng);
  return out;
}

struct Fixture {
  hrisk::workcell::Scenario scenario;
  hrisk::abstraction::Abstraction abstraction;
  std::unique_ptr<hrisk::abstraction::KernelTransitions> transitions;
  hrisk::workcell::PlanarRobot robot;
  hrisk::workcell::Plan plan;
  std::vector<HumanSample> humans;
};

Fixture* fixture(const std::string& dx) {
  static std::map<std::string, std::unique_ptr<Fixture>> cache;
  if (auto it = cache.find(dx); it != cache.end()) return it->second.get();
  const auto path = "/tmp/hrisk-bench/shoe-" + dx + ".hra";
  auto loaded = hrisk::abstraction::load_abstraction(path);
  auto sc =
      hrisk::workcell::load_scenario(std::string(HRISK_SOURCE_DIR) + "/examples/shoe-cell.yaml");
  if (!loaded.abstraction || !sc.scenario) return cache[dx].get();
  auto f = std::make_unique<Fixture>(
      Fixture{*sc.scenario, std::move(*loaded.abstraction), nullptr, {}, {}, {}});
  f->scenario.dx = f->abstraction.grid().dx();
  f->robot = f->scenario.planar_robot();
  f->plan = hrisk::workcell::realize(f->scenario.program, 1, 3600);
  f->transitions = std::make_unique<hrisk::abstraction::KernelTransitions>(
      f->abstraction, static_cast<int>(f->scenario.steps()));
  f->humans = human_samples(f->scenario, f->plan.duration() - 5);
  if (f->humans.size() > 10000) f->humans.resize(10000);
  return (cache[dx] = std::move(f)).get();
}

void report(benchmark::State& state, std::vector<double>& us) {
  std::sort(us.begin(), us.end());
  if (us.empty()) return;
  state.counters["states"] = static_cast<double>(us.size());
  state.counters["p50_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[us.size() * 99 / 100];
  state.counters["max_us"] = us.back();
}

/// The thread's CPU time in µs: unlike the wall clock, it does not count the time the
/// prediction waits for the core while other work runs on a loaded machine.
double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

/// `go`: the scenario's question (what a GO commits to: m = 5 steps with the brake, swept
/// occupancy, the robot-speed rule); otherwise the paper's (the plan over ceil(0.99 / 0.33) = 3
/// steps at the instants, the relative-speed rule), as before issue 12.
/// `in_step`: the in-step rule (the scenario's default); false gives the end-of-step cells
/// alone, the rule before issue 24, for comparison.
/// `tables`: the in-step tests from tables (PredictorOptions::in_step_tables); false gives
/// the segment-by-segment reference (the same predictions), for comparison.
/// `sigma` > 0: each start is a tracker's estimate with that noise (m per sample and axis),
/// spread over the cells its error allows (workcell::noisy_start, DecisionOptions).
void BM_Predict(benchmark::State& state, std::string dx, bool early_exit, bool go,
                double drop_fraction = 0, bool in_step = true, bool tables = true,
                double sigma = 0) {
  Fixture* f = fixture(dx);
  if (f == nullptr || f->humans.empty()) {
    state.SkipWithError(("no /tmp/hrisk-bench/shoe-" + dx + ".hra or no ETH/UCY data").c_str());
    return;
  }
  hrisk::workcell::PredictorOptions o = hrisk::workcell::predictor_options(f->scenario);
  if (!go) {
    o = {};
    o.steps = hrisk::workcell::horizon_steps(f->scenario.stop_time, f->scenario.dt, 0.01);
    o.relspeed_threshold = f->scenario.relative_speed_threshold;
    o.halt_threshold = f->scenario.halt_threshold;
  }
  o.early_exit = early_exit;
  o.drop_fraction = drop_fraction;
  o.in_step = o.in_step && in_step;
  o.in_step_tables = tables;
  hrisk::workcell::CollisionPredictor predictor(*f->transitions, f->robot, f->plan, o);
  std::vector<double> us, cpu;
  std::vector<std::tuple<double, std::size_t, bool, std::size_t>>
      cost;  // latency, states, halt, steps
  std::size_t halts = 0, touched = 0, refined = 0;
  for (auto _ : state) {
    us.clear();
    cpu.clear();
    cost.clear();
    for (const auto& h : f->humans) {
      const auto cs =
          hrisk::workcell::cell_state_of(*f->transitions, h.x, h.y, h.vx, h.vy, h.ax, h.ay);
      const double c0 = thread_cpu_us();
      const auto t = std::chrono::steady_clock::now();
      const auto p =
          sigma > 0 ? predictor.predict(hrisk::workcell::noisy_start(
                                            *f->transitions, {h.x, h.y, h.vx, h.vy, h.ax, h.ay},
                                            sigma, f->scenario.dt),
                                        h.t0)
                    : predictor.predict(cs, h.t0);
      us.push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t).count());
      cpu.push_back(thread_cpu_us() - c0);
      benchmark::DoNotOptimize(p.bad);
      cost.emplace_back(us.back(), p.states_touched, p.halt, p.steps_run);
      halts += p.halt;
      refined += p.refined;
      touched += p.states_touched;
    }
  }
  report(state, us);
  std::sort(cpu.begin(), cpu.end());
  if (!cpu.empty()) state.counters["p99_cpu_us"] = cpu[cpu.size() * 99 / 100];
  // What the slowest 1 % cost: they set the p99.
  std::sort(cost.begin(), cost.end());
  double slow_states = 0, slow_halts = 0;
  const std::size_t first_slow = cost.size() * 99 / 100;
  for (std::size_t i = first_slow; i < cost.size(); ++i) {
    slow_states += static_cast<double>(std::get<1>(cost[i]));
    slow_halts += std::get<2>(cost[i]);
  }
  if (cost.size() > first_slow) {
    const auto n = static_cast<double>(cost.size() - first_slow);
    state.counters["slowest1pc_states"] = slow_states / n;
    state.counters["slowest1pc_halt_share"] = slow_halts / n;
  }
  state.counters["refined_share"] =
      static_cast<double>(refined) / static_cast<double>(state.iterations() * f->humans.size());
  state.counters["halt_share"] =
      static_cast<double>(halts) / static_cast<double>(state.iterations() * f->humans.size());
  state.counters["mean_states"] =
      static_cast<double>(touched) / static_cast<double>(state.iterations() * f->humans.size());
}

/// PRISM/Storm's way on the same question: backward bounded until over every state of the
/// local DTMC (its construction not timed), for the first 200 states.
void BM_BackwardLocalDtmc(benchmark::State& state, std::string dx) {
  Fixture* f = fixture(dx);
  if (f == nullptr || f->humans.empty()) {
    state.SkipWithError("no abstraction or no ETH/UCY data");
    return;
  }
  const std::size_t m = f->scenario.steps();
  std::vector<double> us;
  for (auto _ : state) {
    us.clear();
    for (std::size_t i = 0; i < std::min<std::size_t>(200, f->humans.size()); ++i) {
      const auto& h = f->humans[i];
      const auto cs =
          hrisk::workcell::cell_state_of(*f->transitions, h.x, h.y, h.vx, h.vy, h.ax, h.ay);
      std::string error;
      auto local = hrisk::abstraction::build_local_dtmc(
          f->abstraction, {cs.px, cs.py, cs.vx, cs.vy, cs.ax, cs.ay}, m, std::nullopt, error);
      if (!local) continue;
      auto env =
          hrisk::workcell::make_robot_environment(f->scenario, f->plan, h.t0, local->dtmc, error);
      if (!env) continue;
      const auto t = std::chrono::steady_clock::now();
      std::vector<hrisk::models::StateSet> bad;
      const std::size_t n = local->dtmc.num_states();
      std::vector<double> moving(n);
      for (std::size_t k = 0; k <= m; ++k) {
        env->evaluate(hrisk::workcell::RobotEnvironment::moving_atom, k, moving);
        hrisk::models::StateSet b(n);
        for (std::size_t s = 0; s < n; ++s) b[s] = moving[s] != 0;
        bad.push_back(std::move(b));
      }
      auto x =
          hrisk::checker::bounded_until(local->dtmc.transitions(), hrisk::models::StateSet(n, true),
                                        hrisk::checker::StepSets::per_step(bad), 0, m);
      us.push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t).count());
      benchmark::DoNotOptimize(x.data());
    }
  }
  report(state, us);
}

}  // namespace

BENCHMARK_CAPTURE(BM_Predict, dx10_go_early_exit, "0.10", true, true)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Predict, dx10_go_full, "0.10", false, true)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Predict, dx10_plan_early_exit, "0.10", true, false)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Predict, dx10_plan_full, "0.10", false, false)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Predict, dx5_go_early_exit, "0.05", true, true)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Predict, dx5_go_cells_only, "0.05", true, true, 0.0, false)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Predict, dx5_go_by_segment, "0.05", true, true, 0.0, true, false)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
// A tracker with 5 cm of noise per sample (DecisionOptions::tracker_sigma).
BENCHMARK_CAPTURE(BM_Predict, dx5_go_noisy5cm, "0.05", true, true, 0.0, true, true, 0.05)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Predict, dx5_go_full, "0.05", false, true)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Predict, dx5_plan_early_exit, "0.05", true, false)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Predict, dx5_plan_full, "0.05", false, false)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Predict, dx2_go_early_exit, "0.02", true, true)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Predict, dx2_go_cells_only, "0.02", true, true, 0.0, false)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Predict, dx2_go_by_segment, "0.02", true, true, 0.0, true, false)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Predict, dx2_go_full, "0.02", false, true)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Predict, dx2_plan_early_exit, "0.02", true, false)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Predict, dx2_plan_full, "0.02", false, false)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
// Finite-state-projection pruning (states below drop_fraction·θ carried in the upper bound,
// an exact re-run when that leaves the verdict open).
BENCHMARK_CAPTURE(BM_Predict, dx5_go_drop1pc, "0.05", true, true, 0.01)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Predict, dx2_go_drop1pc, "0.02", true, true, 0.01)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Predict, dx2_go_drop10pc, "0.02", true, true, 0.1)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BackwardLocalDtmc, dx10, "0.10")->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BackwardLocalDtmc, dx5, "0.05")->Iterations(1)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
