#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "checker/linear_solve.hpp"
#include "models/dtmc.hpp"

namespace hrisk::checker {

/// State rewards per step (one vector when they do not depend on the step, as StepSets).
class StepRewards {
 public:
  StepRewards() = default;
  explicit StepRewards(std::vector<double> rewards) { steps_.push_back(std::move(rewards)); }
  static StepRewards per_step(std::vector<std::vector<double>> rewards) {
    StepRewards r;
    r.steps_ = std::move(rewards);
    return r;
  }
  const std::vector<double>& at(std::size_t step) const {
    return steps_.size() == 1 ? steps_.front() : steps_.at(step);
  }
  bool time_varying() const { return steps_.size() > 1; }

 private:
  std::vector<std::vector<double>> steps_;
};

/// A reward structure ready for the numerics: state rewards (possibly per step) and the
/// expected transition reward of each state's next step, sum_t P(s,t) r(s,t).
struct RewardVectors {
  StepRewards state;
  std::vector<double> transition;  // per state; empty when the structure has none
};

/// What an unbounded reward or steady-state computation found.
struct SolvedValues {
  std::vector<double> values;
  double error_bound = 0;  // certified, from solve(), at the worst state
  /// The part of error_bound owed to rows that sum to 1 only within the loader's tolerance,
  /// and the largest such |1 - row sum| among the solved states (see linear_solve.hpp).
  double row_sum_error = 0, row_defect = 0;
  std::string method;
  std::size_t iterations = 0;
};

/// What a step-bounded reward computation found within a budget of products.
struct BoundedRewards {
  std::vector<double> values;  // valid only when complete
  std::size_t products = 0;    // matrix-vector products run
  bool complete = true;        // false: k needs more than max_products
};

/// R [ C<=k ]: state rewards of steps 0..k-1 plus transition rewards of the first k steps
/// (PRISM's semantics), by k backward matrix-vector products; with rewards that do not vary
/// with the step, stopped at a fixed point (bit for bit the full iteration's values). At most
/// `max_products` products.
BoundedRewards cumulative_reward(const models::TransitionMatrix& matrix,
                                 const RewardVectors& rewards, std::size_t k,
                                 std::uint64_t max_products);

/// R [ I=k ]: the expected state reward at step k, by k products stopped at a fixed point.
/// At most `max_products` products.
BoundedRewards instantaneous_reward(const models::TransitionMatrix& matrix,
                                    const StepRewards& rewards, std::size_t k,
                                    std::uint64_t max_products);

/// R [ F target ]: the reward cumulated until target first holds; 0 in target states and
/// infinity where reaching target is not certain (PRISM's semantics).
SolvedValues reachability_reward(const models::TransitionMatrix& matrix,
                                 const RewardVectors& rewards, const models::StateSet& target,
                                 const SolverOptions& options);

/// The long-run average of `per_state` (an indicator for S [ phi ], the state plus expected
/// transition reward for R [ S ]): per bottom strongly connected component its stationary
/// distribution's average, then the probabilities of ending in each (one linear system over
/// the transient states).
SolvedValues long_run_average(const models::TransitionMatrix& matrix,
                              const std::vector<double>& per_state, const SolverOptions& options);

}  // namespace hrisk::checker
