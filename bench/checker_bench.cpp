// Load time and P=? [ F<=100 "bad" ] on a random sparse DTMC (1,000,000 states, 10
// transitions each, 1 % bad), all states (backward, on 1 and 2 OpenMP threads) and from the
// initial state (forward). The model is generated once into $HRISK_BENCH_DIR (default
// /tmp/hrisk-bench).
//
//   ./build/bench/hrisk_bench_checker --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

// The checker links OpenMP privately; the number of threads is set through its runtime.
#if __has_include(<omp.h>)
#include <omp.h>
#define HRISK_BENCH_OPENMP 1
#endif

#include "bench/generate_random_dtmc.hpp"
#include "checker/bounded_until.hpp"
#include "models/prism_explicit.hpp"

namespace {

constexpr std::uint32_t kStates = 1'000'000;
constexpr std::uint32_t kPerState = 10;

std::filesystem::path model_path() {
  const char* env = std::getenv("HRISK_BENCH_DIR");
  std::filesystem::path dir = env ? env : "/tmp/hrisk-bench";
  auto tra = dir / "random1m.tra";
  if (!std::filesystem::exists(tra))
    hrisk::bench::generate_random_dtmc(dir, "random1m", kStates, kPerState, 0.01, 20261213);
  return tra;
}

const hrisk::models::Dtmc& model() {
  static const hrisk::models::Dtmc m = [] {
    auto r = hrisk::models::load_prism_explicit(hrisk::models::sibling_paths(model_path()));
    if (!r.model) std::abort();
    return std::move(*r.model);
  }();
  return m;
}

void BM_LoadTra(benchmark::State& state) {
  auto paths = hrisk::models::sibling_paths(model_path());
  for (auto _ : state) {
    auto r = hrisk::models::load_prism_explicit(paths);
    benchmark::DoNotOptimize(r.model);
  }
  state.counters["transitions"] = static_cast<double>(kStates) * kPerState;
  state.counters["MB"] = static_cast<double>(std::filesystem::file_size(paths.tra)) / 1e6;
}
BENCHMARK(BM_LoadTra)->Unit(benchmark::kMillisecond);

// Arguments: the bound k, the number of threads.
void BM_BoundedBackwardAllStates(benchmark::State& state) {
  const auto& m = model();
  hrisk::models::StateSet all(m.num_states(), true);
#ifdef HRISK_BENCH_OPENMP
  const int saved = omp_get_max_threads();
  omp_set_num_threads(static_cast<int>(state.range(1)));
#endif
  for (auto _ : state) {
    auto x = hrisk::checker::bounded_until(m.transitions(), all, *m.find_label("bad"), 0,
                                           static_cast<std::size_t>(state.range(0)));
    benchmark::DoNotOptimize(x.data());
  }
#ifdef HRISK_BENCH_OPENMP
  omp_set_num_threads(saved);
#endif
  // Bytes one product moves at the least, counted as STREAM counts (no write-allocate): per
  // non-zero its value and column (12 B); per active row its row pointer and its entry in the
  // list of active rows (8 B) and the write of y (8 B); x once (8 B per state), if the gathered
  // entries stay in the cache. The setup (finding the active rows) is in the time, too: the
  // difference between k = 200 and k = 100 is the time of 100 products alone.
  const double nnz = static_cast<double>(m.transitions().nonZeros());
  const double n = static_cast<double>(m.num_states());
  state.counters["GB/s"] =
      benchmark::Counter((12 * nnz + 24 * n) * static_cast<double>(state.range(0)) * 1e-9,
                         benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_BoundedBackwardAllStates)
    ->Args({100, 1})
    ->Args({100, 2})
    ->Args({200, 1})
    ->Args({200, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_BoundedForwardFromInitial(benchmark::State& state) {
  const auto& m = model();
  hrisk::models::StateSet all(m.num_states(), true);
  std::vector<double> init(m.num_states(), 0.0);
  init[0] = 1.0;
  std::optional<hrisk::checker::Threshold> t;
  if (state.range(1) > 0) t = hrisk::checker::Threshold{hrisk::checker::Threshold::Op::ge, 0.5};
  std::size_t steps = 0;
  for (auto _ : state) {
    auto r = hrisk::checker::forward_bounded_until(m.transitions(), init, all, *m.find_label("bad"),
                                                   static_cast<std::size_t>(state.range(0)), t);
    steps = r.steps;
    benchmark::DoNotOptimize(r.reached);
  }
  state.counters["steps"] = static_cast<double>(steps);
}
// Second argument: 1 = with the threshold P>=0.5 (early exit), 0 = the full value.
BENCHMARK(BM_BoundedForwardFromInitial)
    ->Args({100, 0})
    ->Args({100, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
