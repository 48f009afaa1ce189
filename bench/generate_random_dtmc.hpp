#pragma once

#include <cstdint>
#include <filesystem>

namespace hrisk::bench {

/// Writes a reproducible random sparse DTMC in PRISM explicit format (`stem.tra`, `stem.lab`):
/// `states` states, each with `per_state` distinct successors (uniform targets, weights from a
/// seeded 64-bit generator, normalised), and a fraction `bad_fraction` of states labelled "bad".
/// State 0 is initial. Deterministic for a given seed on every platform (own generator).
/// With `goal_fraction` > 0, a further fraction of the states (never "bad" ones, never 0) is
/// labelled "goal", for `!"bad" U "goal"`; the "bad" labels are the same as without it.
void generate_random_dtmc(const std::filesystem::path& dir, const std::string& stem,
                          std::uint32_t states, std::uint32_t per_state, double bad_fraction,
                          std::uint64_t seed, double goal_fraction = 0);

}  // namespace hrisk::bench
