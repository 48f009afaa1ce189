#include "properties/printer.hpp"

#include <gtest/gtest.h>

namespace hrisk::properties {
namespace {

ExprPtr id(const char* n) { return make_expr(Span{}, Identifier{n}); }
ExprPtr num(std::int64_t v) { return make_expr(Span{}, Literal{v}); }
ExprPtr real(double v) { return make_expr(Span{}, Literal{v}); }
ExprPtr bin(BinaryOp op, ExprPtr a, ExprPtr b) {
  return make_expr(Span{}, Binary{op, std::move(a), std::move(b)});
}
ExprPtr un(UnaryOp op, ExprPtr a) { return make_expr(Span{}, Unary{op, std::move(a)}); }

TEST(Print, FewestParentheses) {
  using B = BinaryOp;
  EXPECT_EQ(print(*bin(B::mul, bin(B::add, id("a"), id("b")), id("c"))), "(a + b) * c");
  EXPECT_EQ(print(*bin(B::add, id("a"), bin(B::mul, id("b"), id("c")))), "a + b * c");
  EXPECT_EQ(print(*bin(B::sub, id("a"), bin(B::sub, id("b"), id("c")))), "a - (b - c)");
  EXPECT_EQ(print(*bin(B::sub, bin(B::sub, id("a"), id("b")), id("c"))), "a - b - c");
  EXPECT_EQ(print(*bin(B::implies, id("a"), bin(B::implies, id("b"), id("c")))), "a => b => c");
  EXPECT_EQ(print(*bin(B::implies, bin(B::implies, id("a"), id("b")), id("c"))), "(a => b) => c");
  EXPECT_EQ(print(*bin(B::iff, bin(B::implies, id("a"), id("b")), id("c"))), "(a => b) <=> c");
  EXPECT_EQ(print(*bin(B::implies, bin(B::iff, id("a"), id("b")), id("c"))), "a <=> b => c");
  EXPECT_EQ(print(*un(UnaryOp::logical_not, bin(B::logical_and, id("a"), id("b")))), "!(a & b)");
  EXPECT_EQ(print(*un(UnaryOp::logical_not, bin(B::eq, id("a"), num(1)))), "!a = 1");
  EXPECT_EQ(print(*bin(B::eq, un(UnaryOp::logical_not, id("a")), id("b"))), "(!a) = b");
  EXPECT_EQ(print(*un(UnaryOp::negate, bin(B::add, id("a"), num(1)))), "-(a + 1)");
  EXPECT_EQ(print(*bin(B::mul, num(-3), id("x"))), "-3 * x");
  EXPECT_EQ(print(*un(UnaryOp::negate, num(-3))), "--3");
}

TEST(Print, Literals) {
  EXPECT_EQ(print(*real(0.1)), "0.1");
  EXPECT_EQ(print(*real(3.0)), "3.0");
  EXPECT_EQ(print(*real(1e-7)), "1e-07");
  EXPECT_EQ(print(*num(42)), "42");
  EXPECT_EQ(print(*make_expr(Span{}, Literal{true})), "true");
}

TEST(Print, OperatorsAndFile) {
  auto path = std::make_shared<PathFormula>();
  path->kind = PathKind::until;
  path->lhs = make_expr(Span{}, LabelRef{"a"});
  path->rhs = un(UnaryOp::negate, id("x"));
  path->bound.kind = TimeBound::Kind::le;
  path->bound.upper = bin(BinaryOp::add, id("k"), num(1));
  EXPECT_EQ(print(*path), "\"a\" U<=k + 1 (-x)");
  ExprPtr p = make_expr(Span{}, ProbOp{Comparison::ge, real(0.5), path});
  EXPECT_EQ(print(*p), "P>=0.5 [ \"a\" U<=k + 1 (-x) ]");
  ExprPtr f = make_expr(Span{}, Filter{FilterOp::forall, p, nullptr});
  EXPECT_EQ(print(*f), "filter(forall, P>=0.5 [ \"a\" U<=k + 1 (-x) ])");

  PropertyFile file;
  file.constants.push_back(ConstDecl{Span{}, Span{}, Type::real, "v", real(0.25)});
  file.constants.push_back(ConstDecl{Span{}, Span{}, Type::integer, "m", nullptr});
  file.labels.push_back(LabelDecl{Span{}, Span{}, "l", id("occupied")});
  file.formulas.push_back(FormulaDecl{Span{}, Span{}, "near", id("x")});
  file.properties.push_back(Property{Span{}, std::string("halt"), f});
  EXPECT_EQ(print(file),
            "const double v = 0.25;\nconst int m;\nformula near = x;\nlabel \"l\" = occupied;\n"
            "\"halt\": filter(forall, P>=0.5 [ \"a\" U<=k + 1 (-x) ])\n");
}

ExprPtr reward(RewardRef ref, Comparison c, ExprPtr bound, RewardPathKind kind, ExprPtr k,
               ExprPtr target = nullptr) {
  RewardOp op;
  op.structure = std::move(ref);
  op.comparison = c;
  op.bound = std::move(bound);
  op.path.kind = kind;
  op.path.bound = std::move(k);
  op.path.target = std::move(target);
  return make_expr(Span{}, std::move(op));
}

TEST(Print, RewardAndSteadyOperators) {
  EXPECT_EQ(print(*reward({}, Comparison::query, nullptr, RewardPathKind::cumulative,
                          bin(BinaryOp::sub, id("k"), num(1)))),
            "R=? [ C<=k - 1 ]");
  EXPECT_EQ(print(*reward({Span{}, std::string("time"), std::nullopt}, Comparison::le, real(2.5),
                          RewardPathKind::instantaneous, num(3))),
            "R{\"time\"}<=2.5 [ I=3 ]");
  EXPECT_EQ(
      print(*reward({Span{}, std::nullopt, 2}, Comparison::gt, bin(BinaryOp::add, id("r"), num(1)),
                    RewardPathKind::reachability, nullptr,
                    bin(BinaryOp::logical_or, make_expr(Span{}, LabelRef{"a"}), id("b")))),
      "R{2}>r + 1 [ F \"a\" | b ]");
  // a bound below the additive level gets parentheses, as P's does
  EXPECT_EQ(print(*reward({}, Comparison::ge, bin(BinaryOp::lt, id("a"), id("b")),
                          RewardPathKind::steady_state, nullptr)),
            "R>=(a < b) [ S ]");
  EXPECT_EQ(print(*make_expr(Span{}, SteadyOp{Comparison::query, nullptr, id("x")})), "S=? [ x ]");
  EXPECT_EQ(print(*make_expr(
                Span{}, SteadyOp{Comparison::lt, real(0.5), un(UnaryOp::logical_not, id("x"))})),
            "S<0.5 [ !x ]");
  // R and S bind like primaries
  ExprPtr s = make_expr(Span{}, SteadyOp{Comparison::query, nullptr, id("x")});
  EXPECT_EQ(print(*bin(BinaryOp::mul, un(UnaryOp::negate, s), num(2))), "-S=? [ x ] * 2");

  PropertyFile file;
  file.labels.push_back(LabelDecl{Span{}, Span{}, "l", id("occupied")});
  file.rewards.push_back(RewardDecl{Span{},
                                    Span{},
                                    std::string("time"),
                                    {RewardItem{Span{}, make_expr(Span{}, Literal{true}), num(1)},
                                     RewardItem{Span{}, make_expr(Span{}, LabelRef{"l"}),
                                                bin(BinaryOp::mul, id("x"), real(0.5))}}});
  file.rewards.push_back(
      RewardDecl{Span{},
                 Span{},
                 std::nullopt,
                 {RewardItem{Span{}, make_expr(Span{}, LabelRef{"g"}), num(2)}}});
  file.properties.push_back(Property{Span{}, std::nullopt, s});
  EXPECT_EQ(print(file),
            "label \"l\" = occupied;\n"
            "rewards \"time\"\n  true : 1;\n  \"l\" : x * 0.5;\nendrewards\n"
            "rewards\n  \"g\" : 2;\nendrewards\n"
            "S=? [ x ]\n");
}

TEST(SameTree, RewardOperators) {
  auto r = [](std::int64_t k, std::optional<std::int64_t> index) {
    return reward({Span{}, std::nullopt, index}, Comparison::query, nullptr,
                  RewardPathKind::cumulative, num(k));
  };
  EXPECT_TRUE(same_tree(*r(2, 1), *r(2, 1)));
  EXPECT_FALSE(same_tree(*r(2, 1), *r(3, 1)));
  EXPECT_FALSE(same_tree(*r(2, 1), *r(2, 2)));
  EXPECT_FALSE(same_tree(*r(2, 1), *r(2, std::nullopt)));
  EXPECT_FALSE(same_tree(*r(2, std::nullopt), *reward({}, Comparison::query, nullptr,
                                                      RewardPathKind::instantaneous, num(2))));
}

TEST(SameTree, IgnoresSpansOnly) {
  ExprPtr a = bin(BinaryOp::add, id("x"), num(1));
  ExprPtr b = make_expr(Span{3, 9}, Binary{BinaryOp::add, make_expr(Span{3, 4}, Identifier{"x"}),
                                           make_expr(Span{8, 9}, Literal{std::int64_t{1}})});
  EXPECT_TRUE(same_tree(*a, *b));
  EXPECT_FALSE(same_tree(*a, *bin(BinaryOp::sub, id("x"), num(1))));
  EXPECT_FALSE(same_tree(*a, *bin(BinaryOp::add, id("x"), real(1.0))));  // int vs double
  EXPECT_FALSE(same_tree(*a, *bin(BinaryOp::add, id("y"), num(1))));
  EXPECT_FALSE(same_tree(*id("x"), *make_expr(Span{}, Identifier{"x", NameKind::variable})));
}

}  // namespace
}  // namespace hrisk::properties
