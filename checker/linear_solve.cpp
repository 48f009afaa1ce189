// Topological, certified solution of x = A x + b (see linear_solve.hpp). Each strongly
// connected component is one block: its rows restricted to itself, its inflow from the blocks
// already solved folded into two right-hand sides (from their lower and upper bounds), so the
// bounds of a block include the uncertainty of everything downstream.
#include "checker/linear_solve.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

#include "checker/detail/direct_lu.hpp"
#include "checker/detail/graph.hpp"

namespace hrisk::checker {

namespace {

constexpr std::size_t kSmallBlock = 2000;            // factorised without trying to iterate
constexpr std::size_t kTrialSweeps = 200;            // the iterative try of a larger block
constexpr std::size_t kLargestFactorised = 500'000;  // never analysed for a direct solve
// The LU is worth it only while its flops are within what the iterations would cost: some 200
// sweeps of about two flops per entry, with a factor for the LU's better use of the cache.
// A random 1,000-state component (an LU of ~3e8 flops, ~0.2 s) iterates in a few ms.
constexpr double kFlopsPerEntry = 1000;
// After the trial, a block whose changes still shrink by this factor per sweep or faster is
// left to the iterations (0.97: a further factor 1e-6 within ~450 sweeps).
constexpr double kSlowRate = 0.97;

/// One component: A restricted to it (off-diagonal by rows, diagonal apart) and its
/// right-hand sides.
struct Block {
  std::vector<int> unknowns;  // sorted by model state, so columns stay ascending
  std::vector<int> row_start{0}, columns;
  std::vector<double> values, diagonal, scale, b_lower, b_upper;  // scale = 1 / (1 - diagonal)
  /// Per row: delta (|1 - row sum|) plus the rows' gains of the blocks before, A_down g_down
  /// (the v of LinearSystem's perturbation bound).
  std::vector<double> defect;
  double excess = 0;  // the largest row sum - 1 beyond rounding (> 0: a row sums above 1)
  std::size_t size() const { return unknowns.size(); }
};

/// The block's iterates: `lo` solves x = A x + b_lower, `hi` solves x = A x + b_upper (the
/// inflow from downstream at its lower and upper bounds), `w` solves w = A w + 1.
struct Iterates {
  std::vector<double> lo, hi, w;
  explicit Iterates(std::size_t n) : lo(n, 0.0), hi(n, 0.0), w(n, 0.0) {}
};

/// The certificate's factors: lo - down w <= x <= hi + up w for the exact solution x.
struct Certificate {
  bool valid = false;
  double up = 0, down = 0;
  double gain = 0;  // max (defect / d): defect_gain = gain w
  double lower(const Iterates& it, std::size_t i) const { return it.lo[i] - down * it.w[i]; }
  double upper(const Iterates& it, std::size_t i) const { return it.hi[i] + up * it.w[i]; }
};

/// If d = w - A w > 0 everywhere, hi + up w with up = max (b_upper + A hi - hi) / d is a
/// super-solution (so above the exact one: (I - A)^-1 >= 0), and lo - down w likewise a
/// sub-solution. Invalid when some d <= 0 or w <= 0 (w not yet a proof that the block is left:
/// w > 0 with (I - A) w > 0 is what makes I - A an M-matrix, (I - A)^-1 >= 0; a direct
/// solution has d = 1 even where rows that sum above 1 make w negative).
Certificate certify(const Block& block, const Iterates& it) {
  Certificate c;
  const bool same = it.lo == it.hi;  // exact inflow: one system, one gather fewer
  for (std::size_t i = 0; i < block.size(); ++i) {
    const double a = block.diagonal[i];
    double ahi = a * it.hi[i], aw = a * it.w[i];
    double alo = same ? 0.0 : a * it.lo[i];
    for (int k = block.row_start[i]; k < block.row_start[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(block.columns[static_cast<std::size_t>(k)]);
      const double v = block.values[static_cast<std::size_t>(k)];
      ahi += v * it.hi[j];
      aw += v * it.w[j];
      if (!same) alo += v * it.lo[j];
    }
    if (same) alo = ahi;
    const double d = it.w[i] - aw;
    if (!(d > 0) || !(it.w[i] > 0)) return c;
    c.gain = std::max(c.gain, block.defect[i] / d);
    c.up = std::max(c.up, (block.b_upper[i] + ahi - it.hi[i]) / d);
    c.down = std::max(c.down, (it.lo[i] - block.b_lower[i] - alo) / d);
  }
  c.valid = std::isfinite(c.up) && std::isfinite(c.down) && std::isfinite(c.gain);
  return c;
}

/// The block's own error: how far the certified bounds lie outside the iterates. (The spread
/// hi - lo between the iterates is the inflow's uncertainty, passed on, not added to.)
double own_error(const Certificate& c, const Iterates& it) {
  double m = 0;
  for (double w : it.w) m = std::max(m, std::max(c.up, c.down) * w);
  return m;
}

/// What double rounding alone leaves: a few ulps of the values times the largest expected
/// time to leave.
double rounding_floor(const Iterates& it) {
  double big_x = 1, big_w = 1;
  for (double v : it.hi) big_x = std::max(big_x, std::abs(v));
  for (double v : it.w) big_w = std::max(big_w, v);
  return 4 * std::numeric_limits<double>::epsilon() * big_x * big_w;
}

/// One sweep of x = A x + b over the block: Gauss-Seidel in place, or Jacobi (from a copy).
/// One vector at a time, so the gathered entries stay in cache as long as they can (three
/// side by side would triple the working set). Returns the largest change.
double sweep(const Block& block, const std::vector<double>& b, std::vector<double>& x, bool jacobi,
             std::vector<double>& copy) {
  const double* from = x.data();
  if (jacobi) {
    copy = x;
    from = copy.data();
  }
  const int* start = block.row_start.data();
  const int* columns = block.columns.data();
  const double* values = block.values.data();
  double change = 0;
  for (std::size_t i = 0; i < block.size(); ++i) {
    double sum = b[i];
    for (int k = start[i]; k < start[i + 1]; ++k)
      sum += values[k] * from[static_cast<std::size_t>(columns[k])];
    const double v = sum * block.scale[i];
    change = std::max(change, std::abs(v - x[i]));
    x[i] = v;
  }
  return change;
}

/// Sweeps on x = A x + b_lower (and b_upper, unless the inflow is exact and both are the same
/// system) until the block's own error is at most `target`, or until it stops shrinking near
/// the floor that rounding sets. w = A w + 1 is swept only before a certificate, until it
/// changes by less than 1e-3 relative (any w with w - A w > 0 proves the bound; a rough one
/// only loosens it a little). Returns the sweeps done (of all three), or nothing when `budget`
/// ran out.
std::optional<std::size_t> iterate(const Block& block, bool jacobi, double target,
                                   std::size_t budget, Iterates& it, Certificate& cert,
                                   double* rate = nullptr) {
  const std::size_t n = block.size();
  const bool exact = block.b_lower == block.b_upper;
  const std::vector<double> ones(n, 1.0);
  std::vector<double> copy;
  std::size_t next_check = 64, last_check = 0, done = 0, sweeps = 0;
  double best = std::numeric_limits<double>::infinity(), previous = 0;
  int stalls = 0;
  while (done < budget) {
    double change = sweep(block, block.b_lower, it.lo, jacobi, copy);
    if (!exact) change = std::max(change, sweep(block, block.b_upper, it.hi, jacobi, copy));
    done += exact ? 1 : 2;
    ++sweeps;
    // The certificate costs about two sweeps: check once the geometric estimate of the
    // remaining error, change * rho / (1 - rho) with rho the last ratio of changes, is within
    // the target (then every few sweeps, an eighth of those done), else at doubling intervals.
    const double rho = previous > 0 ? change / previous : 1.0;
    previous = change;
    if (rate) *rate = rho;
    const bool settled = change <= target || (rho < 1 && change * rho / (1 - rho) <= target);
    if (sweeps < next_check && !(settled && sweeps >= last_check + 8)) continue;
    last_check = sweeps;
    for (std::size_t k = 0; k <= sweeps && done < budget; ++k) {
      double relative = 0;
      const double moved = sweep(block, ones, it.w, jacobi, copy);
      ++done;
      for (double w : it.w) relative = std::max(relative, moved / std::max(w, 1.0));
      if (relative < 1e-3) break;
    }
    if (exact) it.hi = it.lo;
    cert = certify(block, it);
    const double width = cert.valid ? own_error(cert, it) : best;
    if (cert.valid && width <= target) return done;
    if (settled && cert.valid && width <= 100 * rounding_floor(it)) {
      stalls = width >= 0.99 * best ? stalls + 1 : 0;
      if (stalls >= 2) return done;  // rounding's floor: accept, the bound says so
    }
    best = std::min(best, width);
    next_check = settled ? sweeps + std::max<std::size_t>(8, sweeps / 8)
                         : std::max<std::size_t>(sweeps * 2, 64);
  }
  return std::nullopt;
}

bool direct(const Block& block, double flops_limit, Iterates& it, std::string& why) {
  const std::size_t n = block.size();
  std::vector<int> row_start{0}, columns;
  std::vector<double> values, ones(n, 1.0);
  columns.reserve(block.columns.size() + n);
  values.reserve(block.columns.size() + n);
  for (std::size_t i = 0; i < n; ++i) {
    // I - A: the off-diagonal entries negated, 1 - a_ii on the diagonal.
    detail::append_row(static_cast<int>(i), block.columns.data(), block.values.data(),
                       block.row_start[i], block.row_start[i + 1], -1.0, 1.0 - block.diagonal[i],
                       columns, values);
    row_start.push_back(static_cast<int>(columns.size()));
  }
  detail::DirectLu lu;
  if (!lu.factorise(static_cast<int>(n), row_start, columns, values, flops_limit, why))
    return false;
  auto lo = lu.solve(block.b_lower);
  auto hi = lu.solve(block.b_upper);
  auto w = lu.solve(ones);
  if (lo.empty() || hi.empty() || w.empty()) {
    why = "UMFPACK failed to solve the linear system";
    return false;
  }
  it.lo = std::move(lo);
  it.hi = std::move(hi);
  it.w = std::move(w);
  return true;
}

/// Why a component whose rows sum above 1 has no certificate: `states` states, the first of
/// them (by model state) `state`.
std::string unbounded_time_message(int state, std::size_t states, double excess) {
  char over[32];
  std::snprintf(over, sizeof over, "%.3g", excess);
  const std::string which = states == 1 ? "state " + std::to_string(state)
                                        : "a component of " + std::to_string(states) +
                                              " states (from state " + std::to_string(state) + ")";
  return "no error bound exists for " + which + ": its rows sum to up to 1 + " + over +
         " (within the row-sum tolerance) and, as loaded, it is left with less probability than "
         "that, so the time spent in it is unbounded; make the rows sum to 1 (or refuse such "
         "rows with a smaller --row-tolerance)";
}

/// The longest chain of components with more than one state (whose errors can add up).
std::size_t chain_depth(const models::TransitionMatrix& P, const LinearSystem& system,
                        const detail::Components& c) {
  std::vector<std::size_t> depth(c.count(), 0);
  std::size_t deepest = 1;
  const int* outer = P.outerIndexPtr();
  const int* inner = P.innerIndexPtr();
  for (std::size_t k = 0; k < c.count(); ++k) {
    std::size_t below = 0;
    for (int i = c.start[k]; i < c.start[k + 1]; ++i) {
      const int s = system.states[static_cast<std::size_t>(c.members[static_cast<std::size_t>(i)])];
      for (int e = outer[s]; e < outer[s + 1]; ++e) {
        const int t = system.local[static_cast<std::size_t>(inner[e])];
        if (t >= 0 && c.of[static_cast<std::size_t>(t)] != static_cast<int>(k))
          below =
              std::max(below, depth[static_cast<std::size_t>(c.of[static_cast<std::size_t>(t)])]);
      }
    }
    depth[k] = below + (c.start[k + 1] - c.start[k] > 1 ? 1 : 0);
    deepest = std::max(deepest, depth[k]);
  }
  return deepest;
}

}  // namespace

// Long because each component, in order, is assembled from the bounds of those already solved and
// then goes through one cascade (closed form, trial sweeps, UMFPACK, iteration) sharing its
// iterates, certificate and the whole solve's sweep budget. The block's assembly could be split
// out; left inline because it reads `position` and the earlier blocks' `out` bounds.
LinearSolution solve(const LinearSystem& system, const SolverOptions& options) {
  using Method = SolverOptions::Method;
  const auto& P = *system.matrix;
  const std::size_t m = system.states.size();
  LinearSolution out;
  out.x.assign(m, 0.0);
  out.lower.assign(m, 0.0);
  out.upper.assign(m, 0.0);
  out.defect_gain.assign(m, 0.0);
  const bool nonnegative =
      std::all_of(system.b.begin(), system.b.end(), [](double v) { return v >= 0; });
  const auto components = detail::strongly_connected(P, system.states, system.local);
  out.components = components.count();
  std::vector<int> position(m, -1);             // an unknown's index within its block
  bool used[4] = {false, false, false, false};  // closed form, umfpack, gauss-seidel, jacobi
  std::size_t budget = options.max_iterations;
  const std::size_t depth = chain_depth(P, system, components);
  const int* outer = P.outerIndexPtr();
  const int* inner = P.innerIndexPtr();
  const double* value = P.valuePtr();

  for (std::size_t c = 0; c < components.count(); ++c) {
    Block block;
    block.unknowns.assign(components.members.begin() + components.start[c],
                          components.members.begin() + components.start[c + 1]);
    std::sort(block.unknowns.begin(), block.unknowns.end(), [&](int a, int b) {
      return system.states[static_cast<std::size_t>(a)] <
             system.states[static_cast<std::size_t>(b)];
    });
    const std::size_t n = block.size();
    out.largest_component = std::max(out.largest_component, n);
    for (std::size_t i = 0; i < n; ++i)
      position[static_cast<std::size_t>(block.unknowns[i])] = static_cast<int>(i);
    block.diagonal.assign(n, 0.0);
    block.b_lower.resize(n);
    block.b_upper.resize(n);
    block.defect.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto u = static_cast<std::size_t>(block.unknowns[i]);
      double lo = system.b[u], hi = system.b[u], sum = 0, gain_in = 0;
      const int s = system.states[u];
      for (int k = outer[s]; k < outer[s + 1]; ++k) {
        sum += value[k];
        const int t = system.local[static_cast<std::size_t>(inner[k])];
        if (t < 0) continue;
        const auto ti = static_cast<std::size_t>(t);
        if (components.of[ti] == static_cast<int>(c)) {
          if (ti == u) {
            block.diagonal[i] += value[k];
          } else {
            block.columns.push_back(position[ti]);
            block.values.push_back(value[k]);
          }
        } else {
          lo += value[k] * out.lower[ti];
          hi += value[k] * out.upper[ti];
          gain_in += value[k] * out.defect_gain[ti];
        }
      }
      block.b_lower[i] = lo;
      block.b_upper[i] = hi;
      // The row's defect. One within the summation's own rounding (an ulp per entry: the
      // decimals of a file that sum to 1, parsed and added) is rounding, which the
      // certificate leaves out (linear_solve.hpp); a larger one is the model's.
      const double entries = static_cast<double>(outer[s + 1] - outer[s]);
      const double off = std::abs(1.0 - sum);
      const double delta = off > entries * std::numeric_limits<double>::epsilon() ? off : 0.0;
      out.row_defect = std::max(out.row_defect, delta);
      if (delta > 0) block.excess = std::max(block.excess, sum - 1.0);
      block.defect[i] = delta + gain_in;
      block.scale.push_back(1.0 / (1.0 - block.diagonal[i]));
      block.row_start.push_back(static_cast<int>(block.columns.size()));
    }

    Iterates it(n);
    Certificate cert;
    std::string why;
    bool solved = false, mixing = false;
    if (n == 1 && block.columns.empty() && !(block.diagonal[0] < 1.0)) {
      // A self-loop of 1 in a row that also leaves (it sums above 1, within the tolerance):
      // as loaded the state is never left, so no bound on its value exists.
      out.error = unbounded_time_message(system.states[static_cast<std::size_t>(block.unknowns[0])],
                                         1, block.excess);
      break;
    }
    if (n == 1 && block.columns.empty()) {
      const double scale = 1.0 / (1.0 - block.diagonal[0]);
      it.lo[0] = block.b_lower[0] * scale;
      it.hi[0] = block.b_upper[0] * scale;
      it.w[0] = scale;
      used[0] = true;
      solved = true;
    } else if (options.method == Method::umfpack || options.method == Method::automatic) {
      // A large block is first given a short iterative try, as cheap as UMFPACK's analysis
      // of it: well-mixing blocks (random graphs, whose LU fills in) are done by then; slowly
      // mixing ones (long chains, where the LU is cheap) go on to the factorisation.
      if (options.method == Method::automatic && n > kSmallBlock) {
        const double target = options.epsilon / static_cast<double>(depth);
        const std::size_t trial = std::min<std::size_t>(budget, kTrialSweeps);
        double rate = 1;
        if (auto sweeps = iterate(block, false, target, trial, it, cert, &rate)) {
          budget -= *sweeps;
          out.iterations += *sweeps;
          used[2] = solved = true;
        } else {
          budget -= trial;
          out.iterations += trial;
          // Still converging at a useful rate: another few hundred sweeps cost less than
          // UMFPACK's analysis of a large block, which random graphs then refuse anyway.
          mixing = rate < kSlowRate;
        }
      }
      if (!solved && !mixing && (options.method == Method::umfpack || n <= kLargestFactorised)) {
        const double limit =
            options.method == Method::umfpack
                ? std::numeric_limits<double>::infinity()
                : std::min(options.direct_flops,
                           kFlopsPerEntry * static_cast<double>(block.columns.size() + n));
        Iterates direct_it(n);
        solved = direct(block, limit, direct_it, why);
        if (solved) {
          it = std::move(direct_it);
          used[1] = true;
        }
        if (!solved && options.method == Method::umfpack) {
          out.error = "UMFPACK could not solve the linear system of " + std::to_string(n) +
                      " unknowns: " + why;
          break;
        }
      }
    }
    // The block's own share of the error budget: the errors of the blocks along a chain add
    // up (each passes on what flows in at most undiminished: its rows are substochastic).
    const double target = options.epsilon / static_cast<double>(depth);
    if (solved) cert = certify(block, it);
    // Iterate where nothing solved the block yet, or to tighten a direct solution whose
    // certificate is too loose (rounding on an ill-conditioned block).
    if (!solved || !cert.valid || own_error(cert, it) > target) {
      const bool jacobi = options.method == Method::jacobi;
      auto sweeps = iterate(block, jacobi, target, budget, it, cert);
      if (!sweeps) {
        char eps[32];
        std::snprintf(eps, sizeof eps, "%g", options.epsilon);
        out.error = std::string(jacobi ? "Jacobi" : "Gauss-Seidel") +
                    " did not reach the error bound " + eps + " within " +
                    std::to_string(options.max_iterations) + " iterations";
        if (cert.valid) {
          char reached[32];
          std::snprintf(reached, sizeof reached, "%.3g", own_error(cert, it));
          out.error += std::string(" (it reached ") + reached + ")";
        } else if (block.excess > 0) {
          out.error = unbounded_time_message(
              system.states[static_cast<std::size_t>(block.unknowns[0])], n, block.excess);
        }
        out.iterations += budget;
        break;
      }
      budget -= *sweeps;
      out.iterations += *sweeps;
      used[jacobi ? 3 : 2] = true;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const auto u = static_cast<std::size_t>(block.unknowns[i]);
      double lo = cert.lower(it, i), hi = cert.upper(it, i);
      if (nonnegative) lo = std::max(lo, 0.0);
      out.lower[u] = lo;
      out.upper[u] = hi;
      out.defect_gain[u] = cert.gain * it.w[i];
      out.x[u] = 0.5 * (lo + hi);
      out.error_bound = std::max(out.error_bound, 0.5 * (hi - lo));
    }
  }
  if (!out.error.empty()) {
    out.x.clear();
    out.lower.clear();
    out.upper.clear();
    out.defect_gain.clear();
    return out;
  }
  static constexpr const char* names[] = {"closed-form", "umfpack", "gauss-seidel", "jacobi"};
  for (int k = 0; k < 4; ++k) {
    if (!used[k]) continue;
    if (!out.method.empty()) out.method += '+';
    out.method += names[k];
  }
  return out;
}

}  // namespace hrisk::checker
