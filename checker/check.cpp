// The checker only dispatches on the formula; the numerics live in next.cpp,
// bounded_until.cpp and until.cpp and see matrices and state sets only (Storm's split).
#include "checker/check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "checker/bounded_until.hpp"
#include "checker/filter.hpp"
#include "checker/next.hpp"
#include "checker/rewards.hpp"
#include "checker/state_sets.hpp"
#include "checker/step_limit.hpp"
#include "checker/until.hpp"
#include "properties/canonical.hpp"
#include "properties/evaluate.hpp"
#include "properties/printer.hpp"

namespace hrisk::checker {

namespace p = hrisk::properties;

namespace {

Threshold::Op threshold_op(p::Comparison c) {
  switch (c) {
    case p::Comparison::lt: return Threshold::Op::lt;
    case p::Comparison::le: return Threshold::Op::le;
    case p::Comparison::gt: return Threshold::Op::gt;
    default: return Threshold::Op::ge;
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
    } else if (const auto* r = std::get_if<p::RewardOp>(&property.node)) {
      run_operator(property, r->comparison, r->bound, result);
    } else if (const auto* st = std::get_if<p::SteadyOp>(&property.node)) {
      run_operator(property, st->comparison, st->bound, result);
    } else if (const auto* filter = std::get_if<p::Filter>(&property.node)) {
      auto inner = evaluator_.values(*filter->property, 0);
      auto where =
          filter->states ? evaluator_.states(*filter->states, 0) : *model_.find_label("init");
      auto reduced = reduce_filter(filter->op, inner, where);
      if (!reduced.error.empty()) throw EvaluationError{reduced.error};
      result.boolean = reduced.boolean ||
                       (p::is_state_formula(*filter->property) &&
                        (filter->op == p::FilterOp::first || filter->op == p::FilterOp::state ||
                         filter->op == p::FilterOp::print));
      result.value = reduced.value;
      result.printed = std::move(reduced.printed);
      result.method = top_method_.empty() ? "state-formula" : top_method_;
      result.iterations = top_iterations_;
    } else {
      result.values = evaluator_.values(property, 0);
      result.boolean = p::is_state_formula(property);
      result.method = "state-formula";
      summarise_initial(result);
    }
    return result;
  }

 private:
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
    check_horizon(path);
    const auto& init = model_.initial_states();
    // The forward path only within the step limit: beyond it the backward one may still end
    // at a fixed point, or refuses the bound as hrisk-mpi does.
    const bool bounded_from_zero = path.kind == p::CanonicalPath::Kind::until && path.upper &&
                                   path.lower == 0 && *path.upper >= 0 &&
                                   static_cast<std::uint64_t>(*path.upper) <= limits().limit();
    if (op.comparison != p::Comparison::query && init.size() == 1 && options_.allow_forward &&
        bounded_from_zero) {
      run_forward(op, path, result);
      return;
    }
    auto probs = path_values(op);
    result.method = top_method_;
    result.iterations = top_iterations_;
    result.error_bound = top_error_bound_;
    if (top_error_bound_) {
      result.row_sum_error = std::min(top_row_sum_error_, *top_error_bound_);
      result.row_defect = top_row_defect_;
    }
    if (op.comparison == p::Comparison::query) {
      result.values = std::move(probs);
      summarise_initial(result);
      return;
    }
    const Threshold t{threshold_op(op.comparison), p::literal_value(*op.bound)};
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
    result.verdict_unproved = unproved(probs, t.p);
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
    Threshold t{threshold_op(op.comparison), p::literal_value(*op.bound)};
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

  /// The step-limit rule on this model (checker/step_limit.hpp, shared with hrisk-mpi).
  StepLimit limits() const {
    return {model_.num_transitions(), model_.num_states(), options_.max_work};
  }

  /// Per-step sets or rewards are computed for every step up to the bound, and a fixed point
  /// only counts where they stop changing: a time-varying bound beyond the limit is refused
  /// before anything is allocated.
  void check_varying_bound(bool varying, std::uint64_t bound) const {
    if (varying && bound > limits().limit()) throw EvaluationError{limits().message(bound)};
  }

