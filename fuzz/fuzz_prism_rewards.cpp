// Feeds one input as a PRISM state-reward file (.srew) and as a transition-reward file (.trew),
// each beside a small valid .tra, to models::load_prism_explicit.
#include <cstdint>

#include "fuzz/fuzz_support.hpp"
#include "fuzz/model_beside.hpp"
#include "models/prism_explicit.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static hrisk::fuzz::MemFile tra("fuzz.tra"), rew("fuzz.rew");
  static const std::string& tra_path = tra.write(hrisk::fuzz::kSmallTra);
  hrisk::models::BuildOptions options;
  options.memory_limit = hrisk::fuzz::kModelMemoryLimit;
  const std::string& rew_path = rew.write(hrisk::fuzz::as_text(data, size));
  for (bool state : {true, false}) {
    hrisk::models::ExplicitPaths paths;
    paths.tra = tra_path;
    (state ? paths.state_rewards : paths.transition_rewards).push_back(rew_path);
    auto result = hrisk::models::load_prism_explicit(paths, options);
    for (const auto& issue : result.issues) (void)hrisk::models::format(issue);
  }
  return 0;
}
