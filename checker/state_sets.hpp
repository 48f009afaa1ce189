#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "checker/step_sets.hpp"
#include "models/dtmc.hpp"
#include "models/environment.hpp"
#include "properties/ast.hpp"

namespace hrisk::checker {

/// Evaluates state formulas and expressions over all states of a model, at a step of the
/// horizon (time-varying atoms come from the environment). Nested P, R and S operators are
/// computed by `operator_values` (their query values; the bound is compared here), supplied by
/// the checker so that this file stays about state formulas.
class StateFormulaEvaluator {
 public:
  /// Per-state values of a ProbOp, RewardOp or SteadyOp node, as if it were a query.
  using OperatorValues = std::function<std::vector<double>(const properties::Expr&)>;

  StateFormulaEvaluator(const models::Dtmc& model, const models::Environment* environment,
                        OperatorValues operator_values);

  /// Per-state values of `expr` at `step` (booleans as 0/1). Throws EvaluationError.
  std::vector<double> values(const properties::Expr& expr, std::size_t step) const;
  /// The states where the boolean `expr` holds at `step`.
  models::StateSet states(const properties::Expr& expr, std::size_t step) const;
  /// The state set of `expr` at each step 0..horizon (static when it uses no atom).
  StepSets step_sets(const properties::Expr& expr, std::size_t horizon) const;
  /// True if `expr` uses a time-varying atom (outside nested P operators).
  static bool time_varying(const properties::Expr& expr);

 private:
  const models::Dtmc& model_;
  const models::Environment* environment_;
  OperatorValues operator_values_;
  std::vector<models::AtomInfo> atoms_;
};

/// A property that cannot be evaluated on this model (reported as Result::error).
struct EvaluationError {
  std::string message;
};

}  // namespace hrisk::checker