  /// A bound beyond the horizon the model was built for has no meaning on it.
  void check_horizon(std::uint64_t bound) const {
    if (options_.horizon && bound > *options_.horizon)
      throw EvaluationError{"a step bound of " + std::to_string(bound) +
                            " is beyond the horizon of " + std::to_string(*options_.horizon) +
                            " steps this model was built for (its states at that step are "
                            "absorbing): bound the property by at most " +
                            std::to_string(*options_.horizon) + " steps"};
  }

  /// The horizon rule for a path formula: its largest step bound (the lower one when it has
  /// no upper one).
  void check_horizon(const p::CanonicalPath& path) const {
    if (!options_.horizon) return;
    if (path.kind == p::CanonicalPath::Kind::next) return check_horizon(1);
    const std::int64_t most = path.upper ? std::max(*path.upper, path.lower) : path.lower;
    check_horizon(static_cast<std::uint64_t>(std::max<std::int64_t>(0, most)));
  }

  /// Per-state query values of a nested P, R or S operator.
  std::vector<double> operator_values(const p::Expr& e) {
    if (const auto* op = std::get_if<p::ProbOp>(&e.node)) return path_values(*op);
    if (const auto* op = std::get_if<p::RewardOp>(&e.node)) return reward_values(*op);
    return steady_values(std::get<p::SteadyOp>(e.node));
  }

  /// True when the certified error of the last unbounded solve reaches `bound` from the value
  /// at an initial state.
  bool unproved(const std::vector<double>& values, double bound) const {
    if (!top_error_bound_) return false;
    for (auto s : model_.initial_states())
      if (std::abs(values[s] - bound) <= *top_error_bound_) return true;
    return false;
  }

  /// Top-level R or S: the values, then the bound if there is one (as run_prob_op does).
  void run_operator(const p::Expr& e, p::Comparison comparison, const p::ExprPtr& bound,
                    Result& result) {
    auto values = operator_values(e);
    result.method = top_method_;
    result.iterations = top_iterations_;
    result.error_bound = top_error_bound_;
    if (top_error_bound_) {
      result.row_sum_error = std::min(top_row_sum_error_, *top_error_bound_);
      result.row_defect = top_row_defect_;
    }
    if (comparison == p::Comparison::query) {
      result.values = std::move(values);
      summarise_initial(result);
      return;
    }
    const Threshold t{threshold_op(comparison), p::literal_value(*bound)};
    result.boolean = true;
    bool all = true;
    std::optional<double> deciding;
    for (auto s : model_.initial_states())
      if (!t.holds(values[s]) && all) {
        all = false;
        deciding = values[s];
      }
    result.probability = deciding ? *deciding : values[model_.initial_states().front()];
    result.verdict_unproved = unproved(values, t.p);
    for (auto& v : values) v = t.holds(v);
    result.values = std::move(values);
    result.value = all ? 1.0 : 0.0;
  }

