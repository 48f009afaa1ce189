#pragma once

// The property-file grammar (Boost.Spirit X3): attributes, tokens, semantic actions and rules,
// as in the X3 examples' `*_def.hpp`. Included by lang/grammar.cpp only.
//
// The X3 rules below build the AST of properties/ast.hpp directly through semantic actions, so
// that every node gets its source span. Structure, following the X3 calc/rexpr examples: a
// skipper, tokens, the expression levels (PRISM's precedence, weakest first), path formulas,
// the kinds of item. lang::parse drives the grammar one item at a time, so that it can report a
// syntax error and resume at the next `;`/line (error recovery stays in plain C++); a `rewards`
// block is driven one reward item at a time the same way.
//
// `R` and `S` are not reserved (a model may have variables with those names, as PRISM's may
// not): they start an operator only when followed by `{`, `=?`, or a comparison, a bound and
// `[`. Telling the last form from a comparison `R < k` means parsing the bound before deciding;
// `once` remembers where that failed, so that a bound is never parsed more than twice however
// deeply such attempts nest (while tried, R and S count as a nesting level, as P does). `C` and
// `I` are keywords only inside the brackets of R.
//
// Robustness: recursion in the grammar happens only through `primary` (parentheses, P, filter,
// calls, bounds), which is guarded by a nesting counter; operator chains are parsed by loops,
// and the tree depth they produce is limited too, so that the recursive passes over the AST
// (printer, check, destructors) cannot overflow the stack either.

#include <algorithm>
#include <boost/fusion/include/at_c.hpp>
#include <boost/spirit/home/x3.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <utility>

#include "lang/detail/directives.hpp"

