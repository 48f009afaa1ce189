// Reward and steady-state numerics (PRISM's semantics for DTMCs; Baier & Katoen 10.5 for the
// long-run part: bottom SCCs, their stationary distributions, the probabilities of reaching
// them).
#include "checker/rewards.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "checker/detail/direct_lu.hpp"
#include "checker/detail/graph.hpp"
#include "checker/until.hpp"

namespace hrisk::checker {

namespace {

using models::TransitionMatrix;

/// y = P x (rows of P times x).
void multiply(const TransitionMatrix& P, const std::vector<double>& x, std::vector<double>& y) {
  const int* outer = P.outerIndexPtr();
  const int* inner = P.innerIndexPtr();
  const double* value = P.valuePtr();
  const auto n = static_cast<std::size_t>(P.rows());
  for (std::size_t s = 0; s < n; ++s) {
    double sum = 0;
    for (int k = outer[s]; k < outer[s + 1]; ++k)
      sum += value[k] * x[static_cast<std::size_t>(inner[k])];
    y[s] = sum;
  }
}

/// The stationary distribution of one bottom SCC (states ascending): pi (I - P_B) = 0 with
/// sum pi = 1, by LU on the transposed system with one equation replaced by the sum; by the
/// power method on the lazy chain (I + P_B) / 2 (aperiodic, same pi) when UMFPACK estimates
/// the LU above SolverOptions::direct_flops or the component has over 500,000 states.
/// Neither proves an error bound (the power method's rule is a change below epsilon), so a
/// long-run value over a bottom component of several states carries none.
/// `local` maps the component's states to 0..n-1 (the caller sets it, -1 elsewhere unused).
std::vector<double> stationary(const TransitionMatrix& P, const std::vector<int>& states,
                               const std::vector<int>& local, const SolverOptions& options,
                               std::string& method, std::size_t& iterations) {
  const std::size_t n = states.size();
  if (n == 1) return {1.0};
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max())) return {};  // int indices
  const int* outer = P.outerIndexPtr();
  const int* inner = P.innerIndexPtr();
  const double* value = P.valuePtr();
  // LU wherever UMFPACK estimates it cheap, whatever --method forces for the transient part:
  // the power method has no error bound to offer.
  const bool direct_ok = n <= 500'000;
  if (direct_ok) {
    // M = (I - P_B)^T, its row 0 replaced by ones (the sum of pi), so M pi = e_0. Row i of
    // (I - P_B)^T holds -P(j, i) for the predecessors j and 1 - P(i, i) on the diagonal;
    // filling by ascending source j keeps the columns ascending, the diagonal merged after.
    std::vector<int> count(n + 1, 0);
    std::vector<double> diagonal;
    diagonal.resize(n, 1.0);
    for (std::size_t j = 0; j < n; ++j)
      for (int k = outer[states[j]]; k < outer[states[j] + 1]; ++k) {
        const auto i = static_cast<std::size_t>(local[static_cast<std::size_t>(inner[k])]);
        if (i == j)
          diagonal[i] -= value[k];
        else
          ++count[i + 1];
      }
    std::vector<int> off_start(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) off_start[i + 1] = off_start[i] + count[i + 1];
    std::vector<int> off_columns(static_cast<std::size_t>(std::max(0, off_start.back())));
    std::vector<double> off_values(off_columns.size());
    std::vector<int> fill(off_start.begin(), off_start.end() - 1);
    for (std::size_t j = 0; j < n; ++j)
      for (int k = outer[states[j]]; k < outer[states[j] + 1]; ++k) {
        const auto i = static_cast<std::size_t>(local[static_cast<std::size_t>(inner[k])]);
        if (i == j) continue;
        off_columns[static_cast<std::size_t>(fill[i])] = static_cast<int>(j);
        off_values[static_cast<std::size_t>(fill[i]++)] = -value[k];
      }
    std::vector<int> row_start{0}, columns;
    std::vector<double> values;
    columns.reserve(off_columns.size() + 2 * n);
    values.reserve(columns.capacity());
    for (std::size_t j = 0; j < n; ++j) {
      columns.push_back(static_cast<int>(j));
      values.push_back(1.0);
    }
    row_start.push_back(static_cast<int>(n));
    for (std::size_t i = 1; i < n; ++i) {
      detail::append_row(static_cast<int>(i), off_columns.data(), off_values.data(), off_start[i],
                         off_start[i + 1], 1.0, diagonal[i], columns, values);
      row_start.push_back(static_cast<int>(columns.size()));
    }
    detail::DirectLu lu;
    std::string why;
    const double limit = options.method == SolverOptions::Method::umfpack
                             ? std::numeric_limits<double>::infinity()
                             : options.direct_flops;
    if (lu.factorise(static_cast<int>(n), row_start, columns, values, limit, why)) {
      std::vector<double> e0(n, 0.0);
      e0[0] = 1.0;
      auto pi = lu.solve(e0);
      if (!pi.empty()) {
        double sum = 0;
        for (double& v : pi) sum += (v = std::max(v, 0.0));
        for (double& v : pi) v /= sum;
        method = "umfpack";
        return pi;
      }
    }
  }
  std::vector<double> pi(n, 1.0 / static_cast<double>(n)), next(n);
  method = "power";
  for (std::size_t it = 1; it <= options.max_iterations; ++it) {
    std::fill(next.begin(), next.end(), 0.0);
    for (std::size_t j = 0; j < n; ++j)
      for (int k = outer[states[j]]; k < outer[states[j] + 1]; ++k)
        next[static_cast<std::size_t>(local[static_cast<std::size_t>(inner[k])])] +=
            0.5 * pi[j] * value[k];
    double change = 0;
    for (std::size_t j = 0; j < n; ++j) {
      next[j] += 0.5 * pi[j];
      change += std::abs(next[j] - pi[j]);
    }
    std::swap(pi, next);
    ++iterations;
    // L1 change per lazy step; the distance to pi can be larger by 1 / (1 - |lambda_2|), so
    // the rule is three orders tighter than epsilon (no bound is claimed either way).
    if (change < 1e-3 * options.epsilon) return pi;
  }
  return {};
}

}  // namespace

