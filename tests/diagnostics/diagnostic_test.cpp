// The one error model: one type, one formatter (code-point columns, caret, notes, suggestion),
// one "did you mean" rule — and every input's diagnostics through it.
#include "diagnostics/diagnostic.hpp"

#include <gtest/gtest.h>

#include <string>

#include "api/hrisk.hpp"
#include "workcell/scenario.hpp"

namespace hrisk {
namespace {

TEST(Diagnostic, FormatsLocationCaretSuggestionAndNotes) {
  Diagnostic d{.message = "unknown label \"sx\"",
               .file = "p.pctl",
               .line = 2,
               .column = 8,
               .length = 4,
               .source_line = "P=? [ F \"sx\" ]",
               .suggestion = "six"};
  d.notes.push_back({.severity = Severity::note,
                     .message = "labels are declared here",
                     .file = "m.lab",
                     .line = 1});
  EXPECT_EQ(format(d),
            "p.pctl:2:8: error: unknown label \"sx\"; did you mean 'six'?\n"
            "  P=? [ F \"sx\" ]\n"
            "         ^~~~\n"
            "m.lab:1: note: labels are declared here\n");
  EXPECT_EQ(headline(d), "p.pctl:2:8: error: unknown label \"sx\"; did you mean 'six'?");
  EXPECT_EQ(format(Diagnostic{.message = "no file"}), "error: no file\n");
  EXPECT_EQ(format(Diagnostic{.severity = Severity::warning, .message = "w", .file = "f"}),
            "f: warning: w\n");
}

TEST(Diagnostic, ColumnsAndCaretsCountCodePointsNotBytes) {
  // "ä" is two bytes: the caret under 'x' is at code point 5, byte 6.
  const Source src{"p.pctl", "// ä\nP=? [ x ]\n\"äö\" + y"};
  const auto y = locate(Diagnostic{.span = {static_cast<std::uint32_t>(src.text.size() - 1),
                                            static_cast<std::uint32_t>(src.text.size())},
                                   .message = "unknown y"},
                        src);
  EXPECT_EQ(y.line, 3u);
  EXPECT_EQ(y.column, 8u);
  EXPECT_EQ(format(y), "p.pctl:3:8: error: unknown y\n  \"äö\" + y\n         ^\n");
  EXPECT_EQ(code_point_column("a: ä b", 7), 6u);  // yaml-cpp's byte column 7 is 'b'
  // A scenario error after a non-ASCII key on its line: yaml-cpp's byte column becomes a
  // code-point column, so the caret sits under the value (it used to sit one to the right).
  const auto r = workcell::parse_scenario("grid: {dä: 1, dx: -1, dt: 0.3}\n", "c.yaml");
  std::string all;
  for (const auto& issue : r.issues) all += format(issue);
  EXPECT_NE(all.find("c.yaml:1:19: error: 'grid.dx' must be positive, got -1\n"
                     "  grid: {dä: 1, dx: -1, dt: 0.3}\n"
                     "                    ^\n"),
            std::string::npos)
      << all;
}

TEST(Diagnostic, EchoesAtMost120CodePointsOfALongLineWithTheCaretStillRight) {
  // A 100,000-operand chain echoed its 400 KB line, padded as long again for the caret.
  std::string line;
  for (int i = 0; i < 100'000; ++i) line += i == 0 ? "x" : " & x";
  line += " & 2";
  const std::size_t column = line.size();  // the '2'
  const Diagnostic d{.message = "'&' needs booleans, found int",
                     .file = "p.pctl",
                     .line = 1,
                     .column = column,
                     .source_line = line};
  // The window: 40 code points before the caret, the rest after; "…" where it is cut.
  const std::string shown = line.substr(column - 1 - 40);
  EXPECT_EQ(format(d), "p.pctl:1:" + std::to_string(column) +
                           ": error: '&' needs booleans, found int\n"
                           "  \u2026" +
                           shown + "\n  " + std::string(41, ' ') + "^\n");
  // At the start, cut at the end only; the underline stops before the "…".
  const Diagnostic start{
      .message = "m", .file = "p", .line = 1, .column = 3, .length = 500, .source_line = line};
  EXPECT_EQ(format(start), "p:1:3: error: m\n  " + line.substr(0, 120) + "\u2026\n    ^" +
                               std::string(117, '~') + "\n");
  // In the middle: 40 before, 80 after, both ends cut.
  const Diagnostic middle{
      .message = "m", .file = "p", .line = 1, .column = 1001, .source_line = line};
  EXPECT_EQ(format(middle), "p:1:1001: error: m\n  \u2026" + line.substr(960, 120) + "\u2026\n  " +
                                std::string(41, ' ') + "^\n");
}

TEST(Diagnostic, PrintsAtMostTenNotes) {
  Diagnostic d{.message = "m", .file = "p"};
  for (int i = 0; i < 1000; ++i)
    d.notes.push_back({.severity = Severity::note, .message = "n", .file = "p"});
  std::string expected = "p: error: m\n";
  for (int i = 0; i < 10; ++i) expected += "p: note: n\n";
  EXPECT_EQ(format(d), expected + "note: 990 more notes not shown\n");
}

TEST(Diagnostic, ALeadingByteOrderMarkIsNeitherAColumnNorEchoed) {
  const Source src{"p.pctl", "\xEF\xBB\xBFP=? [ y ]\n"};
  const auto y = locate(Diagnostic{.span = {9, 10}, .message = "unknown y"}, src);
  EXPECT_EQ(format(y), "p.pctl:1:7: error: unknown y\n  P=? [ y ]\n        ^\n");
}

TEST(Diagnostic, OneDidYouMeanRuleForEveryName) {
  const std::vector<std::string> names{"plan", "go_commitment", "relative_speed"};
  EXPECT_EQ(nearest_name("plna", names), "plan");
  EXPECT_EQ(nearest_name("relativ_sped", names), "relative_speed");
  EXPECT_EQ(nearest_name("xyz", names), std::nullopt);
  EXPECT_EQ(nearest_name("p", {"q"}), std::nullopt);  // one letter is not a typo of another
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
}

TEST(Diagnostic, TheFacadeReturnsDiagnosticsAsDataWithTheirNotes) {
  const auto model = load_dtmc(std::string(HRISK_SOURCE_DIR) + "/examples/die.tra");
  ASSERT_TRUE(model);
  const auto props = parse_properties("\"a\": P=? [ F \"six\" ]\n\"a\": P=? [ F \"done\" ]\n",
                                      *model.dtmc, nullptr, {}, "twice.pctl");
  ASSERT_FALSE(props);
  ASSERT_EQ(props.diagnostics.size(), 1u);
  const Diagnostic& d = props.diagnostics[0];
  EXPECT_EQ(d.file, "twice.pctl");
  EXPECT_EQ(d.line, 2u);
  ASSERT_EQ(d.notes.size(), 1u) << format(d);
  EXPECT_EQ(d.notes[0].severity, Severity::note);
  EXPECT_EQ(d.notes[0].line, 1u);
  ASSERT_EQ(props.errors.size(), 1u);
  EXPECT_NE(props.errors[0].find("note: previous property named \"a\" is here"), std::string::npos)
      << props.errors[0];
  const auto missing = load_dtmc("/nonexistent/m.tra");
  ASSERT_FALSE(missing);
  ASSERT_FALSE(missing.diagnostics.empty());
  EXPECT_EQ(missing.diagnostics[0].file, "/nonexistent/m.tra");
}

}  // namespace
}  // namespace hrisk
