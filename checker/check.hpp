#pragma once
// checker/: properties on DTMCs. State formulas become (per-step) state sets; next, bounded
// until (forward with early exit, or backward over time-varying sets) and unbounded until
// (prob0/prob1, then UMFPACK or Gauss-Seidel) give each state's probability; filters reduce
// them to the initial states' answer. The collision predictor (collision_predictor.hpp) is the
// same bounded until on the abstraction's on-the-fly DTMC. Depends on models/ and properties/,
// never on lang/ or abstraction/. Entry point: checker::check.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "checker/until.hpp"
#include "models/dtmc.hpp"
#include "models/environment.hpp"
#include "properties/ast.hpp"

namespace hrisk::checker {

/// How check() may compute.
struct CheckOptions {
  SolverOptions solver;
  /// Use the forward early-exit path for a top-level bounded `P~p` with one initial state.
  bool allow_forward = true;
  /// The most work a step bound may ask for (`F>=k`, ...), in matrix entries visited (steps
  /// times transitions plus states): about 10-30 s on this kind of machine. Iterations that
  /// reach a fixed point stop there; more is refused with an error naming the limit.
  std::uint64_t max_work = 20'000'000'000ULL;
  /// The steps the model was built for, when it was (a local DTMC's states first reached at
  /// its horizon are absorbing): a step bound beyond it is an error, not a number.
  std::optional<std::uint64_t> horizon;
};

/// The outcome of checking one property.
struct Result {
  /// Per-state values of the top-level formula (probabilities, numbers, or 0/1 for booleans);
  /// empty when the forward path ran (it computes the initial state only) or for filters.
  std::vector<double> values;
  bool boolean = false;
  /// The reported value: at the initial state, or the filter's value. With several initial
  /// states and no filter, `range` holds [min, max] over them and `value` the minimum.
  double value = 0;
  std::optional<std::pair<double, double>> range;
  /// For `P~p` at top level: the probability that decided the verdict (at the initial
  /// state; with several initial states, the one that decided it).
  std::optional<double> probability;
  /// For filter(print, ...): the states and their values.
  std::vector<std::pair<std::size_t, double>> printed;
  /// Which algorithm ran: "next", "bounded-backward", "bounded-forward", "graph",
  /// "state-formula", or the unbounded solver's methods ("closed-form", "umfpack",
  /// "gauss-seidel", "jacobi", several joined by '+').
  std::string method;
  /// A guaranteed bound on |value - exact| from an unbounded solver's certificate (at the
  /// initial states; nested operators' bounds are not propagated). Absent for the bounded
  /// and graph methods, exact up to floating-point rounding.
  std::optional<double> error_bound;
  /// With an error bound: the part of it owed to rows of the model that sum to 1 only within
  /// the loader's tolerance (their error grows with the expected time spent in the solved
  /// states; see checker/linear_solve.hpp), and the largest such |1 - row sum|. 0 when every
  /// solved row sums to 1 within its rounding (see checker/linear_solve.hpp).
  double row_sum_error = 0, row_defect = 0;
  /// For `P~p`, `R~r`, `S~p` with an error bound: the bound lies within it of the value at
  /// an initial state, so the verdict follows the computed value but is not proved (the
  /// exact value may sit on the bound itself, as in `R<=25` for an expected 25 steps).
  bool verdict_unproved = false;
  std::size_t iterations = 0;  // matrix-vector products or solver sweeps
  bool stopped_early = false;  // forward path: decided before the bound
  std::size_t steps = 0;       // forward path: steps propagated
  /// Non-empty when checking failed (a solver error, a time-varying atom without an
  /// environment, an unbounded operator over time-varying labels); no value then.
  std::string error;
};

/// Checks a property resolved by lang::check (see lang/check.hpp for the invariants of
/// `property`). Time-varying atoms are read from `environment` (may be null when the
/// property uses none). The model and environment are only read: concurrent checks on one
/// model are safe.
Result check(const models::Dtmc& model, const properties::Expr& property,
             const models::Environment* environment = nullptr, const CheckOptions& options = {});

}  // namespace hrisk::checker
