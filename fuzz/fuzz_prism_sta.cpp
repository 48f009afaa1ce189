// Feeds a PRISM .sta file, beside a small valid .tra, to models::load_prism_explicit.
#include <cstdint>

#include "fuzz/fuzz_support.hpp"
#include "fuzz/model_beside.hpp"
#include "models/prism_explicit.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static hrisk::fuzz::MemFile tra("fuzz.tra"), sta("fuzz.sta");
  static const std::string& tra_path = tra.write(hrisk::fuzz::kSmallTra);
  hrisk::models::BuildOptions options;
  options.memory_limit = hrisk::fuzz::kModelMemoryLimit;
  hrisk::models::ExplicitPaths paths;
  paths.tra = tra_path;
  paths.sta = sta.write(hrisk::fuzz::as_text(data, size));
  auto result = hrisk::models::load_prism_explicit(paths, options);
  for (const auto& issue : result.issues) (void)hrisk::models::format(issue);
  return 0;
}
