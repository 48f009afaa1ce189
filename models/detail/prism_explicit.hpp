#pragma once

// The PRISM explicit loader with its tuning knob exposed, for tests.

#include <cstddef>

#include "models/prism_explicit.hpp"

namespace hrisk::models::detail {

/// A `.tra` file longer than this is parsed by two threads (one per half, split at a line
/// boundary); below it, thread start-up costs more than it saves.
inline constexpr std::size_t kParallelParseBytes = std::size_t{16} << 20;

/// load_prism_explicit, parsing the `.tra` with two threads when it is longer than
/// `parallel_bytes` (0: always, which lets tests run every case through both paths).
LoadResult load_prism_explicit(const ExplicitPaths& paths, const BuildOptions& options,
                               std::size_t parallel_bytes);

}  // namespace hrisk::models::detail
