#include "models/dtmc.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace hrisk::models {

const StateSet* Dtmc::find_label(const std::string& name) const {
  for (const auto& [label, states] : labels_)
    if (label == name) return &states;
  return nullptr;
}

const StateVariable* Dtmc::find_variable(const std::string& name) const {
  for (const auto& v : variables_)
    if (v.name == name) return &v;
  return nullptr;
}

std::string Dtmc::add_rewards(RewardStructure structure) {
  const auto label = structure.name.empty() ? std::string("an unnamed reward structure")
                                            : "reward structure \"" + structure.name + "\"";
  if (!structure.state.empty() && structure.state.size() != num_states())
    return label + " has " + std::to_string(structure.state.size()) + " state rewards for " +
           std::to_string(num_states()) + " states";
  if (!structure.transition.empty() && structure.transition.size() != num_transitions())
    return label + " has " + std::to_string(structure.transition.size()) +
           " transition rewards for " + std::to_string(num_transitions()) + " transitions";
  for (std::size_t s = 0; s < structure.state.size(); ++s)
    if (!std::isfinite(structure.state[s]) || structure.state[s] < 0)
      return label + ": the reward of state " + std::to_string(s) + " is not a finite number >= 0";
  const int* outer = matrix_.outerIndexPtr();
  for (std::size_t s = 0; s < num_states(); ++s)
    for (int k = outer[s]; k < outer[s + 1] && !structure.transition.empty(); ++k) {
      const double r = structure.transition[static_cast<std::size_t>(k)];
      if (!std::isfinite(r) || r < 0)
        return label + ": the reward of transition " + std::to_string(s) + " -> " +
               std::to_string(matrix_.innerIndexPtr()[k]) + " is not a finite number >= 0";
    }
  for (const auto& r : rewards_)
    if (!structure.name.empty() && r.name == structure.name)
      return "the model has two reward structures named \"" + structure.name + "\"";
  rewards_.push_back(std::move(structure));
  return {};
}

DtmcBuilder::DtmcBuilder(std::size_t num_states) : n_(num_states) {}

void DtmcBuilder::reserve(std::size_t transitions) {
  from_.reserve(transitions);
  to_.reserve(transitions);
  prob_.reserve(transitions);
}

void DtmcBuilder::add_transition(std::size_t from, std::size_t to, double probability) {
  // Stored in 32 bits; an index beyond them is kept out of range (0xffffffff >= any n
  // build() accepts, which is at most 2^31-1) so that build() reports it instead of a
  // truncated index silently naming another state.
  constexpr std::size_t kMax = std::numeric_limits<std::uint32_t>::max();
  from_.push_back(static_cast<std::uint32_t>(std::min(from, kMax)));
  to_.push_back(static_cast<std::uint32_t>(std::min(to, kMax)));
  prob_.push_back(probability);
}

void DtmcBuilder::set_initial_states(std::vector<std::size_t> states) {
  initial_ = std::move(states);
}

void DtmcBuilder::set_label(const std::string& name, StateSet states) {
  // By an index: a .lab may declare hundreds of thousands of labels.
  const auto [it, added] = label_index_.try_emplace(name, labels_.size());
  if (!added) {
    labels_[it->second].second = std::move(states);
    return;
  }
  labels_.emplace_back(name, std::move(states));
}

void DtmcBuilder::add_variable(StateVariable variable) {
  if (variable.type != StateVariable::Type::integer) {
    variable.integers.clear();
  } else if (variable.integers.empty()) {
    // Built from doubles (tests, the abstraction): rounded, saturated at the int64 range.
    constexpr double kTwo63 = 9223372036854775808.0;
    variable.integers.reserve(variable.values.size());
    for (double x : variable.values)
      variable.integers.push_back(!(x < kTwo63)     ? std::numeric_limits<std::int64_t>::max()
                                  : !(x >= -kTwo63) ? std::numeric_limits<std::int64_t>::min()
                                                    : static_cast<std::int64_t>(std::llround(x)));
  } else if (variable.values.empty()) {
    variable.values.assign(variable.integers.begin(), variable.integers.end());
  }
  variables_.push_back(std::move(variable));
}