namespace hrisk::lang::detail {

namespace {

namespace fusion = boost::fusion;

// ---------------------------------------------------------------------------------------------
// Attributes

/// An expression with the depth of its tree.
struct Node {
  ExprPtr e;
  std::uint32_t depth = 1;
};

struct PathNode {
  PathPtr p;
  std::uint32_t depth = 1;
};

struct BoundNode {
  TimeBound b;
  std::uint32_t depth = 0;
};

struct ProbCmp {
  Comparison comparison = Comparison::query;
  Node bound;
};

struct Name {
  std::string text;
  Span span;
};

/// `{"name"}` or `{2}` after R; `end` is where the `}` ends.
struct RefNode {
  std::optional<std::string> name;
  std::optional<std::int64_t> index;
  std::uint32_t end = 0;
  bool present = false;
};

/// What follows `R`: the structure (if given) and the comparison.
struct RewardHead {
  RefNode ref;
  ProbCmp cmp;
};

struct RewardPathNode {
  RewardPath path;
  std::uint32_t depth = 0;
};

template <typename T>
Node make_node(State& st, Span span, T node, std::uint32_t child_depth) {
  const std::uint32_t depth = child_depth + 1;
  if (depth > max_tree_depth) {
    throw SyntaxError{st.base + span.begin, "expression nested too deeply (more than " +
                                                std::to_string(max_tree_depth) + " levels)"};
  }
  return {make_expr(span, std::move(node)), depth};
}

Node make_binary(State& st, BinaryOp op, const Node& lhs, const Node& rhs) {
  return make_node(st, Span{lhs.e->span.begin, rhs.e->span.end}, Binary{op, lhs.e, rhs.e},
                   std::max(lhs.depth, rhs.depth));
}

// ---------------------------------------------------------------------------------------------
// Tokens

const auto id_char = x3::char_("a-zA-Z0-9_");
const auto digit = x3::char_("0-9");

auto kw(const char* word) { return x3::lexeme[x3::lit(word) >> !id_char]; }

bool is_reserved(std::string_view w) {
  static constexpr std::string_view reserved[] = {
      "true",   "false", "P",     "X",       "U",   "F",   "G",   "filter",  "const",     "int",
      "double", "bool",  "label", "formula", "min", "max", "abs", "rewards", "endrewards"};
  for (std::string_view r : reserved) {
    if (w == r) return true;
  }
  return false;
}

const x3::symbols<BinaryOp> eq_ops({{"=", BinaryOp::eq}, {"!=", BinaryOp::ne}}, "'=' or '!='");
const x3::symbols<BinaryOp> rel_ops(
    {{"<", BinaryOp::lt}, {"<=", BinaryOp::le}, {">", BinaryOp::gt}, {">=", BinaryOp::ge}},
    "a comparison");
const x3::symbols<BinaryOp> add_ops({{"+", BinaryOp::add}, {"-", BinaryOp::sub}}, "'+' or '-'");
const x3::symbols<BinaryOp> mul_ops({{"*", BinaryOp::mul}, {"/", BinaryOp::div}}, "'*' or '/'");
const x3::symbols<Comparison> prob_cmps(
    {{"<", Comparison::lt}, {"<=", Comparison::le}, {">", Comparison::gt}, {">=", Comparison::ge}},
    "a comparison");
const x3::symbols<Type> type_names(
    {{"int", Type::integer}, {"double", Type::real}, {"bool", Type::boolean}}, "a type");
const x3::symbols<FilterOp> filter_ops({{"min", FilterOp::min},
                                        {"max", FilterOp::max},
                                        {"avg", FilterOp::avg},
                                        {"sum", FilterOp::sum},
                                        {"count", FilterOp::count},
                                        {"forall", FilterOp::forall},
                                        {"exists", FilterOp::exists},
                                        {"first", FilterOp::first},
                                        {"print", FilterOp::print},
                                        {"state", FilterOp::state}},
                                       "a filter operator");

// ---------------------------------------------------------------------------------------------
// Semantic actions

const auto make_name = [](auto& ctx) {
  const State& st = x3::get<state_tag>(ctx);
  const Range& r = x3::_attr(ctx);
  std::string text(r.begin(), r.end());
  if (is_reserved(text)) {
    x3::_pass(ctx) = false;
    return;
  }
  x3::_val(ctx) = Name{std::move(text), span_of(st, r)};
};

const auto make_label_name = [](auto& ctx) {
  const State& st = x3::get<state_tag>(ctx);
  const Range& r = x3::_attr(ctx);
  x3::_val(ctx) = Name{std::string(r.begin() + 1, r.end() - 1), span_of(st, r)};
};

const auto make_number = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  const Range& r = x3::_attr(ctx);
  const std::string_view text(r.begin(), r.size());
  const Span span = span_of(st, r);
  if (text.find_first_of(".eE") == std::string_view::npos) {
    std::int64_t value = 0;
    auto [p, ec] = std::from_chars(r.begin(), r.end(), value);
    if (ec != std::errc() || p != r.end()) {
      throw SyntaxError{r.begin(), "integer literal '" + std::string(text) + "' is too large"};
    }
    x3::_val(ctx) = make_node(st, span, Literal{value}, 0);
  } else {
    double value = 0;
    auto [p, ec] = std::from_chars(r.begin(), r.end(), value);
    if (ec != std::errc() || p != r.end()) {
      // from_chars says only "out of range"; strtod tells underflow (0 or subnormal) from
      // overflow (infinity).
      const double approx = std::strtod(std::string(text).c_str(), nullptr);
      throw SyntaxError{
          r.begin(), "number '" + std::string(text) +
                         (std::isinf(approx) ? "' overflows a double (the largest is about 1.8e308)"
                                             : "' underflows a double (the smallest positive is "
                                               "about 4.9e-324); write 0 if 0 is meant")};
    }
    x3::_val(ctx) = make_node(st, span, Literal{value}, 0);
  }
};

template <bool Value>
const auto make_bool = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  x3::_val(ctx) = make_node(st, span_of(st, x3::_attr(ctx)), Literal{Value}, 0);
};

const auto make_identifier = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  const Name& n = x3::_attr(ctx);
  x3::_val(ctx) = make_node(st, n.span, Identifier{n.text}, 0);
};

const auto make_label_ref = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  const Name& n = x3::_attr(ctx);
  x3::_val(ctx) = make_node(st, n.span, LabelRef{n.text}, 0);
};

const auto copy_node = [](auto& ctx) { x3::_val(ctx) = x3::_attr(ctx); };

// a (op b)* with one operator per level: folds to the left.
template <BinaryOp Op>
const auto fold_left_same = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  Node lhs = fusion::at_c<0>(attr);
  for (const Node& rhs : fusion::at_c<1>(attr)) lhs = make_binary(st, Op, lhs, rhs);
  x3::_val(ctx) = lhs;
};

// a (op b)* with several operators per level (symbol attribute): folds to the left.
const auto fold_left = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  Node lhs = fusion::at_c<0>(attr);
  for (const auto& op_rhs : fusion::at_c<1>(attr)) {
    lhs = make_binary(st, fusion::at_c<0>(op_rhs), lhs, fusion::at_c<1>(op_rhs));
  }
  x3::_val(ctx) = lhs;
};

