// Bounded until, backward and forward. Backward: the standard value iteration of bounded
// reachability (Baier & Katoen, Principles of Model Checking, 10.1.1; PRISM's
// ProbModelChecker.computeBoundedUntilProbs), extended to PRISM's interval bounds U[a,b] by a
// second phase of a steps in which only phi is required. Forward: the transient distribution
// (Baier & Katoen 10.1.1, "forward" formulation) with absorbing goal and dropped dead mass.
#include "checker/bounded_until.hpp"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <chrono>
#include <limits>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "checker/detail/graph.hpp"
#include "checker/detail/row_times.hpp"

namespace hrisk::checker {

StepSets StepSets::per_step(std::vector<models::StateSet> sets) {
  assert(!sets.empty());
  StepSets s;
  s.sets_ = std::move(sets);
  s.static_from_ = s.sets_.size() - 1;
  while (s.static_from_ > 0 && s.sets_[s.static_from_ - 1] == s.sets_.back()) --s.static_from_;
  return s;
}

bool Threshold::holds(double value) const {
  switch (op) {
    case Op::lt: return value < p;
    case Op::le: return value <= p;
    case Op::gt: return value > p;
    case Op::ge: return value >= p;
  }
  return false;
}

namespace {

using models::TransitionMatrix;

// Both cores, with OpenMP rather than TBB. GCC ships libgomp, and a sparse matrix-vector
// product is memory-bound: it needs no task graph or work stealing, only the rows split into
// contiguous ranges of about equal non-zeros (each thread streams its own stretch of the
// matrix) and one barrier per step (a step reads x and writes y, then the roles swap) —
// a parallel loop over row ranges, which is what OpenMP expresses in one pragma. Every row's
// sum is computed by one thread in index order, so the result is bit-identical to the serial
// loop whatever the number of threads (OMP_NUM_THREADS) and however the rows are handed out.
//
// Two measured facts of the shared 2-core machines this runs on (docs/benchmarks.md) shape
// the rest. The ranges are handed out dynamically, kChunksPerThread per thread, rather than
// one per thread: when another process preempts one thread, the other takes over its ranges
// instead of idling at the barrier. And when the machine is loaded, a preempted thread still
// holds the other at every step's barrier for a scheduler time slice, and one thread is then
// up to four times as fast as two; since the result cannot depend on the choice, ThreadChoice
// times both and runs the steps in blocks on whichever is currently faster. Below
// kMinParallelWork non-zeros per step (~0.2 ms) everything stays on one thread (the small
// models of the collision predictor among them).
//
constexpr std::size_t kMinParallelWork = std::size_t{1} << 18;
constexpr int kChunksPerThread = 16;

int max_threads() {
#ifdef _OPENMP
  return std::max(1, omp_get_max_threads());
#else
  return 1;
#endif
}

// Chooses, block by block, between one thread and all of them from measured step times. The
// first step on all threads only wakes them (its time is not used); then each is timed, the
// faster runs and the slower is timed again every kExploreEvery blocks, so that a change in
// the machine's load is followed. A block lasts about kBlockSeconds and at least
// kMinBlockSteps steps (long enough to time and to amortise waking the threads, short enough
// to follow the load).
class ThreadChoice {
 public:
  struct Block {
    bool parallel;
    std::size_t steps;
  };
  /// The next block, of at most `left` steps.
  Block next(std::size_t left) {
    bool parallel;
    if (!warm_ || per_step_[1] == 0)
      parallel = true;
    else if (per_step_[0] == 0)
      parallel = false;
    else
      parallel = (per_step_[1] < per_step_[0]) != (++blocks_ % kExploreEvery == 0);
    const double per_step = per_step_[parallel ? 1 : 0];
    std::size_t steps = warm_ ? kMinBlockSteps : 1;
    if (per_step > 0)
      steps = static_cast<std::size_t>(
          std::clamp(kBlockSeconds / per_step, static_cast<double>(kMinBlockSteps), 1e9));
    return {parallel, std::min(steps, left)};
  }
  void record(const Block& block, double seconds) {
    if (block.parallel && !warm_) {
      warm_ = true;
      return;
    }
    double& estimate = per_step_[block.parallel ? 1 : 0];
    const double measured = std::max(seconds, 1e-9) / static_cast<double>(block.steps);
    estimate = estimate > 0 ? 0.5 * (estimate + measured) : measured;
  }

