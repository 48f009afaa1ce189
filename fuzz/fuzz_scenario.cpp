// Feeds a scenario YAML file to workcell::parse_scenario (what load_scenario does after reading
// the file), and formats its issues.
#include <cstdint>
#include <string>

#include "fuzz/fuzz_support.hpp"
#include "workcell/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(hrisk::fuzz::as_text(data, size));
  auto result = hrisk::workcell::parse_scenario(text, "fuzz.yaml");
  for (const auto& issue : result.issues) (void)hrisk::workcell::format(issue);
  if (result.scenario) (void)result.scenario->planar_robot();
  return 0;
}
