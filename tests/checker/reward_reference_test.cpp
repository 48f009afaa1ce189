// Rewards and steady state against PRISM: every property of
// tests/checker/data/prism-rewards/NAME/NAME.props, checked on the files PRISM exported (with
// its .srew/.trew reward files), against expected.json. Where PRISM's exact engine gave a
// rational, the value must be within 1e-9 of it and inside the certified interval (the
// certificate is checked, not only the value); elsewhere within 1e-9 relative of PRISM's
// explicit engine (PRISM's own iterative error there reaches 2e-9 absolute on values ~100,
// see the data's README). Infinity and booleans exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "models/prism_explicit.hpp"
#include "tests/support/check_text.hpp"

namespace hrisk::checker {
namespace {

const std::filesystem::path kData =
    std::filesystem::path(HRISK_SOURCE_DIR) / "tests" / "checker" / "data" / "prism-rewards";

class PrismRewardReference : public ::testing::TestWithParam<const char*> {};

TEST_P(PrismRewardReference, AgreesWithPrism) {
  const std::string name = GetParam();
  const auto folder = kData / name;
  auto loaded = models::load_prism_explicit(models::sibling_paths(folder / (name + ".tra")));
  ASSERT_TRUE(loaded.model) << (loaded.issues.empty() ? "" : models::format(loaded.issues[0]));
  const auto& model = *loaded.model;
  ASSERT_FALSE(model.rewards().empty() && name != "birth_death") << "no reward files read";
  std::ifstream in(folder / "expected.json");
  const auto expected = nlohmann::json::parse(in);
  ASSERT_GT(expected.size(), 5u);
  // expected.json answers every property of NAME.props, in order, no more and no fewer.
  {
    std::ifstream props(folder / (name + ".props"));
    std::stringstream text;
    text << props.rdbuf();
    const auto properties = testing::resolve(text.str(), model);
    ASSERT_EQ(properties.size(), expected.size());
    for (std::size_t i = 0; i < properties.size(); ++i)
      EXPECT_EQ(expected[i]["index"].get<std::size_t>(), i + 1) << properties[i].text;
  }
  for (const auto& e : expected) {
    const std::string property = e["property"];
    SCOPED_TRACE(name + ": " + property);
    for (auto method : {SolverOptions::Method::automatic, SolverOptions::Method::gauss_seidel}) {
      CheckOptions options;
      options.solver.method = method;
      auto r = testing::check_text(property, model, nullptr, options);
      ASSERT_TRUE(r.error.empty()) << r.error;
      const auto& v = e["value"];
      if (v.is_boolean()) {
        EXPECT_TRUE(r.boolean);
        // An exact value on the bound (R<=25 for 25 expected steps) cannot be decided in
        // floating point: the result must say so, and then either verdict is honest.
        if (!r.verdict_unproved) {
          EXPECT_EQ(r.value != 0, v.get<bool>());
        }
        if (name == "gambler" && property == "R<=25 [ F \"end\" ]") {
          EXPECT_TRUE(r.verdict_unproved);
        }
      } else if (v.is_string()) {
        ASSERT_EQ(v.get<std::string>(), "Infinity");
        EXPECT_EQ(r.value, std::numeric_limits<double>::infinity());
      } else if (e.contains("exact_decimal") && e["exact_decimal"].is_number()) {
        const double exact = e["exact_decimal"];
        EXPECT_NEAR(r.value, exact, 1e-9);
        if (r.error_bound) {
          EXPECT_LE(std::abs(r.value - exact), *r.error_bound + 1e-13);
        }
      } else {
        const double prism = v;
        EXPECT_NEAR(r.value, prism, 1e-9 * std::max(1.0, std::abs(prism)));
      }
    }
  }
}

TEST(ExampleFiles, DieRewardsGivesItsResultLines) {
  const auto examples = std::filesystem::path(HRISK_SOURCE_DIR) / "examples";
  auto loaded = models::load_prism_explicit(models::sibling_paths(examples / "die.tra"));
  ASSERT_TRUE(loaded.model);
  std::ifstream in(examples / "die-rewards.pctl");
  std::stringstream text;
  text << in.rdbuf();
  auto properties = testing::resolve(text.str(), *loaded.model);
  // The RESULT lines, in order.
  std::vector<std::string> results;
  std::istringstream lines(text.str());
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("// RESULT: ", 0) == 0) results.push_back(line.substr(11));
  ASSERT_EQ(properties.size(), results.size());
  ASSERT_EQ(properties.size(), 5u);
  for (std::size_t i = 0; i < properties.size(); ++i) {
    SCOPED_TRACE(properties[i].text);
    auto r = check(*loaded.model, *properties[i].expr);
    ASSERT_EQ(r.error, "");
    const double expected =
        results[i] == "Infinity" ? std::numeric_limits<double>::infinity() : std::stod(results[i]);
    if (std::isinf(expected))
      EXPECT_EQ(r.value, expected);
    else
      EXPECT_NEAR(r.value, expected, 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(Prism, PrismRewardReference,
                         ::testing::Values("die", "gambler", "gambler_p04", "birth_death",
                                           "multi_bscc", "random"));

}  // namespace
}  // namespace hrisk::checker
