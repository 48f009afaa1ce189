// Inputs found by the libFuzzer harnesses (fuzz/, docs/reliability.md): each must give a
// located error, quickly, and nothing else.
#include <gtest/gtest.h>

#include <string>

#include "abstraction/motion_model_file.hpp"

namespace hrisk::abstraction {
namespace {

// fuzz_motion_model: a number beyond the range of a double is nlohmann::json's out_of_range,
// not its parse_error, and escaped parse_motion_model (std::terminate).
TEST(FuzzRegression, MotionModelNumberOutOfRangeIsAnError) {
  const MotionModelLoad r = parse_motion_model("m.json", "{\"dt\": -1.781e30812499999999996}");
  EXPECT_FALSE(r.model);
  EXPECT_EQ(r.error,
            "m.json: error: not valid JSON: [json.exception.out_of_range.406] number overflow "
            "parsing '-1.781e30812499999999996'");
}

}  // namespace
}  // namespace hrisk::abstraction
