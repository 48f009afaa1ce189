// Every ```pctl block of docs/property-language.md must parse and check without a
// diagnostic against testing::test_signature(), so the reference cannot rot. So must every
// ~~~pctl block: the examples with R and S operators, which tests/checker/doc_examples_test.cpp
// does not run through the checker (its grid model has no reward structures).

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "lang/check.hpp"
#include "lang/parse.hpp"
#include "tests/lang/test_signature.hpp"
#include "tests/lang/tree.hpp"

namespace hrisk::lang {
namespace {

struct Block {
  std::size_t line;
  std::string text;
};

std::vector<Block> pctl_blocks(const std::string& markdown) {
  std::vector<Block> blocks;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  std::string fence;  // "```" or "~~~" inside a block, empty outside
  Block current;
  while (pos < markdown.size()) {
    std::size_t end = markdown.find('\n', pos);
    if (end == std::string::npos) end = markdown.size();
    const std::string line = markdown.substr(pos, end - pos);
    ++line_no;
    if (fence.empty() && (line.rfind("```pctl", 0) == 0 || line.rfind("~~~pctl", 0) == 0)) {
      fence = line.substr(0, 3);
      current = Block{line_no + 1, ""};
    } else if (!fence.empty() && line.rfind(fence, 0) == 0) {
      fence.clear();
      blocks.push_back(current);
    } else if (!fence.empty()) {
      current.text += line + "\n";
    }
    pos = end + 1;
  }
  EXPECT_TRUE(fence.empty()) << "unterminated pctl block";
  return blocks;
}

TEST(Docs, EveryPctlExampleParsesAndChecks) {
  const auto path = std::filesystem::path(HRISK_SOURCE_DIR) / "docs" / "property-language.md";
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  const auto blocks = pctl_blocks(testing::read_file(path.string()));
  EXPECT_GE(blocks.size(), 9u);
  EXPECT_TRUE(std::any_of(blocks.begin(), blocks.end(), [](const Block& b) {
    return b.text.find("endrewards") != std::string::npos;
  })) << "the ~~~pctl blocks (R and S) are read too";
  std::size_t properties = 0;
  for (const Block& b : blocks) {
    const std::string name = "property-language.md block at line " + std::to_string(b.line);
    ParseResult p = parse(b.text);
    ASSERT_TRUE(p.file) << properties::format(p.diagnostics, {name, b.text});
    std::vector<ConstOverride> overrides;
    const std::string marker = "// --const ";
    if (b.text.rfind(marker, 0) == 0) {
      std::vector<properties::Diagnostic> od;
      overrides = parse_const_overrides(
          b.text.substr(marker.size(), b.text.find('\n') - marker.size()), od);
      EXPECT_TRUE(od.empty()) << name;
    }
    CheckResult c = check(*p.file, testing::test_signature(), overrides, b.text);
    EXPECT_TRUE(c.diagnostics.empty()) << properties::format(c.diagnostics, {name, b.text});
    properties += c.properties.size();
  }
  EXPECT_GE(properties, 20u);
}

}  // namespace
}  // namespace hrisk::lang
