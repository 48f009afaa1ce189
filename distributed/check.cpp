// The distributed checker: checker/check.cpp's dispatch and checker/state_sets.cpp's
// evaluation over each rank's slice of the states, the numerics on PETSc.
//  - next: one MatMult (Baier & Katoen, Principles of Model Checking, 10.1.1);
//  - bounded until U[a,b]: b - a MatMults with the vector masked to phi & !psi and psi
//    fixed at 1, then a MatMults masked to phi (checker/bounded_until.cpp's two phases);
//  - unbounded until: prob0/prob1 (Baier & Katoen, algorithms 45 and 46) by a distributed
//    breadth-first search, then (I - A) x = b on the remaining states by PETSc's KSP, with
//    checker/linear_solve.hpp's certificate: w ~ (I - A)^-1 1 solved too, and with
//    d = (I - A) w > 0 and r = b - (I - A) x, x - max(-r/d) w <= exact <= x + max(r/d) w.
#include "distributed/check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "checker/state_sets.hpp"
#include "checker/step_limit.hpp"
#include "distributed/blocks.hpp"
#include "properties/canonical.hpp"
#include "properties/evaluate.hpp"

namespace hrisk::distributed {

namespace p = hrisk::properties;

namespace {

/// A property that cannot be checked (reported as Result::error): the serial checker's
/// exception, thrown here at the same point on every rank, since every decision that throws
/// is taken on global values.
using checker::EvaluationError;

/// Iterations of one KSP solve before it is judged by its certificate.
constexpr PetscInt kMaxKspIterations = 20000;

using Local = std::vector<double>;  // one value per owned row

double all_reduce(double v, MPI_Op op, MPI_Comm comm) {
  double out = 0;
  MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, op, comm);
  return out;
}

/// The rows of the matrix as graphs: each rank's diagonal block (local columns) with its
/// local predecessors (the transpose of the block's pattern), and the off-diagonal block
/// (ghost columns), whose reached states the ranks exchange.
class Graph {
 public:
  Graph(Blocks& blocks, MPI_Comm comm) : blocks_(blocks), comm_(comm) {
    const auto& d = blocks.diagonal();
    const PetscInt rows = blocks.rows();
    const auto n = static_cast<std::size_t>(rows);
    pred_start_.assign(n + 1, 0);
    for (PetscInt k = 0; k < d.outer[rows]; ++k)
      ++pred_start_[static_cast<std::size_t>(d.inner[k]) + 1];
    for (std::size_t j = 0; j < n; ++j) pred_start_[j + 1] += pred_start_[j];
    pred_.resize(static_cast<std::size_t>(d.outer[rows]));
    std::vector<PetscInt> fill(pred_start_.begin(), pred_start_.end() - 1);
    for (PetscInt s = 0; s < rows; ++s)
      for (PetscInt k = d.outer[s]; k < d.outer[s + 1]; ++k)
        pred_[static_cast<std::size_t>(fill[static_cast<std::size_t>(d.inner[k])]++)] = s;
    global_ = blocks.vec();
  }

  /// The states in `through` with a path through `through` states to `targets` (and the
  /// targets): a breadth-first search over each rank's block, then an exchange of the
  /// ghost columns, until no rank finds a new state.
  std::vector<char> can_reach(const std::vector<char>& targets, const std::vector<char>& through,
                              std::size_t& rounds) {
    const auto n = static_cast<std::size_t>(blocks_.rows());
    const auto& off = blocks_.off_diagonal();
    std::vector<char> reach = targets;
    std::vector<PetscInt> queue;
    for (std::size_t s = 0; s < n; ++s)
      if (reach[s]) queue.push_back(static_cast<PetscInt>(s));
    rounds = 0;
    while (true) {
      for (std::size_t head = 0; head < queue.size(); ++head) {
        const auto j = static_cast<std::size_t>(queue[head]);
        for (PetscInt k = pred_start_[j]; k < pred_start_[j + 1]; ++k) {
          const auto s = static_cast<std::size_t>(pred_[static_cast<std::size_t>(k)]);
          if (reach[s] || !through[s]) continue;
          reach[s] = 1;
          queue.push_back(static_cast<PetscInt>(s));
        }
      }
      queue.clear();
      ++rounds;
      if (Ranks(comm_).size == 1) break;
      PetscScalar* g;
      ok(VecGetArray(global_.get(), &g), "VecGetArray");
      for (std::size_t s = 0; s < n; ++s) g[s] = reach[s] ? 1.0 : 0.0;
      ok(VecRestoreArray(global_.get(), &g), "VecRestoreArray");
      const auto h = blocks_.gather(global_.get());
      for (std::size_t s = 0; s < n; ++s) {
        if (reach[s] || !through[s]) continue;
        for (PetscInt k = off.outer[s]; k < off.outer[s + 1]; ++k)
          if (h[static_cast<std::size_t>(off.inner[k])] != 0.0) {
            reach[s] = 1;
            queue.push_back(static_cast<PetscInt>(s));
            break;
          }
      }
      if (!any_rank(!queue.empty(), comm_)) break;
    }
    return reach;
  }

