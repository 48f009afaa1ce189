// Unbounded until: graph precomputation (Prob0/Prob1, Baier & Katoen 10.1.1, algorithms 45
// and 46; PRISM's and Storm's prob0/prob1 for DTMCs), then the linear system
// x = P_maybe x + P_maybe,yes 1 on the remaining states, by the topological certified solver.
#include "checker/until.hpp"

#include <algorithm>

#include "checker/detail/graph.hpp"

namespace hrisk::checker {

models::StateSet prob0(const models::TransitionMatrix& matrix, const models::StateSet& phi,
                       const models::StateSet& psi) {
  return detail::prob0(detail::Predecessors(matrix), phi, psi);
}

models::StateSet prob1(const models::TransitionMatrix& matrix, const models::StateSet& phi,
                       const models::StateSet& psi, const models::StateSet& no) {
  return detail::prob1(detail::Predecessors(matrix), phi, psi, no);
}

using models::TransitionMatrix;

UntilResult until(const TransitionMatrix& matrix, const models::StateSet& phi,
                  const models::StateSet& psi, const SolverOptions& options) {
  const std::size_t n = phi.size();
  const detail::Predecessors pred(matrix);
  const auto no = detail::prob0(pred, phi, psi);
  const auto yes = detail::prob1(pred, phi, psi, no);

  UntilResult result;
  result.values.assign(n, 0.0);
  std::vector<int> maybe;
  std::vector<int> index(n, -1);
  for (std::size_t s = 0; s < n; ++s) {
    if (yes[s]) {
      result.values[s] = 1.0;
      ++result.yes;
    } else if (no[s]) {
      ++result.no;
    } else {
      index[s] = static_cast<int>(maybe.size());
      maybe.push_back(static_cast<int>(s));
    }
  }
  result.maybe = maybe.size();
  if (maybe.empty()) {
    result.method = "graph";
    result.lower = result.upper = result.values;
    return result;
  }
  LinearSystem system{&matrix, std::move(maybe), std::move(index), {}};
  system.b.assign(system.states.size(), 0.0);
  const int* outer = matrix.outerIndexPtr();
  const int* inner = matrix.innerIndexPtr();
  const double* value = matrix.valuePtr();
  for (std::size_t u = 0; u < system.states.size(); ++u)
    for (int k = outer[system.states[u]]; k < outer[system.states[u] + 1]; ++k)
      if (yes[static_cast<std::size_t>(inner[k])]) system.b[u] += value[k];
  auto solved = solve(system, options);
  result.method = solved.method;
  result.components = solved.components;
  result.iterations = solved.iterations;
  if (!solved.error.empty()) {
    result.error = std::move(solved.error);
    result.values.clear();
    return result;
  }
  result.lower = result.values;
  result.upper = result.values;
  result.defect.assign(n, 0.0);
  result.row_defect = solved.row_defect;
  result.error_bound = solved.error_bound;
  for (std::size_t u = 0; u < system.states.size(); ++u) {
    const auto s = static_cast<std::size_t>(system.states[u]);
    // The exact values lie in [0, 1]; so do the bounds. Rows that sum to 1 only within the
    // tolerance widen them by the gain (V = 1: probabilities; see linear_solve.hpp), and the
    // value is then the middle of what is left of the interval in [0, 1].
    const double gain = solved.defect_gain[u];
    result.defect[s] = gain;
    result.lower[s] = std::clamp(solved.lower[u] - gain, 0.0, 1.0);
    result.upper[s] = std::clamp(solved.upper[u] + gain, 0.0, 1.0);
    result.values[s] =
        gain > 0 ? 0.5 * (result.lower[s] + result.upper[s]) : std::clamp(solved.x[u], 0.0, 1.0);
    result.error_bound = std::max({result.error_bound, result.upper[s] - result.values[s],
                                   result.values[s] - result.lower[s]});
  }
  return result;
}

}  // namespace hrisk::checker