// a (=> b)*: folds to the right (a => b => c is a => (b => c)).
const auto fold_implies = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  const Node& first = fusion::at_c<0>(attr);
  const auto& rest = fusion::at_c<1>(attr);
  if (rest.empty()) {
    x3::_val(ctx) = first;
    return;
  }
  Node rhs = rest.back();
  for (std::size_t i = rest.size() - 1; i-- > 0;) {
    rhs = make_binary(st, BinaryOp::implies, rest[i], rhs);
  }
  x3::_val(ctx) = make_binary(st, BinaryOp::implies, first, rhs);
};

// (op)+ operand: prefix operators, innermost last.
template <UnaryOp Op>
const auto fold_prefix = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  const auto& ops = fusion::at_c<0>(attr);
  Node operand = fusion::at_c<1>(attr);
  for (std::size_t i = ops.size(); i-- > 0;) {
    operand = make_node(st, Span{offset(st, ops[i].begin()), operand.e->span.end},
                        Unary{Op, operand.e}, operand.depth);
  }
  x3::_val(ctx) = operand;
};

const auto make_call = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  const Range& name = fusion::at_c<0>(attr);
  const std::string_view word(name.begin(), name.size());
  Call call;
  call.function = word == "min" ? Function::min : word == "max" ? Function::max : Function::abs;
  std::uint32_t depth = fusion::at_c<1>(attr).depth;
  call.args.push_back(fusion::at_c<1>(attr).e);
  for (const Node& arg : fusion::at_c<2>(attr)) {
    call.args.push_back(arg.e);
    depth = std::max(depth, arg.depth);
  }
  x3::_val(ctx) =
      make_node(st, Span{offset(st, name.begin()), fusion::at_c<3>(attr)}, std::move(call), depth);
};

const auto make_filter = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  Filter f;
  f.op = fusion::at_c<1>(attr);
  const Node& prop = fusion::at_c<2>(attr);
  f.property = prop.e;
  std::uint32_t depth = prop.depth;
  if (const auto& states = fusion::at_c<3>(attr)) {
    f.states = states->e;
    depth = std::max(depth, states->depth);
  }
  x3::_val(ctx) = make_node(
      st, Span{offset(st, fusion::at_c<0>(attr).begin()), fusion::at_c<4>(attr)}, f, depth);
};

const auto make_query = [](auto& ctx) { x3::_val(ctx) = ProbCmp{Comparison::query, {}}; };
const auto make_cmp = [](auto& ctx) {
  auto& attr = x3::_attr(ctx);
  x3::_val(ctx) = ProbCmp{fusion::at_c<0>(attr), fusion::at_c<1>(attr)};
};

const auto make_prob = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  const ProbCmp& cmp = fusion::at_c<1>(attr);
  const PathNode& path = fusion::at_c<2>(attr);
  ProbOp op{cmp.comparison, cmp.bound.e, path.p};
  const std::uint32_t depth = std::max(path.depth, cmp.bound.e ? cmp.bound.depth : 0u);
  x3::_val(ctx) = make_node(
      st, Span{offset(st, fusion::at_c<0>(attr).begin()), fusion::at_c<3>(attr)}, op, depth);
};

// MDP operators: a clear error rather than "expected an expression".
const auto refuse_pmin = [](auto& ctx) {
  throw SyntaxError{x3::_attr(ctx).begin(),
                    "Pmin/Pmax are for MDPs; a DTMC has one value: use P=?"};
};
const auto refuse_rmin = [](auto& ctx) {
  throw SyntaxError{x3::_attr(ctx).begin(),
                    "Rmin/Rmax are for MDPs; a DTMC has one value: use R=?"};
};

const auto copy_cmp = [](auto& ctx) { x3::_val(ctx) = x3::_attr(ctx); };

// `R<= [`, `S> [`: the bound is missing (else the fallback, a comparison `R <= ...`, would
// report a missing expression).
const auto missing_reward_bound = [](auto& ctx) {
  throw SyntaxError{x3::_attr(ctx).end(), "expected a reward bound"};
};
const auto missing_probability_bound = [](auto& ctx) {
  throw SyntaxError{x3::_attr(ctx).end(), "expected a probability bound"};
};

const auto make_ref_name = [](auto& ctx) {
  RefNode ref;
  ref.name = x3::_attr(ctx).text;
  x3::_val(ctx) = ref;
};

const auto make_ref_index = [](auto& ctx) {
  const Range& r = x3::_attr(ctx);
  std::int64_t value = 0;
  auto [p, ec] = std::from_chars(r.begin(), r.end(), value);
  if (ec != std::errc() || p != r.end()) {
    throw SyntaxError{
        r.begin(), "reward structure index '" + std::string(r.begin(), r.end()) + "' is too large"};
  }
  RefNode ref;
  ref.index = value;
  x3::_val(ctx) = ref;
};