 private:
  Blocks& blocks_;
  MPI_Comm comm_;
  std::vector<PetscInt> pred_start_, pred_;
  VecHandle global_;
};

/// What until() computed.
struct Until {
  Local values, lower, upper;
  double error_bound = 0;  // largest max(upper - value, value - lower) over all states
  std::string method;
  std::size_t iterations = 0;
};

class Engine {
 public:
  Engine(const Model& model, const CheckOptions& options, MPI_Comm comm)
      : model_(model),
        options_(options),
        comm_(comm),
        local_(static_cast<std::size_t>(model.local_size())) {}

  Result run(const p::Expr& property) {
    Result result;
    if (const auto* op = std::get_if<p::ProbOp>(&property.node)) {
      run_prob_op(*op, result);
    } else if (const auto* filter = std::get_if<p::Filter>(&property.node)) {
      auto inner = values(*filter->property);
      auto where = filter->states ? values(*filter->states) : label("init");
      auto reduced = reduce_filter(filter->op, inner, where);
      result.boolean = reduced.boolean ||
                       (p::is_state_formula(*filter->property) &&
                        (filter->op == p::FilterOp::first || filter->op == p::FilterOp::state ||
                         filter->op == p::FilterOp::print));
      result.value = reduced.value;
      result.printed = std::move(reduced.printed);
      result.method = top_method_.empty() ? "state-formula" : top_method_;
      result.iterations = top_iterations_;
    } else {
      auto v = values(property);
      result.boolean = p::is_state_formula(property);
      result.method = "state-formula";
      summarise_initial(v, result);
    }
    return result;
  }

 private:
  // ---- state formulas -------------------------------------------------------------------

  Local label(const std::string& name) const {
    const auto* l = model_.find_label(name);
    if (l == nullptr) throw EvaluationError{"the model has no label \"" + name + "\""};
    Local out(local_);
    for (std::size_t s = 0; s < local_; ++s) out[s] = l->states[s] ? 1.0 : 0.0;
    return out;
  }

  Local values(const p::Expr& expr) {
    return std::visit(
        [&](const auto& node) -> Local {
          using T = std::decay_t<decltype(node)>;
          if constexpr (std::is_same_v<T, p::Literal>) {
            return Local(local_, p::literal_value(node));
          } else if constexpr (std::is_same_v<T, p::Identifier>) {
            if (node.kind == p::NameKind::variable) {
              const auto* v = model_.find_variable(node.name);
              if (v == nullptr)
                throw EvaluationError{"the model has no variable '" + node.name + "'"};
              return v->values;
            }
            throw EvaluationError{"'" + node.name +
                                  "' is a time-varying atom, but no environment supplies it"};
          } else if constexpr (std::is_same_v<T, p::LabelRef>) {
            return label(node.name);
          } else if constexpr (std::is_same_v<T, p::Unary>) {
            auto v = values(*node.operand);
            for (auto& x : v) x = node.op == p::UnaryOp::logical_not ? (x == 0 ? 1.0 : 0.0) : -x;
            return v;
          } else if constexpr (std::is_same_v<T, p::Binary>) {
            auto a = values(*node.lhs);
            auto b = values(*node.rhs);
            for (std::size_t s = 0; s < local_; ++s) a[s] = p::apply(node.op, a[s], b[s]);
            return a;
          } else if constexpr (std::is_same_v<T, p::Call>) {
            auto acc = values(*node.args.front());
            if (node.function == p::Function::abs) {
              for (auto& x : acc) x = std::abs(x);
              return acc;
            }
            for (std::size_t k = 1; k < node.args.size(); ++k) {
              auto b = values(*node.args[k]);
              for (std::size_t s = 0; s < local_; ++s)
                acc[s] = node.function == p::Function::min ? std::min(acc[s], b[s])
                                                           : std::max(acc[s], b[s]);
            }
            return acc;
          } else if constexpr (std::is_same_v<T, p::ProbOp>) {
            auto probs = path_values(node);
            if (node.comparison == p::Comparison::query) return probs;
            const double bound = p::literal_value(*node.bound);
            for (auto& x : probs) x = p::compare(node.comparison, x, bound);
            return probs;
          } else if constexpr (std::is_same_v<T, p::Filter>) {
            auto inner = values(*node.property);
            auto where = node.states ? values(*node.states) : label("init");
            return Local(local_, reduce_filter(node.op, inner, where).value);
          } else {
            throw EvaluationError{"R and S operators are not supported by the distributed engine"};
          }
        },
        expr.node);
  }

