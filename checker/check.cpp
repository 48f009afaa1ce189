// The checker only dispatches on the formula; the numerics live in next.cpp,
// bounded_until.cpp and until.cpp and see matrices and state sets only (Storm's split).
#include "checker/check.hpp"

#include <algorithm>
#include <stdexcept>

#include "checker/bounded_until.hpp"
#include "checker/filter.hpp"
#include "checker/next.hpp"
#include "checker/state_sets.hpp"
#include "checker/until.hpp"
#include "properties/canonical.hpp"

namespace hrisk::checker {

namespace p = hrisk::properties;

namespace {

double literal_value(const p::Expr& e) {
  return std::visit([](auto v) { return static_cast<double>(v); },
                    std::get<p::Literal>(e.node).value);
}

Threshold::Op threshold_op(p::Comparison c) {
  switch (c) {
    case p::Comparison::lt:
      return Threshold::Op::lt;
    case p::Comparison::le:
      return Threshold::Op::le;
    case p::Comparison::gt:
      return Threshold::Op::gt;
    default:
      return Threshold::Op::ge;
  }
}

/// `1 - x op p`  <=>  `x op' 1 - p`, with op mirrored.
Threshold complement(Threshold t) {
  static constexpr Threshold::Op mirror[] = {Threshold::Op::gt, Threshold::Op::ge,
                                             Threshold::Op::lt, Threshold::Op::le};
  return {mirror[static_cast<int>(t.op)], 1.0 - t.p};
}

class Checker {
 public:
  Checker(const models::Dtmc& model, const models::Environment* environment,
          const CheckOptions& options)
      : model_(model),
        options_(options),
        evaluator_(model, environment, [this](const p::Expr& e) { return operator_values(e); }) {}

  Result run(const p::Expr& property) {
    Result result;
    if (const auto* op = std::get_if<p::ProbOp>(&property.node)) {
      run_prob_op(*op, result);
    } else if (const auto* filter = std::get_if<p::Filter>(&property.node)) {
      auto inner = evaluator_.values(*filter->property, 0);
      auto where =
          filter->states ? evaluator_.states(*filter->states, 0) : *model_.find_label("init");
      auto reduced = reduce_filter(filter->op, inner, where);
      if (!reduced.error.empty()) throw EvaluationError{reduced.error};
      result.boolean = reduced.boolean ||
                       (is_boolean(*filter->property) &&
                        (filter->op == p::FilterOp::first || filter->op == p::FilterOp::state ||
                         filter->op == p::FilterOp::print));
      result.value = reduced.value;
      result.printed = std::move(reduced.printed);
      result.method = top_method_.empty() ? "state-formula" : top_method_;
      result.iterations = top_iterations_;
    } else {
      result.values = evaluator_.values(property, 0);
      result.boolean = is_boolean(property);
      result.method = "state-formula";
      summarise_initial(result);
    }
    return result;
  }

 private:
  static bool is_boolean(const p::Expr& e) {
    return std::visit(
        [](const auto& node) -> bool {
          using T = std::decay_t<decltype(node)>;
          if constexpr (std::is_same_v<T, p::Literal>) {
            return std::holds_alternative<bool>(node.value);
          } else if constexpr (std::is_same_v<T, p::LabelRef>) {
            return true;
          } else if constexpr (std::is_same_v<T, p::Unary>) {
            return node.op == p::UnaryOp::logical_not;
          } else if constexpr (std::is_same_v<T, p::Binary>) {
            return node.op < p::BinaryOp::add;
          } else if constexpr (std::is_same_v<T, p::ProbOp>) {
            return node.comparison != p::Comparison::query;
          } else if constexpr (std::is_same_v<T, p::Filter>) {
            return node.op == p::FilterOp::forall || node.op == p::FilterOp::exists;
          } else {
            return false;  // identifiers: the checker reads values; 0/1 for bool variables
          }
        },
        e.node);
  }

  void summarise_initial(Result& result) const {
    const auto& init = model_.initial_states();
    double lo = result.values[init.front()], hi = lo;
    for (auto s : init) {
      lo = std::min(lo, result.values[s]);
      hi = std::max(hi, result.values[s]);
    }
    result.value = lo;
    if (init.size() > 1) result.range = std::pair{lo, hi};
  }

  void run_prob_op(const p::ProbOp& op, Result& result) {
    const auto path = p::canonicalise(*op.path);
    const auto& init = model_.initial_states();
    const bool bounded_from_zero = path.kind == p::CanonicalPath::Kind::until && path.upper &&
                                   path.lower == 0 && *path.upper >= 0;
    if (op.comparison != p::Comparison::query && init.size() == 1 && options_.allow_forward &&
        bounded_from_zero) {
      run_forward(op, path, result);
      return;
    }
    auto probs = path_values(op);
    result.method = top_method_;
    result.iterations = top_iterations_;
    result.error_bound = top_error_bound_;
    if (op.comparison == p::Comparison::query) {
      result.values = std::move(probs);
      summarise_initial(result);
      return;
    }
    const Threshold t{threshold_op(op.comparison), literal_value(*op.bound)};
    result.boolean = true;
    result.values.resize(probs.size());
    bool all = true;
    std::optional<double> deciding;
    for (std::size_t s = 0; s < probs.size(); ++s) result.values[s] = t.holds(probs[s]);
    for (auto s : init) {
      if (!t.holds(probs[s]) && all) {
        all = false;
        deciding = probs[s];
      }
    }
    result.value = all ? 1.0 : 0.0;
    result.probability = deciding ? *deciding : probs[init.front()];
  }