const auto finish_ref = [](auto& ctx) {
  auto& attr = x3::_attr(ctx);
  RefNode ref = fusion::at_c<0>(attr);
  ref.end = fusion::at_c<1>(attr);
  ref.present = true;
  x3::_val(ctx) = ref;
};

const auto head_with_ref = [](auto& ctx) {
  auto& attr = x3::_attr(ctx);
  x3::_val(ctx) = RewardHead{fusion::at_c<0>(attr), fusion::at_c<1>(attr)};
};
const auto head_plain = [](auto& ctx) { x3::_val(ctx) = RewardHead{RefNode{}, x3::_attr(ctx)}; };

template <RewardPathKind Kind>
const auto make_step_reward = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  const Node& bound = fusion::at_c<1>(attr);
  RewardPathNode n;
  n.path.span = Span{offset(st, fusion::at_c<0>(attr).begin()), bound.e->span.end};
  n.path.kind = Kind;
  n.path.bound = bound.e;
  n.depth = bound.depth;
  x3::_val(ctx) = n;
};

const auto make_reach_reward = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  const Node& target = fusion::at_c<1>(attr);
  RewardPathNode n;
  n.path.span = Span{offset(st, fusion::at_c<0>(attr).begin()), target.e->span.end};
  n.path.kind = RewardPathKind::reachability;
  n.path.target = target.e;
  n.depth = target.depth;
  x3::_val(ctx) = n;
};

const auto make_long_run_reward = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  RewardPathNode n;
  n.path.span = span_of(st, x3::_attr(ctx));
  n.path.kind = RewardPathKind::steady_state;
  x3::_val(ctx) = n;
};

const auto refuse_bounded_f = [](auto& ctx) {
  throw SyntaxError{x3::_attr(ctx).end(),
                    "the F of an R operator takes no step bound (the reward cumulated over the "
                    "first k steps is C<=k)"};
};

const auto make_reward = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  const Range& r = fusion::at_c<0>(attr);
  const RewardHead& head = fusion::at_c<1>(attr);
  const RewardPathNode& path = fusion::at_c<2>(attr);
  RewardOp op;
  op.structure.span =
      Span{offset(st, r.begin()), head.ref.present ? head.ref.end : offset(st, r.end())};
  op.structure.name = head.ref.name;
  op.structure.index = head.ref.index;
  op.comparison = head.cmp.comparison;
  op.bound = head.cmp.bound.e;
  op.path = path.path;
  const std::uint32_t depth = std::max(path.depth, head.cmp.bound.e ? head.cmp.bound.depth : 0u);
  x3::_val(ctx) =
      make_node(st, Span{offset(st, r.begin()), fusion::at_c<3>(attr)}, std::move(op), depth);
};

const auto make_steady = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  const ProbCmp& cmp = fusion::at_c<1>(attr);
  const Node& formula = fusion::at_c<2>(attr);
  SteadyOp op{cmp.comparison, cmp.bound.e, formula.e};
  const std::uint32_t depth = std::max(formula.depth, cmp.bound.e ? cmp.bound.depth : 0u);
  x3::_val(ctx) = make_node(
      st, Span{offset(st, fusion::at_c<0>(attr).begin()), fusion::at_c<3>(attr)}, op, depth);
};

template <TimeBound::Kind Kind>
const auto make_open_bound = [](auto& ctx) {
  const Node& n = x3::_attr(ctx);
  BoundNode b;
  b.b.kind = Kind;
  if constexpr (Kind == TimeBound::Kind::le || Kind == TimeBound::Kind::lt) {
    b.b.upper = n.e;
  } else {
    b.b.lower = n.e;
  }
  b.depth = n.depth;
  x3::_val(ctx) = b;
};

const auto make_interval = [](auto& ctx) {
  auto& attr = x3::_attr(ctx);
  const Node& lo = fusion::at_c<0>(attr);
  const Node& hi = fusion::at_c<1>(attr);
  BoundNode b;
  b.b.kind = TimeBound::Kind::interval;
  b.b.lower = lo.e;
  b.b.upper = hi.e;
  b.depth = std::max(lo.depth, hi.depth);
  x3::_val(ctx) = b;
};

const auto make_no_bound = [](auto& ctx) { x3::_val(ctx) = BoundNode{}; };

