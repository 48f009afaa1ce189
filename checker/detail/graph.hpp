#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "models/dtmc.hpp"

namespace hrisk::checker::detail {

/// The predecessor graph (transpose pattern of the transition matrix), in CSR form.
struct Predecessors {
  std::vector<int> offsets;  // size n + 1
  std::vector<int> sources;  // predecessors of j: sources[offsets[j] .. offsets[j+1])
  explicit Predecessors(const models::TransitionMatrix& matrix);
};

inline constexpr std::uint32_t unreachable = std::numeric_limits<std::uint32_t>::max();

/// Breadth-first distance (in steps) from each state to `targets`, moving only through states
/// of `through` before reaching a target; `unreachable` where there is no such path, or where
/// it is longer than `max_steps`.
std::vector<std::uint32_t> distance_to(const Predecessors& pred, const models::StateSet& targets,
                                       const models::StateSet& through,
                                       std::uint32_t max_steps = unreachable - 1);

/// phi & !psi: the states through which a path of `phi U psi` may still pass.
models::StateSet unsettled(const models::StateSet& phi, const models::StateSet& psi);

/// Prob0 and Prob1 of `phi U psi` on one predecessor graph (checker/until.hpp).
models::StateSet prob0(const Predecessors& pred, const models::StateSet& phi,
                       const models::StateSet& psi);
models::StateSet prob1(const Predecessors& pred, const models::StateSet& phi,
                       const models::StateSet& psi, const models::StateSet& no);

/// States that can reach `targets` through states of `through` (targets included).
models::StateSet can_reach(const Predecessors& pred, const models::StateSet& targets,
                           const models::StateSet& through);

/// Strongly connected components of the subgraph of `matrix` induced by the states with
/// `local[s] >= 0` (local indices 0 .. m-1), found by Tarjan's algorithm without recursion.
/// Components come in reverse topological order: every edge leaving a component goes to one
/// listed before it, so solving them in order sees its successors solved.
struct Components {
  std::vector<int> members;  // local indices, grouped by component
  std::vector<int> start;    // component c is members[start[c] .. start[c+1])
  std::vector<int> of;       // component of each local index
  std::size_t count() const { return start.size() - 1; }
};
Components strongly_connected(const models::TransitionMatrix& matrix,
                              const std::vector<int>& states, const std::vector<int>& local);

}  // namespace hrisk::checker::detail
