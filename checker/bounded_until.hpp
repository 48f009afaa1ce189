#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "checker/step_sets.hpp"
#include "models/dtmc.hpp"

namespace hrisk::checker {

/// What bounded_until computed within a budget of products.
struct BoundedValues {
  std::vector<double> values;  // valid only when complete
  std::size_t products = 0;    // matrix-vector products run
  bool complete = true;        // false: the bound needs more than max_products
};

/// P(phi U[lower, upper] psi) for every state, by backward iteration (upper - lower + lower
/// sparse matrix-vector products): psi must hold at some step t in [lower, upper] and phi at
/// every step before t. Sets may vary with the step (StepSets). Static sets restrict the
/// products to the states that can still reach psi. A stretch of steps with the same sets
/// stops at a fixed point (an iterate equal to the previous one: every later one is equal),
/// so the values are those of the full iteration, bit for bit. At most `max_products`
/// products; a bound that needs more comes back incomplete. `lower <= upper` required.
BoundedValues bounded_until(const models::TransitionMatrix& matrix, const StepSets& phi,
                            const StepSets& psi, std::size_t lower, std::size_t upper,
                            std::uint64_t max_products);

/// As above without a limit on the products.
std::vector<double> bounded_until(const models::TransitionMatrix& matrix, const StepSets& phi,
                                  const StepSets& psi, std::size_t lower, std::size_t upper);

/// A probability threshold `value op p` for early exit, e.g. {ge, 0.05}.
struct Threshold {
  enum class Op { lt, le, gt, ge };
  Op op = Op::ge;
  double p = 0;
  bool holds(double value) const;
};

/// What forward_bounded_until found.
struct ForwardResult {
  std::vector<double> reached_per_step;  // accumulated P(phi U<=t psi), t = 0 .. steps
  double reached = 0;     // mass that satisfied the path formula (lower bound of the value)
  double undecided = 0;   // mass that may still satisfy it (value <= reached + undecided)
  std::size_t steps = 0;  // steps propagated
  bool stopped_early = false;
  std::optional<bool> verdict;  // set when a threshold was given
};

/// P(phi U<=k psi) from an initial distribution, propagated forward step by step. With a
/// threshold it stops as soon as the verdict is known: both `reached` and `reached +
/// undecided` fall on the same side of it. Mass in states that can no longer reach psi in the
/// remaining steps is dropped (it can never count). Exact up to floating-point rounding:
/// the result equals the backward value at the initial distribution.
ForwardResult forward_bounded_until(const models::TransitionMatrix& matrix,
                                    const std::vector<double>& initial, const StepSets& phi,
                                    const StepSets& psi, std::size_t k,
                                    std::optional<Threshold> threshold = std::nullopt);

}  // namespace hrisk::checker