PathNode path_node(State& st, Span span, PathKind kind, const BoundNode& bound, const Node* lhs,
                   const Node& rhs) {
  auto p = std::make_shared<PathFormula>();
  p->span = span;
  p->kind = kind;
  p->bound = bound.b;
  p->lhs = lhs ? lhs->e : nullptr;
  p->rhs = rhs.e;
  std::uint32_t depth = std::max(bound.depth, rhs.depth);
  if (lhs) depth = std::max(depth, lhs->depth);
  ++depth;
  if (depth > max_tree_depth) {
    throw SyntaxError{st.base + span.begin, "expression nested too deeply"};
  }
  return {std::move(p), depth};
}

const auto make_next = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  const Node& rhs = fusion::at_c<1>(attr);
  x3::_val(ctx) = path_node(st, Span{offset(st, fusion::at_c<0>(attr).begin()), rhs.e->span.end},
                            PathKind::next, BoundNode{}, nullptr, rhs);
};

template <PathKind Kind>
const auto make_unary_path = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  const Node& rhs = fusion::at_c<2>(attr);
  x3::_val(ctx) = path_node(st, Span{offset(st, fusion::at_c<0>(attr).begin()), rhs.e->span.end},
                            Kind, fusion::at_c<1>(attr), nullptr, rhs);
};

const auto make_until = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  const Node& lhs = fusion::at_c<0>(attr);
  const Node& rhs = fusion::at_c<2>(attr);
  x3::_val(ctx) = path_node(st, Span{lhs.e->span.begin, rhs.e->span.end}, PathKind::until,
                            fusion::at_c<1>(attr), &lhs, rhs);
};

const auto add_const = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  ConstDecl c;
  c.span = Span{offset(st, fusion::at_c<0>(attr).begin()), fusion::at_c<4>(attr)};
  c.type = fusion::at_c<1>(attr).value_or(Type::integer);
  const Name& name = fusion::at_c<2>(attr);
  c.name = name.text;
  c.name_span = name.span;
  if (const auto& value = fusion::at_c<3>(attr)) c.value = value->e;
  st.file->constants.push_back(std::move(c));
};

const auto add_label = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  const Name& name = fusion::at_c<1>(attr);
  st.file->labels.push_back(
      LabelDecl{Span{offset(st, fusion::at_c<0>(attr).begin()), fusion::at_c<3>(attr)}, name.span,
                name.text, fusion::at_c<2>(attr).e});
};

const auto add_formula = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  const Name& name = fusion::at_c<1>(attr);
  st.file->formulas.push_back(
      FormulaDecl{Span{offset(st, fusion::at_c<0>(attr).begin()), fusion::at_c<3>(attr)}, name.span,
                  name.text, fusion::at_c<2>(attr).e});
};

const auto start_rewards = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  const Range& keyword = fusion::at_c<0>(attr);
  st.rewards->span.begin = offset(st, keyword.begin());
  if (const auto& name = fusion::at_c<1>(attr)) {
    st.rewards->name = name->text;
    st.rewards->name_span = name->span;
  } else {
    st.rewards->name_span = span_of(st, keyword);
  }
};

const auto add_reward_item = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  const Node& guard = fusion::at_c<0>(attr);
  st.rewards->items.push_back(RewardItem{Span{guard.e->span.begin, fusion::at_c<2>(attr)}, guard.e,
                                         fusion::at_c<1>(attr).e});
};

// PRISM's `[action] guard : value;`: parsed whole (so that parsing goes on), then refused.
const auto refuse_transition_item = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  st.diags->push_back({Severity::error,
                       Span{offset(st, fusion::at_c<0>(attr).begin()), fusion::at_c<1>(attr)},
                       "a property file has no actions: transition rewards ('[action] guard : "
                       "value;') must come from the model (import a .trew file with "
                       "--trans-rewards)"});
};

const auto add_property = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  auto& attr = x3::_attr(ctx);
  const Name& name = fusion::at_c<0>(attr);
  const Node& expr = fusion::at_c<1>(attr);
  st.file->properties.push_back(
      Property{Span{name.span.begin, expr.e->span.end}, name.text, expr.e});
};

const auto add_unnamed_property = [](auto& ctx) {
  State& st = x3::get<state_tag>(ctx);
  const Node& expr = x3::_attr(ctx);
  st.file->properties.push_back(Property{expr.e->span, std::nullopt, expr.e});
};

// ---------------------------------------------------------------------------------------------
// Rules

