#include "lang/parse.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "properties/printer.hpp"
#include "tests/lang/tree.hpp"
#include "tests/support/shared_data.hpp"

namespace hrisk::lang {
namespace {

using properties::format;
using properties::print;
using properties::same_tree;
using testing::sexpr;

/// The tree of a file holding one property, or the formatted errors.
std::string tree(const std::string& text) {
  ParseResult r = parse(text);
  if (!r.file) return format(r.diagnostics, {"t", text});
  if (r.file->properties.size() != 1) return "not one property";
  return sexpr(*r.file->properties[0].expr);
}

TEST(Parse, PrismExamplesHaveTheRightTree) {
  EXPECT_EQ(tree("P=? [ !\"eat\" U p1>=8 & p1<=9 ]"),
            "(P=? (U (! \"eat\") (& (>= p1 8) (<= p1 9))))");
  EXPECT_EQ(tree("P=? [ F[5,15] p2=8 | p2=9 ]"), "(P=? (F[5,15] (| (= p2 8) (= p2 9))))");
  EXPECT_EQ(tree("P=? [ F<=5 P>0.5 [ F<=4 \"eat\" ] ]"), "(P=? (F<=5 (P>0.5 (F<=4 \"eat\"))))");
  EXPECT_EQ(tree("filter(min, P=? [ F<=6 \"eat\" ], \"hungry\")"),
            "(filter(min (P=? (F<=6 \"eat\")) \"hungry\")");
  EXPECT_EQ(tree("filter(forall, P>=1 [ F \"done\" & \"odd\" ], \"init\" & pay=0)"),
            "(filter(forall (P>=1 (F (& \"done\" \"odd\"))) (& \"init\" (= pay 0)))");
  EXPECT_EQ(tree("P=? [ X assigned_y ]"), "(P=? (X assigned_y))");
  EXPECT_EQ(tree("filter(state, P=? [ F<=4 agree1=1 ], \"init\" & pay=2)"),
            "(filter(state (P=? (F<=4 (= agree1 1))) (& \"init\" (= pay 2)))");
  EXPECT_EQ(tree("P=? [ G<=m !\"impact\" ]"), "(P=? (G<=m (! \"impact\")))");
  EXPECT_EQ(tree("P<0.1 [ \"a\" U>=3 \"b\" ]"), "(P<0.1 (U>=3 \"a\" \"b\"))");
  EXPECT_EQ(tree("P<=0.1 [ \"a\" U>k+1 \"b\" ]"), "(P<=0.1 (U>(+ k 1) \"a\" \"b\"))");
  EXPECT_EQ(tree("P>=1-theta [ F<k \"b\" ]"), "(P>=(- 1 theta) (F<k \"b\"))");
  EXPECT_EQ(tree("filter(avg, P=? [ F \"b\" ])"), "(filter(avg (P=? (F \"b\")))");
}

TEST(Parse, Precedence) {
  EXPECT_EQ(tree("a | b & c"), "(| a (& b c))");
  EXPECT_EQ(tree("a & b | c"), "(| (& a b) c)");
  EXPECT_EQ(tree("a => b => c"), "(=> a (=> b c))");
  EXPECT_EQ(tree("a <=> b <=> c"), "(<=> (<=> a b) c)");
  EXPECT_EQ(tree("a <=> b => c"), "(=> (<=> a b) c)");
  EXPECT_EQ(tree("a => b <=> c"), "(=> a (<=> b c))");
  EXPECT_EQ(tree("a | b <=> c"), "(<=> (| a b) c)");
  EXPECT_EQ(tree("!a & b"), "(& (! a) b)");
  EXPECT_EQ(tree("!x = 1"), "(! (= x 1))");
  EXPECT_EQ(tree("!!a"), "(! (! a))");
  EXPECT_EQ(tree("x = 1 != b"), "(!= (= x 1) b)");
  EXPECT_EQ(tree("x < y = b"), "(= (< x y) b)");
  EXPECT_EQ(tree("x + 1 < y * 2"), "(< (+ x 1) (* y 2))");
  EXPECT_EQ(tree("a - b - c"), "(- (- a b) c)");
  EXPECT_EQ(tree("a / b * c"), "(* (/ a b) c)");
  EXPECT_EQ(tree("-x * -2"), "(* (neg x) (neg 2))");
  EXPECT_EQ(tree("--x"), "(neg (neg x))");
  EXPECT_EQ(tree("-(x + 1)"), "(neg (+ x 1))");
  EXPECT_EQ(tree("(a | b) & c"), "(& (| a b) c)");
  EXPECT_EQ(tree("x<=y"), "(<= x y)");
  EXPECT_EQ(tree("x<=>y"), "(<=> x y)");
  EXPECT_EQ(tree("x=>y"), "(=> x y)");
  EXPECT_EQ(tree("x!=y"), "(!= x y)");
  EXPECT_EQ(tree("min(x, 2) + max(1, y, 3) * abs(-z)"),
            "(+ (min x 2) (* (max 1 y 3) (abs (neg z))))");
  EXPECT_EQ(tree("speed >= 0.5*vmax"), "(>= speed (* 0.5 vmax))");
  EXPECT_EQ(tree("true & !false"), "(& true (! false))");
}

TEST(Parse, LiteralsAndNames) {
  ParseResult r = parse("3; 2.5; 1e3; 7.; true; x_1; \"a b\"");
  ASSERT_TRUE(r.file);
  ASSERT_EQ(r.file->properties.size(), 7u);
  using properties::Literal;
  const auto& ps = r.file->properties;
  EXPECT_EQ(std::get<Literal>(ps[0].expr->node).value, Literal{std::int64_t{3}}.value);
  EXPECT_EQ(std::get<Literal>(ps[1].expr->node).value, Literal{2.5}.value);
  EXPECT_EQ(std::get<Literal>(ps[2].expr->node).value, Literal{1000.0}.value);
  EXPECT_EQ(std::get<Literal>(ps[3].expr->node).value, Literal{7.0}.value);
  EXPECT_EQ(std::get<Literal>(ps[4].expr->node).value, Literal{true}.value);
  EXPECT_EQ(std::get<properties::Identifier>(ps[5].expr->node).name, "x_1");
  EXPECT_EQ(std::get<properties::LabelRef>(ps[6].expr->node).name, "a b");
}

TEST(Parse, Declarations) {
  const std::string text =
      "// examples/collision.pctl\n"
      "const int    m         = 3;      // steps\n"
      "const double v_rel_max = 0.25;\n"
      "const bool   strict;\n"
      "const n;\n"
      "label \"contact\" = occupied;\n"
      "label \"impact\"  = occupied & relspeed > v_rel_max;\n"
      "formula near = dist < 0.5;\n"
      "\"halt\": P>=0.05 [ F<=m \"impact\" ]\n"
      "P=? [ !\"contact\" U<=m \"impact\" ]; P=? [ G<=m !\"impact\" ]\n"
      "/* a block\n comment */ P=? [ F near ]\n";
  ParseResult r = parse(text);
  ASSERT_TRUE(r.file) << format(r.diagnostics, {"t", text});
  const auto& f = *r.file;
  ASSERT_EQ(f.constants.size(), 4u);
  EXPECT_EQ(f.constants[0].name, "m");
  EXPECT_EQ(f.constants[0].type, properties::Type::integer);
  EXPECT_EQ(f.constants[1].type, properties::Type::real);
  EXPECT_EQ(f.constants[2].type, properties::Type::boolean);
  EXPECT_EQ(f.constants[2].value, nullptr);
  EXPECT_EQ(f.constants[3].type, properties::Type::integer);
  ASSERT_EQ(f.labels.size(), 2u);
  EXPECT_EQ(f.labels[1].name, "impact");
  EXPECT_EQ(sexpr(*f.labels[1].formula), "(& occupied (> relspeed v_rel_max))");
  ASSERT_EQ(f.formulas.size(), 1u);
  EXPECT_EQ(f.formulas[0].name, "near");
  ASSERT_EQ(f.properties.size(), 4u);
  EXPECT_EQ(f.properties[0].name, "halt");
  EXPECT_FALSE(f.properties[1].name);
  // spans: the declaration, its name, and each node
  auto text_of = [&](properties::Span s) { return text.substr(s.begin, s.end - s.begin); };
  EXPECT_EQ(text_of(f.constants[0].span), "const int    m         = 3;");
  EXPECT_EQ(text_of(f.constants[0].name_span), "m");
  EXPECT_EQ(text_of(f.labels[0].name_span), "\"contact\"");
  EXPECT_EQ(text_of(f.properties[0].span), "\"halt\": P>=0.05 [ F<=m \"impact\" ]");
  EXPECT_EQ(text_of(f.properties[0].expr->span), "P>=0.05 [ F<=m \"impact\" ]");
  const auto& prob = std::get<properties::ProbOp>(f.properties[0].expr->node);
  EXPECT_EQ(text_of(prob.bound->span), "0.05");
  EXPECT_EQ(text_of(prob.path->span), "F<=m \"impact\"");
  EXPECT_EQ(text_of(prob.path->bound.upper->span), "m");
  EXPECT_EQ(text_of(prob.path->rhs->span), "\"impact\"");
  const auto& until = *std::get<properties::ProbOp>(f.properties[1].expr->node).path;
  EXPECT_EQ(text_of(until.span), "!\"contact\" U<=m \"impact\"");
  EXPECT_EQ(text_of(until.lhs->span), "!\"contact\"");
  EXPECT_EQ(text_of(f.labels[1].formula->span), "occupied & relspeed > v_rel_max");
}

TEST(Parse, RewardAndSteadyOperators) {
  EXPECT_EQ(tree("R=? [ C<=3 ]"), "(R=? (C<=3))");
  EXPECT_EQ(tree("R{\"time\"}<=2.5 [ I=k+1 ]"), "(R{\"time\"}<=2.5 (I=(+ k 1)))");
  EXPECT_EQ(tree("R{2}>r [ F \"goal\" | x > 1 ]"), "(R{2}>r (F (| \"goal\" (> x 1))))");
  EXPECT_EQ(tree("R>=0 [ S ]"), "(R>=0 S)");
  EXPECT_EQ(tree("R < 1.5 [ S ]"), "(R<1.5 S)");
  EXPECT_EQ(tree("S=? [ \"goal\" & x < 2 ]"), "(S=? (& \"goal\" (< x 2)))");
  EXPECT_EQ(tree("S>=1-p [ \"goal\" ]"), "(S>=(- 1 p) \"goal\")");
  EXPECT_EQ(tree("P>=1 [ F R<=3 [ C<=2 ] ]"), "(P>=1 (F (R<=3 (C<=2))))");
  EXPECT_EQ(tree("R=? [ F P>0.5 [ X \"a\" ] ]"), "(R=? (F (P>0.5 (X \"a\"))))");
  EXPECT_EQ(tree("filter(max, R=? [ F \"goal\" ], \"init\")"),
            "(filter(max (R=? (F \"goal\")) \"init\")");
  // R and S are primaries, like P
  EXPECT_EQ(tree("R=? [ S ] + 1 < 2 * S=? [ \"a\" ]"), "(< (+ (R=? S) 1) (* 2 (S=? \"a\")))");
  EXPECT_EQ(tree("!R<=3 [ C<=2 ] & S>0.5 [ \"a\" ]"), "(& (! (R<=3 (C<=2))) (S>0.5 \"a\"))");
  EXPECT_EQ(tree("-R=? [ I=2 ]"), "(neg (R=? (I=2)))");
  // the bound of R~r is additive, as P's
  EXPECT_EQ(tree("R<=r+1 [ C<=k-1 ]"), "(R<=(+ r 1) (C<=(- k 1)))");

  const std::string text = "R{\"time\"}<=2.5 [ C<=k ] | S>0.5 [ \"a\" ]";
  ParseResult r = parse(text);
  ASSERT_TRUE(r.file);
  auto text_of = [&](properties::Span s) { return text.substr(s.begin, s.end - s.begin); };
  const auto& top = std::get<properties::Binary>(r.file->properties[0].expr->node);
  const auto& rew = std::get<properties::RewardOp>(top.lhs->node);
  EXPECT_EQ(text_of(top.lhs->span), "R{\"time\"}<=2.5 [ C<=k ]");
  EXPECT_EQ(text_of(rew.structure.span), "R{\"time\"}");
  EXPECT_EQ(rew.structure.name, "time");
  EXPECT_FALSE(rew.structure.index);
  EXPECT_EQ(text_of(rew.bound->span), "2.5");
  EXPECT_EQ(text_of(rew.path.span), "C<=k");
  EXPECT_EQ(text_of(rew.path.bound->span), "k");
  EXPECT_EQ(rew.resolved, nullptr);
  EXPECT_EQ(text_of(top.rhs->span), "S>0.5 [ \"a\" ]");
  const auto plain = parse("R=? [ F \"a\" ]; R{12}=? [ S ]");
  ASSERT_TRUE(plain.file);
  const auto& p0 = std::get<properties::RewardOp>(plain.file->properties[0].expr->node);
  EXPECT_EQ(p0.structure.span.end - p0.structure.span.begin, 1u);  // the `R`
  EXPECT_FALSE(p0.structure.name || p0.structure.index);
  EXPECT_EQ(p0.path.kind, properties::RewardPathKind::reachability);
  const auto& p1 = std::get<properties::RewardOp>(plain.file->properties[1].expr->node);
  EXPECT_EQ(p1.structure.index, 12);
  EXPECT_EQ(p1.path.kind, properties::RewardPathKind::steady_state);
}

TEST(Parse, RSCIStayNamesOutsideTheirOperators) {
  // not reserved: a model may have variables called R, S, C, I (PRISM's may not)
  EXPECT_EQ(tree("R < 3"), "(< R 3)");
  EXPECT_EQ(tree("S >= 2 & C = I"), "(& (>= S 2) (= C I))");
  EXPECT_EQ(tree("2 * R < 3"), "(< (* 2 R) 3)");
  EXPECT_EQ(tree("-R <= 1"), "(<= (neg R) 1)");
  EXPECT_EQ(tree("R = 1"), "(= R 1)");
  EXPECT_EQ(tree("R < (R < (S < 1))"), "(< R (< R (< S 1)))");
  EXPECT_EQ(tree("P=? [ R = 1 U S > 2 ]"), "(P=? (U (= R 1) (> S 2)))");
  EXPECT_EQ(tree("P>=R [ F S ]"), "(P>=R (F S))");
  EXPECT_EQ(tree("R=? [ C<=C ]"), "(R=? (C<=C))");
  EXPECT_EQ(tree("R=? [ I=I+C ]"), "(R=? (I=(+ I C)))");
  EXPECT_EQ(tree("R=? [ F S > 0 ]"), "(R=? (F (> S 0)))");
  EXPECT_EQ(tree("Pmin + Rmax > Smin"), "(> (+ Pmin Rmax) Smin)");
  EXPECT_EQ(tree("filter(sum, R, S > 1)"), "(filter(sum R (> S 1))");
}

TEST(Parse, RewardsBlocks) {
  const std::string text =
      "rewards \"time\"\n"
      "  true : 1;\n"
      "  \"goal\" & x > 1 : x + 0.5;\n"
      "endrewards\n"
      "rewards\n"
      "  \"goal\" : 2;  // unnamed: a string followed by ':' starts an item\n"
      "endrewards\n"
      "rewards \"a\" \"goal\" : 1; endrewards rewards \"e\" endrewards\n"
      "P=? [ F \"goal\" ]\n";
  ParseResult r = parse(text);
  ASSERT_TRUE(r.file) << format(r.diagnostics, {"t", text});
  auto text_of = [&](properties::Span s) { return text.substr(s.begin, s.end - s.begin); };
  const auto& rw = r.file->rewards;
  ASSERT_EQ(rw.size(), 4u);
  EXPECT_EQ(rw[0].name, "time");
  EXPECT_EQ(text_of(rw[0].name_span), "\"time\"");
  EXPECT_EQ(text_of(rw[0].span),
            "rewards \"time\"\n  true : 1;\n  \"goal\" & x > 1 : x + 0.5;\nendrewards");
  ASSERT_EQ(rw[0].items.size(), 2u);
  EXPECT_EQ(text_of(rw[0].items[1].span), "\"goal\" & x > 1 : x + 0.5;");
  EXPECT_EQ(sexpr(*rw[0].items[1].guard), "(& \"goal\" (> x 1))");
  EXPECT_EQ(sexpr(*rw[0].items[1].value), "(+ x 0.5)");
  EXPECT_FALSE(rw[1].name);
  EXPECT_EQ(text_of(rw[1].name_span), "rewards");
  ASSERT_EQ(rw[1].items.size(), 1u);
  EXPECT_EQ(sexpr(*rw[1].items[0].guard), "\"goal\"");
  EXPECT_EQ(rw[2].name, "a");
  ASSERT_EQ(rw[2].items.size(), 1u);
  EXPECT_EQ(sexpr(*rw[2].items[0].guard), "\"goal\"");
  EXPECT_EQ(rw[3].name, "e");
  EXPECT_TRUE(rw[3].items.empty());
  EXPECT_EQ(r.file->properties.size(), 1u);

  // `!` cannot continue a guard, `!=` can
  ParseResult n = parse(
      "rewards \"n\" !\"goal\" : 1; endrewards\n"
      "rewards \"a\" != \"b\" : 1; endrewards");
  ASSERT_TRUE(n.file) << format(n.diagnostics, {"t", "t"});
  ASSERT_EQ(n.file->rewards.size(), 2u);
  EXPECT_EQ(n.file->rewards[0].name, "n");
  EXPECT_EQ(sexpr(*n.file->rewards[0].items.at(0).guard), "(! \"goal\")");
  EXPECT_FALSE(n.file->rewards[1].name);
  EXPECT_EQ(sexpr(*n.file->rewards[1].items.at(0).guard), "(!= \"a\" \"b\")");
}

// A representative set; the reference properties are added below.
const char* const round_trip_inputs[] = {
    "P=? [ F<=10 \"a\" ]",
    "P>=0.05 [ \"a\" U<=3 \"b\" | !\"c\" ]",
    "P<0.5 [ X x > 2 ]",
    "P>0.5 [ G[2,k+1] x + 1 < 3 ]",
    "P=? [ F>=2 (-x > 1) ]",
    "P=? [ \"a\" U<(k) \"b\" ]",
    "P=? [ \"a\" U>k*2 (-(x) = 1) ]",
    "(a => b) => c",
    "a => (b => c)",
    "!(a & b) | (c <=> d)",
    "(!a) = b",
    "-(x - y) * (z + 1) / -2",
    "x - (y - z)",
    "x - -1",
    "min(x, max(y, 2.5), abs(-z)) >= 1e-3",
    "filter(forall, P>=1 [ F \"done\" & \"odd\" ], \"init\" & pay = 0)",
    "filter(count, x > 1)",
    "P=? [ F P>0.5 [ F (x > 1 => y < 2) ] ]",
    "\"name\": P=? [ F true ]",
    "P>=1-theta [ F \"b\" ]",
    "R=? [ C<=k ]",
    "R{\"time\"}<=2.5 [ I=k - 1 ]",
    "R{2}>r [ F \"goal\" | x > 1 ]",
    "R>=0 [ S ]",
    "S=? [ \"goal\" & x < 2 ]",
    "S>=1-p [ !\"goal\" ]",
    "P>=1 [ F R<=3 [ C<=2 ] ]",
    "filter(max, R{\"time\"}=? [ F \"goal\" ], \"init\") + S=? [ true ] * 2",
    "R < 3 & S = C + I",
    "R=? [ C<=(-k) ]",
};

void expect_round_trip(const std::string& text) {
  ParseResult first = parse(text);
  ASSERT_TRUE(first.file) << text << "\n" << format(first.diagnostics, {"t", text});
  for (const auto& p : first.file->properties) {
    const std::string printed = print(*p.expr);
    ParseResult second = parse(printed);
    ASSERT_TRUE(second.file) << printed << "\n" << format(second.diagnostics, {"t", printed});
    ASSERT_EQ(second.file->properties.size(), 1u) << printed;
    EXPECT_TRUE(same_tree(*p.expr, *second.file->properties[0].expr))
        << text << "\nprinted as " << printed << "\n"
        << sexpr(*p.expr) << "\n"
        << sexpr(*second.file->properties[0].expr);
  }
  // the whole file too
  const std::string printed_file = print(*first.file);
  ParseResult again = parse(printed_file);
  ASSERT_TRUE(again.file) << printed_file;
  EXPECT_EQ(print(*again.file), printed_file);
}

TEST(RoundTrip, RepresentativeInputs) {
  for (const char* text : round_trip_inputs) expect_round_trip(text);
  expect_round_trip(
      "const int m = 3; const double v = 0.25; formula f = x + m; label \"l\" = f > v;\n"
      "\"p\": P=? [ F<=m \"l\" ]");
}

TEST(RoundTrip, RewardBlocks) {
  expect_round_trip(
      "rewards \"time\" true : 1; \"goal\" & x > 1 : x + 0.5; endrewards\n"
      "rewards \"goal\" : 2; occupied : -relspeed; endrewards\n"
      "rewards \"a\" \"goal\" : 1; endrewards\n"
      "rewards endrewards\n"
      "R{\"time\"}=? [ C<=3 ]");
  // unnamed, with a first guard that is a label: printed on its own line, read back as a guard
  ParseResult r = parse("rewards\n  \"goal\" : 2;\nendrewards\n");
  ASSERT_TRUE(r.file);
  EXPECT_EQ(print(*r.file), "rewards\n  \"goal\" : 2;\nendrewards\n");
}

TEST(RoundTrip, ReferenceProperties) {
  const std::filesystem::path dir = std::filesystem::path(HRISK_SHARED_DIR) / "reference";
  HRISK_NEEDS_SHARED(dir, "no reference suite");
  std::size_t count = 0;
  for (const auto& model : std::filesystem::directory_iterator(dir)) {
    if (!model.is_directory()) continue;
    for (const auto& file : std::filesystem::directory_iterator(model.path())) {
      if (file.path().extension() != ".pctl") continue;
      const std::string text = testing::read_file(file.path().string());
      ParseResult r = parse(text);
      ASSERT_TRUE(r.file) << format(r.diagnostics, {file.path().string(), text});
      count += r.file->properties.size();
      expect_round_trip(text);
    }
  }
  EXPECT_EQ(count, 60u);
}

std::string errors(const std::string& text) {
  ParseResult r = parse(text);
  EXPECT_FALSE(r.file) << text;
  return format(r.diagnostics, {"t", text});
}

TEST(SyntaxErrors, SayWhatWasExpected) {
  EXPECT_EQ(errors("P<=0.05 [ F<=10 \"collision\""),
            "t:1:28: error: expected ']' to close the path formula\n"
            "  P<=0.05 [ F<=10 \"collision\"\n"
            "                             ^\n");
  EXPECT_EQ(errors("P=? [ F \"a\" ) ]"),
            "t:1:13: error: expected ']' to close the path formula\n"
            "  P=? [ F \"a\" ) ]\n"
            "              ^\n");
  EXPECT_EQ(errors("P=? [ \"a\" ]"),
            "t:1:11: error: expected a temporal operator (X, F, G or U)\n"
            "  P=? [ \"a\" ]\n"
            "            ^\n");
  EXPECT_EQ(errors("x +\n"),
            "t:1:4: error: expected an expression after the operator\n"
            "  x +\n"
            "     ^\n");
  EXPECT_EQ(errors("P[ F \"a\" ]"),
            "t:1:2: error: expected '=?' or a comparison (<, <=, >, >=) after 'P'\n"
            "  P[ F \"a\" ]\n"
            "   ^\n");
  EXPECT_EQ(errors("99999999999999999999"),
            "t:1:1: error: integer literal '99999999999999999999' is too large\n"
            "  99999999999999999999\n"
            "  ^\n");
}

TEST(SyntaxErrors, NumbersOutOfRangeSayWhichWay) {
  // 1e-400 rounds to 0 (was "is out of range", and elsewhere "not a number in [0,1]").
  EXPECT_EQ(errors("P>=1e-400 [ F \"a\" ]"),
            "t:1:4: error: number '1e-400' underflows a double (the smallest positive is about "
            "4.9e-324); write 0 if 0 is meant\n"
            "  P>=1e-400 [ F \"a\" ]\n"
            "     ^\n");
  EXPECT_EQ(errors("P=? [ F<=1e400 \"a\" ]"),
            "t:1:10: error: number '1e400' overflows a double (the largest is about 1.8e308)\n"
            "  P=? [ F<=1e400 \"a\" ]\n"
            "           ^\n");
}

TEST(Parse, SkipsALeadingByteOrderMark) {
  // Windows editors write one; it was "expected a property" at 1:1, naming nothing visible.
  const std::string bom = "\xEF\xBB\xBF";
  auto p = parse(bom + "P=? [ F \"a\" ]\n");
  EXPECT_TRUE(p.file);
  EXPECT_TRUE(p.diagnostics.empty());
  // Its columns are not counted, and it is not echoed.
  EXPECT_EQ(errors(bom + "P=? [ F \"a\" ] ]"),
            "t:1:15: error: expected ';' or a new line after the property\n"
            "  P=? [ F \"a\" ] ]\n"
            "                ^\n");
  // Only at the start: elsewhere it is a stray character.
  EXPECT_FALSE(parse("P=? [ F \"a\" ]\n" + bom + "P=? [ F \"a\" ]\n").file);
}

TEST(SyntaxErrors, RewardAndSteadyOperators) {
  EXPECT_EQ(errors("R=? [ X \"a\" ]"),
            "t:1:7: error: expected 'C<=', 'I=', 'F' or 'S' in an R operator\n"
            "  R=? [ X \"a\" ]\n"
            "        ^\n");
  EXPECT_EQ(errors("R{\"time\"} [ S ]"),
            "t:1:11: error: expected '=?' or a comparison (<, <=, >, >=) after the reward "
            "structure\n"
            "  R{\"time\"} [ S ]\n"
            "            ^\n");
  EXPECT_EQ(errors("Rmax=? [ F \"a\" ]"),
            "t:1:1: error: Rmin/Rmax are for MDPs; a DTMC has one value: use R=?\n"
            "  Rmax=? [ F \"a\" ]\n"
            "  ^\n");
  EXPECT_EQ(errors("P max=? [ F \"a\" ]"),
            "t:1:3: error: Pmin/Pmax are for MDPs; a DTMC has one value: use P=?\n"
            "  P max=? [ F \"a\" ]\n"
            "    ^\n");
  EXPECT_EQ(errors("S=? \"a\""),
            "t:1:5: error: expected '[' to open the state formula of S\n"
            "  S=? \"a\"\n"
            "      ^\n");
  EXPECT_EQ(errors("rewards \"r\" [go] true : 1; endrewards"),
            "t:1:13: error: a property file has no actions: transition rewards ('[action] guard "
            ": value;') must come from the model (import a .trew file with --trans-rewards)\n"
            "  rewards \"r\" [go] true : 1; endrewards\n"
            "              ^~~~\n");
}

TEST(SyntaxErrors, RewardsBlocksRecoverAtEachItem) {
  const std::string text =
      "rewards \"a\"\n"
      "  true 1;\n"
      "  x > : 2;\n"
      "  [go] true : 1;\n"
      "  \"goal\" : 3 endrewards\n"
      "endrewards\n"
      "rewards \"b\"\n"
      "  true : 1;\n"
      "const int k = 2;\n"
      "P=? [ F \"goal\" ]\n";
  ParseResult r = parse(text);
  EXPECT_FALSE(r.file);
  std::vector<std::pair<std::size_t, std::size_t>> where;
  for (const auto& d : r.diagnostics) {
    const auto lc = properties::line_column(text, d.span.begin);
    where.emplace_back(lc.line, lc.column);
  }
  const std::vector<std::pair<std::size_t, std::size_t>> expected{{2, 8},  {3, 7}, {4, 3},
                                                                  {5, 14}, {6, 1}, {8, 12}};
  EXPECT_EQ(where, expected) << format(r.diagnostics, {"t", text});
}

TEST(SyntaxErrors, RecoverAtEachItem) {
  const std::string text =
      "P=? [ F \"a\"\n"
      "P=? [ F \"b\" ]\n"
      "P=? [ \"c\" ]; P>= [ F \"d\" ]\n"
      "const int = 3;\n"
      "label \"x = 3;\n"
      "filter(bogus, x)\n"
      "@\n";
  ParseResult r = parse(text);
  EXPECT_FALSE(r.file);
  std::vector<std::pair<std::size_t, std::size_t>> where;
  for (const auto& d : r.diagnostics) {
    const auto lc = properties::line_column(text, d.span.begin);
    where.emplace_back(lc.line, lc.column);
  }
  const std::vector<std::pair<std::size_t, std::size_t>> expected{
      {1, 12}, {3, 11}, {3, 18}, {4, 11}, {5, 14}, {6, 8}, {7, 1}};
  EXPECT_EQ(where, expected);
}

TEST(SyntaxErrors, PropertiesNeedASeparator) {
  EXPECT_EQ(errors("P=? [ F \"a\" ] P=? [ F \"b\" ]"),
            "t:1:15: error: expected ';' or a new line after the property\n"
            "  P=? [ F \"a\" ] P=? [ F \"b\" ]\n"
            "                ^\n");
  ParseResult ok = parse("P=? [ F \"a\" ]; P=? [ F \"b\" ];;\n P=? [\n F \"c\" ] ;");
  ASSERT_TRUE(ok.file);
  EXPECT_EQ(ok.file->properties.size(), 3u);
}

TEST(Robustness, DeepNestingIsAnErrorNotACrash) {
  const std::string parens = std::string(10000, '(') + "x" + std::string(10000, ')');
  ParseResult r = parse(parens);
  ASSERT_FALSE(r.file);
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_NE(r.diagnostics[0].message.find("nested too deeply"), std::string::npos);

  for (const std::string& prefix : {std::string("!"), std::string("-"), std::string("P=? [ F ")}) {
    std::string deep;
    for (int i = 0; i < 10000; ++i) deep += prefix;
    ParseResult d = parse(deep + "x");
    ASSERT_FALSE(d.file) << prefix;
    EXPECT_NE(d.diagnostics[0].message.find("nested too deeply"), std::string::npos) << prefix;
  }
  std::string chain = "x";
  for (int i = 0; i < 100000; ++i) chain += " & x";
  ParseResult c = parse(chain);
  ASSERT_FALSE(c.file);
  EXPECT_NE(c.diagnostics[0].message.find("nested too deeply"), std::string::npos);

  // moderate nesting is fine
  EXPECT_TRUE(parse(std::string(50, '(') + "x" + std::string(50, ')')).file);
}

TEST(Robustness, NestedRewardAttemptsStayLinear) {
  // `R < (S < (... ))`: each R and S is tried as an operator (its bound parsed) and then read
  // as a name; without `once` the attempts would double at every level. While tried, R and S
  // count as a nesting level each, as P does.
  std::string deep;
  for (int i = 0; i < 95; ++i) deep += "R<(S<(";
  deep += "1";
  for (int i = 0; i < 95; ++i) deep += "))";
  ParseResult r = parse(deep);
  ASSERT_FALSE(r.file);
  EXPECT_NE(r.diagnostics[0].message.find("nested too deeply"), std::string::npos);
  std::string ok;
  for (int i = 0; i < 24; ++i) ok += "R<(S<(";
  ok += "1";
  for (int i = 0; i < 24; ++i) ok += "))";
  EXPECT_TRUE(parse(ok).file);
  std::string ops;
  for (int i = 0; i < 24; ++i) ops += "R<=(S>(";
  ops += "1";
  for (int i = 0; i < 24; ++i) ops += ") [ \"a\" ]) [ S ]";
  EXPECT_TRUE(parse(ops).file);
}

TEST(Robustness, RandomBytes) {
  std::mt19937 rng(12345);
  for (int round = 0; round < 200; ++round) {
    std::string text(1 + rng() % 400, '\0');
    for (char& c : text) c = static_cast<char>(rng() % 256);
    ParseResult r = parse(text);
    if (!r.file) {
      EXPECT_FALSE(r.diagnostics.empty());
      EXPECT_LE(r.diagnostics.size(), 51u);
      (void)format(r.diagnostics, {"random", text});  // formatting must cope too
    }
  }
  // random tokens of the language are nastier than random bytes
  const char* tokens[] = {"P",   "=?",     "[",   "]", "(",     ")",     "F",     "G",      "X",
                          "U",   "<=",     ">",   "&", "|",     "!",     "\"a\"", "x",      "3",
                          "0.5", "filter", "min", ",", ";",     "\n",    "/*",    "*/",     "//",
                          "\"",  "=>",     "<=>", "-", "const", "label", "=",     "formula"};
  for (int round = 0; round < 500; ++round) {
    std::string text;
    const int n = 1 + static_cast<int>(rng() % 40);
    for (int i = 0; i < n; ++i) text += std::string(tokens[rng() % std::size(tokens)]) + " ";
    ParseResult r = parse(text);
    EXPECT_EQ(r.file.has_value(), r.diagnostics.empty()) << text;
  }
}

TEST(Robustness, RandomRewardTokens) {
  std::mt19937 rng(4242);
  const char* tokens[] = {"R",    "S",          "C",       "I",  "{",    "}",   "\"t\"", "2",
                          "=?",   "<=",         ">",       "[",  "]",    "F",   "x",     "=",
                          ":",    ";",          "rewards", "\n", "true", "&",   "(",     ")",
                          "Rmin", "endrewards", "\"",      "-",  "P",    "0.5", "/*",    "*/"};
  for (int round = 0; round < 3000; ++round) {
    std::string text;
    const int n = 1 + static_cast<int>(rng() % 40);
    for (int i = 0; i < n; ++i) text += std::string(tokens[rng() % std::size(tokens)]) + " ";
    ParseResult r = parse(text);
    EXPECT_EQ(r.file.has_value(), r.diagnostics.empty()) << text;
    EXPECT_LE(r.diagnostics.size(), 51u);
    (void)format(r.diagnostics, {"random", text});
  }
}

TEST(Robustness, TenMegabyteFile) {
  const std::string line = "\"halt\": P>=0.05 [ F<=10 \"impact\" & x > 3 ] // comment\n";
  std::string text;
  while (text.size() < 10u * 1024 * 1024) text += line;
  ParseResult r = parse(text);
  ASSERT_TRUE(r.file);
  EXPECT_EQ(r.file->properties.size(), text.size() / line.size());

  std::string bad = text + "P=? [ F\n";
  ParseResult b = parse(bad);
  ASSERT_FALSE(b.file);
  ASSERT_EQ(b.diagnostics.size(), 1u);
}

TEST(Robustness, UnterminatedCommentAndString) {
  EXPECT_EQ(errors("P=? [ F \"a\" ]\n/* no end\nP=? [ F \"b\" ]"),
            "t:2:1: error: unterminated comment: '/*' without a matching '*/'\n"
            "  /* no end\n"
            "  ^~\n");
  EXPECT_EQ(errors("P=? [ F \"abc ]\nP=? [ F \"b\" ]"),
            "t:1:15: error: expected '\"' to close the label name (strings end at the end of the "
            "line)\n"
            "  P=? [ F \"abc ]\n"
            "                ^\n");
  EXPECT_FALSE(parse("\"").file);
  EXPECT_FALSE(parse("/*").file);
  EXPECT_FALSE(parse("P=? [ F \"a").file);
  EXPECT_TRUE(parse("// only a comment").file);
  EXPECT_TRUE(parse("").file);
  EXPECT_TRUE(parse("\"/*\"; /* \"*/ x").file);
}

}  // namespace
}  // namespace hrisk::lang
