#pragma once
// One parallel loop for the whole tree (the abstraction's kernels, the working-day study).

#include <cstddef>
#include <functional>
#include <string_view>

namespace hrisk::base {

/// Called with (items done, items in all) after each item, one call at a time.
using Progress = std::function<void(std::size_t done, std::size_t total)>;

/// How a long library computation reports where it is: (the stage, e.g. "kernels"; items of
/// the stage done; items of the stage in all), one call at a time, from any thread. The
/// library never draws anything itself: the caller decides (the CLI draws a bar on a
/// terminal, cli/progress_bar.hpp). Empty: nothing reported.
using StageProgress =
    std::function<void(std::string_view stage, std::size_t done, std::size_t total)>;

/// Runs f(i) for every i in [0, n) on `threads` threads (0: the hardware's), items handed out
/// one at a time. The first exception thrown by any f(i) stops the handing out and is rethrown
/// here once every thread has finished its current item; it never terminates the process.
void parallel_for(std::size_t n, unsigned threads, const std::function<void(std::size_t)>& f,
                  const Progress& progress = {});

}  // namespace hrisk::base
