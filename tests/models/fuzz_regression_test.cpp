// Inputs found by the libFuzzer harnesses (fuzz/, docs/reliability.md): each must give a
// located error, quickly, and nothing else.
#include <gtest/gtest.h>

#include <string>

#include "models/storm_drn.hpp"
#include "tests/support/temp_dir.hpp"

namespace hrisk::models {
namespace {

using testing::TempDir;

// fuzz_storm_drn: an @nr_states of 7e14 was allocated for (row lines, the builder) before the
// states were read, and aborted with bad_alloc.
TEST(FuzzRegression, DrnStateCountTheFileCannotHoldIsRefusedBeforeAllocating) {
  TempDir dir;
  const auto r = load_storm_drn(dir.write("m.drn",
                                          "@type: DTMC\n@reward_models\ntime cost\n@nr_states\n"
                                          "699999999990000   \n@nr_choices\n3\n@model\n"
                                          "state 0 [0, 1] init\n\taction 0\n\t\t0 : 1\n"));
  ASSERT_FALSE(r.model);
  ASSERT_EQ(r.issues.size(), 1u);
  EXPECT_EQ(r.issues[0].line, 5u);
  EXPECT_EQ(r.issues[0].message,
            "@nr_states is 699999999990000, but the 38 bytes after @model cannot list that many "
            "states (truncated file?)");
}

}  // namespace
}  // namespace hrisk::models