  // ---- reductions over the initial states and filters -----------------------------------

  /// The value at global state `s` (held by one rank), on every rank.
  double value_at(const Local& v, std::uint64_t s) const {
    double mine = 0;
    if (s >= static_cast<std::uint64_t>(model_.first) &&
        s < static_cast<std::uint64_t>(model_.last))
      mine = v[static_cast<std::size_t>(s) - static_cast<std::size_t>(model_.first)];
    return all_reduce(mine, MPI_SUM, comm_);
  }

  /// The lowest state where `pick(s)` holds among the owned ones, over all ranks (UINT64_MAX
  /// if none).
  template <typename Pick>
  std::uint64_t lowest(Pick&& pick) const {
    std::uint64_t mine = std::numeric_limits<std::uint64_t>::max(), out = 0;
    for (std::size_t s = 0; s < local_; ++s)
      if (pick(s)) {
        mine = static_cast<std::uint64_t>(model_.first) + s;
        break;
      }
    MPI_Allreduce(&mine, &out, 1, MPI_UINT64_T, MPI_MIN, comm_);
    return out;
  }

  void summarise_initial(const Local& v, Result& result) const {
    const auto& init = model_.find_label("init")->states;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t s = 0; s < local_; ++s)
      if (init[s]) {
        lo = std::min(lo, v[s]);
        hi = std::max(hi, v[s]);
      }
    lo = all_reduce(lo, MPI_MIN, comm_);
    hi = all_reduce(hi, MPI_MAX, comm_);
    result.value = lo;
    if (model_.num_initial > 1) result.range = std::pair{lo, hi};
  }

  struct FilterValue {
    double value = 0;
    bool boolean = false;
    std::vector<std::pair<std::size_t, double>> printed;
  };

  /// checker::reduce_filter over the ranks.
  FilterValue reduce_filter(p::FilterOp op, const Local& v, const Local& where) const {
    using Op = p::FilterOp;
    FilterValue out;
    std::uint64_t count = 0;
    for (std::size_t s = 0; s < local_; ++s) count += where[s] != 0;
    count = sum_ranks(count, comm_);
    if (count == 0) throw EvaluationError{"the filter's state formula holds in no state"};
    const auto first = lowest([&](std::size_t s) { return where[s] != 0; });
    switch (op) {
      case Op::min:
      case Op::max: {
        double acc = op == Op::min ? std::numeric_limits<double>::infinity()
                                   : -std::numeric_limits<double>::infinity();
        for (std::size_t s = 0; s < local_; ++s)
          if (where[s] != 0) acc = op == Op::min ? std::min(acc, v[s]) : std::max(acc, v[s]);
        out.value = all_reduce(acc, op == Op::min ? MPI_MIN : MPI_MAX, comm_);
        break;
      }
      case Op::avg:
      case Op::sum: {
        double sum = 0;
        for (std::size_t s = 0; s < local_; ++s)
          if (where[s] != 0) sum += v[s];
        sum = all_reduce(sum, MPI_SUM, comm_);
        out.value = op == Op::avg ? sum / static_cast<double>(count) : sum;
        break;
      }
      case Op::count: {
        std::uint64_t c = 0;
        for (std::size_t s = 0; s < local_; ++s) c += where[s] != 0 && v[s] != 0;
        out.value = static_cast<double>(sum_ranks(c, comm_));
        break;
      }
      case Op::forall:
      case Op::exists: {
        bool any_false = false, any_true = false;
        for (std::size_t s = 0; s < local_; ++s)
          if (where[s] != 0) (v[s] != 0 ? any_true : any_false) = true;
        out.boolean = true;
        out.value = op == Op::forall ? !any_rank(any_false, comm_) : any_rank(any_true, comm_);
        break;
      }
      case Op::first: out.value = value_at(v, first); break;
      case Op::print: {
        out.value = value_at(v, first);
        std::vector<Diagnostic> mine;  // (state, value) pairs carried as diagnostics' fields
        for (std::size_t s = 0; s < local_; ++s)
          if (where[s] != 0) {
            Diagnostic d;
            d.line = static_cast<std::size_t>(model_.first) + s;
            char buf[32];
            std::snprintf(buf, sizeof buf, "%.17g", v[s]);
            d.message = buf;
            mine.push_back(std::move(d));
          }
        for (const auto& d : gather_diagnostics(mine, comm_))
          out.printed.emplace_back(d.line, std::stod(d.message));
        break;
      }
      case Op::state:
        if (count != 1)
          throw EvaluationError{
              "filter(state, ...) needs exactly one state, but its state formula holds in " +
              std::to_string(count)};
        out.value = value_at(v, first);
        break;
    }
    return out;
  }