  void run_forward(const p::ProbOp& op, const p::CanonicalPath& path, Result& result) {
    const auto k = static_cast<std::size_t>(*path.upper);
    auto phi = evaluator_.step_sets(*path.phi, k);
    auto psi_expr = path.psi;
    auto psi = evaluator_.step_sets(*psi_expr, k);
    std::vector<double> initial(model_.num_states(), 0.0);
    initial[model_.initial_states().front()] = 1.0;
    Threshold t{threshold_op(op.comparison), literal_value(*op.bound)};
    const auto inner_t = path.complement ? complement(t) : t;
    auto fwd = forward_bounded_until(model_.transitions(), initial, phi, psi, k, inner_t);
    result.method = "bounded-forward";
    result.boolean = true;
    result.value = fwd.verdict.value_or(false) ? 1.0 : 0.0;
    result.probability = path.complement ? 1.0 - fwd.reached - fwd.undecided : fwd.reached;
    result.stopped_early = fwd.stopped_early;
    result.steps = fwd.steps;
    result.iterations = fwd.steps;
    if (fwd.stopped_early)
      result.range = path.complement
                         ? std::pair{1.0 - fwd.reached - fwd.undecided, 1.0 - fwd.reached}
                         : std::pair{fwd.reached, fwd.reached + fwd.undecided};
  }

  /// Per-state query values of a nested P, R or S operator.
  std::vector<double> operator_values(const p::Expr& e) {
    if (const auto* op = std::get_if<p::ProbOp>(&e.node)) return path_values(*op);
    throw EvaluationError{"R and S operators are not supported yet"};
  }

  /// Probabilities of the path formula of `op` for every state. Records how it ran: nested
  /// operators are computed first, so the outermost one is recorded last.
  std::vector<double> path_values(const p::ProbOp& op) {
    const auto path = p::canonicalise(*op.path);
    const auto& P = model_.transitions();
    const std::size_t n = model_.num_states();
    std::vector<double> x;
    std::string method;
    std::size_t iterations = 0;
    if (path.kind == p::CanonicalPath::Kind::next) {
      auto psi = evaluator_.step_sets(*path.psi, 1);
      x = next(P, psi.at(1));
      method = "next";
      iterations = 1;
    } else if (path.upper) {
      if (*path.upper < path.lower) {
        x.assign(n, 0.0);  // an empty interval, e.g. U<0
        method = "bounded-backward";
      } else {
        const auto upper = static_cast<std::size_t>(*path.upper);
        const auto lower = static_cast<std::size_t>(path.lower);
        auto phi = evaluator_.step_sets(*path.phi, upper);
        auto psi = evaluator_.step_sets(*path.psi, upper);
        x = bounded_until(P, phi, psi, lower, upper);
        method = "bounded-backward";
        iterations = upper;
      }
    } else {
      if (StateFormulaEvaluator::time_varying(*path.phi) ||
          StateFormulaEvaluator::time_varying(*path.psi))
        throw EvaluationError{
            "an unbounded temporal operator needs static labels: bound it by the horizon "
            "(e.g. F<=m) to use time-varying atoms"};
      auto phi = evaluator_.states(*path.phi, 0);
      auto psi = evaluator_.states(*path.psi, 0);
      auto solved = until(P, phi, psi, options_.solver);
      if (!solved.error.empty()) throw EvaluationError{solved.error};
      x = std::move(solved.values);
      method = solved.method;
      iterations = solved.iterations;
      if (solved.method != "graph") {
        double bound = 0;
        for (auto s : model_.initial_states())
          bound = std::max({bound, solved.upper[s] - x[s], x[s] - solved.lower[s]});
        top_error_bound_ = path.lower > 0 ? solved.error_bound : bound;
      }
      // U[a, inf): a further `lower` steps in which phi must hold.
      std::vector<double> y(n, 0.0);
      for (std::int64_t step = 0; step < path.lower; ++step) {
        for (std::size_t s = 0; s < n; ++s) {
          double sum = 0;
          if (phi[s])
            for (models::TransitionMatrix::InnerIterator it(P, static_cast<Eigen::Index>(s)); it;
                 ++it)
              sum += it.value() * x[static_cast<std::size_t>(it.col())];
          y[s] = sum;
        }
        std::swap(x, y);
        ++iterations;
      }
    }
    if (path.complement)
      for (auto& v : x) v = 1.0 - v;
    top_method_ = method;
    top_iterations_ = iterations;
    if (path.upper || path.kind == p::CanonicalPath::Kind::next || method == "graph")
      top_error_bound_.reset();
    return x;
  }

  const models::Dtmc& model_;
  const CheckOptions& options_;
  StateFormulaEvaluator evaluator_;
  std::string top_method_;
  std::size_t top_iterations_ = 0;
  std::optional<double> top_error_bound_;
};

}  // namespace

Result check(const models::Dtmc& model, const properties::Expr& property,
             const models::Environment* environment, const CheckOptions& options) {
  Result result;
  try {
    result = Checker(model, environment, options).run(property);
  } catch (const EvaluationError& e) {
    result = Result{};
    result.error = e.message;
  }
  return result;
}

}  // namespace hrisk::checker
