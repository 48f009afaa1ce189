// hrisk_bench_triad: the STREAM triad a[i] = b[i] + s * c[i] (McCalpin, "Memory Bandwidth and
// Machine Balance in Current High Performance Computers", IEEE TCCA Newsletter, 1995) on three
// arrays much larger than the caches, on one thread and on two, printing GB/s. It is the
// yardstick of docs/benchmarks.md: a sparse matrix-vector product cannot stream faster than
// the triad does, so the bounded iteration's bytes per second over the one-thread triad's says
// how close to the memory system it runs.
//
//   ./build/bench/hrisk_bench_triad [MB_PER_ARRAY=80] [REPETITIONS=20]
//
// Like STREAM, it counts 24 bytes per element (read b and c, write a) and reports the best and
// the median repetition; a write-allocate cache also reads a, i.e. the hardware moves 32 bytes.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

namespace {

struct Timing {
  double best = 0;    // GB/s of the fastest repetition
  double median = 0;  // GB/s of the median one
};

Timing triad(double* a, const double* b, const double* c, std::size_t n, int threads,
             int repetitions) {
  const double s = 3.0;
  std::vector<double> seconds;
  for (int r = 0; r < repetitions; ++r) {
    const auto start = std::chrono::steady_clock::now();
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::size_t i = 0; i < n; ++i) a[i] = b[i] + s * c[i];
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(seconds.begin(), seconds.end());
  const double bytes = 24.0 * static_cast<double>(n);
  return {bytes / seconds.front() * 1e-9, bytes / seconds[seconds.size() / 2] * 1e-9};
}

}  // namespace

int main(int argc, char** argv) {
  const double mb = argc > 1 ? std::strtod(argv[1], nullptr) : 80.0;
  const int repetitions = argc > 2 ? std::atoi(argv[2]) : 20;
  if (mb <= 0 || repetitions <= 0) {
    std::fprintf(stderr, "usage: %s [MB_PER_ARRAY=80] [REPETITIONS=20]\n", argv[0]);
    return 2;
  }
  const auto n = static_cast<std::size_t>(mb * 1e6 / sizeof(double));
  auto a = std::make_unique<double[]>(n);
  auto b = std::make_unique<double[]>(n);
  auto c = std::make_unique<double[]>(n);
  // First touch by the threads that will use the pages (one memory node here, but cheap).
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = 0.0;
    b[i] = 1.0;
    c[i] = 2.0;
  }
  std::printf("triad: 3 arrays of %.0f MB, %d repetitions, 24 bytes per element\n", mb,
              repetitions);
  for (int threads : {1, 2}) {
    const Timing t = triad(a.get(), b.get(), c.get(), n, threads, repetitions);
    std::printf("threads %d: best %.2f GB/s, median %.2f GB/s\n", threads, t.best, t.median);
  }
  // Keeps the stores from being optimised away.
  double check = 0;
  for (std::size_t i = 0; i < n; i += 4096) check += a[i];
  return check == 7.0 * static_cast<double>((n + 4095) / 4096) ? 0 : 1;
}
