// Feeds a `--const` text to lang::parse_const_overrides, then, as `hrisk check` does, checks
// the names against a property file with undefined constants and lets lang::check evaluate
// the values.
#include <cstdint>
#include <string>

#include "fuzz/fuzz_support.hpp"
#include "lang/check.hpp"
#include "lang/parse.hpp"
#include "properties/diagnostic.hpp"
#include "tests/lang/test_signature.hpp"

namespace {

constexpr std::string_view kProperties =
    "const int m;\n"
    "const double theta;\n"
    "const bool strict;\n"
    "const int k = m + 1;\n"
    "P=? [ F<=m \"bad\" ]\n"
    "P>=theta [ \"goal\" U[m,k] \"bad\" ]\n"
    "filter(forall, strict => x > m)\n";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hrisk;
  static const properties::PropertyFile file = [] {
    auto parsed = lang::parse(kProperties);
    if (!parsed.file) std::abort();
    return *std::move(parsed.file);
  }();
  static const properties::Signature signature = lang::testing::test_signature();
  const std::string text(fuzz::as_text(data, size));
  std::vector<properties::Diagnostic> diagnostics;
  const auto overrides = lang::parse_const_overrides(text, diagnostics);
  (void)properties::format(diagnostics, {"--const", text});
  if (properties::has_errors(diagnostics)) return 0;
  const auto names = lang::check_const_names(file, overrides, "fuzz.pctl");
  (void)properties::format(names, {"--const", text});
  if (properties::has_errors(names)) return 0;
  const auto checked = lang::check(file, signature, overrides, kProperties);
  (void)properties::format(checked.diagnostics, {"fuzz.pctl", std::string(kProperties)});
  return 0;
}
