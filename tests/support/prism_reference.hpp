#pragma once

// The shared reference models (../shared/reference/NAME/NAME.{tra,lab,sta,pctl}, exported by
// PRISM) and PRISM's results for them, for the tests that cross-validate an engine against
// PRISM (tests/checker/reference_test.cpp, tests/distributed/distributed_test.cpp). Needs
// HRISK_SHARED_DIR, which those tests' CMakeLists define.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>
#include "tests/support/shared_data.hpp"

namespace hrisk::testing {

/// The models under ../shared/reference/.
inline constexpr const char* kPrismReferenceModels[] = {"dining_crypt", "phil",     "csma",
                                                        "firewire",     "zeroconf", "channel"};

/// The folder of reference model `name` (it may be absent: the tests then skip).
inline std::filesystem::path prism_reference_folder(const std::string& name) {
  return std::filesystem::path(HRISK_SHARED_DIR) / "reference" / name;
}

/// The fixture of a test run on every reference model (::testing::ValuesIn of
/// kPrismReferenceModels): skipped where the model's folder is absent.
class PrismReferenceTest : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override { HRISK_NEEDS_SHARED(folder(), "cannot cross-validate against PRISM"); }
  std::string model_name() const { return GetParam(); }
  std::filesystem::path folder() const { return prism_reference_folder(model_name()); }
  /// The model's file with extension `ext` (".tra", ".pctl", ...).
  std::filesystem::path file(const std::string& ext) const {
    return folder() / (model_name() + ext);
  }
};

/// A property of a PRISM regression file and PRISM's result for it ("true", "false" or a
/// number).
struct PrismExpected {
  std::string property;
  std::string result;
};

/// Splits a PRISM regression file into (property, RESULT) pairs: each property line after
/// the `// RESULT: VALUE` line that gives its result.
inline std::vector<PrismExpected> read_prism_results(const std::filesystem::path& pctl) {
  std::ifstream in(pctl);
  std::vector<PrismExpected> out;
  std::string line, result;
  while (std::getline(in, line)) {
    if (line.rfind("// RESULT:", 0) == 0) {
      result = line.substr(10);
      result.erase(0, result.find_first_not_of(' '));
    } else if (!line.empty() && line.rfind("//", 0) != 0) {
      out.push_back({line, result});
      result.clear();
    }
  }
  return out;
}

}  // namespace hrisk::testing
