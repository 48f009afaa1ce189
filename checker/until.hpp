#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "checker/linear_solve.hpp"
#include "models/dtmc.hpp"

namespace hrisk::checker {

/// States with P(phi U psi) = 0: those that cannot reach psi through phi (graph search).
models::StateSet prob0(const models::TransitionMatrix& matrix, const models::StateSet& phi,
                       const models::StateSet& psi);

/// States with P(phi U psi) = 1: those from which no path through phi & !psi reaches a prob0
/// state (PRISM's and Storm's Prob1 for DTMCs). `no` is prob0's result.
models::StateSet prob1(const models::TransitionMatrix& matrix, const models::StateSet& phi,
                       const models::StateSet& psi, const models::StateSet& no);

/// What until() computed, and how.
struct UntilResult {
  std::vector<double> values;
  /// Certified bounds per state (equal to values on the yes and no states); see solve().
  std::vector<double> lower, upper;
  double error_bound = 0;                  // largest max(upper - value, value - lower)
  std::size_t yes = 0, no = 0, maybe = 0;  // sizes of the graph-precomputed partitions
  std::string method;                      // solve()'s methods, or "graph" (no maybe states)
  std::size_t components = 0;              // strongly connected components of the maybe states
  std::size_t iterations = 0;              // sweeps of the iterative solvers
  std::string error;                       // a solver failure, as text; values empty then
  /// Per state: the part of [lower, upper] owed to rows that sum to 1 only within the loader's
  /// tolerance (LinearSolution::defect_gain; 0 on the yes and no states), and the largest such
  /// row defect |1 - row sum| among the solved states.
  std::vector<double> defect;
  double row_defect = 0;
};

/// P(phi U psi) for every state: prob0/prob1, then x = P_maybe x + P_maybe,yes 1 on the rest,
/// by solve() (topological, certified).
UntilResult until(const models::TransitionMatrix& matrix, const models::StateSet& phi,
                  const models::StateSet& psi, const SolverOptions& options = {});

}  // namespace hrisk::checker
