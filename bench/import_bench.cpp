// PRISM explicit import of a random sparse DTMC (1,000,000 states, 10 transitions each, a
// 337 MB .tra), against reading the same bytes as `cat FILE > /dev/null` does. The model is
// generated once into $HRISK_BENCH_DIR (default /tmp/hrisk-bench), shared with the checker
// bench; the page cache is warm after the first iteration, so this measures parsing, not
// the disk.
//
//   ./build/bench/hrisk_bench_import --benchmark_min_time=2
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <vector>

#include "bench/generate_random_dtmc.hpp"
#include "models/detail/prism_explicit.hpp"
#include "models/prism_explicit.hpp"

namespace {

constexpr std::uint32_t kStates = 1'000'000;
constexpr std::uint32_t kPerState = 10;

std::filesystem::path bench_dir() {
  const char* env = std::getenv("HRISK_BENCH_DIR");
  return env ? env : "/tmp/hrisk-bench";
}

std::filesystem::path model_path() {
  auto tra = bench_dir() / "random1m.tra";
  if (!std::filesystem::exists(tra))
    hrisk::bench::generate_random_dtmc(bench_dir(), "random1m", kStates, kPerState, 0.01, 20261213);
  return tra;
}

/// The same model with a comment line after the header: the sorted route's second thread
/// cannot count the first half's lines without parsing, so this takes the general route
/// (a counting pass, then a filling pass), as a file with unsorted rows does.
std::filesystem::path general_route_path() {
  auto tra = bench_dir() / "random1m-comment.tra";
  if (!std::filesystem::exists(tra)) {
    std::ifstream in(model_path(), std::ios::binary);
    std::ofstream out(tra, std::ios::binary);
    std::string header;
    std::getline(in, header);
    out << header << "\n# this comment sends the reader down the general route\n" << in.rdbuf();
  }
  return tra;
}

void set_counters(benchmark::State& state, const std::filesystem::path& tra) {
  const auto bytes = std::filesystem::file_size(tra);
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
  state.counters["MB"] = static_cast<double>(bytes) / 1e6;
  state.counters["transitions"] = static_cast<double>(kStates) * kPerState;
}

void import(benchmark::State& state, const std::filesystem::path& tra, std::size_t parallel) {
  hrisk::models::ExplicitPaths paths{tra, std::nullopt, std::nullopt};
  for (auto _ : state) {
    auto r = hrisk::models::detail::load_prism_explicit(paths, {}, parallel);
    if (!r.model) state.SkipWithError("the model does not load");
    benchmark::DoNotOptimize(r.model);
  }
  set_counters(state, tra);
}

void BM_ImportTra(benchmark::State& state) {
  import(state, model_path(), hrisk::models::detail::kParallelParseBytes);
}
BENCHMARK(BM_ImportTra)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ImportTraOneThread(benchmark::State& state) {
  import(state, model_path(), std::numeric_limits<std::size_t>::max());
}
BENCHMARK(BM_ImportTraOneThread)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ImportTraGeneralRoute(benchmark::State& state) {
  import(state, general_route_path(), hrisk::models::detail::kParallelParseBytes);
}
BENCHMARK(BM_ImportTraGeneralRoute)->Unit(benchmark::kMillisecond)->UseRealTime();

/// What `cat FILE > /dev/null` does: read() into a 128 KiB buffer until the end.
void BM_ReadLikeCat(benchmark::State& state) {
  const auto tra = model_path();
  std::vector<char> buffer(128 << 10);
  for (auto _ : state) {
    const int fd = ::open(tra.c_str(), O_RDONLY);
    std::size_t total = 0;
    for (ssize_t got; (got = ::read(fd, buffer.data(), buffer.size())) > 0;)
      total += static_cast<std::size_t>(got);
    ::close(fd);
    benchmark::DoNotOptimize(total);
  }
  set_counters(state, tra);
}
BENCHMARK(BM_ReadLikeCat)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
