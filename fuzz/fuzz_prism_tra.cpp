// Feeds a PRISM explicit .tra file to models::load_prism_explicit.
#include <cstdint>

#include "fuzz/fuzz_support.hpp"
#include "models/prism_explicit.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static hrisk::fuzz::MemFile tra("fuzz.tra");
  hrisk::models::BuildOptions options;
  options.memory_limit = hrisk::fuzz::kModelMemoryLimit;
  // Summing duplicates is a second path through the row builder: take it on one input in two.
  options.sum_duplicates = size % 2 == 1;
  hrisk::models::ExplicitPaths paths;
  paths.tra = tra.write(hrisk::fuzz::as_text(data, size));
  auto result = hrisk::models::load_prism_explicit(paths, options);
  for (const auto& issue : result.issues) (void)hrisk::models::format(issue);
  return 0;
}
