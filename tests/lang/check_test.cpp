#include "lang/check.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <random>
#include <tuple>

#include "lang/parse.hpp"
#include "properties/printer.hpp"
#include "tests/lang/test_signature.hpp"
#include "tests/lang/tree.hpp"

namespace hrisk::lang {
namespace {

using properties::format;
using testing::sexpr;

CheckResult checked(const std::string& text, const std::string& overrides = "") {
  ParseResult p = parse(text);
  EXPECT_TRUE(p.file) << format(p.diagnostics, {"t", text});
  if (!p.file) return {};
  std::vector<properties::Diagnostic> d;
  auto o = parse_const_overrides(overrides, d);
  EXPECT_TRUE(d.empty());
  return check(*p.file, testing::test_signature(), o, text);
}

/// The resolved tree of the only property, or the formatted diagnostics.
std::string resolved(const std::string& text, const std::string& overrides = "") {
  CheckResult r = checked(text, overrides);
  if (!r.diagnostics.empty()) return format(r.diagnostics, {"t", text});
  if (r.properties.empty()) return "no property";
  return sexpr(*r.properties.back().expr);
}

TEST(Check, SubstitutesConstantsFormulasAndLabels) {
  EXPECT_EQ(resolved("const int m = 3; const double v = 0.25;\n"
                     "label \"impact\" = occupied & relspeed > v;\n"
                     "P>=0.05 [ F<=m \"impact\" ]"),
            "(P>=0.05 (F<=3 (& occupied (> relspeed 0.25))))");
  EXPECT_EQ(resolved("const int k = 2; const int m = k * 3 + 1; formula f = x + m;\n"
                     "label \"l\" = f > y; P=? [ \"l\" U[k, m] \"goal\" ]"),
            "(P=? (U[2,7] (> (+ x 7) y) \"goal\"))");
  EXPECT_EQ(resolved("formula a = x > 1; formula b = a & y < 2; P=? [ X b ]"),
            "(P=? (X (& (> x 1) (< y 2))))");
  EXPECT_EQ(resolved("const double t = 1/4; P<t [ F \"bad\" ]"), "(P<0.25 (F \"bad\"))");
  EXPECT_EQ(resolved("const int p = 1; P>=p [ F \"bad\" ]"), "(P>=1.0 (F \"bad\"))");
  EXPECT_EQ(resolved("filter(forall, P>=1 [ F \"goal\" ], \"init\" & x = 0)"),
            "(filter(forall (P>=1.0 (F \"goal\")) (& \"init\" (= x 0)))");
  EXPECT_EQ(resolved("P=? [ F speed >= 0.5 * max(1, 2) & !\"deadlock\" ]"),
            "(P=? (F (& (>= speed 1.0) (! \"deadlock\"))))");
}

TEST(Check, ResolvedTreeInvariants) {
  CheckResult r = checked("const int m = 2; P=? [ F<=m+1 x > m ]");
  ASSERT_EQ(r.properties.size(), 1u);
  const auto& prob = std::get<properties::ProbOp>(r.properties[0].expr->node);
  EXPECT_EQ(prob.bound, nullptr);
  const auto& bound = std::get<properties::Literal>(prob.path->bound.upper->node);
  EXPECT_EQ(std::get<std::int64_t>(bound.value), 3);
  const auto& gt = std::get<properties::Binary>(prob.path->rhs->node);
  EXPECT_EQ(std::get<properties::Identifier>(gt.lhs->node).kind, properties::NameKind::variable);
  EXPECT_FALSE(r.properties[0].time_varying);
  EXPECT_EQ(r.properties[0].text, "P=? [ F<=m+1 x > m ]");

  CheckResult b = checked("P>=1 [ F occupied ]");
  ASSERT_EQ(b.properties.size(), 1u);
  const auto& pb = std::get<properties::ProbOp>(b.properties[0].expr->node);
  EXPECT_EQ(std::get<double>(std::get<properties::Literal>(pb.bound->node).value), 1.0);
  EXPECT_EQ(std::get<properties::Identifier>(pb.path->rhs->node).kind, properties::NameKind::atom);
  EXPECT_TRUE(b.properties[0].time_varying);
}

TEST(Check, TimeVaryingThroughLabelsAndFormulas) {
  CheckResult r = checked(
      "label \"near\" = dist < 0.5; formula fast = relspeed > 1;\n"
      "\"a\": P=? [ F \"near\" ]\n\"b\": P=? [ F fast ]\n\"c\": P=? [ F \"bad\" ]\n"
      "\"d\": P=? [ F P>0.5 [ F \"bad\" ] & occupied ]");
  ASSERT_EQ(r.properties.size(), 4u);
  EXPECT_TRUE(r.properties[0].time_varying);
  EXPECT_TRUE(r.properties[1].time_varying);
  EXPECT_FALSE(r.properties[2].time_varying);
  EXPECT_TRUE(r.properties[3].time_varying);  // the inner P is static: allowed
  EXPECT_EQ(r.properties[0].name, "a");
}

TEST(Check, Overrides) {
  EXPECT_EQ(resolved("const int m; const double t; P>t [ F<=m \"bad\" ]", "m=4, t=0.5"),
            "(P>0.5 (F<=4 \"bad\"))");
  EXPECT_EQ(resolved("const double t; const bool b; P=? [ F b & x > t ]", "t=3,b=false"),
            "(P=? (F (& false (> x 3.0))))");
  EXPECT_EQ(resolved("const int m = 3; P=? [ F<=m \"bad\" ]", "m=4"),
            "t:1:11: error: constant 'm' is defined in the file; it cannot also be given with "
            "--const\n"
            "  const int m = 3; P=? [ F<=m \"bad\" ]\n"
            "            ^\n");
}

TEST(Check, ParseConstOverrides) {
  std::vector<properties::Diagnostic> d;
  auto o = parse_const_overrides(" m = 3 ,theta=0.05", d);
  EXPECT_TRUE(d.empty());
  ASSERT_EQ(o.size(), 2u);
  EXPECT_EQ(o[0].name, "m");
  EXPECT_EQ(o[0].value, "3");
  EXPECT_EQ(o[1].name, "theta");
  EXPECT_EQ(o[1].value, "0.05");
  EXPECT_TRUE(parse_const_overrides("", d).empty());
  EXPECT_TRUE(d.empty());

  const std::string bad = "m=3,k,=2,m=4,v=";
  parse_const_overrides(bad, d);
  EXPECT_EQ(format(d, {"--const", bad}),
            "--const:1:5: error: expected NAME=VALUE, but there is no '='\n"
            "  m=3,k,=2,m=4,v=\n"
            "      ^\n"
            "--const:1:7: error: expected a constant name before '='\n"
            "  m=3,k,=2,m=4,v=\n"
            "        ^\n"
            "--const:1:10: error: constant 'm' is given twice\n"
            "  m=3,k,=2,m=4,v=\n"
            "           ^~~\n"
            "--const:1:14: error: expected a value after '='\n"
            "  m=3,k,=2,m=4,v=\n"
            "               ^~\n");
}

TEST(Check, TypesOfOperators) {
  EXPECT_EQ(resolved("filter(count, x > 1)"), "(filter(count (> x 1))");
  EXPECT_EQ(resolved("filter(avg, P=? [ F \"bad\" ], x > 1)"),
            "(filter(avg (P=? (F \"bad\")) (> x 1))");
  EXPECT_NE(resolved("filter(forall, P=? [ F \"bad\" ])").find("needs a Boolean property"),
            std::string::npos);
  EXPECT_NE(resolved("filter(min, x > 1)").find("needs a numeric property"), std::string::npos);
  EXPECT_NE(resolved("P=? [ F x ]").find("must be a Boolean state formula"), std::string::npos);
  EXPECT_NE(resolved("x = true").find("cannot compare an int with a Boolean"), std::string::npos);
  EXPECT_NE(resolved("abs(x, y) > 1").find("abs takes exactly one argument"), std::string::npos);
  EXPECT_NE(resolved("const int c = x; c > 1").find("must be a constant expression"),
            std::string::npos);
  EXPECT_NE(resolved("const int a = b; const int b = 1; a > 1").find("used before"),
            std::string::npos);
  EXPECT_NE(resolved("P=? [ F<=x \"bad\" ]").find("'x' is a state variable"), std::string::npos);
  EXPECT_NE(resolved("P=? [ F[4,2] \"bad\" ]").find("empty step interval"), std::string::npos);
  EXPECT_EQ(resolved("P=? [ F<0 \"bad\" ]"), "(P=? (F<0 \"bad\"))");
}

/// The RewardOp at the top of the only property.
const properties::RewardOp& reward_of(const CheckResult& r) {
  return std::get<properties::RewardOp>(r.properties.at(0).expr->node);
}

TEST(Check, RewardStructuresResolveByNameIndexAndDefault) {
  // the model's structures: "time", then an unnamed one; then the file's blocks in order
  const std::string blocks =
      "const int c = 2;\n"
      "rewards \"steps\" x > c : c * 2; \"goal\" : speed; endrewards\n"
      "rewards true : 0.5; endrewards\n";
  for (const auto& [op, model_index, items] :
       std::vector<std::tuple<std::string, std::optional<std::size_t>, std::size_t>>{
           {"R=? [ C<=c ]", 0, 0},
           {"R{\"time\"}=? [ C<=c ]", 0, 0},
           {"R{1}=? [ C<=c ]", 0, 0},
           {"R{2}=? [ C<=c ]", 1, 0},
           {"R{3}=? [ C<=c ]", std::nullopt, 2},
           {"R{\"steps\"}=? [ C<=c ]", std::nullopt, 2},
           {"R{4}=? [ C<=c ]", std::nullopt, 1}}) {
    CheckResult r = checked(blocks + op);
    ASSERT_EQ(r.properties.size(), 1u) << op << format(r.diagnostics, {"t", blocks + op});
    const auto& rew = reward_of(r);
    ASSERT_NE(rew.resolved, nullptr) << op;
    EXPECT_EQ(rew.resolved->model_index, model_index) << op;
    EXPECT_EQ(rew.resolved->items.size(), items) << op;
  }
  // the file's items are substituted
  CheckResult r = checked(blocks + "R{\"steps\"}<=c [ I=c+1 ]");
  ASSERT_EQ(r.properties.size(), 1u);
  const auto& rew = reward_of(r);
  EXPECT_EQ(sexpr(*rew.resolved->items[0].guard), "(> x 2)");
  EXPECT_EQ(sexpr(*rew.resolved->items[0].value), "4");
  EXPECT_EQ(sexpr(*rew.resolved->items[1].guard), "\"goal\"");
  EXPECT_EQ(std::get<properties::Identifier>(rew.resolved->items[1].value->node).kind,
            properties::NameKind::variable);
  // bounds are literals: R's real, C's and I's integer
  EXPECT_EQ(std::get<double>(std::get<properties::Literal>(rew.bound->node).value), 2.0);
  EXPECT_EQ(std::get<std::int64_t>(std::get<properties::Literal>(rew.path.bound->node).value), 3);
  EXPECT_FALSE(r.properties[0].time_varying);

  // plain R with no model structure: the file's first block
  ParseResult p = parse(blocks + "R=? [ S ]");
  ASSERT_TRUE(p.file);
  properties::Signature no_rewards = testing::test_signature();
  no_rewards.reward_structures.clear();
  CheckResult f = check(*p.file, no_rewards, {}, blocks + "R=? [ S ]");
  ASSERT_EQ(f.properties.size(), 1u) << format(f.diagnostics, {"t", blocks});
  EXPECT_FALSE(reward_of(f).resolved->model_index);
  EXPECT_EQ(reward_of(f).resolved->items.size(), 2u);
}

TEST(Check, RNeedsARewardStructure) {
  const std::string text = "R=? [ C<=2 ]\nR{\"time\"}<=1 [ F \"goal\" ] | S>0.5 [ \"goal\" ]\n";
  ParseResult p = parse(text);
  ASSERT_TRUE(p.file);
  properties::Signature sig = testing::test_signature();
  sig.reward_structures.clear();
  CheckResult r = check(*p.file, sig, {}, text);
  EXPECT_EQ(format(r.diagnostics, {"t", text}),
            "t:1:1: error: R needs a reward structure: import one (--state-rewards/"
            "--trans-rewards) or declare one in this file with 'rewards ... endrewards'\n"
            "  R=? [ C<=2 ]\n"
            "  ^\n"
            "t:2:1: error: R needs a reward structure: import one (--state-rewards/"
            "--trans-rewards) or declare one in this file with 'rewards ... endrewards'\n"
            "  R{\"time\"}<=1 [ F \"goal\" ] | S>0.5 [ \"goal\" ]\n"
            "  ^~~~~~~~~\n");
  // unnamed structures only: a name cannot match, the message says how to refer to one
  sig.reward_structures = {""};
  CheckResult u = check(*p.file, sig, {}, text);
  EXPECT_EQ(format(u.diagnostics, {"t", text}),
            "t:2:1: error: unknown reward structure \"time\" (no reward structure has a name: "
            "refer to one by its index, R{1})\n"
            "  R{\"time\"}<=1 [ F \"goal\" ] | S>0.5 [ \"goal\" ]\n"
            "  ^~~~~~~~~\n");
}

TEST(Check, RewardAndSteadyOperatorsTypesAndNesting) {
  EXPECT_EQ(resolved("R=? [ S ] + 1 > S=? [ \"goal\" ] * 2"),
            "(> (+ (R=? S) 1) (* (S=? \"goal\") 2))");
  EXPECT_EQ(resolved("filter(forall, R<=3 [ F \"goal\" ] => S>=0.5 [ !\"bad\" ])"),
            "(filter(forall (=> (R<=3.0 (F \"goal\")) (S>=0.5 (! \"bad\"))))");
  EXPECT_EQ(resolved("filter(avg, R{2}=? [ I=3 ], x > 1)"), "(filter(avg (R{2}=? (I=3)) (> x 1))");
  EXPECT_EQ(resolved("P>=1 [ F R<=3 [ C<=2 ] ]"), "(P>=1.0 (F (R<=3.0 (C<=2))))");
  EXPECT_EQ(resolved("R=? [ F P>0.5 [ X \"goal\" ] & S>0 [ \"bad\" ] ]"),
            "(R=? (F (& (P>0.5 (X \"goal\")) (S>0.0 \"bad\"))))");
  EXPECT_NE(resolved("filter(max, S>=0.5 [ \"goal\" ])").find("needs a numeric property"),
            std::string::npos);
  EXPECT_NE(resolved("R<=3 [ S ] + 1").find("must be numbers, but this is a Boolean"),
            std::string::npos);
  EXPECT_NE(resolved("P=? [ F R=? [ S ] ]").find("must be a Boolean state formula"),
            std::string::npos);

  // every R reached by the tree carries its structure, nested ones too
  CheckResult r = checked("P>=0.5 [ F R{2}<=3 [ C<=2 ] ] & R=? [ F R>1 [ S ] ] > 0");
  ASSERT_EQ(r.properties.size(), 1u);
  std::function<void(const properties::Expr&)> walk = [&](const properties::Expr& e) {
    std::visit(
        [&](const auto& n) {
          using N = std::decay_t<decltype(n)>;
          if constexpr (std::is_same_v<N, properties::RewardOp>) {
            EXPECT_NE(n.resolved, nullptr) << properties::print(e);
            if (n.path.target) walk(*n.path.target);
          } else if constexpr (std::is_same_v<N, properties::Binary>) {
            walk(*n.lhs);
            walk(*n.rhs);
          } else if constexpr (std::is_same_v<N, properties::ProbOp>) {
            walk(*n.path->rhs);
          }
        },
        e.node);
  };
  walk(*r.properties[0].expr);
}

TEST(Check, TimeVaryingRewardsForBoundedOperatorsOnly) {
  CheckResult r = checked(
      "label \"near\" = dist < 0.5;\n"
      "rewards \"danger\" \"near\" : relspeed; endrewards\n"
      "rewards \"static\" \"goal\" : 1; endrewards\n"
      "R{\"danger\"}=? [ C<=3 ]\nR{\"danger\"}<=1 [ I=2 ]\nR{\"static\"}=? [ F \"goal\" ]\n"
      "S=? [ \"goal\" ]\nR{\"static\"}=? [ C<=2 ] + R=? [ S ]");
  ASSERT_EQ(r.properties.size(), 5u) << format(r.diagnostics, {"t", "t"});
  EXPECT_TRUE(r.properties[0].time_varying);
  EXPECT_TRUE(r.properties[1].time_varying);
  EXPECT_FALSE(r.properties[2].time_varying);
  EXPECT_FALSE(r.properties[3].time_varying);
  EXPECT_FALSE(r.properties[4].time_varying);
}

TEST(Check, NoPropertiesWhenThereIsAnError) {
  CheckResult r = checked("P=? [ F \"bad\" ]\nP=? [ F \"nope\" ]");
  EXPECT_TRUE(r.properties.empty());
  EXPECT_EQ(r.diagnostics.size(), 1u);
}

}  // namespace
}  // namespace hrisk::lang