  // ---- P operators ----------------------------------------------------------------------

  void run_prob_op(const p::ProbOp& op, Result& result) {
    auto probs = path_values(op);
    result.method = top_method_;
    result.iterations = top_iterations_;
    result.error_bound = top_error_bound_;
    if (op.comparison == p::Comparison::query) {
      summarise_initial(probs, result);
      return;
    }
    const double bound = p::literal_value(*op.bound);
    const auto& init = model_.find_label("init")->states;
    result.boolean = true;
    const auto failing = lowest(
        [&](std::size_t s) { return init[s] && !p::compare(op.comparison, probs[s], bound); });
    const bool all = failing == std::numeric_limits<std::uint64_t>::max();
    result.value = all ? 1.0 : 0.0;
    result.probability =
        value_at(probs, all ? lowest([&](std::size_t s) { return init[s] != 0; }) : failing);
    if (top_error_bound_) {
      bool near = false;
      for (std::size_t s = 0; s < local_; ++s)
        near = near || (init[s] && std::abs(probs[s] - bound) <= *top_error_bound_);
      result.verdict_unproved = any_rank(near, comm_);
    }
  }

  /// The step-limit rule on this model (checker/step_limit.hpp, shared with hrisk check).
  checker::StepLimit limits() const {
    return {model_.num_transitions, static_cast<std::uint64_t>(model_.num_states),
            options_.max_work};
  }

  /// Probabilities of the path formula of `op` on the owned rows; records how it ran
  /// (checker/check.cpp's path_values).
  Local path_values(const p::ProbOp& op) {
    const auto path = p::canonicalise(*op.path);
    Local x;
    std::string method;
    std::size_t iterations = 0;
    std::optional<double> bound;
    if (path.kind == p::CanonicalPath::Kind::next) {
      x = next(values(*path.psi));
      method = "next";
      iterations = 1;
    } else if (path.upper) {
      method = "bounded-backward";
      if (*path.upper < path.lower) {
        x.assign(local_, 0.0);
      } else {
        const auto upper = static_cast<std::size_t>(*path.upper);
        const auto lower = static_cast<std::size_t>(path.lower);
        x = bounded_until(values(*path.phi), values(*path.psi), lower, upper, iterations);
      }
    } else {
      const auto phi = values(*path.phi);
      auto solved = until(phi, values(*path.psi));
      x = std::move(solved.values);
      method = solved.method;
      iterations = solved.iterations;
      if (method != "graph") {
        double b = 0;
        const auto& init = model_.find_label("init")->states;
        for (std::size_t s = 0; s < local_; ++s)
          if (init[s]) b = std::max({b, solved.upper[s] - x[s], x[s] - solved.lower[s]});
        bound = path.lower > 0 ? solved.error_bound : all_reduce(b, MPI_MAX, comm_);
      }
      // U[a, inf): a further `lower` products in which phi must hold, stopped at a fixed point.
      for (std::int64_t step = 0; step < path.lower; ++step) {
        if (static_cast<std::uint64_t>(step) >= limits().limit())
          throw EvaluationError{limits().message(static_cast<std::uint64_t>(path.lower))};
        auto y = multiply(x);
        for (std::size_t s = 0; s < local_; ++s) y[s] = phi[s] != 0 ? y[s] : 0.0;
        const bool fixed = !any_rank(x != y, comm_);
        x = std::move(y);
        ++iterations;
        if (fixed) break;
      }
    }
    if (path.complement)
      for (auto& v : x) v = 1.0 - v;
    top_method_ = method;
    top_iterations_ = iterations;
    top_error_bound_ = bound;
    return x;
  }

  // ---- numerics -------------------------------------------------------------------------

  Mat P() const { return model_.matrix.get(); }

