#pragma once

#include <cstddef>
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
  std::string method;
  std::size_t iterations = 0;
};

/// R [ C<=k ]: state rewards of steps 0..k-1 plus transition rewards of the first k steps
/// (PRISM's semantics), by k backward matrix-vector products.
std::vector<double> cumulative_reward(const models::TransitionMatrix& matrix,
                                      const RewardVectors& rewards, std::size_t k);

/// R [ I=k ]: the expected state reward at step k.
std::vector<double> instantaneous_reward(const models::TransitionMatrix& matrix,
                                         const StepRewards& rewards, std::size_t k);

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