namespace hrisk::lang {
namespace {

TEST(Check, RandomTokenStreamsNeverCrash) {
  std::mt19937 rng(777);
  const char* tokens[] = {
      "P",        "=?",   ">=0.5", "[",   "]",   "(", ")",       "F",        "G", "X",
      "U",        "<=3",  "[1,2]", "&",   "|",   "!", "\"bad\"", "\"goal\"", "x", "speed",
      "occupied", "dist", "3",     "0.5", "-",   "*", "/",       "+",        "=", "filter(min,",
      "min(",     ",",    "true",  "=>",  "<=>", "<", "k",       "\"l\""};
  const std::string prelude = "const int k = 2; label \"l\" = occupied;\n";
  int parsed = 0;
  for (int round = 0; round < 20000; ++round) {
    std::string text = prelude;
    const int n = 1 + static_cast<int>(rng() % 16);
    for (int i = 0; i < n; ++i) text += std::string(tokens[rng() % std::size(tokens)]) + " ";
    ParseResult p = parse(text);
    if (!p.file) continue;
    ++parsed;
    CheckResult c = check(*p.file, testing::test_signature(), {}, text);
    EXPECT_EQ(c.properties.empty(),
              properties::has_errors(c.diagnostics) || p.file->properties.empty())
        << text;
    (void)properties::format(c.diagnostics, {"fuzz", text});
  }
  EXPECT_GT(parsed, 100);
}

}  // namespace
}  // namespace hrisk::lang