const x3::rule<class name_rule, Name> name = "a name";
const x3::rule<class label_name_rule, Name> label_name = "a label name";
const x3::rule<class number_rule, Node> number = "a number";
const x3::rule<class expr_rule, Node> expr = "an expression";
const x3::rule<class iff_rule, Node> iff_expr = "an expression";
const x3::rule<class or_rule, Node> or_expr = "an expression";
const x3::rule<class and_rule, Node> and_expr = "an expression";
const x3::rule<class not_rule, Node> not_expr = "an expression";
const x3::rule<class eq_rule, Node> eq_expr = "an expression";
const x3::rule<class rel_rule, Node> rel_expr = "an expression";
const x3::rule<class add_rule, Node> add_expr = "an expression";
const x3::rule<class mul_rule, Node> mul_expr = "an expression";
const x3::rule<class unary_rule, Node> unary_expr = "an expression";
const x3::rule<class primary_rule, Node> primary = "an expression";
const x3::rule<class atom_rule, Node> atom = "an expression";
const x3::rule<class true_rule, Node> true_lit = "true";
const x3::rule<class false_rule, Node> false_lit = "false";
const x3::rule<class label_ref_rule, Node> label_ref = "a label";
const x3::rule<class identifier_rule, Node> identifier = "a name";
const x3::rule<class paren_rule, Node> paren = "a parenthesised expression";
const x3::rule<class call_rule, Node> call = "a function call";
const x3::rule<class filter_rule, Node> filter = "a filter";
const x3::rule<class prob_rule, Node> prob_op = "a P operator";
const x3::rule<class prob_cmp_rule, ProbCmp> prob_cmp = "a P comparison";
const x3::rule<class bound_rule, BoundNode> time_bound = "a time bound";
const x3::rule<class mdp_op_rule, Node> mdp_op = "an MDP operator";
const x3::rule<class reward_op_rule, Node> reward_op = "an R operator";
const x3::rule<class reward_head_rule, RewardHead> reward_head = "an R operator";
const x3::rule<class reward_ref_rule, RefNode> reward_ref = "a reward structure";
const x3::rule<class reward_key_rule, RefNode> reward_key = "a reward structure";
const x3::rule<class reward_cmp_rule, ProbCmp> reward_cmp = "an R comparison";
const x3::rule<class query_cmp_rule, ProbCmp> query_cmp = "'=?'";
const x3::rule<class soft_cmp_rule, ProbCmp> soft_cmp = "a comparison and a bound";
const x3::rule<class reward_path_rule, RewardPathNode> reward_path = "a reward formula";
const x3::rule<class steady_op_rule, Node> steady_op = "an S operator";
const x3::rule<class steady_cmp_rule, ProbCmp> steady_cmp = "an S comparison";
const x3::rule<class rewards_head_rule> rewards_head = "a reward structure";
const x3::rule<class reward_item_rule> reward_item = "a reward item";
const x3::rule<class path_rule, PathNode> path = "a path formula";
const x3::rule<class item_rule> item = "a declaration or a property";

const auto name_def = token[x3::lexeme[x3::char_("a-zA-Z_") >> *id_char]][make_name];
const auto label_name_def =
    token[quoted("'\"' to close the label name (strings end at the end of the line)")]
         [make_label_name];

const auto number_def =
    token[x3::lexeme[+digit >> -('.' >> *digit) >>
                     -(x3::char_("eE") >> -x3::char_("+-") >> +digit)]][make_number];

// Weakest first; PRISM's order (docs/property-language.md has the table).
const auto expr_def =
    (iff_expr >> *("=>" >> expect("an expression after '=>'", iff_expr)))[fold_implies];
const auto iff_expr_def = (or_expr >> *("<=>" >> expect("an expression after '<=>'",
                                                        or_expr)))[fold_left_same<BinaryOp::iff>];
const auto or_expr_def =
    (and_expr >>
     *('|' >> expect("an expression after '|'", and_expr)))[fold_left_same<BinaryOp::logical_or>];
const auto and_expr_def =
    (not_expr >>
     *('&' >> expect("an expression after '&'", not_expr)))[fold_left_same<BinaryOp::logical_and>];
const auto not_expr_def =
    (+token[x3::lit('!') >> !x3::lit('=')] >>
     expect("an expression after '!'", eq_expr))[fold_prefix<UnaryOp::logical_not>] |
    eq_expr[copy_node];
const auto eq_expr_def =
    (rel_expr >>
     *((eq_ops - "=>") >> expect("an expression after the comparison", rel_expr)))[fold_left];
const auto rel_expr_def =
    (add_expr >>
     *((rel_ops - "<=>") >> expect("an expression after the comparison", add_expr)))[fold_left];
const auto add_expr_def =
    (mul_expr >> *(add_ops >> expect("an expression after the operator", mul_expr)))[fold_left];
const auto mul_expr_def =
    (unary_expr >> *(mul_ops >> expect("an expression after the operator", unary_expr)))[fold_left];
