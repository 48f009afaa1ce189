// hrisk_generate_dtmc: writes the benchmarks' random DTMCs (bench/generate_random_dtmc.hpp) as
// PRISM explicit files, so that hrisk and PRISM can be run on the same files.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench/generate_random_dtmc.hpp"

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr,
                 "usage: %s DIR STEM STATES PER_STATE [BAD_FRACTION=0.01] [SEED=1] "
                 "[GOAL_FRACTION=0]\n",
                 argv[0]);
    return 2;
  }
  const auto states = std::strtoul(argv[3], nullptr, 10);
  const auto per_state = std::strtoul(argv[4], nullptr, 10);
  const double bad = argc > 5 ? std::strtod(argv[5], nullptr) : 0.01;
  const auto seed = argc > 6 ? std::strtoull(argv[6], nullptr, 10) : 1ULL;
  const double goal = argc > 7 ? std::strtod(argv[7], nullptr) : 0.0;
  if (states == 0 || states > 0xffffffffUL || per_state == 0 || per_state > states) {
    std::fprintf(stderr, "error: need 1 <= PER_STATE <= STATES < 2^32\n");
    return 2;
  }
  hrisk::bench::generate_random_dtmc(argv[1], argv[2], static_cast<std::uint32_t>(states),
                                     static_cast<std::uint32_t>(per_state), bad, seed, goal);
  return 0;
}