BoundedRewards cumulative_reward(const TransitionMatrix& P, const RewardVectors& rewards,
                                 std::size_t k, std::uint64_t max_products) {
  const auto n = static_cast<std::size_t>(P.rows());
  BoundedRewards out;
  std::vector<double> v(n, 0.0), next(n);
  // v -> P v + r is one map when r does not vary: an unchanged v stays unchanged.
  const bool may_stop = !rewards.state.time_varying();
  for (std::size_t step = k; step-- > 0;) {
    if (out.products >= max_products) {
      out.complete = false;
      return out;
    }
    multiply(P, v, next);
    ++out.products;
    const auto& r = rewards.state.at(step);
    for (std::size_t s = 0; s < n; ++s) {
      next[s] += r.empty() ? 0.0 : r[s];
      if (!rewards.transition.empty()) next[s] += rewards.transition[s];
    }
    std::swap(v, next);
    if (may_stop && v == next) break;
  }
  out.values = std::move(v);
  return out;
}

BoundedRewards instantaneous_reward(const TransitionMatrix& P, const StepRewards& rewards,
                                    std::size_t k, std::uint64_t max_products) {
  const auto n = static_cast<std::size_t>(P.rows());
  BoundedRewards out;
  std::vector<double> v = rewards.at(k);
  if (v.empty()) {
    out.values.assign(n, 0.0);
    return out;
  }
  std::vector<double> next(n);
  for (std::size_t step = 0; step < k; ++step) {
    if (out.products >= max_products) {
      out.complete = false;
      return out;
    }
    multiply(P, v, next);
    ++out.products;
    std::swap(v, next);
    if (v == next) break;  // v -> P v: an unchanged v stays unchanged
  }
  out.values = std::move(v);
  return out;
}

