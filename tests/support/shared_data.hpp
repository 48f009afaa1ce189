#pragma once
// The shared material beside the project (../shared: PRISM's reference models, the ETH/UCY
// trajectories) is not in the repository. A test that needs it skips with a message where it
// is absent — and fails in CI, where it must be there: .ci/run sets HRISK_REQUIRE_SHARED=1, so
// that a missing or misplaced folder cannot turn the cross-validation into silent skips.

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace hrisk::testing {

/// Whether the environment requires the shared material (HRISK_REQUIRE_SHARED set, not "0").
inline bool shared_required() {
  const char* v = std::getenv("HRISK_REQUIRE_SHARED");
  return v != nullptr && *v != '\0' && std::strcmp(v, "0") != 0;
}

}  // namespace hrisk::testing

/// Ends the test when `where` (shared material) is absent: skipped with `what` in the message,
/// or failed where HRISK_REQUIRE_SHARED is set. In a void function or a fixture's SetUp.
#define HRISK_NEEDS_SHARED(where, what)                                               \
  do {                                                                                \
    const std::filesystem::path hrisk_needed_{where};                                 \
    if (!std::filesystem::exists(hrisk_needed_)) {                                    \
      if (::hrisk::testing::shared_required())                                        \
        FAIL() << hrisk_needed_ << " is absent (" << (what)                           \
               << "); HRISK_REQUIRE_SHARED is set, so this is a failure, not a skip"; \
      GTEST_SKIP() << hrisk_needed_ << " is absent: " << (what);                      \
    }                                                                                 \
  } while (0)