  VecHandle vec() const {
    VecHandle v;
    ok(MatCreateVecs(P(), v.out(), nullptr), "MatCreateVecs");
    return v;
  }
  static void set(Vec v, const Local& x) {
    PetscScalar* a;
    ok(VecGetArray(v, &a), "VecGetArray");
    std::copy(x.begin(), x.end(), a);
    ok(VecRestoreArray(v, &a), "VecRestoreArray");
  }
  static Local get(Vec v) {
    PetscInt n;
    ok(VecGetLocalSize(v, &n), "VecGetLocalSize");
    const PetscScalar* a;
    ok(VecGetArrayRead(v, &a), "VecGetArrayRead");
    Local x(a, a + n);
    ok(VecRestoreArrayRead(v, &a), "VecRestoreArrayRead");
    return x;
  }

  Blocks& blocks() {
    if (!blocks_) blocks_ = std::make_unique<Blocks>(P());
    return *blocks_;
  }

  /// P x.
  Local multiply(const Local& x) {
    auto in = vec(), out = vec();
    set(in.get(), x);
    std::vector<PetscInt> all(local_);
    for (std::size_t s = 0; s < local_; ++s) all[s] = static_cast<PetscInt>(s);
    blocks().multiply(in.get(), all, out.get());
    return get(out.get());
  }

  Local next(const Local& psi) {
    Local indicator(local_);
    for (std::size_t s = 0; s < local_; ++s) indicator[s] = psi[s] != 0 ? 1.0 : 0.0;
    return multiply(indicator);
  }

  /// P(phi U[lower, upper] psi): upper - lower products over the phi & !psi rows with the psi
  /// rows fixed at 1 and the others at 0, then lower products over the phi rows with the
  /// others at 0 (checker/bounded_until.cpp's two phases). Only the rows that change are
  /// multiplied (Blocks::multiply), into two buffers that swap.
  Local bounded_until(const Local& phi, const Local& psi, std::size_t lower, std::size_t upper,
                      std::size_t& products) {
    auto& B = blocks();
    auto x = vec(), y = vec();
    Local fixed(local_);
    std::vector<PetscInt> active, in_phi, outside_phi;
    for (std::size_t s = 0; s < local_; ++s) {
      const auto row = static_cast<PetscInt>(s);
      fixed[s] = psi[s] != 0 ? 1.0 : 0.0;
      if (phi[s] != 0 && psi[s] == 0) active.push_back(row);
      (phi[s] != 0 ? in_phi : outside_phi).push_back(row);
    }
    set(x.get(), fixed);
    set(y.get(), fixed);
    // Each phase is one map: an iterate equal to the previous one (on every rank) ends it,
    // and at most limits().limit() products in all (checker::bounded_until's rule).
    const std::uint64_t limit = limits().limit();
    products = 0;
    auto phase = [&](std::size_t steps, const std::vector<PetscInt>& rows, bool zero_outside) {
      for (std::size_t t = 0; t < steps; ++t) {
        if (products >= limit) throw EvaluationError{limits().message(upper)};
        B.multiply(x.get(), rows, y.get());
        if (zero_outside && t < 2) {  // each buffer's rows outside phi once: from psi's 1 to 0
          PetscScalar* out;
          ok(VecGetArray(y.get(), &out), "VecGetArray");
          for (PetscInt s : outside_phi) out[s] = 0.0;
          ok(VecRestoreArray(y.get(), &out), "VecRestoreArray");
        }
        ++products;
        PetscBool same = PETSC_FALSE;
        ok(VecEqual(x.get(), y.get(), &same), "VecEqual");
        std::swap(x, y);
        if (same == PETSC_TRUE) break;
      }
    };
    phase(upper - lower, active, false);
    phase(lower, in_phi, true);
    return get(x.get());
  }

  Graph& graph() {
    if (!graph_) graph_ = std::make_unique<Graph>(blocks(), comm_);
    return *graph_;
  }

  Until until(const Local& phi_values, const Local& psi_values) {
    std::vector<char> phi(local_), psi(local_), through(local_);
    for (std::size_t s = 0; s < local_; ++s) {
      phi[s] = phi_values[s] != 0;
      psi[s] = psi_values[s] != 0;
      through[s] = phi[s] && !psi[s];
    }
    std::size_t rounds = 0;
    auto no = graph().can_reach(psi, phi, rounds);  // prob0: its complement
    for (auto& c : no) c = !c;
    auto yes = graph().can_reach(no, through, rounds);  // prob1: its complement
    for (auto& c : yes) c = !c;
    Until out;
    out.values.assign(local_, 0.0);
    std::vector<PetscInt> maybe;
    for (std::size_t s = 0; s < local_; ++s) {
      if (yes[s])
        out.values[s] = 1.0;
      else if (!no[s])
        maybe.push_back(model_.first + static_cast<PetscInt>(s));
    }
    if (sum_ranks(maybe.size(), comm_) == 0) {
      out.method = "graph";
      out.lower = out.upper = out.values;
      return out;
    }
    solve(maybe, yes, out);
    return out;
  }

