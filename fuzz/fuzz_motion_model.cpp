// Feeds a motion-model JSON file to abstraction::parse_motion_model; a model that loads is
// written back and must read back.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "abstraction/motion_model_file.hpp"
#include "fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hrisk::abstraction;
  const std::string text(hrisk::fuzz::as_text(data, size));
  auto load = parse_motion_model("fuzz.json", text);
  if (!load.model) return 0;
  const std::string again = motion_model_json(*load.model);
  auto reload = parse_motion_model("fuzz.json (written back)", again);
  if (!reload.model) {
    std::fprintf(stderr, "a model that loaded does not read back: %s\n", reload.error.c_str());
    std::abort();
  }
  return 0;
}