  /// The reward structure of `op` as vectors, state rewards per step up to `horizon` when
  /// they use time-varying atoms. Rewards must be finite and >= 0 (PRISM's rule too).
  RewardVectors reward_vectors(const p::RewardOp& op, std::size_t horizon) {
    const std::size_t n = model_.num_states();
    RewardVectors out;
    const auto& resolved = *op.resolved;
    const bool varying = varying_rewards(op);
    if (resolved.model_index) {
      const auto& structure = model_.rewards().at(*resolved.model_index);
      out.state = StepRewards(structure.state);
      if (!structure.transition.empty()) {
        const auto& P = model_.transitions();
        out.transition.assign(n, 0.0);
        const int* outer = P.outerIndexPtr();
        const double* value = P.valuePtr();
        for (std::size_t s = 0; s < n; ++s)
          for (int k = outer[s]; k < outer[s + 1]; ++k)
            out.transition[s] += value[k] * structure.transition[static_cast<std::size_t>(k)];
      }
      return out;
    }
    auto at_step = [&](std::size_t step) {
      std::vector<double> r(n, 0.0);
      for (const auto& item : resolved.items) {
        const auto guard = evaluator_.states(*item.guard, step);
        const auto value = evaluator_.values(*item.value, step);
        for (std::size_t s = 0; s < n; ++s) {
          if (!guard[s]) continue;
          if (!std::isfinite(value[s]) || value[s] < 0)
            throw EvaluationError{"the reward " + properties::print(*item.value) + " is " +
                                  std::to_string(value[s]) + " in state " + std::to_string(s) +
                                  (varying ? " at step " + std::to_string(step) : "") +
                                  ": rewards must be finite and >= 0"};
          r[s] += value[s];
        }
      }
      return r;
    };
    if (!varying) {
      out.state = StepRewards(at_step(0));
    } else {
      std::vector<std::vector<double>> steps;
      for (std::size_t t = 0; t <= horizon; ++t) steps.push_back(at_step(t));
      out.state = StepRewards::per_step(std::move(steps));
    }
    return out;
  }

  /// True if the state rewards of `op` use time-varying atoms.
  static bool varying_rewards(const p::RewardOp& op) {
    const auto& resolved = *op.resolved;
    if (resolved.model_index) return false;
    for (const auto& item : resolved.items)
      if (StateFormulaEvaluator::time_varying(*item.guard) ||
          StateFormulaEvaluator::time_varying(*item.value))
        return true;
    return false;
  }

  std::vector<double> reward_values(const p::RewardOp& op) {
    const auto& P = model_.transitions();
    const std::uint64_t k = op.path.bound ? step_count(p::literal_value(*op.path.bound)) : 0;
    std::vector<double> x;
    top_error_bound_.reset();
    top_iterations_ = 0;
    if (op.path.bound) check_horizon(k);
    auto bounded = [&](BoundedRewards r, const char* method) {
      if (!r.complete) throw EvaluationError{limits().message(k)};
      top_method_ = method;
      top_iterations_ = r.products;
      return std::move(r.values);
    };
    switch (op.path.kind) {
      case p::RewardPathKind::cumulative:
        check_varying_bound(varying_rewards(op), k);
        x = bounded(cumulative_reward(P, reward_vectors(op, k), k, limits().limit()),
                    "reward-cumulative");
        break;
      case p::RewardPathKind::instantaneous:
        check_varying_bound(varying_rewards(op), k);
        x = bounded(instantaneous_reward(P, reward_vectors(op, k).state, k, limits().limit()),
                    "reward-instantaneous");
        break;
      case p::RewardPathKind::reachability: {
        const auto target = evaluator_.states(*op.path.target, 0);
        auto solved = unbounded(
            [&] { return reachability_reward(P, reward_vectors(op, 0), target, options_.solver); });
        x = std::move(solved.values);
        break;
      }
      case p::RewardPathKind::steady_state: {
        const auto rewards = reward_vectors(op, 0);
        std::vector<double> per_state = rewards.state.at(0);
        per_state.resize(model_.num_states(), 0.0);
        for (std::size_t s = 0; s < rewards.transition.size(); ++s)
          per_state[s] += rewards.transition[s];
        x = unbounded([&] { return long_run_average(P, per_state, options_.solver); }).values;
        break;
      }
    }
    return x;
  }

  std::vector<double> steady_values(const p::SteadyOp& op) {
    const auto phi = evaluator_.states(*op.formula, 0);
    std::vector<double> indicator(phi.size());
    for (std::size_t s = 0; s < phi.size(); ++s) indicator[s] = phi[s] ? 1.0 : 0.0;
    return unbounded(
               [&] { return long_run_average(model_.transitions(), indicator, options_.solver); })
        .values;
  }

