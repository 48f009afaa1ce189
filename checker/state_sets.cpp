// State formulas -> per-state values and state sets, vectorised over all states.
#include "checker/state_sets.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <variant>

#include "checker/filter.hpp"
#include "properties/evaluate.hpp"

namespace hrisk::checker {

namespace p = hrisk::properties;

namespace {

/// `x OP k` or `k OP x` for an integer model variable x and an integer literal k, compared as
/// 64-bit integers (booleans as 0/1); nothing for any other operands. Doubles hold integers
/// exactly only up to 2^53: `x = 9007199254740992` must not hold where x is ...993.
std::optional<std::vector<double>> exact_integer_comparison(const models::Dtmc& model,
                                                            const p::Binary& node) {
  if (node.op < p::BinaryOp::eq || node.op > p::BinaryOp::ge) return std::nullopt;
  const auto* lhs_id = std::get_if<p::Identifier>(&node.lhs->node);
  const auto* rhs_id = std::get_if<p::Identifier>(&node.rhs->node);
  const auto* lhs_lit = std::get_if<p::Literal>(&node.lhs->node);
  const auto* rhs_lit = std::get_if<p::Literal>(&node.rhs->node);
  const bool variable_left = lhs_id != nullptr && rhs_lit != nullptr;
  if (!variable_left && !(rhs_id != nullptr && lhs_lit != nullptr)) return std::nullopt;
  const auto& id = variable_left ? *lhs_id : *rhs_id;
  const auto* k = std::get_if<std::int64_t>(&(variable_left ? rhs_lit : lhs_lit)->value);
  if (id.kind != p::NameKind::variable || k == nullptr) return std::nullopt;
  const auto* v = model.find_variable(id.name);
  if (v == nullptr || v->type != models::StateVariable::Type::integer ||
      v->integers.size() != model.num_states())
    return std::nullopt;
  std::vector<double> out(v->integers.size());
  for (std::size_t s = 0; s < out.size(); ++s) {
    const std::int64_t a = variable_left ? v->integers[s] : *k;
    const std::int64_t b = variable_left ? *k : v->integers[s];
    bool holds = false;
    switch (node.op) {
      case p::BinaryOp::eq: holds = a == b; break;
      case p::BinaryOp::ne: holds = a != b; break;
      case p::BinaryOp::lt: holds = a < b; break;
      case p::BinaryOp::le: holds = a <= b; break;
      case p::BinaryOp::gt: holds = a > b; break;
      default: holds = a >= b; break;
    }
    out[s] = holds ? 1.0 : 0.0;
  }
  return out;
}

}  // namespace

StateFormulaEvaluator::StateFormulaEvaluator(const models::Dtmc& model,
                                             const models::Environment* environment,
                                             OperatorValues operator_values)
    : model_(model), environment_(environment), operator_values_(std::move(operator_values)) {
  if (environment_ != nullptr) atoms_ = environment_->atoms();
}

bool StateFormulaEvaluator::time_varying(const p::Expr& expr) {
  return std::visit(
      [](const auto& node) -> bool {
        using T = std::decay_t<decltype(node)>;
        if constexpr (std::is_same_v<T, p::Identifier>) {
          return node.kind == p::NameKind::atom;
        } else if constexpr (std::is_same_v<T, p::Unary>) {
          return time_varying(*node.operand);
        } else if constexpr (std::is_same_v<T, p::Binary>) {
          return time_varying(*node.lhs) || time_varying(*node.rhs);
        } else if constexpr (std::is_same_v<T, p::Call>) {
          return std::any_of(node.args.begin(), node.args.end(),
                             [](const auto& a) { return time_varying(*a); });
        } else {
          // Literals and labels are static; nested P and filters over atoms are rejected by
          // lang::check.
          return false;
        }
      },
      expr.node);
}

std::vector<double> StateFormulaEvaluator::values(const p::Expr& expr, std::size_t step) const {
  const std::size_t n = model_.num_states();
  return std::visit(
      [&](const auto& node) -> std::vector<double> {
        using T = std::decay_t<decltype(node)>;
        if constexpr (std::is_same_v<T, p::Literal>) {
          return std::vector<double>(n, p::literal_value(node));
        } else if constexpr (std::is_same_v<T, p::Identifier>) {
          if (node.kind == p::NameKind::variable) {
            const auto* v = model_.find_variable(node.name);
            if (v == nullptr)
              throw EvaluationError{"the model has no variable '" + node.name + "'"};
            return v->values;
          }
          if (node.kind == p::NameKind::atom) {
            if (environment_ == nullptr)
              throw EvaluationError{"'" + node.name +
                                    "' is a time-varying atom, but no environment supplies it"};
            for (std::size_t a = 0; a < atoms_.size(); ++a) {
              if (atoms_[a].name != node.name) continue;
              std::vector<double> out(n, 0.0);
              environment_->evaluate(a, step, out);
              return out;
            }
            throw EvaluationError{"the environment does not supply '" + node.name + "'"};
          }
          throw EvaluationError{"unresolved name '" + node.name + "' (internal error)"};
        } else if constexpr (std::is_same_v<T, p::LabelRef>) {
          const auto* set = model_.find_label(node.name);
          if (set == nullptr) throw EvaluationError{"the model has no label \"" + node.name + "\""};
          std::vector<double> out(n);
          for (std::size_t s = 0; s < n; ++s) out[s] = (*set)[s] ? 1.0 : 0.0;
          return out;
        } else if constexpr (std::is_same_v<T, p::Unary>) {
          auto v = values(*node.operand, step);
          for (auto& x : v) x = node.op == p::UnaryOp::logical_not ? (x == 0 ? 1.0 : 0.0) : -x;
          return v;
        } else if constexpr (std::is_same_v<T, p::Binary>) {
          if (auto exact = exact_integer_comparison(model_, node)) return std::move(*exact);
          auto a = values(*node.lhs, step);
          auto b = values(*node.rhs, step);
          for (std::size_t s = 0; s < n; ++s) a[s] = p::apply(node.op, a[s], b[s]);
          return a;
        } else if constexpr (std::is_same_v<T, p::Call>) {
          auto acc = values(*node.args.front(), step);
          if (node.function == p::Function::abs) {
            for (auto& x : acc) x = std::abs(x);
            return acc;
          }
          for (std::size_t k = 1; k < node.args.size(); ++k) {
            auto b = values(*node.args[k], step);
            for (std::size_t s = 0; s < n; ++s)
              acc[s] = node.function == p::Function::min ? std::min(acc[s], b[s])
                                                         : std::max(acc[s], b[s]);
          }
          return acc;
        } else if constexpr (std::is_same_v<T, p::ProbOp> || std::is_same_v<T, p::RewardOp> ||
                             std::is_same_v<T, p::SteadyOp>) {
          auto probs = operator_values_(expr);
          if (node.comparison == p::Comparison::query) return probs;
          const double bound = p::literal_value(*node.bound);
          for (auto& x : probs) x = p::compare(node.comparison, x, bound);
          return probs;
        } else {
          static_assert(std::is_same_v<T, p::Filter>);
          auto inner = values(*node.property, step);
          auto where = node.states ? states(*node.states, step) : *model_.find_label("init");
          auto reduced = reduce_filter(node.op, inner, where);
          if (!reduced.error.empty()) throw EvaluationError{reduced.error};
          return std::vector<double>(n, reduced.value);
        }
      },
      expr.node);
}

models::StateSet StateFormulaEvaluator::states(const p::Expr& expr, std::size_t step) const {
  return models::from_indicator(values(expr, step));
}

StepSets StateFormulaEvaluator::step_sets(const p::Expr& expr, std::size_t horizon) const {
  if (!time_varying(expr)) return StepSets(states(expr, 0));
  std::vector<models::StateSet> sets;
  sets.reserve(horizon + 1);
  for (std::size_t t = 0; t <= horizon; ++t) sets.push_back(states(expr, t));
  return StepSets::per_step(std::move(sets));
}

}  // namespace hrisk::checker