namespace {

/// Adds the effect of rows that sum to 1 only within the tolerance to a reward's error bound
/// (linear_solve.hpp: |x'_u - x_u| <= V g_u, V bounding |x'| on the rows' successors). The
/// expected rewards x' of a chain whose rows sum to 1 are not known to be below anything in
/// advance, but with X the largest certified upper bound of x and kappa = max g,
/// |x'| <= X + E with E = max |x' - x| <= kappa (X + E), so E <= kappa X / (1 - kappa) when
/// kappa < 1; the solved states lie in [x - (half-width + g (X + E))]. State rewards only: a
/// transition reward r(s,t) moves with P'(s,t) too, by up to delta_s max_t r(s,t), which the
/// expected per-state vector does not keep, so those (and kappa >= 1) leave no certificate
/// (NaN, "not certified") where some row's sum is not exactly 1.
void widen_for_row_defects(const LinearSolution& solved, SolvedValues& out,
                           bool state_rewards_only) {
  out.row_defect = solved.row_defect;
  double kappa = 0, big_x = 0;
  for (std::size_t u = 0; u < solved.x.size(); ++u) {
    kappa = std::max(kappa, solved.defect_gain[u]);
    big_x = std::max(big_x, std::abs(solved.upper[u]));
  }
  if (kappa == 0) return;
  if (!state_rewards_only || !(kappa < 1)) {
    out.error_bound = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  const double scale = big_x + kappa * big_x / (1 - kappa);  // V = X + E
  for (std::size_t u = 0; u < solved.x.size(); ++u) {
    const double share = solved.defect_gain[u] * scale;
    out.row_sum_error = std::max(out.row_sum_error, share);
    out.error_bound = std::max(out.error_bound, 0.5 * (solved.upper[u] - solved.lower[u]) + share);
  }
}

}  // namespace

SolvedValues reachability_reward(const TransitionMatrix& P, const RewardVectors& rewards,
                                 const models::StateSet& target, const SolverOptions& options) {
  const auto n = static_cast<std::size_t>(P.rows());
  const detail::Predecessors pred(P);
  const models::StateSet all(n, true);
  const auto no = detail::prob0(pred, all, target);
  const auto sure = detail::prob1(pred, all, target, no);
  SolvedValues out;
  out.values.assign(n, std::numeric_limits<double>::infinity());
  LinearSystem system{&P, {}, std::vector<int>(n, -1), {}};
  const auto& r = rewards.state.at(0);
  for (std::size_t s = 0; s < n; ++s) {
    if (target[s]) {
      out.values[s] = 0.0;
    } else if (sure[s]) {
      system.local[s] = static_cast<int>(system.states.size());
      system.states.push_back(static_cast<int>(s));
      system.b.push_back((r.empty() ? 0.0 : r[s]) +
                         (rewards.transition.empty() ? 0.0 : rewards.transition[s]));
    }
  }
  if (system.states.empty()) {
    out.method = "graph";
    return out;
  }
  auto solved = solve(system, options);
  if (!solved.error.empty()) throw std::runtime_error(solved.error);
  for (std::size_t u = 0; u < system.states.size(); ++u)
    out.values[static_cast<std::size_t>(system.states[u])] = solved.x[u];
  out.error_bound = solved.error_bound;
  out.method = solved.method;
  out.iterations = solved.iterations;
  widen_for_row_defects(solved, out, rewards.transition.empty());
  return out;
}

// Could be split at its three steps (bottom components and their stationary averages, the backward
// sweep settling transient states reached by one value, the linear solve for the rest); left whole
// because each hands the next `out.values` and the settled sets.
SolvedValues long_run_average(const TransitionMatrix& P, const std::vector<double>& per_state,
                              const SolverOptions& options) {
  const auto n = static_cast<std::size_t>(P.rows());
  std::vector<int> states(n), local(n);
  for (std::size_t s = 0; s < n; ++s) states[s] = local[s] = static_cast<int>(s);
  const auto c = detail::strongly_connected(P, states, local);
  const int* outer = P.outerIndexPtr();
  const int* inner = P.innerIndexPtr();
  const double* value = P.valuePtr();
  // A component is bottom when no edge leaves it.
  std::vector<bool> bottom(c.count(), true);
  for (std::size_t s = 0; s < n; ++s)
    for (int k = outer[s]; k < outer[s + 1]; ++k)
      if (c.of[static_cast<std::size_t>(inner[k])] != c.of[s])
        bottom[static_cast<std::size_t>(c.of[s])] = false;
  SolvedValues out;
  out.values.assign(n, 0.0);
  std::vector<bool> in_bottom(n, false);
  bool certified = true;
  std::string stationary_method;
  std::vector<int> scratch(n, -1);  // a bottom component's local indices
  for (std::size_t k = 0; k < c.count(); ++k) {
    if (!bottom[k]) continue;
    std::vector<int> members(c.members.begin() + c.start[k], c.members.begin() + c.start[k + 1]);
    std::sort(members.begin(), members.end());
    std::string method;
    for (std::size_t i = 0; i < members.size(); ++i)
      scratch[static_cast<std::size_t>(members[i])] = static_cast<int>(i);
    auto pi = stationary(P, members, scratch, options, method, out.iterations);
    if (pi.empty())
      throw std::runtime_error(
          "the power method did not find the stationary distribution of a "
          "bottom component of " +
          std::to_string(members.size()) + " states within " +
          std::to_string(options.max_iterations) + " iterations");
    if (members.size() > 1 && (stationary_method.empty() || method == "power"))
      stationary_method = method;
    certified = certified && (members.size() == 1);
    // A convex combination: rounding in pi (summing to 1 +- a few ulps) must not take it out of
    // its members' range (S=? [ true ] of 1 + 2e-16).
    double average = 0, least = std::numeric_limits<double>::infinity(), most = -least;
    for (std::size_t i = 0; i < members.size(); ++i) {
      const double v = per_state[static_cast<std::size_t>(members[i])];
      average += pi[i] * v;
      least = std::min(least, v);
      most = std::max(most, v);
    }
    average = std::clamp(average, least, most);
    for (int s : members) {
      out.values[static_cast<std::size_t>(s)] = average;
      in_bottom[static_cast<std::size_t>(s)] = true;
    }
  }
  // Every path ends in a bottom component with probability 1, so a transient state that can
  // reach bottom components of one value only has that value exactly: the graph settles it,
  // as Prob1 settles until (solving it would leave 1 - 1e-10 for S=? [ true ] after a
  // transient of 10^4 steps). One backward sweep tags each state with the single value that
  // reaches it, or as mixed; only the mixed ones are solved.
  std::vector<bool> settled = in_bottom, mixed(n, false);
  {
    const detail::Predecessors pred(P);
    std::vector<int> queue;
    for (std::size_t s = 0; s < n; ++s)
      if (in_bottom[s]) queue.push_back(static_cast<int>(s));
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const auto t = static_cast<std::size_t>(queue[head]);
      for (int k = pred.offsets[t]; k < pred.offsets[t + 1]; ++k) {
        const auto s = static_cast<std::size_t>(pred.sources[static_cast<std::size_t>(k)]);
        if (in_bottom[s] || mixed[s]) continue;
        if (!settled[s]) {  // first reached: t's value (or mixed, if t is mixed)
          settled[s] = true;
          mixed[s] = mixed[t];
          out.values[s] = out.values[t];
          queue.push_back(static_cast<int>(s));
        } else if (mixed[t] || out.values[s] != out.values[t]) {
          mixed[s] = true;  // a second value reaches it: once more, to pass it on
          queue.push_back(static_cast<int>(s));
        }
      }
    }
  }
  LinearSystem system{&P, {}, std::vector<int>(n, -1), {}};
  for (std::size_t s = 0; s < n; ++s) {
    if (settled[s] && !mixed[s]) continue;
    system.local[s] = static_cast<int>(system.states.size());
    system.states.push_back(static_cast<int>(s));
  }
  for (const int s : system.states) {
    double b = 0;
    for (int k = outer[s]; k < outer[s + 1]; ++k) {
      const auto t = static_cast<std::size_t>(inner[k]);
      if (system.local[t] < 0) b += value[k] * out.values[t];
    }
    system.b.push_back(b);
  }
  out.method = stationary_method.empty() ? "bscc" : "bscc(" + stationary_method + ")";
  if (!system.states.empty()) {
    auto solved = solve(system, options);
    if (!solved.error.empty()) throw std::runtime_error(solved.error);
    for (std::size_t u = 0; u < system.states.size(); ++u)
      out.values[static_cast<std::size_t>(system.states[u])] = solved.x[u];
    out.error_bound = solved.error_bound;
    out.method += "+" + solved.method;
    out.iterations += solved.iterations;
    // The transient values are averages of the per-state values: V = max |per_state|.
    double scale = 0;
    for (double v : per_state) scale = std::max(scale, std::abs(v));
    out.row_defect = solved.row_defect;
    for (std::size_t u = 0; u < system.states.size(); ++u) {
      const double share = solved.defect_gain[u] * scale;
      out.row_sum_error = std::max(out.row_sum_error, share);
      out.error_bound =
          std::max(out.error_bound, 0.5 * (solved.upper[u] - solved.lower[u]) + share);
    }
  }
  if (!certified) out.error_bound = std::numeric_limits<double>::quiet_NaN();
  return out;
}

}  // namespace hrisk::checker