  /// Runs an unbounded reward or steady-state computation and records how it ran (the error
  /// bound at the initial states is the solver's worst one: the values come from one system).
  template <typename F>
  SolvedValues unbounded(F&& compute) {
    SolvedValues solved;
    try {
      solved = compute();
    } catch (const std::runtime_error& e) {
      throw EvaluationError{e.what()};
    }
    top_method_ = solved.method;
    top_iterations_ = solved.iterations;
    if (solved.method == "graph" || std::isnan(solved.error_bound))
      top_error_bound_.reset();
    else
      top_error_bound_ = solved.error_bound;
    top_row_sum_error_ = solved.row_sum_error;
    top_row_defect_ = solved.row_defect;
    return solved;
  }

  /// Probabilities of the path formula of `op` for every state. Records how it ran: nested
  /// operators are computed first, so the outermost one is recorded last.
  std::vector<double> path_values(const p::ProbOp& op) {
    const auto path = p::canonicalise(*op.path);
    check_horizon(path);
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
        check_varying_bound(StateFormulaEvaluator::time_varying(*path.phi) ||
                                StateFormulaEvaluator::time_varying(*path.psi),
                            upper);
        auto phi = evaluator_.step_sets(*path.phi, upper);
        auto psi = evaluator_.step_sets(*path.psi, upper);
        auto bounded = bounded_until(P, phi, psi, lower, upper, limits().limit());
        if (!bounded.complete) throw EvaluationError{limits().message(upper)};
        x = std::move(bounded.values);
        method = "bounded-backward";
        iterations = bounded.products;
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
        double bound = 0, share = 0;
        for (auto s : model_.initial_states()) {
          bound = std::max({bound, solved.upper[s] - x[s], x[s] - solved.lower[s]});
          share = std::max(share, solved.defect[s]);
        }
        top_row_defect_ = solved.row_defect;
        top_row_sum_error_ = share;
        if (path.lower > 0) {
          // The further `lower` products: with e the error before one, P' y' - P y =
          // P (y' - y) + (P' - P) y' is at most (1 + delta) e + delta, so e + 1 grows by
          // 1 + delta a step (to at most 1: these are probabilities).
          // The products run over every phi row (prob0 and prob1 states too), not only the
          // linear system's: delta is the largest defect among them.
          double delta = solved.row_defect;
          for (std::size_t s = 0; s < n; ++s) {
            if (!phi[s]) continue;
            double row = 0;
            std::size_t entries = 0;
            for (models::TransitionMatrix::InnerIterator it(P, static_cast<Eigen::Index>(s)); it;
                 ++it, ++entries)
              row += it.value();
            // A defect within the sum's own rounding counts as rounding, as in linear_solve.
            const double d = std::abs(1 - row);
            if (d > static_cast<double>(entries) * std::numeric_limits<double>::epsilon())
              delta = std::max(delta, d);
          }
          const double grown =
              delta > 0 ? std::expm1(static_cast<double>(path.lower) * std::log1p(delta)) : 0;
          bound = std::min(1.0, solved.error_bound + (1 + solved.error_bound) * grown);
          top_row_sum_error_ = std::min(1.0, share + (1 + share) * grown);
        }
        top_error_bound_ = bound;
      }
      // U[a, inf): a further `lower` steps in which phi must hold. The products stop early at
      // a fixed point (identical iterates stay identical); a bound that reaches none within
      // the limit is refused rather than run for hours.
      std::vector<double> y(n, 0.0);
      const std::uint64_t limit = limits().limit();
      for (std::int64_t step = 0; step < path.lower; ++step) {
        if (static_cast<std::uint64_t>(step) >= limit)
          throw EvaluationError{limits().message(static_cast<std::uint64_t>(path.lower))};
        for (std::size_t s = 0; s < n; ++s) {
          double sum = 0;
          if (phi[s])
            for (models::TransitionMatrix::InnerIterator it(P, static_cast<Eigen::Index>(s)); it;
                 ++it)
              sum += it.value() * x[static_cast<std::size_t>(it.col())];
          y[s] = sum;
        }
        const bool fixed = x == y;
        std::swap(x, y);
        ++iterations;
        if (fixed) break;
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
  double top_row_sum_error_ = 0, top_row_defect_ = 0;  // see Result::row_sum_error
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
