#include "checker/detail/graph.hpp"

#include <algorithm>

namespace hrisk::checker::detail {

Predecessors::Predecessors(const models::TransitionMatrix& matrix) {
  const auto n = static_cast<std::size_t>(matrix.rows());
  offsets.assign(n + 1, 0);
  const int* outer = matrix.outerIndexPtr();
  const int* inner = matrix.innerIndexPtr();
  const int nnz = outer[n];
  for (int k = 0; k < nnz; ++k) ++offsets[static_cast<std::size_t>(inner[k]) + 1];
  for (std::size_t j = 0; j < n; ++j) offsets[j + 1] += offsets[j];
  sources.resize(static_cast<std::size_t>(nnz));
  std::vector<int> fill(offsets.begin(), offsets.end() - 1);
  for (std::size_t s = 0; s < n; ++s)
    for (int k = outer[s]; k < outer[s + 1]; ++k)
      sources[static_cast<std::size_t>(fill[static_cast<std::size_t>(inner[k])]++)] =
          static_cast<int>(s);
}

std::vector<std::uint32_t> distance_to(const Predecessors& pred, const models::StateSet& targets,
                                       const models::StateSet& through, std::uint32_t max_steps) {
  const std::size_t n = targets.size();
  std::vector<std::uint32_t> dist(n, unreachable);
  std::vector<int> queue;
  queue.reserve(n);
  for (std::size_t s = 0; s < n; ++s)
    if (targets[s]) {
      dist[s] = 0;
      queue.push_back(static_cast<int>(s));
    }
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const auto j = static_cast<std::size_t>(queue[head]);
    if (dist[j] >= max_steps) continue;
    for (int k = pred.offsets[j]; k < pred.offsets[j + 1]; ++k) {
      const auto s = static_cast<std::size_t>(pred.sources[static_cast<std::size_t>(k)]);
      if (dist[s] != unreachable || !through[s]) continue;
      dist[s] = dist[j] + 1;
      queue.push_back(static_cast<int>(s));
    }
  }
  return dist;
}

models::StateSet can_reach(const Predecessors& pred, const models::StateSet& targets,
                           const models::StateSet& through) {
  auto dist = distance_to(pred, targets, through);
  models::StateSet r(targets.size());
  for (std::size_t s = 0; s < r.size(); ++s) r[s] = dist[s] != unreachable;
  return r;
}

models::StateSet unsettled(const models::StateSet& phi, const models::StateSet& psi) {
  models::StateSet through(phi.size());
  for (std::size_t s = 0; s < phi.size(); ++s) through[s] = phi[s] && !psi[s];
  return through;
}

models::StateSet prob0(const Predecessors& pred, const models::StateSet& phi,
                       const models::StateSet& psi) {
  return models::set_not(can_reach(pred, psi, phi));
}

models::StateSet prob1(const Predecessors& pred, const models::StateSet& phi,
                       const models::StateSet& psi, const models::StateSet& no) {
  return models::set_not(can_reach(pred, no, unsettled(phi, psi)));
}

Components strongly_connected(const models::TransitionMatrix& matrix,
                              const std::vector<int>& states, const std::vector<int>& local) {
  const int m = static_cast<int>(states.size());
  const int* outer = matrix.outerIndexPtr();
  const int* inner = matrix.innerIndexPtr();
  Components c;
  c.of.assign(static_cast<std::size_t>(m), -1);
  c.start.push_back(0);
  c.members.reserve(static_cast<std::size_t>(m));
  std::vector<int> number(static_cast<std::size_t>(m), -1), low(static_cast<std::size_t>(m), 0);
  std::vector<int> stack;  // Tarjan's stack of visited, unassigned nodes
  struct Frame {
    int node;
    int edge;  // next position in the node's row
  };
  std::vector<Frame> calls;
  int counter = 0;
  for (int root = 0; root < m; ++root) {
    if (number[static_cast<std::size_t>(root)] >= 0) continue;
    calls.push_back({root, outer[states[static_cast<std::size_t>(root)]]});
    number[static_cast<std::size_t>(root)] = low[static_cast<std::size_t>(root)] = counter++;
    stack.push_back(root);
    while (!calls.empty()) {
      Frame& f = calls.back();
      const auto v = static_cast<std::size_t>(f.node);
      const int end = outer[states[v] + 1];
      bool descended = false;
      while (f.edge < end) {
        const int w = local[static_cast<std::size_t>(inner[f.edge++])];
        if (w < 0) continue;
        const auto wi = static_cast<std::size_t>(w);
        if (number[wi] < 0) {
          number[wi] = low[wi] = counter++;
          stack.push_back(w);
          calls.push_back({w, outer[states[wi]]});
          descended = true;
          break;
        }
        if (c.of[wi] < 0) low[v] = std::min(low[v], number[wi]);
      }
      if (descended) continue;
      if (low[v] == number[v]) {
        const int id = static_cast<int>(c.count());
        int w;
        do {
          w = stack.back();
          stack.pop_back();
          c.of[static_cast<std::size_t>(w)] = id;
          c.members.push_back(w);
        } while (w != f.node);
        c.start.push_back(static_cast<int>(c.members.size()));
      }
      const int finished = f.node;
      calls.pop_back();
      if (!calls.empty()) {
        const auto parent = static_cast<std::size_t>(calls.back().node);
        low[parent] = std::min(low[parent], low[static_cast<std::size_t>(finished)]);
      }
    }
  }
  return c;
}

}  // namespace hrisk::checker::detail