namespace {

std::string fmt_double(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

}  // namespace

// Long because it is one conversion of the triplets to CSR (range checks, counting sort by row with
// deadlock self-loops, then each row sorted, merged and sum-checked as it is written), every phase
// reporting through the one capped `report` and the triplets freed as soon as they are copied.
std::optional<Dtmc> DtmcBuilder::build(const BuildOptions& options,
                                       std::vector<BuildProblem>& problems,
                                       std::size_t max_problems) && {
  const std::size_t before = problems.size();
  auto report = [&](std::string message, std::optional<std::size_t> state) {
    if (problems.size() - before < max_problems) problems.push_back({std::move(message), state});
  };
  const std::size_t m = prob_.size();
  if (n_ == 0) {
    report("the model has no states", std::nullopt);
    return std::nullopt;
  }
  if (n_ > static_cast<std::size_t>(std::numeric_limits<int>::max()) ||
      m > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    report("the model is too large (more than 2^31-1 states or transitions)", std::nullopt);
    return std::nullopt;
  }
  for (std::size_t t = 0; t < m; ++t) {
    if (from_[t] >= n_ || to_[t] >= n_) {
      report("transition " + std::to_string(from_[t]) + " -> " + std::to_string(to_[t]) +
                 ": state index out of range [0, " + std::to_string(n_ - 1) + "]",
             from_[t] < n_ ? std::optional<std::size_t>(from_[t]) : std::nullopt);
      continue;
    }
    const double p = prob_[t];
    if (!(p >= 0.0 && p <= 1.0))  // also catches NaN
      report("transition " + std::to_string(from_[t]) + " -> " + std::to_string(to_[t]) +
                 " has probability " + fmt_double(p) + ", expected a number in [0, 1]",
             from_[t]);
  }
  if (problems.size() > before) return std::nullopt;

  // Counting sort by source row, then sort each row by target: O(m + sum r log r).
  std::vector<int> outer(n_ + 1, 0);
  for (std::size_t t = 0; t < m; ++t) ++outer[from_[t] + 1];
  std::vector<std::size_t> deadlocks;
  for (std::size_t i = 0; i < n_; ++i)
    if (outer[i + 1] == 0) deadlocks.push_back(i);
  // Deadlock rows get one self-loop each.
  {
    std::size_t d = 0;
    for (std::size_t i = 0; i < n_; ++i) {
      if (d < deadlocks.size() && deadlocks[d] == i) {
        outer[i + 1] = 1;
        ++d;
      }
    }
  }
  std::partial_sum(outer.begin(), outer.end(), outer.begin());
  const std::size_t nnz = static_cast<std::size_t>(outer[n_]);
  std::vector<std::pair<int, double>> entries(nnz);
  std::vector<int> fill(outer.begin(), outer.end() - 1);
  for (std::size_t t = 0; t < m; ++t)
    entries[static_cast<std::size_t>(fill[from_[t]]++)] = {static_cast<int>(to_[t]), prob_[t]};
  for (std::size_t i : deadlocks)
    entries[static_cast<std::size_t>(fill[i]++)] = {static_cast<int>(i), 1.0};
  std::vector<std::uint32_t>().swap(from_);
  std::vector<std::uint32_t>().swap(to_);
  std::vector<double>().swap(prob_);

  TransitionMatrix matrix(static_cast<Eigen::Index>(n_), static_cast<Eigen::Index>(n_));
  matrix.makeCompressed();
  matrix.resizeNonZeros(static_cast<Eigen::Index>(nnz));
  int* mouter = matrix.outerIndexPtr();
  int* minner = matrix.innerIndexPtr();
  double* mvalue = matrix.valuePtr();
  std::size_t out = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    mouter[i] = static_cast<int>(out);
    auto first = entries.begin() + outer[i];
    auto last = entries.begin() + outer[i + 1];
    if (!std::is_sorted(first, last,
                        [](const auto& a, const auto& b) { return a.first < b.first; }))
      std::sort(first, last, [](const auto& a, const auto& b) { return a.first < b.first; });
    double sum = 0.0;
    for (auto it = first; it != last; ++it) {
      if (out > static_cast<std::size_t>(mouter[i]) && minner[out - 1] == it->first) {
        if (!options.sum_duplicates) {
          report("duplicate transition " + std::to_string(i) + " -> " + std::to_string(it->first) +
                     " (allow summing duplicates to add them up, as PRISM does)",
                 i);
        }
        mvalue[out - 1] += it->second;
      } else {
        minner[out] = it->first;
        mvalue[out] = it->second;
        ++out;
      }
      sum += it->second;
    }
    if (std::abs(sum - 1.0) > options.row_sum_tolerance)
      report("the probabilities out of state " + std::to_string(i) + " sum to " + fmt_double(sum) +
                 ", expected 1 (tolerance " + fmt_double(options.row_sum_tolerance) + ")",
             i);
    if (options.sum_duplicates) {
      for (int k = mouter[i]; k < static_cast<int>(out); ++k)
        if (mvalue[k] > 1.0 + options.row_sum_tolerance)
          report("summed transition " + std::to_string(i) + " -> " + std::to_string(minner[k]) +
                     " has probability " + fmt_double(mvalue[k]) + ", expected at most 1",
                 i);
    }
  }
  mouter[n_] = static_cast<int>(out);
  if (problems.size() > before) return std::nullopt;
  matrix.resizeNonZeros(static_cast<Eigen::Index>(out));
  entries.clear();