 private:
  static constexpr double kBlockSeconds = 0.01;
  static constexpr std::size_t kMinBlockSteps = 4;
  static constexpr std::size_t kExploreEvery = 8;
  bool warm_ = false;
  double per_step_[2] = {0, 0};  // seconds per step on one thread, on all; 0 = not yet timed
  std::size_t blocks_ = 0;
};

struct Csr {
  const int* outer;
  const int* inner;
  const double* value;
  int nnz;
  explicit Csr(const TransitionMatrix& P)
      : outer(P.outerIndexPtr()),
        inner(P.innerIndexPtr()),
        value(P.valuePtr()),
        nnz(std::max(1, outer[P.rows()])) {}
  // The cost of row s in a product: its non-zeros plus one for the row's own load and store.
  std::size_t work(int s) const { return static_cast<std::size_t>(outer[s + 1] - outer[s]) + 1; }
};

// Row s of P times x, summed in index order (the order every thread count keeps), with the
// stream prefetch of checker/detail/row_times.hpp.
inline double row_times(const Csr& P, int s, const double* x) {
  return detail::row_times(P.outer, P.inner, P.value, P.nnz, s, x);
}

// What run_steps did: the steps run, and whether the last one changed nothing.
struct Ran {
  std::size_t steps = 0;
  bool fixed = false;
};

// Runs `steps` double-buffered steps over `count` items (rows): step(t, in, out, begin, end)
// computes items [begin, end) of step t = 0 .. steps-1 from `in` into `out` and returns
// whether any of them differs from `in`, then the buffers swap; the result ends in x. With
// stop_at_fixed_point, a step that changed nothing ends the run (the caller guarantees that
// the step is the same map for all the steps asked for, so every later one would be equal).
// row(i) is the row of item i, for the split by work.
template <class Row, class Step>
Ran run_steps(const Csr& P, std::size_t count, Row row, std::vector<double>& x,
              std::vector<double>& y, std::size_t steps, bool stop_at_fixed_point, Step step) {
  Ran ran;
  double* in = x.data();
  double* out = y.data();
  std::size_t work = 0;
  for (std::size_t i = 0; i < count; ++i) work += P.work(row(i));
  const int threads = work >= kMinParallelWork && steps > 0 ? max_threads() : 1;
  if (threads == 1) {
    for (std::size_t t = 0; t < steps; ++t) {
      const bool changed = step(t, in, out, std::size_t{0}, count);
      std::swap(in, out);
      ++ran.steps;
      if (stop_at_fixed_point && !changed) {
        ran.fixed = true;
        break;
      }
    }
  } else {
    // Contiguous chunks of about equal work: bounds[c] .. bounds[c + 1].
    const std::size_t chunks = static_cast<std::size_t>(threads) * kChunksPerThread;
    std::vector<std::size_t> bounds(chunks + 1, count);
    bounds[0] = 0;
    std::size_t done = 0, chunk = 1;
    for (std::size_t i = 0; i < count && chunk < chunks; ++i) {
      done += P.work(row(i));
      while (chunk < chunks && done * chunks >= work * chunk) bounds[chunk++] = i + 1;
    }
    const auto last = static_cast<std::ptrdiff_t>(chunks);
    ThreadChoice choice;
    for (std::size_t t = 0; t < steps && !ran.fixed;) {
      auto block = choice.next(steps - t);
      const auto start = std::chrono::steady_clock::now();
      std::size_t block_steps = block.steps;
      if (!block.parallel) {
        for (std::size_t b = 0; b < block.steps; ++b) {
          const bool changed = step(t + b, in, out, std::size_t{0}, count);
          std::swap(in, out);
          if (stop_at_fixed_point && !changed) {
            ran.fixed = true;
            block_steps = b + 1;
            break;
          }
        }
      } else {
        // changed[k]: some chunk of step k changed a value. Every thread reads it after the
        // step's barrier, so all of them leave the block at the same step.
        std::vector<std::atomic<bool>> changed(block.steps);
        for (auto& c : changed) c.store(false, std::memory_order_relaxed);
#pragma omp parallel num_threads(threads)
        {
          double* a = in;
          double* b = out;
          for (std::size_t k = 0; k < block.steps; ++k) {
            // The loop's implicit barrier ends the step.
#pragma omp for schedule(dynamic, 1)
            for (std::ptrdiff_t c = 0; c < last; ++c)
              if (step(t + k, a, b, bounds[static_cast<std::size_t>(c)],
                       bounds[static_cast<std::size_t>(c) + 1]))
                changed[k].store(true, std::memory_order_relaxed);
            std::swap(a, b);
            if (stop_at_fixed_point && !changed[k].load(std::memory_order_relaxed)) break;
          }
        }
        if (stop_at_fixed_point)
          for (std::size_t k = 0; k < block.steps; ++k)
            if (!changed[k].load(std::memory_order_relaxed)) {
              ran.fixed = true;
              block_steps = k + 1;
              break;
            }
        if (block_steps % 2 == 1) std::swap(in, out);
      }
      block.steps = block_steps;
      choice.record(
          block, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      t += block_steps;
      ran.steps += block_steps;
    }
  }
  if (in != x.data()) std::swap(x, y);
  return ran;
}

// `steps` products restricted to `rows`: y[s] = (P x)[s] for s in rows, then swap; the other
// entries keep whatever both buffers hold (equal in both: a step that changes no row of
// `rows` is a fixed point). The result ends in x.
Ran iterate_rows(const TransitionMatrix& matrix, const std::vector<int>& rows,
                 std::vector<double>& x, std::vector<double>& y, std::size_t steps,
                 bool stop_at_fixed_point) {
  if (steps == 0) return {};
  if (rows.empty()) return {0, true};
  const Csr P(matrix);
  return run_steps(
      P, rows.size(), [&](std::size_t i) { return rows[i]; }, x, y, steps, stop_at_fixed_point,
      [&](std::size_t, const double* in, double* out, std::size_t begin, std::size_t end) {
        bool changed = false;
        for (std::size_t i = begin; i < end; ++i) {
          const auto r = static_cast<std::size_t>(rows[i]);
          const double v = row_times(P, rows[i], in);
          changed = changed || v != in[r];
          out[r] = v;
        }
        return changed;
      });
}

// Runs `wanted` steps of one map, at most `budget` of them, stopping at a fixed point: adds
// the steps run to `done` and returns false when the budget ran out first.
template <class Run>
bool within(std::size_t wanted, std::uint64_t budget, std::size_t& done, Run run) {
  const std::uint64_t left = budget - std::min<std::uint64_t>(budget, done);
  const auto steps = static_cast<std::size_t>(std::min<std::uint64_t>(wanted, left));
  const Ran ran = run(steps);
  done += ran.steps;
  return ran.fixed || steps == wanted;
}

// Breadth-first distances to psi through `through` states, as detail::distance_to computes
// them (unreachable beyond max_steps), searched bottom-up (Beamer, Asanovic & Patterson,
// "Direction-optimizing breadth-first search", SC 2012): each level scans the rows not
// reached yet for a successor reached at an earlier level. It needs no predecessor graph,
// whose construction costs about as much as ten products on rand1m (scattered writes), and
// on a well-connected model it ends within a few levels. Where it would take many (long
// chains, a slowly growing frontier) it stops after scanning kBottomUpBudget entries per
// non-zero and searches top-down on the predecessor graph instead.
constexpr std::size_t kBottomUpBudget = 4;

std::vector<std::uint32_t> distances(const TransitionMatrix& matrix, const models::StateSet& psi,
                                     const models::StateSet& through, std::size_t max_steps) {
  const std::size_t n = psi.size();
  const auto max_level =
      static_cast<std::uint32_t>(std::min<std::size_t>(max_steps, detail::unreachable - 1));
  const Csr P(matrix);
  std::vector<std::uint32_t> dist(n, detail::unreachable);
  std::vector<int> open;  // through states not reached yet
  for (std::size_t s = 0; s < n; ++s) {
    if (psi[s])
      dist[s] = 0;
    else if (through[s])
      open.push_back(static_cast<int>(s));
  }
  const std::size_t budget = kBottomUpBudget * static_cast<std::size_t>(P.outer[n]) + n;
  std::size_t scanned = 0;
  for (std::uint32_t level = 1; level <= max_level && !open.empty(); ++level) {
    if (scanned > budget)
      return detail::distance_to(detail::Predecessors(matrix), psi, through, max_level);
    std::size_t kept = 0;
    for (int s : open) {
      int k = P.outer[s];
      while (k < P.outer[s + 1] && dist[static_cast<std::size_t>(P.inner[k])] >= level) ++k;
      scanned += static_cast<std::size_t>(k - P.outer[s]) + 1;
      if (k < P.outer[s + 1])
        dist[static_cast<std::size_t>(s)] = level;
      else
        open[kept++] = s;
    }
    if (kept == open.size()) break;  // nothing new: the rest cannot reach psi
    open.resize(kept);
  }
  return dist;
}

// Static sets: only rows of `active` states change; the others keep their fixed value, set
// once in both buffers. Each phase is one map, so each may stop at a fixed point.
BoundedValues backward_static(const TransitionMatrix& P, const models::StateSet& phi,
                              const models::StateSet& psi, std::size_t lower, std::size_t upper,
                              std::uint64_t budget) {
  const std::size_t n = phi.size();
  BoundedValues out;
  // Phase 1 (steps lower..upper): psi states are 1; phi & !psi states that can reach psi
  // within upper - lower steps iterate; the rest are 0.
  const models::StateSet through = detail::unsettled(phi, psi);
  const std::size_t span = upper - lower;
  const auto dist = distances(P, psi, through, span);
  std::vector<double> x(n, 0.0);
  std::vector<int> active;
  for (std::size_t s = 0; s < n; ++s) {
    if (psi[s])
      x[s] = 1.0;
    else if (through[s] && dist[s] != detail::unreachable)
      active.push_back(static_cast<int>(s));
  }
  std::vector<double> y = x;
  out.complete = within(span, budget, out.products, [&](std::size_t steps) {
    return iterate_rows(P, active, x, y, steps, true);
  });
  if (!out.complete || lower == 0) {
    out.values = std::move(x);
    return out;
  }
  // Phase 2 (steps 0..lower-1): phi must hold, psi does not count by itself. Its first step
  // also sets the rows outside phi to 0, so the fixed point is looked for from the second on.
  active.clear();
  for (std::size_t s = 0; s < n; ++s)
    if (phi[s]) active.push_back(static_cast<int>(s));
  y.assign(n, 0.0);
  out.complete = within(1, budget, out.products, [&](std::size_t steps) {
    return iterate_rows(P, active, x, y, steps, false);
  });
  y.assign(n, 0.0);  // rows outside phi must stay 0 from now on
  out.complete = out.complete && within(lower - 1, budget, out.products, [&](std::size_t steps) {
                   return iterate_rows(P, active, x, y, steps, true);
                 });
  out.values = std::move(x);
  return out;
}

// Time-varying sets: every row at every step, in stretches of steps that share one map (the
// same sets, psi counting or not); the stretches from the step where both sets stop changing
// may stop at a fixed point, the earlier ones run in full.
BoundedValues backward_varying(const TransitionMatrix& matrix, const StepSets& phi,
                               const StepSets& psi, std::size_t lower, std::size_t upper,
                               std::uint64_t budget) {
  const std::size_t n = phi.num_states();
  BoundedValues out;
  std::vector<double> x(n, 0.0), y(n, 0.0);
  {
    const auto& g = psi.at(upper);
    for (std::size_t s = 0; s < n; ++s) x[s] = g[s] ? 1.0 : 0.0;
  }
  const Csr P(matrix);
  // Runs the steps computing the values at times from, from - 1, ..., bottom.
  auto stretch = [&](std::size_t from, std::size_t bottom, bool may_stop) {
    return within(from - bottom + 1, budget, out.products, [&](std::size_t steps) {
      return run_steps(
          P, n, [](std::size_t s) { return static_cast<int>(s); }, x, y, steps, may_stop,
          [&](std::size_t b, const double* in, double* o, std::size_t begin, std::size_t end) {
            const std::size_t t = from - b;
            const auto& f = phi.at(t);
            const auto& g = psi.at(t);
            const bool psi_counts = t >= lower;
            bool changed = false;
            for (std::size_t s = begin; s < end; ++s) {
              double v = 0.0;
              if (psi_counts && g[s])
                v = 1.0;
              else if (f[s])
                v = row_times(P, static_cast<int>(s), in);
              changed = changed || v != in[s];
              o[s] = v;
            }
            return changed;
          });
    });
  };
  const std::size_t fixed_from = std::max(phi.static_from(), psi.static_from());
  // Times upper-1 .. 0, cut where the map changes: at fixed_from and at lower.
  std::size_t top = upper;  // one past the next time to compute
  auto run_down_to = [&](std::size_t bottom, bool may_stop) {
    if (top > bottom && out.complete) out.complete = stretch(top - 1, bottom, may_stop);
    top = std::min(top, bottom);
  };
  if (fixed_from <= lower) {
    run_down_to(lower, true);
    run_down_to(fixed_from, true);
  } else {
    run_down_to(fixed_from, true);
  }
  run_down_to(0, false);
  out.values = std::move(x);
  return out;
}

}  // namespace

BoundedValues bounded_until(const TransitionMatrix& matrix, const StepSets& phi,
                            const StepSets& psi, std::size_t lower, std::size_t upper,
                            std::uint64_t max_products) {
  assert(lower <= upper);
  if (phi.is_static() && psi.is_static())
    return backward_static(matrix, phi.at(0), psi.at(0), lower, upper, max_products);
  return backward_varying(matrix, phi, psi, lower, upper, max_products);
}

std::vector<double> bounded_until(const TransitionMatrix& matrix, const StepSets& phi,
                                  const StepSets& psi, std::size_t lower, std::size_t upper) {
  return bounded_until(matrix, phi, psi, lower, upper, std::numeric_limits<std::uint64_t>::max())
      .values;
}

// Long because the forward loop switches from a sparse frontier to a dense sweep mid-run and both
// share mass, next, the frontier and the raw CSR pointers. The liveness precomputation could be its
// own function; left inline because `is_live` reads either of its two results.
ForwardResult forward_bounded_until(const TransitionMatrix& P, const std::vector<double>& initial,
                                    const StepSets& phi, const StepSets& psi, std::size_t k,
                                    std::optional<Threshold> threshold) {
  const std::size_t n = initial.size();
  // live(s, t): from s at step t, psi can still be reached by step k. Static sets: a distance
  // bound; time-varying ones: one backward graph sweep per step.
  std::vector<std::uint32_t> dist;
  std::vector<models::StateSet> live;
  if (phi.is_static() && psi.is_static()) {
    dist = distances(P, psi.at(0), detail::unsettled(phi.at(0), psi.at(0)), k);
  } else {
    live.assign(k + 1, models::StateSet(n, false));
    live[k] = psi.at(k);
    for (std::size_t t = k; t-- > 0;) {
      const auto& f = phi.at(t);
      const auto& g = psi.at(t);
      for (std::size_t s = 0; s < n; ++s) {
        if (g[s]) {
          live[t][s] = true;
          continue;
        }
        if (!f[s]) continue;
        for (int e = P.outerIndexPtr()[s]; e < P.outerIndexPtr()[s + 1]; ++e)
          if (live[t + 1][static_cast<std::size_t>(P.innerIndexPtr()[e])]) {
            live[t][s] = true;
            break;
          }
      }
    }
  }
  auto is_live = [&](std::size_t s, std::size_t t) {
    return live.empty() ? dist[s] != detail::unreachable && dist[s] <= k - t : live[t][s];
  };

  ForwardResult result;
  std::vector<double> mass(initial), next(n, 0.0);
  // The support is kept as a list while it is small (cost proportional to the states
  // reached); once it covers more than 1/32 of the states, a dense sweep in index order is
  // faster (sequential rows instead of random ones).
  std::vector<int> frontier, next_frontier;
  std::vector<char> in_next(n, 0);
  bool dense = false;
  for (std::size_t s = 0; s < n; ++s)
    if (initial[s] != 0.0) frontier.push_back(static_cast<int>(s));
  const int* outer = P.outerIndexPtr();
  const int* inner = P.innerIndexPtr();
  const double* value = P.valuePtr();
  for (std::size_t t = 0;; ++t) {
    // Absorb the goal mass and drop the dead mass at step t.
    const auto& g = psi.at(t);
    double undecided = 0.0;
    bool any = false;
    auto settle = [&](std::size_t s) {
      if (g[s]) {
        result.reached += mass[s];
        mass[s] = 0.0;
        return false;
      }
      if (!is_live(s, t)) {
        mass[s] = 0.0;
        return false;
      }
      undecided += mass[s];
      return true;
    };
    if (dense) {
      for (std::size_t s = 0; s < n; ++s)
        if (mass[s] != 0.0) any = settle(s) || any;
    } else {
      std::size_t kept = 0;
      for (int si : frontier)
        if (settle(static_cast<std::size_t>(si))) frontier[kept++] = si;
      frontier.resize(kept);
      any = kept > 0;
    }
    result.undecided = undecided;
    result.reached_per_step.push_back(result.reached);
    result.steps = t;
    if (threshold) {
      const bool lo = threshold->holds(result.reached);
      const bool hi = threshold->holds(result.reached + undecided);
      if (lo == hi) {
        result.verdict = lo;
        result.stopped_early = t < k;
        return result;
      }
    }
    if (t == k || !any) break;
    // Propagate one step: next = mass * P.
    if (!dense && frontier.size() > n / 32) dense = true;
    if (dense) {
      for (std::size_t s = 0; s < n; ++s) {
        const double m = mass[s];
        if (m == 0.0) continue;
        for (int e = outer[s]; e < outer[s + 1]; ++e)
          next[static_cast<std::size_t>(inner[e])] += m * value[e];
      }
      std::swap(mass, next);
      std::fill(next.begin(), next.end(), 0.0);
      continue;
    }
    next_frontier.clear();
    for (int si : frontier) {
      const auto s = static_cast<std::size_t>(si);
      const double m = mass[s];
      mass[s] = 0.0;
      for (int e = outer[s]; e < outer[s + 1]; ++e) {
        const auto j = static_cast<std::size_t>(inner[e]);
        next[j] += m * value[e];
        if (!in_next[j]) {
          in_next[j] = 1;
          next_frontier.push_back(inner[e]);
        }
      }
    }
    for (int j : next_frontier) {
      mass[static_cast<std::size_t>(j)] = next[static_cast<std::size_t>(j)];
      next[static_cast<std::size_t>(j)] = 0.0;
      in_next[static_cast<std::size_t>(j)] = 0;
    }
    std::swap(frontier, next_frontier);
  }
  if (threshold && !result.verdict) result.verdict = threshold->holds(result.reached);
  return result;
}

}  // namespace hrisk::checker
