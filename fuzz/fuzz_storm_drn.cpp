// Feeds a Storm DRN file to models::load_storm_drn.
#include <cstdint>

#include "fuzz/fuzz_support.hpp"
#include "models/storm_drn.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static hrisk::fuzz::MemFile drn("fuzz.drn");
  hrisk::models::BuildOptions options;
  options.memory_limit = hrisk::fuzz::kModelMemoryLimit;
  auto result = hrisk::models::load_storm_drn(drn.write(hrisk::fuzz::as_text(data, size)), options);
  for (const auto& issue : result.issues) (void)hrisk::models::format(issue);
  return 0;
}
