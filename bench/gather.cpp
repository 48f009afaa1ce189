// hrisk_bench_gather: the random gather s += x[idx[i]] that dominates a product of a random
// sparse matrix with a vector, timed for vectors x of 1 to 64 MB (16M indices, uniform over
// x, fixed seed), printing nanoseconds per gather: where x stops fitting in the caches, and,
// pinned to one CPU at a time or run on two at once, whether the CPUs are alike and share the
// last-level cache (docs/distributed.md, "Why two ranks do not halve rand1m here").
//
//   taskset -c 0 ./build/bench/hrisk_bench_gather [REPETITIONS=10]
//   taskset -c 0 ./build/bench/hrisk_bench_gather & taskset -c 1 ./build/bench/hrisk_bench_gather
//
// The median of the repetitions is reported; the sum is printed so that the loop is kept.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 10;
  constexpr std::size_t kGathers = std::size_t{1} << 24;
  std::vector<std::uint32_t> idx(kGathers);
  std::printf("x (MB)  ns/gather (median of %d)\n", repetitions);
  for (std::size_t mb : {1, 2, 4, 8, 16, 32, 64}) {
    const std::size_t m = mb << 17;  // doubles
    std::vector<double> x(m);
    for (std::size_t i = 0; i < m; ++i) x[i] = static_cast<double>(i);
    std::mt19937_64 rng(1);
    std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(m - 1));
    for (auto& j : idx) j = pick(rng);
    std::vector<double> ns;
    double sum = 0;
    for (int r = 0; r < repetitions; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      for (std::size_t i = 0; i < kGathers; ++i) sum += x[idx[i]];
      const std::chrono::duration<double, std::nano> dt = std::chrono::steady_clock::now() - t0;
      ns.push_back(dt.count() / static_cast<double>(kGathers));
    }
    std::nth_element(ns.begin(), ns.begin() + static_cast<std::ptrdiff_t>(ns.size() / 2), ns.end());
    std::printf("%6zu  %.2f   (sum %g)\n", mb, ns[ns.size() / 2], sum);
  }
}