const auto unary_expr_def =
    (+token[x3::lit('-')] >>
     expect("an expression after '-'", primary))[fold_prefix<UnaryOp::negate>] |
    primary[copy_node];
const auto primary_def = nest[atom];
// No semantic action directly in atom_def (X3 would then drop the alternatives' attributes).
const auto atom_def = number | true_lit | false_lit | prob_op | once<0>[reward_op] |
                      once<1>[steady_op] | mdp_op | filter | call | label_ref | identifier | paren;
const auto true_lit_def = token[kw("true")][make_bool<true>];
const auto false_lit_def = token[kw("false")][make_bool<false>];
const auto label_ref_def = label_name[make_label_ref];
const auto identifier_def = name[make_identifier];
const auto paren_def = '(' >> expect("an expression", expr) >> expect("')'", ')');

const auto call_def =
    (token[x3::lexeme[(x3::lit("min") | x3::lit("max") | x3::lit("abs")) >> !id_char]] >>
     expect("'(' after the function name", '(') >> expect("an argument", expr) >>
     *(',' >> expect("an argument", expr)) >> expect("')' to close the argument list", ')') >>
     there)[make_call];

const auto filter_def =
    (token[kw("filter")] >> expect("'(' after 'filter'", '(') >>
     expect("a filter operator (min, max, avg, sum, count, forall, exists, first, print, state)",
            x3::lexeme[filter_ops >> !id_char]) >>
     expect("',' after the filter operator", ',') >> expect("a property", expr) >>
     -(',' >> expect("a state formula", expr)) >> expect("')' to close the filter", ')') >>
     there)[make_filter];

const auto prob_cmp_def =
    x3::lit("=?")[make_query] | token[kw("min") | kw("max")][refuse_pmin] |
    ((prob_cmps - "<=>") >> expect("a probability bound", add_expr))[make_cmp];

const auto prob_op_def =
    (token[kw("P")] >> expect("'=?' or a comparison (<, <=, >, >=) after 'P'", prob_cmp) >>
     expect("'[' to open the path formula", '[') >> expect("a path formula", path) >>
     expect("']' to close the path formula", ']') >> there)[make_prob];

// `Pmin=?`, `Rmax=?`: refused (PRISM's MDP operators); `Pmin` alone stays a name.
const auto mdp_op_def = (token[kw("Pmin") | kw("Pmax")] >> &x3::lit("=?"))[refuse_pmin] |
                        (token[kw("Rmin") | kw("Rmax")] >> &x3::lit("=?"))[refuse_rmin];

// R{"name"}, R{2}: PRISM's reward structure by name or 1-based index.
const auto reward_key_def =
    label_name[make_ref_name] | token[x3::lexeme[+digit >> !id_char]][make_ref_index];
const auto reward_ref_def =
    ('{' >> expect("a reward structure name in double quotes or an index (1, 2, ...) after '{'",
                   reward_key) >>
     expect("'}' after the reward structure", '}') >> there)[finish_ref];
const auto query_cmp_def = x3::lit("=?")[make_query];
const auto soft_cmp_def = ((prob_cmps - "<=>") >> add_expr)[make_cmp];
const auto reward_cmp_def = x3::lit("=?")[make_query] | token[kw("min") | kw("max")][refuse_rmin] |
                            ((prob_cmps - "<=>") >> expect("a reward bound", add_expr))[make_cmp];
// After `{...}` or `=?` this is an R operator; `R <= k` is one only if `[` follows.
const auto reward_head_def =
    (reward_ref >> expect("'=?' or a comparison (<, <=, >, >=) after the reward structure",
                          reward_cmp))[head_with_ref] |
    query_cmp[head_plain] | token[kw("min") | kw("max")][refuse_rmin] |
    (token[prob_cmps - "<=>"] >> &x3::lit('['))[missing_reward_bound] |
    (soft_cmp >> &x3::lit('['))[head_plain];
const auto reward_path_def =
    (token[kw("C")] >> expect("'<=' after 'C' (the reward cumulated over k steps: C<=k)", "<=") >>
     expect("a step bound after 'C<='", add_expr))[make_step_reward<RewardPathKind::cumulative>] |
    (token[kw("I")] >> expect("'=' after 'I' (the reward at step k: I=k)", '=') >>
     expect("a step bound after 'I='", add_expr))[make_step_reward<RewardPathKind::instantaneous>] |
    (token[kw("F")] >> &x3::char_("<>["))[refuse_bounded_f] |
    (token[kw("F")] >> expect("a state formula after 'F'", expr))[make_reach_reward] |
    token[kw("S")][make_long_run_reward];
