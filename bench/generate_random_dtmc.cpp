#include "bench/generate_random_dtmc.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <string>
#include <vector>

#include "tests/support/splitmix64.hpp"

namespace hrisk::bench {

using hrisk::testing::SplitMix64;

void generate_random_dtmc(const std::filesystem::path& dir, const std::string& stem,
                          std::uint32_t states, std::uint32_t per_state, double bad_fraction,
                          std::uint64_t seed, double goal_fraction) {
  std::filesystem::create_directories(dir);
  SplitMix64 rng{seed};
  std::ofstream tra(dir / (stem + ".tra"), std::ios::binary);
  tra << states << " " << static_cast<std::uint64_t>(states) * per_state << "\n";
  std::string line;
  std::vector<std::uint32_t> targets(per_state);
  std::vector<double> weights(per_state);
  char buf[32];
  for (std::uint32_t s = 0; s < states; ++s) {
    for (std::uint32_t k = 0; k < per_state; ++k) {
      std::uint32_t t;
      do {
        t = static_cast<std::uint32_t>(rng.next() % states);
      } while (std::find(targets.begin(), targets.begin() + k, t) != targets.begin() + k);
      targets[k] = t;
      weights[k] = 0.05 + rng.uniform();
    }
    double sum = 0;
    for (double w : weights) sum += w;
    std::sort(targets.begin(), targets.end());
    double rest = 1.0;
    line.clear();
    for (std::uint32_t k = 0; k < per_state; ++k) {
      double p = k + 1 == per_state ? rest : weights[k] / sum;
      rest -= p;
      line += std::to_string(s) + " " + std::to_string(targets[k]) + " ";
      auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, p);
      line.append(buf, ptr);
      line += '\n';
    }
    tra << line;
  }
  std::ofstream lab(dir / (stem + ".lab"), std::ios::binary);
  lab << "0=\"init\" 1=\"deadlock\" 2=\"bad\"" << (goal_fraction > 0 ? " 3=\"goal\"" : "")
      << "\n0: 0\n";
  SplitMix64 goal_rng{seed ^ 0x60a1ULL};  // its own stream: "bad" stays as without goals
  for (std::uint32_t s = 1; s < states; ++s) {
    const bool bad = rng.uniform() < bad_fraction;
    const bool goal = goal_fraction > 0 && goal_rng.uniform() < goal_fraction;
    if (bad)
      lab << s << ": 2\n";
    else if (goal)
      lab << s << ": 3\n";
  }
}

}  // namespace hrisk::bench
