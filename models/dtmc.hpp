#pragma once
// models/: what the checker runs on, and where it comes from. The DTMC in memory (built
// mutable, frozen into CSR; initial states; labels as state sets; state variables), PRISM
// explicit and Storm DRN import/export, the human kinematic model, the robot, its task
// program and the scenario file, occupancy, and the environment interface that supplies
// time-varying atoms. Never sees properties. Entry point: models::Dtmc.

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/SparseCore>

#include "models/state_set.hpp"

namespace hrisk::models {

/// Row-major CSR transition matrix: row i holds the distribution of the successors of state i.
using TransitionMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

/// A state variable (from a PRISM `.sta` file): `bool` values are stored as 0/1. An integer
/// variable also keeps its exact 64-bit values (`integers`): a double holds integers exactly
/// only up to 2^53, so comparisons with integer literals and the export use `integers`.
struct StateVariable {
  enum class Type { integer, real, boolean };
  std::string name;
  Type type = Type::integer;
  std::vector<double> values;  // one per state
  /// The exact values of an integer variable, one per state (empty for the other types).
  /// DtmcBuilder::add_variable fills in whichever of `values` and `integers` is missing.
  std::vector<std::int64_t> integers = {};
};

/// A reward structure of a model (PRISM's semantics): a reward per state, earned in each step
/// spent there, and a reward per transition, earned when it is taken. Either part may be
/// empty (all zero). `transition` is aligned with the CSR non-zeros of Dtmc::transitions():
/// transition[k] belongs to the k-th stored entry (row-major order).
struct RewardStructure {
  std::string name;  // empty for an unnamed structure (an imported file without a header)
  std::vector<double> state;
  std::vector<double> transition;
};

/// An immutable discrete-time Markov chain: transitions (CSR), initial states, labels as
/// state sets, optional state variables. Built by DtmcBuilder (or the PRISM importer).
class Dtmc {
 public:
  Dtmc() = default;
  Dtmc(const Dtmc&) = default;
  Dtmc& operator=(const Dtmc&) = default;
  /// Moves without copying the matrix: Eigen 3.4's SparseMatrix has no move constructor, so
  /// the implicit one copied it (120 MB for 10^7 transitions, at every return and emplace).
  Dtmc(Dtmc&& other) noexcept;
  Dtmc& operator=(Dtmc&& other) noexcept;

  std::size_t num_states() const { return static_cast<std::size_t>(matrix_.rows()); }
  std::size_t num_transitions() const { return static_cast<std::size_t>(matrix_.nonZeros()); }
  const TransitionMatrix& transitions() const { return matrix_; }

  const std::vector<std::size_t>& initial_states() const { return initial_; }

  /// Labels in declaration order; "init" and "deadlock" are always present.
  const std::vector<std::pair<std::string, StateSet>>& labels() const { return labels_; }
  /// The label's states, or null if there is no such label.
  const StateSet* find_label(const std::string& name) const;

  const std::vector<StateVariable>& variables() const { return variables_; }
  const StateVariable* find_variable(const std::string& name) const;

  /// States that had no outgoing transition and were given a self-loop (PRISM's rule).
  const std::vector<std::size_t>& fixed_deadlocks() const { return deadlocks_; }

  /// Reward structures in the order they were added (imported files, DRN reward models).
  const std::vector<RewardStructure>& rewards() const { return rewards_; }
  /// Adds a reward structure after checking its sizes (state: num_states() or empty;
  /// transition: num_transitions() or empty) and values (finite and >= 0: PRISM's engines
  /// reject negative rewards too). Returns an error message naming the state, empty on success.
  std::string add_rewards(RewardStructure structure);

 private:
  friend class DtmcBuilder;
  TransitionMatrix matrix_;
  std::vector<std::size_t> initial_;
  std::vector<std::pair<std::string, StateSet>> labels_;
  std::vector<StateVariable> variables_;
  std::vector<std::size_t> deadlocks_;
  std::vector<RewardStructure> rewards_;
};

/// Why a DtmcBuilder refused to build, located by state (row) where it applies.
struct BuildProblem {
  std::string message;
  std::optional<std::size_t> state;
};

/// Options of DtmcBuilder::build.
struct BuildOptions {
  /// Allowed |row sum - 1|. PRISM writes 16-17 significant digits, so exported rows sum to 1
  /// within ~1e-15; hand-written files with `0.333` thirds do not pass.
  double row_sum_tolerance = 1e-9;
  /// Sum duplicate (i, j) entries (PRISM's explicit engine does) instead of refusing them.
  bool sum_duplicates = false;
  /// Bytes a model read from a file may take (12 per transition + 40 per state, the reader's
  /// bound), checked against its header before anything is allocated; 0: the machine's
  /// physical memory.
  std::size_t memory_limit = 0;
};

/// Collects transitions, labels and variables, then validates and freezes them into a Dtmc.
class DtmcBuilder {
 public:
  explicit DtmcBuilder(std::size_t num_states);

  std::size_t num_states() const { return n_; }
  void reserve(std::size_t transitions);
  /// Adds i -> j with probability p (validated in build()).
  void add_transition(std::size_t from, std::size_t to, double probability);
  void set_initial_states(std::vector<std::size_t> states);
  /// Adds (or replaces) a label. "deadlock" is recomputed by build() and merged.
  void set_label(const std::string& name, StateSet states);
  void add_variable(StateVariable variable);

  /// Validates (probabilities in [0,1], finite; rows sum to 1; duplicates) and builds. States
  /// without successors get a self-loop and the "deadlock" label. With no initial states set,
  /// the "init" label's states are used, else state 0. At most `max_problems` are reported.
  std::optional<Dtmc> build(const BuildOptions& options, std::vector<BuildProblem>& problems,
                            std::size_t max_problems = 5) &&;

  /// Freezes a finished CSR matrix into a Dtmc without copying it (the PRISM importer parses
  /// straight into the CSR arrays), with this builder's labels, initial states and variables
  /// as build() treats them; the builder's own transitions must be empty. `matrix` must be
  /// what build() makes: num_states() square, compressed, targets ascending and distinct in
  /// each row, rows checked; `fixed_deadlocks` the ascending states whose row is the self-loop
  /// build() would have added. `matrix` is left empty. Throws std::invalid_argument on a
  /// matrix of the wrong shape (a caller's bug, not bad input).
  std::optional<Dtmc> build_from_csr(TransitionMatrix&& matrix,
                                     std::vector<std::size_t> fixed_deadlocks,
                                     std::vector<BuildProblem>& problems) &&;

 private:
  std::size_t n_;
  std::vector<std::uint32_t> from_, to_;
  std::vector<double> prob_;
  std::optional<std::vector<std::size_t>> initial_;
  std::vector<std::pair<std::string, StateSet>> labels_;
  std::unordered_map<std::string, std::size_t> label_index_;  // name -> position in labels_
  std::vector<StateVariable> variables_;

  /// Adds the labels ("init", "deadlock" first), initial states and variables to `dtmc`, whose
  /// matrix and deadlocks are set; the problem if they do not fit.
  std::optional<BuildProblem> attach_labels(Dtmc& dtmc);
};

}  // namespace hrisk::models
