#pragma once

// The storage of an Abstraction (the .hra file's tables), for abstraction_file.cpp, the build
// and the tests. Not installed: an embedder reads an abstraction through Abstraction's lookups.

#include <cstdint>
#include <span>
#include <vector>

#include "abstraction/kernel.hpp"

namespace hrisk::abstraction {

/// Owned tables (built, or copied from a file).
struct Abstraction::Tables {
  std::vector<std::int32_t> kernel_of;  ///< (v0 index * num_pdfs + pdf) -> kernel id or -1
  std::vector<std::uint64_t> offsets;   ///< kernel id -> first successor; size kernels + 1
  std::vector<double> epsilon;
  std::vector<double> error;
  std::vector<StoredSuccessor> successors;
};

/// Views into tables owned elsewhere (a memory-mapped file), kept alive by `owner`.
struct Abstraction::Views {
  std::span<const std::int32_t> kernel_of;
  std::span<const std::uint64_t> offsets;
  std::span<const double> epsilon;
  std::span<const double> error;
  std::span<const StoredSuccessor> successors;
};

/// The tables in place (no copy).
inline Abstraction::Views Abstraction::views() const {
  return {kernel_of_, offsets_, epsilon_, error_, successors_};
}

}  // namespace hrisk::abstraction