  Dtmc dtmc;
  dtmc.matrix_.swap(matrix);
  dtmc.deadlocks_ = std::move(deadlocks);
  if (auto problem = attach_labels(dtmc)) {
    report(std::move(problem->message), problem->state);
    return std::nullopt;
  }
  return dtmc;
}

std::optional<BuildProblem> DtmcBuilder::attach_labels(Dtmc& dtmc) {
  for (auto& [name, set] : labels_) {
    if (set.size() != n_) {
      return BuildProblem{"label \"" + name + "\" has " + std::to_string(set.size()) +
                              " flags, expected " + std::to_string(n_),
                          std::nullopt};
    }
  }
  // "init" first, "deadlock" second, then the rest in declaration order (PRISM's layout).
  StateSet deadlock(n_, false);
  for (std::size_t i : dtmc.deadlocks_) deadlock[i] = true;
  for (const auto& [name, set] : labels_)
    if (name == "deadlock") deadlock = set_or(deadlock, set);
  StateSet init(n_, false);
  if (initial_) {
    for (std::size_t s : *initial_) {
      if (s >= n_) {
        return BuildProblem{"initial state " + std::to_string(s) + " out of range", std::nullopt};
      }
      init[s] = true;
    }
  } else if (auto it = std::find_if(labels_.begin(), labels_.end(),
                                    [](const auto& l) { return l.first == "init"; });
             it != labels_.end()) {
    init = it->second;
  } else {
    init[0] = true;
  }
  for (std::size_t s = 0; s < n_; ++s)
    if (init[s]) dtmc.initial_.push_back(s);
  if (dtmc.initial_.empty()) {
    return BuildProblem{"the model has no initial states (no state carries the \"init\" label)",
                        std::nullopt};
  }
  dtmc.labels_.emplace_back("init", std::move(init));
  dtmc.labels_.emplace_back("deadlock", std::move(deadlock));
  for (auto& [name, set] : labels_)
    if (name != "init" && name != "deadlock") dtmc.labels_.emplace_back(name, std::move(set));
  for (auto& v : variables_) {
    if (v.values.size() != n_ || (!v.integers.empty() && v.integers.size() != n_)) {
      return BuildProblem{"variable " + v.name + " has " + std::to_string(v.values.size()) +
                              " values, expected " + std::to_string(n_),
                          std::nullopt};
    }
  }
  dtmc.variables_ = std::move(variables_);
  return std::nullopt;
}

std::optional<Dtmc> DtmcBuilder::build_from_csr(TransitionMatrix&& matrix,
                                                std::vector<std::size_t> fixed_deadlocks,
                                                std::vector<BuildProblem>& problems) && {
  if (static_cast<std::size_t>(matrix.rows()) != n_ ||
      static_cast<std::size_t>(matrix.cols()) != n_ || !matrix.isCompressed() || !prob_.empty())
    throw std::invalid_argument(
        "DtmcBuilder::build_from_csr: expected a compressed square matrix of num_states() rows "
        "and a builder without transitions");
  Dtmc dtmc;
  dtmc.matrix_.swap(matrix);
  dtmc.deadlocks_ = std::move(fixed_deadlocks);
  if (auto problem = attach_labels(dtmc)) {
    problems.push_back(std::move(*problem));
    return std::nullopt;
  }
  return dtmc;
}

Dtmc::Dtmc(Dtmc&& other) noexcept
    : initial_(std::move(other.initial_)),
      labels_(std::move(other.labels_)),
      variables_(std::move(other.variables_)),
      deadlocks_(std::move(other.deadlocks_)),
      rewards_(std::move(other.rewards_)) {
  matrix_.swap(other.matrix_);
}

Dtmc& Dtmc::operator=(Dtmc&& other) noexcept {
  if (this == &other) return *this;
  TransitionMatrix().swap(matrix_);
  matrix_.swap(other.matrix_);
  initial_ = std::move(other.initial_);
  labels_ = std::move(other.labels_);
  variables_ = std::move(other.variables_);
  deadlocks_ = std::move(other.deadlocks_);
  rewards_ = std::move(other.rewards_);
  return *this;
}

}  // namespace hrisk::models