const auto reward_op_def =
    (token[kw("R")] >> reward_head >> expect("'[' to open the reward formula", '[') >>
     expect("'C<=', 'I=', 'F' or 'S' in an R operator", reward_path) >>
     expect("']' to close the reward formula", ']') >> there)[make_reward];

const auto steady_cmp_def = query_cmp[copy_cmp] |
                            (token[prob_cmps - "<=>"] >> &x3::lit('['))[missing_probability_bound] |
                            (soft_cmp >> &x3::lit('['))[copy_cmp];
const auto steady_op_def =
    (token[kw("S")] >> steady_cmp >> expect("'[' to open the state formula of S", '[') >>
     expect("a state formula", expr) >> expect("']' to close the S operator", ']') >>
     there)[make_steady];

const auto time_bound_def =
    ("<=" >> expect("a step bound after '<='", add_expr))[make_open_bound<TimeBound::Kind::le>] |
    ('<' >> expect("a step bound after '<'", add_expr))[make_open_bound<TimeBound::Kind::lt>] |
    (">=" >> expect("a step bound after '>='", add_expr))[make_open_bound<TimeBound::Kind::ge>] |
    ('>' >> expect("a step bound after '>'", add_expr))[make_open_bound<TimeBound::Kind::gt>] |
    ('[' >> expect("a lower step bound", expr) >> expect("',' in the step interval", ',') >>
     expect("an upper step bound", expr) >>
     expect("']' to close the step interval", ']'))[make_interval] |
    x3::eps[make_no_bound];

const auto path_def =
    (token[kw("X")] >> expect("a state formula after 'X'", expr))[make_next] |
    (token[kw("F")] >> time_bound >>
     expect("a state formula after 'F'", expr))[make_unary_path<PathKind::eventually>] |
    (token[kw("G")] >> time_bound >>
     expect("a state formula after 'G'", expr))[make_unary_path<PathKind::globally>] |
    (expr >> expect("a temporal operator (X, F, G or U)", kw("U")) >> time_bound >>
     expect("a state formula after 'U'", expr))[make_until];

const auto const_decl =
    (token[kw("const")] >> -(&(kw("int") | kw("double") | kw("bool")) >> type_names) >>
     expect("a constant name", name) >> -('=' >> expect("an expression", expr)) >>
     expect("';' after the constant declaration", ';') >> there)[add_const];
const auto label_decl =
    (token[kw("label")] >> expect("a label name in double quotes", label_name) >>
     expect("'=' after the label name", '=') >> expect("a state formula", expr) >>
     expect("';' after the label definition", ';') >> there)[add_label];
const auto formula_decl =
    (token[kw("formula")] >> expect("a formula name", name) >>
     expect("'=' after the formula name", '=') >> expect("an expression", expr) >>
     expect("';' after the formula definition", ';') >> there)[add_formula];
// Attributes are not rolled back on backtracking, hence two alternatives, not -(name >> ':').
const auto property_item = (label_name >> ':' >> expr)[add_property] | expr[add_unnamed_property];
const auto item_def = const_decl | label_decl | formula_decl | property_item;

// `rewards ["name"]`: a string is the name unless it starts the first item's guard.
const auto rewards_head_def =
    (token[kw("rewards")] >>
     -(&(label_name >> !(x3::char_(":=<>&|*/+-") | x3::lit("!="))) >> label_name))[start_rewards];
const auto reward_item_def =
    (token[x3::lit('[') >> -x3::lexeme[x3::char_("a-zA-Z_") >> *id_char]] >>
     expect("']' to close the action", ']') >> there >> expect("a guard after the action", expr) >>
     expect("':' after the guard of the reward item", ':') >>
     expect("a reward value after ':'", expr) >>
     expect("';' after the reward item", ';'))[refuse_transition_item] |
    (expr >> expect("':' after the guard of the reward item", ':') >>
     expect("a reward value after ':'", expr) >> expect("';' after the reward item", ';') >>
     there)[add_reward_item];

BOOST_SPIRIT_DEFINE(name, label_name, number, expr, iff_expr, or_expr, and_expr, not_expr, eq_expr,
                    rel_expr, add_expr, mul_expr, unary_expr, primary, atom, true_lit, false_lit,
                    label_ref, identifier, paren, call, filter, prob_op, prob_cmp, time_bound, path,
                    item, mdp_op, reward_op, reward_head, reward_ref, reward_key, reward_cmp,
                    query_cmp, soft_cmp, reward_path, steady_op, steady_cmp, rewards_head,
                    reward_item)

}  // namespace

}  // namespace hrisk::lang::detail