  /// (I - A) x = b on the maybe states (A: P restricted to them, b: P's mass into yes), by
  /// KSP, refined until the certified bound is within epsilon, Jacobi if KSP fails.
  void solve(const std::vector<PetscInt>& maybe, const std::vector<char>& yes, Until& out) {
    IsHandle is;
    ok(ISCreateGeneral(comm_, static_cast<PetscInt>(maybe.size()), maybe.data(), PETSC_COPY_VALUES,
                       is.out()),
       "ISCreateGeneral");
    MatHandle A, M;
    ok(MatCreateSubMatrix(P(), is.get(), is.get(), MAT_INITIAL_MATRIX, A.out()),
       "MatCreateSubMatrix");
    // I - A as I + (-1) A into a preallocated identity: MatAXPY computes the union pattern
    // (MatShift would insert the missing diagonal entries one allocation at a time).
    {
      PetscInt rows, first;
      ok(MatGetLocalSize(A.get(), &rows, nullptr), "MatGetLocalSize");
      ok(MatGetOwnershipRange(A.get(), &first, nullptr), "MatGetOwnershipRange");
      ok(MatCreateAIJ(comm_, rows, rows, PETSC_DETERMINE, PETSC_DETERMINE, 1, nullptr, 0, nullptr,
                      M.out()),
         "MatCreateAIJ");
      for (PetscInt i = first; i < first + rows; ++i)
        ok(MatSetValue(M.get(), i, i, 1.0, INSERT_VALUES), "MatSetValue");
      ok(MatAssemblyBegin(M.get(), MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
      ok(MatAssemblyEnd(M.get(), MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
      ok(MatAXPY(M.get(), -1.0, A.get(), DIFFERENT_NONZERO_PATTERN), "MatAXPY");
      A.reset();
    }
    VecHandle x, b, w, ones, r, d;
    ok(MatCreateVecs(M.get(), x.out(), b.out()), "MatCreateVecs");
    ok(VecDuplicate(x.get(), w.out()), "VecDuplicate");
    ok(VecDuplicate(x.get(), ones.out()), "VecDuplicate");
    ok(VecDuplicate(x.get(), r.out()), "VecDuplicate");
    ok(VecDuplicate(x.get(), d.out()), "VecDuplicate");
    {
      Local y(local_);
      for (std::size_t s = 0; s < local_; ++s) y[s] = yes[s] ? 1.0 : 0.0;
      auto into_yes = multiply(y);
      PetscScalar* a;
      ok(VecGetArray(b.get(), &a), "VecGetArray");
      for (std::size_t u = 0; u < maybe.size(); ++u)
        a[u] = into_yes[static_cast<std::size_t>(maybe[u] - model_.first)];
      ok(VecRestoreArray(b.get(), &a), "VecRestoreArray");
    }
    ok(VecSet(ones.get(), 1.0), "VecSet");

    KspHandle ksp;
    ok(KSPCreate(comm_, ksp.out()), "KSPCreate");
    ok(KSPSetOperators(ksp.get(), M.get(), M.get()), "KSPSetOperators");
    ok(KSPSetType(ksp.get(), options_.ksp.c_str()), "KSPSetType");
    PC pc;
    ok(KSPGetPC(ksp.get(), &pc), "KSPGetPC");
    ok(PCSetType(pc, options_.pc.c_str()), "PCSetType");
    ok(KSPSetPCSide(ksp.get(), PC_RIGHT), "KSPSetPCSide");  // residuals of the system itself
    ok(KSPSetInitialGuessNonzero(ksp.get(), PETSC_TRUE), "KSPSetInitialGuessNonzero");
    ok(KSPSetFromOptions(ksp.get()), "KSPSetFromOptions");  // $PETSC_OPTIONS may tune it

    std::size_t iterations = 0;
    // One solve; false if it broke down or left a non-finite solution (a solve that ran out of
    // iterations is judged by its certificate instead).
    auto run = [&](Vec rhs, Vec sol, double rtol, double atol) {
      ok(KSPSetTolerances(ksp.get(), rtol, atol, 1e10, kMaxKspIterations), "KSPSetTolerances");
      ok(KSPSolve(ksp.get(), rhs, sol), "KSPSolve");
      KSPConvergedReason reason;
      ok(KSPGetConvergedReason(ksp.get(), &reason), "KSPGetConvergedReason");
      PetscInt its;
      ok(KSPGetIterationNumber(ksp.get(), &its), "KSPGetIterationNumber");
      iterations += static_cast<std::size_t>(its);
      PetscReal norm;
      ok(VecNorm(sol, NORM_INFINITY, &norm), "VecNorm");
      return (reason > 0 || reason == KSP_DIVERGED_ITS) && std::isfinite(norm);
    };
    // w ~ (I - A)^-1 1 first, loosely: the certificate needs d = (I - A) w > 0 and w's size.
    ok(VecSet(w.get(), 1.0), "VecSet");
    bool failed = !run(ones.get(), w.get(), 1e-6, 0.0);
    double w_max = 1;
    if (!failed) ok(VecMax(w.get(), nullptr, &w_max), "VecMax");
    // Then x, to a residual whose certificate lies within epsilon: |x - exact| <= max|r / d|
    // w_max with d ~ 1, and |r|_inf <= |r|_2, which KSP measures (right preconditioning).
    const double atol = options_.epsilon / (2 * std::max(1.0, w_max));
    ok(VecSet(x.get(), 0.0), "VecSet");
    failed = failed || !run(b.get(), x.get(), 1e-15, atol);

    double up = 0, down = 0;
    // The certificate's factors (false if d = (I - A) w is not positive everywhere).
    auto certify = [&]() {
      ok(MatMult(M.get(), w.get(), d.get()), "MatMult");
      ok(MatMult(M.get(), x.get(), r.get()), "MatMult");
      ok(VecAYPX(r.get(), -1.0, b.get()), "VecAYPX");  // r = b - (I - A) x
      const PetscScalar *dd, *rr;
      ok(VecGetArrayRead(d.get(), &dd), "VecGetArrayRead");
      ok(VecGetArrayRead(r.get(), &rr), "VecGetArrayRead");
      double lo_d = std::numeric_limits<double>::infinity(), u = 0, dn = 0;
      for (std::size_t i = 0; i < maybe.size(); ++i) {
        lo_d = std::min(lo_d, dd[i]);
        if (dd[i] > 0) {
          u = std::max(u, rr[i] / dd[i]);
          dn = std::max(dn, -rr[i] / dd[i]);
        }
      }
      ok(VecRestoreArrayRead(d.get(), &dd), "VecRestoreArrayRead");
      ok(VecRestoreArrayRead(r.get(), &rr), "VecRestoreArrayRead");
      up = all_reduce(u, MPI_MAX, comm_);
      down = all_reduce(dn, MPI_MAX, comm_);
      return all_reduce(lo_d, MPI_MIN, comm_) > 0;
    };
    // The widest certified interval's half-width, over all maybe states.
    auto width = [&]() {
      double wmax;
      ok(VecMax(w.get(), nullptr, &wmax), "VecMax");
      return std::max(up, down) * wmax;
    };
    std::string method = "petsc-" + options_.ksp + "+" + options_.pc;
    bool certified = !failed && certify();
    if (!failed && !certified) {  // w too rough to prove the bound: refine it
      failed = !run(ones.get(), w.get(), 1e-12, 0.0);
      certified = !failed && certify();
    }
    if (certified && width() > options_.epsilon) {  // one more try on x, tighter
      failed = !run(b.get(), x.get(), 1e-16, atol * 1e-2);
      certified = !failed && certify();
    }
    // A certified bound wider than epsilon is reported as it is; Jacobi only when KSP failed.
    if (failed || !certified) {
      // The fallback: Jacobi sweeps x <- x + D^-1 (b - (I - A) x) on both systems.
      method += "+jacobi";
      VecHandle diag;
      ok(VecDuplicate(x.get(), diag.out()), "VecDuplicate");
      ok(MatGetDiagonal(M.get(), diag.get()), "MatGetDiagonal");
      if (failed) {
        ok(VecSet(x.get(), 0.0), "VecSet");
        ok(VecSet(w.get(), 1.0), "VecSet");
      }
      auto sweep = [&](Vec rhs, Vec sol) {
        ok(MatMult(M.get(), sol, r.get()), "MatMult");
        ok(VecAYPX(r.get(), -1.0, rhs), "VecAYPX");
        ok(VecPointwiseDivide(r.get(), r.get(), diag.get()), "VecPointwiseDivide");
        ok(VecAXPY(sol, 1.0, r.get()), "VecAXPY");
      };
      for (std::size_t k = 0; k < options_.max_iterations; ++k) {
        sweep(b.get(), x.get());
        sweep(ones.get(), w.get());
        ++iterations;
        if (k % 64 == 63 && certify() && width() <= options_.epsilon) break;
      }
      certified = certify();
    }
    if (!certified)
      throw EvaluationError{"the linear solver could not certify its result on " +
                            std::to_string(sum_ranks(maybe.size(), comm_)) +
                            " states (try --ksp bcgs, --pc jacobi)"};
    out.lower = out.values;
    out.upper = out.values;
    const PetscScalar *xx, *ww;
    ok(VecGetArrayRead(x.get(), &xx), "VecGetArrayRead");
    ok(VecGetArrayRead(w.get(), &ww), "VecGetArrayRead");
    double widest = 0;
    for (std::size_t u = 0; u < maybe.size(); ++u) {
      const auto s = static_cast<std::size_t>(maybe[u] - model_.first);
      out.values[s] = std::clamp(xx[u], 0.0, 1.0);
      out.lower[s] = std::clamp(xx[u] - down * ww[u], 0.0, 1.0);
      out.upper[s] = std::clamp(xx[u] + up * ww[u], 0.0, 1.0);
      widest = std::max({widest, out.upper[s] - out.values[s], out.values[s] - out.lower[s]});
    }
    ok(VecRestoreArrayRead(x.get(), &xx), "VecRestoreArrayRead");
    ok(VecRestoreArrayRead(w.get(), &ww), "VecRestoreArrayRead");
    out.error_bound = all_reduce(widest, MPI_MAX, comm_);
    out.method = method;
    out.iterations = iterations;
  }

  const Model& model_;
  const CheckOptions& options_;
  MPI_Comm comm_;
  std::size_t local_;
  std::unique_ptr<Blocks> blocks_;  // before graph_, which refers to it
  std::unique_ptr<Graph> graph_;
  std::string top_method_;
  std::size_t top_iterations_ = 0;
  std::optional<double> top_error_bound_;
};

std::optional<Diagnostic> find_unsupported(const p::Expr& e) {
  return std::visit(
      [&](const auto& node) -> std::optional<Diagnostic> {
        using T = std::decay_t<decltype(node)>;
        auto at = [&](std::string message) {
          return Diagnostic{.span = e.span, .message = std::move(message)};
        };
        if constexpr (std::is_same_v<T, p::RewardOp>) {
          return at(
              "R operators (rewards) are not supported by the distributed engine; use "
              "hrisk check");
        } else if constexpr (std::is_same_v<T, p::SteadyOp>) {
          return at(
              "S operators (steady state) are not supported by the distributed engine; "
              "use hrisk check");
        } else if constexpr (std::is_same_v<T, p::Identifier>) {
          if (node.kind == p::NameKind::atom)
            return at("time-varying atoms are not supported by the distributed engine");
          return std::nullopt;
        } else if constexpr (std::is_same_v<T, p::Unary>) {
          return find_unsupported(*node.operand);
        } else if constexpr (std::is_same_v<T, p::Binary>) {
          if (auto d = find_unsupported(*node.lhs)) return d;
          return find_unsupported(*node.rhs);
        } else if constexpr (std::is_same_v<T, p::Call>) {
          for (const auto& a : node.args)
            if (auto d = find_unsupported(*a)) return d;
          return std::nullopt;
        } else if constexpr (std::is_same_v<T, p::ProbOp>) {
          for (const auto& x : {node.path->lhs, node.path->rhs})
            if (x)
              if (auto d = find_unsupported(*x)) return d;
          return std::nullopt;
        } else if constexpr (std::is_same_v<T, p::Filter>) {
          if (auto d = find_unsupported(*node.property)) return d;
          if (node.states) return find_unsupported(*node.states);
          return std::nullopt;
        } else {
          return std::nullopt;
        }
      },
      e.node);
}

}  // namespace

std::optional<Diagnostic> unsupported(const properties::Expr& property) {
  return find_unsupported(property);
}

Result check(const Model& model, const properties::Expr& property, const CheckOptions& options,
             MPI_Comm comm) {
  Result result;
  try {
    result = Engine(model, options, comm).run(property);
  } catch (const EvaluationError& e) {
    result = Result{};
    result.error = e.message;
  }
  return result;
}

}  // namespace hrisk::distributed
