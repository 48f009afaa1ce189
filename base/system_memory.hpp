#pragma once
// What the machine has, for the estimates made before large allocations.

#include <cstddef>

namespace hrisk::base {

/// The memory available now (Linux: MemAvailable in /proc/meminfo), bytes; 0 when unknown.
double available_memory();

/// The machine's physical memory, bytes (SIZE_MAX when it cannot be read).
std::size_t physical_memory();

}  // namespace hrisk::base
