// HRISK_NEEDS_SHARED: a test whose shared material is absent skips, unless the environment
// requires the material (CI), where it fails.
#include "tests/support/shared_data.hpp"

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

namespace {

constexpr const char* kAbsent = HRISK_SHARED_DIR "/no-such-folder";

/// Sets HRISK_REQUIRE_SHARED to `value` (nullptr: unset) while it lives; restores it after.
class RequireShared {
 public:
  explicit RequireShared(const char* value) {
    if (const char* v = std::getenv("HRISK_REQUIRE_SHARED")) saved_ = v;
    if (value)
      setenv("HRISK_REQUIRE_SHARED", value, 1);
    else
      unsetenv("HRISK_REQUIRE_SHARED");
  }
  ~RequireShared() {
    if (saved_)
      setenv("HRISK_REQUIRE_SHARED", saved_->c_str(), 1);
    else
      unsetenv("HRISK_REQUIRE_SHARED");
  }

 private:
  std::optional<std::string> saved_;
};

void needs_absent() { HRISK_NEEDS_SHARED(kAbsent, "a test of the rule"); }

TEST(SharedData, RequiredAndAbsentIsAFailureNamingThePath) {
  RequireShared on("1");
  EXPECT_TRUE(hrisk::testing::shared_required());
  EXPECT_FATAL_FAILURE(needs_absent(), "no-such-folder\" is absent (a test of the rule)");
}

TEST(SharedData, PresentNeverSkipsOrFails) {
  RequireShared on("1");
  HRISK_NEEDS_SHARED(HRISK_SOURCE_DIR, "the source tree");
  SUCCEED();
}

TEST(SharedData, OnlyANonEmptyValueOtherThanZeroRequiresIt) {
  {
    RequireShared off(nullptr);
    EXPECT_FALSE(hrisk::testing::shared_required());
  }
  {
    RequireShared zero("0");
    EXPECT_FALSE(hrisk::testing::shared_required());
  }
  {
    RequireShared empty("");
    EXPECT_FALSE(hrisk::testing::shared_required());
  }
}

// Not required: the test is skipped. Run by the next test in a child process (a skip ends the
// test that skips, so it cannot observe itself).
TEST(SharedData, DISABLED_NotRequiredAndAbsentSkips) {
  HRISK_NEEDS_SHARED(kAbsent, "a test of the rule");
  ADD_FAILURE() << "not skipped";
}

TEST(SharedData, NotRequiredAndAbsentSkipsWithTheMessage) {
  const std::string cmd = "env -u HRISK_REQUIRE_SHARED /proc/" + std::to_string(getpid()) +
                          "/exe --gtest_also_run_disabled_tests "
                          "--gtest_filter=SharedData.DISABLED_NotRequiredAndAbsentSkips 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buffer[4096];
  while (const std::size_t n = fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
  EXPECT_EQ(pclose(pipe), 0) << out;
  EXPECT_NE(out.find("no-such-folder\" is absent: a test of the rule"), std::string::npos) << out;
  EXPECT_NE(out.find("[  SKIPPED ] 1 test"), std::string::npos) << out;
}

}  // namespace
