#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "models/dtmc.hpp"

namespace hrisk::checker {

/// How to solve the linear systems of unbounded properties (until, reachability rewards,
/// steady state).
struct SolverOptions {
  /// `automatic`: per strongly connected component, a closed form for one state, UMFPACK's
  /// sparse LU where its own estimate of the factorisation's cost is within `direct_flops`,
  /// Gauss-Seidel otherwise. The other methods force one solver for every component with more
  /// than one state.
  enum class Method { automatic, umfpack, gauss_seidel, jacobi };
  Method method = Method::automatic;
  /// Target half-width of the certified interval around every value (absolute): iterative
  /// solvers run until the certificate (see LinearSolution) is this tight.
  double epsilon = 1e-10;
  std::size_t max_iterations = 1'000'000;
  /// `automatic` factorises a component only if UMFPACK's symbolic analysis estimates at most
  /// this many floating-point operations (about a second on this kind of machine).
  double direct_flops = 1e9;
};

/// Solves x = A x + b on the unknowns: `states[u]` is the model state of unknown u, `local[s]`
/// the unknown of model state s (or -1), A the transition matrix restricted to the unknowns
/// (entries to other states are ignored: the caller folds them into `b`), one b per unknown.
/// (I - A) must be nonsingular with every unknown able to leave the unknowns eventually, as
/// after Prob0/Prob1 for until, Prob1 for reachability rewards, BSCCs removed for steady
/// state.
///
/// The components of the unknowns' graph are solved in topological order (Storm's
/// topological solver), each by the method chosen in `options`. Every result carries a
/// certificate: with w ~ (I - A)^-1 1 (the expected steps to leave) and x^ the solver's
/// answer, the residual r = b + A x^ - x^ bounds the exact solution within
/// x^ - d_lo w <= x <= x^ + d_hi w (d = max residual over (w - A w), which must be > 0, a
/// proof that the bound holds). A block's inflow from the blocks solved before it is taken at
/// their lower and upper bounds, so its interval contains theirs' effect. Floating-point
/// rounding in computing the residual is not included (~1e-16 relative per entry).
///
/// The matrix's rows need only sum to 1 within the loader's tolerance, and that error is
/// amplified by the expected time to leave (a row of 1 + 5e-10 turns 0.909 into 1 when the
/// state is left with probability 1.1e-9 a step). `defect_gain` bounds it: let P' be any
/// stochastic matrix with P's nonzero pattern whose row s is within L1 distance
/// delta_s = |1 - sum_t P(s,t)| of P's row s (the renormalised P is one), and x' the solution
/// of its system. Then e = x' - x solves e = A e + rho, with rho the rows of (P' - P) applied
/// to x' (and to whatever b stands for), so |rho_s| <= delta_s V where V bounds |x'| on the
/// row's successors (1 for probabilities). With v = delta + A_down g_down (the blocks before),
/// (I - A)^-1 v <= max(v / d) w for the block's w and d = w - A w > 0, so
/// |x'_u - x_u| <= V defect_gain[u], propagated in the same topological order. A defect within
/// the row sum's own rounding (an ulp per entry) is rounding and not counted.
struct LinearSystem {
  const models::TransitionMatrix* matrix = nullptr;
  std::vector<int> states;
  std::vector<int> local;
  std::vector<double> b;
};

/// What solve() found, per unknown.
struct LinearSolution {
  std::vector<double> x, lower, upper;  // x = (lower + upper) / 2
  /// Largest (upper - lower) / 2 over the unknowns: a guaranteed absolute error of x.
  double error_bound = 0;
  /// "closed-form", "umfpack", "gauss-seidel", "jacobi", or several joined by '+'.
  std::string method;
  std::size_t components = 0;         // strongly connected components solved
  std::size_t largest_component = 0;  // states in the largest one
  std::size_t iterations = 0;         // sweeps of the iterative solvers, summed
  std::string error;                  // a failure, as text; x empty then
  /// Per unknown: how far the solution of a chain whose rows sum exactly to 1 can lie from x,
  /// per unit of the bound V on its values (see LinearSystem). 0 where every row on the way
  /// sums to 1 within its rounding; not included in lower, upper or error_bound.
  std::vector<double> defect_gain;
  double row_defect = 0;  // the largest |1 - row sum| over the unknowns' rows
};

LinearSolution solve(const LinearSystem& system, const SolverOptions& options = {});

}  // namespace hrisk::checker
