#pragma once

#include <cstddef>
#include <vector>

#include "models/state_set.hpp"

namespace hrisk::checker {

/// A state set that may change with the step: at(t) is the set at step t (0 = now). A static
/// set has one entry; a time-varying one repeats its last entry beyond its length.
class StepSets {
 public:
  StepSets() = default;
  /// A static set.
  StepSets(models::StateSet set) : sets_{std::move(set)} {}  // NOLINT: implicit on purpose
  /// A set per step, sets[t] at step t.
  static StepSets per_step(std::vector<models::StateSet> sets);

  const models::StateSet& at(std::size_t step) const {
    return step < sets_.size() ? sets_[step] : sets_.back();
  }
  bool is_static() const { return sets_.size() == 1; }
  /// The first step from which at(t) no longer changes (0 for a static set).
  std::size_t static_from() const { return static_from_; }
  std::size_t num_states() const { return sets_.empty() ? 0 : sets_.front().size(); }

 private:
  std::vector<models::StateSet> sets_;
  std::size_t static_from_ = 0;
};

}  // namespace hrisk::checker
