// Differential checks (issue 14, item 5): two ways of computing the same number must agree, on
// seeded random models (tests/support/random_models.hpp) and random properties
// (tests/support/random_property.hpp):
//  (a) forward against backward bounded until, directly and through check() (allow_forward);
//  (b) the iterative solvers (Gauss-Seidel, Jacobi) against UMFPACK, within the certified
//      bounds, for unbounded until and reachability rewards;
//  (c) random properties end to end: every one parses, checks and computes; values in range;
//      the same value whichever solver; P~p and R~r verdicts consistent with P=? and R=?;
//  (d) the collision predictor against P=? [ F<=m "impact" ] on the exported local DTMC, from
//      random cell states and plan times.
// Every seed is in a SCOPED_TRACE, so a failure names its reproduction.
#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iomanip>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "abstraction/kernel.hpp"
#include "abstraction/kernel_transitions.hpp"
#include "abstraction/local_dtmc.hpp"
#include "abstraction/motion_model_file.hpp"
#include "checker/bounded_until.hpp"
#include "checker/check.hpp"
#include "checker/linear_solve.hpp"
#include "checker/rewards.hpp"
#include "checker/signature.hpp"
#include "checker/until.hpp"
#include "models/environment.hpp"
#include "tests/support/chains.hpp"
#include "tests/support/check_text.hpp"
#include "tests/support/random_models.hpp"
#include "tests/support/random_property.hpp"
#include "tests/support/shoe_cell.hpp"
#include "workcell/collision_predictor.hpp"
#include "workcell/robot.hpp"
#include "workcell/robot_environment.hpp"
#include "workcell/scenario.hpp"

namespace hrisk::workcell {
namespace {
using namespace hrisk::models;   // NOLINT: the DTMC types the cell is tested on
using namespace hrisk::checker;  // NOLINT

using testing::PropertyKind;
using testing::SplitMix64;
using Method = SolverOptions::Method;

std::string seed_text(std::uint64_t seed) { return "seed " + std::to_string(seed); }

/// The shortest text that reads back as `x` (a bound in a property).
std::string number_text(double x) {
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, end);
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

/// phi and psi for bounded until: static, or one set per step for the first `steps` steps
/// (StepSets repeats the last one beyond).
StepSets random_step_sets(SplitMix64& rng, std::size_t n, std::size_t steps, double density) {
  if (rng.chance(0.6)) return StepSets(testing::random_state_set(rng, n, density));
  std::vector<models::StateSet> sets;
  for (std::size_t t = 0; t < steps; ++t)
    sets.push_back(testing::random_state_set(rng, n, density));
  return StepSets::per_step(std::move(sets));
}

// ---- (a) forward against backward bounded until --------------------------------------------
//
// Tolerance 1e-12: both sides sum the same path probabilities (products of at most k + 1
// transition probabilities, k <= 30) in a different order; each of the k products rounds each
// entry by about (row length) ulps, so the difference stays below k * 8 * 2^-53 ~ 3e-14 on a
// value <= 1. 1e-12 leaves a margin of 30, and is far below any modelling difference (dropping
// or double-counting one path of probability >= (0.05/5)^30 would not show, but dropping one
// transition's mass would).
constexpr double kBoundedTolerance = 1e-12;

TEST(Differential, ForwardBoundedUntilEqualsBackwardAtTheInitialDistribution) {
  testing::RandomModelOptions options;
  options.max_states = 60;
  options.max_successors = 5;
  int nontrivial = 0;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    SCOPED_TRACE(seed_text(seed));
    const auto model = testing::random_dtmc(seed, options);
    const auto& P = model.transitions();
    const std::size_t n = model.num_states();
    SplitMix64 rng{seed * 0x9e37 + 1};
    const auto k = static_cast<std::size_t>(rng.between(0, 30));
    const auto phi = random_step_sets(rng, n, k + 1, 0.5 + 0.45 * rng.uniform());
    const auto psi = random_step_sets(rng, n, k + 1, 0.02 + 0.3 * rng.uniform());
    const auto initial = testing::random_distribution(rng, n);

    const auto backward = bounded_until(P, phi, psi, 0, k);
    const double expected = dot(initial, backward);
    const auto forward = forward_bounded_until(P, initial, phi, psi, k);
    EXPECT_NEAR(forward.reached, expected, kBoundedTolerance) << "k = " << k;
    EXPECT_LE(forward.undecided, kBoundedTolerance);  // nothing is undecided at the bound
    EXPECT_FALSE(forward.stopped_early);
    nontrivial += expected > 1e-3 && expected < 1 - 1e-3;
    // Every prefix: reached_per_step[t] is P(phi U<=t psi) (its last entry repeats when the
    // mass ran out before k).
    ASSERT_FALSE(forward.reached_per_step.empty());
    for (std::size_t t = 0; t <= k; t += 1 + k / 6) {
      const double at_t = dot(initial, bounded_until(P, phi, psi, 0, t));
      const double fwd_t =
          forward.reached_per_step[std::min(t, forward.reached_per_step.size() - 1)];
      EXPECT_NEAR(fwd_t, at_t, kBoundedTolerance) << "t = " << t << " of k = " << k;
    }
    // With thresholds: the verdict is the exact one away from the threshold, and the bounds
    // hold the value wherever it stopped.
    const double p_random = rng.uniform();
    for (const double p : {p_random, expected + 1e-9, expected - 1e-9, 0.0, 1.0}) {
      if (p < 0 || p > 1) continue;
      for (const auto op :
           {Threshold::Op::lt, Threshold::Op::le, Threshold::Op::gt, Threshold::Op::ge}) {
        const Threshold th{op, p};
        const auto r = forward_bounded_until(P, initial, phi, psi, k, th);
        ASSERT_TRUE(r.verdict.has_value());
        if (std::abs(expected - p) > kBoundedTolerance) {
          EXPECT_EQ(*r.verdict, th.holds(expected))
              << "op " << static_cast<int>(op) << " p = " << p << " value " << expected
              << " k = " << k << " stopped at " << r.steps;
        }
        EXPECT_LE(r.reached, expected + kBoundedTolerance);
        EXPECT_GE(r.reached + r.undecided, expected - kBoundedTolerance);
      }
    }
  }
  EXPECT_GT(nontrivial, 100);  // most cases are not trivially 0 or 1
}

TEST(Differential, CheckGivesTheSameVerdictWithAndWithoutTheForwardPath) {
  // Through the checker: P~p [ path ] for bounded path formulas (U<=k, F<=k, G<=k, U[0,k]
  // with nested operators) on one initial state, forward (early exit) against backward.
  testing::RandomModelOptions options;
  options.max_states = 40;
  testing::PropertyGeneratorOptions gen_options;
  gen_options.max_depth = 2;
  gen_options.max_bound = 20;
  CheckOptions forward, backward;
  backward.allow_forward = false;
  int ran_forward = 0, stopped_early = 0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    SCOPED_TRACE(seed_text(seed));
    const auto model = testing::random_dtmc(seed, options);
    testing::PropertyGenerator gen(signature_of(model), gen_options);
    const auto path = gen.generate_path(seed, /*bounded_only=*/true);
    SCOPED_TRACE(path.text());
    const auto query = testing::check_text(path.declarations + "P=? [ " + path.body + " ]", model);
    ASSERT_TRUE(query.error.empty()) << query.error;
    const double value = query.value;
    SplitMix64 rng{seed};
    for (const double p : {rng.uniform(), value + 1e-9, value - 1e-9, 0.0, 1.0}) {
      if (p < 0 || p > 1) continue;
      for (const char* op : {"<", "<=", ">", ">="}) {
        const std::string text =
            path.declarations + "P" + op + number_text(p) + " [ " + path.body + " ]";
        const auto a = testing::check_text(text, model, nullptr, forward);
        const auto b = testing::check_text(text, model, nullptr, backward);
        ASSERT_TRUE(a.error.empty() && b.error.empty()) << text << ": " << a.error << b.error;
        ASSERT_TRUE(a.probability && b.probability);
        EXPECT_NE(b.method, "bounded-forward") << text;
        EXPECT_NEAR(*b.probability, value, kBoundedTolerance) << text;
        if (a.method == "bounded-forward") {
          ++ran_forward;
          stopped_early += a.stopped_early;
          if (a.stopped_early) {
            ASSERT_TRUE(a.range) << text;
            EXPECT_GE(value, a.range->first - kBoundedTolerance) << text;
            EXPECT_LE(value, a.range->second + kBoundedTolerance) << text;
          } else {
            EXPECT_NEAR(*a.probability, value, kBoundedTolerance) << text;
          }
        }
        // Only a value within rounding of the bound may be decided differently.
        if (std::abs(value - p) > kBoundedTolerance) {
          EXPECT_EQ(a.value, b.value) << text;
        }
      }
    }
  }
  EXPECT_GT(ran_forward, 1000);
  EXPECT_GT(stopped_early, 100);
}

// ---- (b) iterative solvers against the direct one ------------------------------------------

/// A model's reward structure as RewardVectors (what check() builds for R [ F ... ]).
RewardVectors reward_vectors_of(const models::Dtmc& model, std::size_t index) {
  const auto& structure = model.rewards().at(index);
  RewardVectors out;
  out.state = StepRewards(structure.state.empty() ? std::vector<double>(model.num_states(), 0.0)
                                                  : structure.state);
  if (!structure.transition.empty()) {
    const auto& P = model.transitions();
    out.transition.assign(model.num_states(), 0.0);
    for (std::size_t s = 0; s < model.num_states(); ++s)
      for (int e = P.outerIndexPtr()[s]; e < P.outerIndexPtr()[s + 1]; ++e)
        out.transition[s] += P.valuePtr()[e] * structure.transition[static_cast<std::size_t>(e)];
  }
  return out;
}

// Rounding allowance beside the certificates: the residual that proves a bound is computed in
// floating point (linear_solve.hpp: ~1e-16 relative per entry, not included in the bound), and
// amplified by the expected steps to leave (w <= ~1e3 here). 1e-12 relative covers that with a
// margin for the probabilities (<= 1); rewards scale it by their size.
double rounding(double value) { return 1e-12 * std::max(1.0, std::abs(value)); }

TEST(Differential, IterativeSolversStayWithinTheirCertificatesOfTheDirectSolution) {
  testing::RandomModelOptions options;
  options.max_states = 80;
  options.absorbing = 0.08;
  int contained = 0, iterative_ran = 0;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    SCOPED_TRACE(seed_text(seed));
    const auto model = testing::random_dtmc(seed, options);
    const auto& P = model.transitions();
    const std::size_t n = model.num_states();
    SplitMix64 rng{seed + 77};
    const auto phi = testing::random_state_set(rng, n, 0.6 + 0.4 * rng.uniform());
    const auto psi = testing::random_state_set(rng, n, 0.02 + 0.2 * rng.uniform());
    SolverOptions direct_options;
    direct_options.method = Method::umfpack;
    const auto direct = until(P, phi, psi, direct_options);
    ASSERT_TRUE(direct.error.empty()) << direct.error;
    EXPECT_LE(direct.error_bound, 1e-10);
    // A loose epsilon makes the certificate's claim the real test (a wide interval that must
    // still hold the answer); a tight one, that the solvers get there.
    const double epsilon = rng.chance(0.5) ? 1e-4 : 1e-10;
    for (const auto method : {Method::gauss_seidel, Method::jacobi, Method::automatic}) {
      SCOPED_TRACE("method " + std::to_string(static_cast<int>(method)) + " epsilon " +
                   std::to_string(epsilon));
      SolverOptions o;
      o.method = method;
      o.epsilon = epsilon;
      const auto r = until(P, phi, psi, o);
      ASSERT_TRUE(r.error.empty()) << r.error;
      EXPECT_EQ(r.yes, direct.yes);
      EXPECT_EQ(r.no, direct.no);
      EXPECT_LE(r.error_bound, epsilon * (1 + 1e-9));
      iterative_ran += r.method.find("gauss-seidel") != std::string::npos ||
                       r.method.find("jacobi") != std::string::npos;
      for (std::size_t s = 0; s < n; ++s) {
        const double tol = direct.error_bound + rounding(direct.values[s]);
        EXPECT_LE(r.lower[s], direct.values[s] + tol) << "state " << s;
        EXPECT_GE(r.upper[s], direct.values[s] - tol) << "state " << s;
        EXPECT_LE(r.lower[s], r.values[s]);
        EXPECT_LE(r.values[s], r.upper[s]);
        EXPECT_GE(r.values[s], 0.0) << "state " << s;
        EXPECT_LE(r.values[s], 1.0) << "state " << s;
        contained += r.lower[s] < r.upper[s];
      }
    }
  }
  EXPECT_GT(iterative_ran, 100);  // the forced methods on components of several states
  EXPECT_GT(contained, 1000);     // non-degenerate intervals were tested
}

TEST(Differential, IterativeRewardsStayWithinTheirCertificatesOfTheDirectSolution) {
  testing::RandomModelOptions options;
  options.max_states = 80;
  int finite = 0, infinite = 0;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    SCOPED_TRACE(seed_text(seed));
    const auto model = testing::random_dtmc(seed, options);
    const auto& P = model.transitions();
    const std::size_t n = model.num_states();
    SplitMix64 rng{seed + 99};
    const auto target = testing::random_state_set(rng, n, 0.05 + 0.3 * rng.uniform());
    const auto rewards = reward_vectors_of(model, static_cast<std::size_t>(rng.next() % 3));
    SolverOptions direct_options;
    direct_options.method = Method::umfpack;
    const auto direct = reachability_reward(P, rewards, target, direct_options);
    ASSERT_EQ(direct.values.size(), n);
    double largest = 0;
    for (double v : direct.values)
      if (std::isfinite(v)) largest = std::max(largest, v);
    const double epsilon = rng.chance(0.5) ? 1e-4 : 1e-10;
    for (const auto method : {Method::gauss_seidel, Method::jacobi, Method::automatic}) {
      SCOPED_TRACE("method " + std::to_string(static_cast<int>(method)) + " epsilon " +
                   std::to_string(epsilon));
      SolverOptions o;
      o.method = method;
      o.epsilon = epsilon;
      const auto r = reachability_reward(P, rewards, target, o);
      ASSERT_EQ(r.values.size(), n);
      if (!std::isnan(r.error_bound)) {
        // Large expected rewards (thousands, with expected times to leave as long) meet the
        // floor that rounding sets before epsilon: the solvers then stop and report that
        // bound (linear_solve.cpp, rounding_floor), ~1e-10 relative.
        EXPECT_LE(r.error_bound, std::max(epsilon * (1 + 1e-9), 1e-9 * std::max(1.0, largest)));
      }
      for (std::size_t s = 0; s < n; ++s) {
        const double d = direct.values[s];
        if (std::isinf(d)) {
          EXPECT_TRUE(std::isinf(r.values[s]) && r.values[s] > 0) << "state " << s;
          infinite += method == Method::gauss_seidel;
          continue;
        }
        finite += method == Method::gauss_seidel;
        EXPECT_GE(r.values[s], 0.0) << "state " << s;
        const double bound = (std::isnan(r.error_bound) ? 0.0 : r.error_bound) +
                             (std::isnan(direct.error_bound) ? 0.0 : direct.error_bound);
        EXPECT_NEAR(r.values[s], d, bound + rounding(d)) << "state " << s;
      }
    }
  }
  EXPECT_GT(finite, 1000);
  EXPECT_GT(infinite, 100);
}

// ---- (c) random properties end to end -------------------------------------------------------

/// Checks `text` on `model`; on a parse or semantic error, a failure with the diagnostics.
std::optional<Result> try_check(const std::string& text, const models::Dtmc& model,
                                const CheckOptions& options = {}) {
  try {
    return testing::check_text(text, model, nullptr, options);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "does not parse or check:\n" << text << "\n" << e.what();
    return std::nullopt;
  }
}

/// Whether `value` is in the range its kind promises.
/// `slack`: the rounding allowed for steady-state values (kSteadySlack).
::testing::AssertionResult in_range(PropertyKind kind, const Result& r, double slack = 0) {
  const double v = r.value;
  const double lo = r.range ? r.range->first : v, hi = r.range ? r.range->second : v;
  auto fail = [&](const char* what) {
    return ::testing::AssertionFailure()
           << "value " << v << " [" << lo << ", " << hi << "] is not " << what;
  };
  if (std::isnan(v) || std::isnan(lo) || std::isnan(hi)) return fail("a number");
  switch (kind) {
    case PropertyKind::probability:
      if (lo < -slack || hi > 1 + slack) return fail("a probability");
      break;
    case PropertyKind::reward:
      if (lo < 0) return fail(">= 0");
      break;
    case PropertyKind::boolean:
      if (!(v == 0 || v == 1)) return fail("0 or 1");
      break;
    case PropertyKind::number: break;
  }
  return ::testing::AssertionSuccess();
}

// Steady-state probabilities came out a few hundred ulps above 1 (Regression.
// SteadyStateOfAChainThatSurelyEndsInOneBsccIsOne); since the graph settles the transient
// states that reach bottom components of one value, none may.
constexpr double kSteadySlack = 0;

testing::RandomModelOptions small_models() {
  testing::RandomModelOptions options;
  options.max_states = 25;
  return options;
}

TEST(Differential, EveryGeneratedPropertyParsesChecksAndComputes) {
  // 3000 properties, each on its own random model (some with several initial states).
  int kinds[4] = {0, 0, 0, 0}, nested = 0, declared = 0;
  auto options = small_models();
  options.several_initial = 0.2;
  for (std::uint64_t seed = 0; seed < 3000; ++seed) {
    SCOPED_TRACE(seed_text(seed));
    const auto model = testing::random_dtmc(seed, options);
    testing::PropertyGeneratorOptions gen_options;
    gen_options.single_initial_state = model.initial_states().size() == 1;
    testing::PropertyGenerator gen(signature_of(model), gen_options);
    const auto p = gen.generate(seed);
    const std::string text = p.text();
    const auto r = try_check(text, model);
    if (!r) continue;
    EXPECT_TRUE(r->error.empty()) << text << "\n" << r->error;
    if (!r->error.empty()) continue;
    EXPECT_TRUE(in_range(p.kind, *r, p.steady_state ? kSteadySlack : 0.0)) << text;
    ++kinds[static_cast<int>(p.kind)];
    nested += p.nested_unbounded;
    declared += !p.declarations.empty();
  }
  for (int k : kinds) EXPECT_GT(k, 200);  // every kind well represented
  EXPECT_GT(nested, 200);
  EXPECT_GT(declared, 1500);
}

/// Time-varying atoms for the generator's tests: occupied, relspeed, dist, periodic in the step.
class PeriodicEnvironment : public models::Environment {
 public:
  std::vector<models::AtomInfo> atoms() const override {
    return {{"occupied", true}, {"relspeed", false}, {"dist", false}};
  }
  void evaluate(std::size_t atom, std::size_t step, std::span<double> values) const override {
    for (std::size_t s = 0; s < values.size(); ++s)
      values[s] = atom == 0   ? static_cast<double>((s + step) % 3 == 0)
                  : atom == 1 ? 0.1 * static_cast<double>((7 * s + step) % 5)
                              : 0.3 * static_cast<double>((s + 2 * step) % 4);
  }
};

TEST(Differential, GeneratedPropertiesWithTimeVaryingAtomsParseCheckAndCompute) {
  // 1000 properties over a signature with the atoms: they appear only where the language
  // allows them (a top-level bounded P, a top-level C<=k or I=k).
  const PeriodicEnvironment env;
  int varying = 0;
  for (std::uint64_t seed = 30000; seed < 31000; ++seed) {
    SCOPED_TRACE(seed_text(seed));
    const auto model = testing::random_dtmc(seed, small_models());
    testing::PropertyGenerator gen(signature_of(model, &env));
    const auto p = gen.generate(seed);
    const std::string text = p.text();
    try {
      const auto r = testing::check_text(text, model, &env);
      EXPECT_TRUE(r.error.empty()) << text << "\n" << r.error;
      if (r.error.empty()) {
        EXPECT_TRUE(in_range(p.kind, r, p.steady_state ? kSteadySlack : 0.0)) << text;
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << "does not parse or check:\n" << text << "\n" << e.what();
    }
    varying += p.time_varying;
  }
  EXPECT_GT(varying, 40);  // ~6 %: the atoms have few places to go
}

/// A solver's value against UMFPACK's: within both certificates, plus what a nested unbounded
/// operator (whose error is not propagated) may move a sum or a filter by, plus rounding.
::testing::AssertionResult same_value(const Result& a, const Result& direct,
                                      const testing::GeneratedProperty& p, std::size_t states) {
  if (a.boolean != direct.boolean)
    return ::testing::AssertionFailure() << "Boolean against numeric";
  if (std::isinf(a.value) || std::isinf(direct.value)) {
    if (a.value == direct.value) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << a.value << " against " << direct.value;
  }
  if (a.boolean && (a.verdict_unproved || direct.verdict_unproved))
    return ::testing::AssertionSuccess();  // within the bound of the threshold: either verdict
  // Unbounded values without a certificate (nested ones, filters and sums of them, long-run
  // averages by an iterative solver) may differ by each solver's epsilon (1e-10) per state.
  const bool uncertified =
      p.nested_unbounded || (p.unbounded && !(a.error_bound && direct.error_bound));
  const double tol = a.error_bound.value_or(0) + direct.error_bound.value_or(0) +
                     (uncertified ? 2 * 1e-10 * static_cast<double>(states) : 0.0) +
                     1e-12 * std::max(1.0, std::abs(direct.value));
  if (std::abs(a.value - direct.value) <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << std::setprecision(17) << a.value << " (" << a.method << ") against " << direct.value
         << " (" << direct.method << "), allowed " << tol;
}

TEST(Differential, GeneratedPropertiesHaveTheSameValueWhicheverSolver) {
  // 2000 properties on random models of up to 40 states, each checked with the four methods.
  auto options = small_models();
  options.max_states = 40;
  int unbounded = 0, flips = 0, unconverged = 0;
  for (std::uint64_t seed = 10000; seed < 12000; ++seed) {
    SCOPED_TRACE(seed_text(seed));
    const auto model = testing::random_dtmc(seed, options);
    testing::PropertyGenerator gen(signature_of(model));
    const auto p = gen.generate(seed);
    const std::string text = p.text();
    SCOPED_TRACE(text);
    CheckOptions direct_options;
    direct_options.solver.method = Method::umfpack;
    const auto direct = try_check(text, model, direct_options);
    if (!direct) continue;
    ASSERT_TRUE(direct->error.empty()) << direct->error;
    unbounded += direct->error_bound.has_value();
    for (const auto method : {Method::automatic, Method::gauss_seidel, Method::jacobi}) {
      CheckOptions o;
      o.solver.method = method;
      const auto r = try_check(text, model, o);
      if (!r) continue;
      if (method != Method::automatic &&
          r->error.find("did not reach the error bound") != std::string::npos) {
        // An ill-conditioned system (expected times to leave of ~1e5 steps and more) that a
        // forced iterative method cannot certify to 1e-10 in its budget: an error, not a
        // wrong value. Counted (see Regression.SteadyStateCertificateHoldsTheValue).
        ++unconverged;
        continue;
      }
      ASSERT_TRUE(r->error.empty()) << r->error;
      const auto same = same_value(*r, *direct, p, model.num_states());
      // A nested operator compared with a bound may be decided differently within its
      // (unpropagated) error: rare, counted, never for a property without one.
      if (!same && p.nested_unbounded) {
        ++flips;
        continue;
      }
      EXPECT_TRUE(same) << "method " << static_cast<int>(method);
    }
  }
  EXPECT_GT(unbounded, 200);
  EXPECT_LE(flips, 5) << flips;
  EXPECT_LE(unconverged, 20) << unconverged;
}

TEST(Differential, BoundedOperatorsAgreeWithTheirQueries) {
  // The top-level P=?, R=? and S=? of generated properties, turned into P~p, R~r, S~p with p
  // on either side of the value (beyond its certified error) and at random: the verdict must
  // be the comparison of the value, with the forward path and without, and by Gauss-Seidel.
  auto options = small_models();
  options.max_states = 40;
  int compared = 0;
  for (std::uint64_t seed = 20000; seed < 22000; ++seed) {
    SCOPED_TRACE(seed_text(seed));
    const auto model = testing::random_dtmc(seed, options);
    testing::PropertyGenerator gen(signature_of(model));
    const auto p = gen.generate(seed);
    if (!p.top_query) continue;
    const char top = p.body[0];
    const auto query_at = p.body.find("=?");
    const auto query = try_check(p.text(), model);
    if (!query) continue;
    ASSERT_TRUE(query->error.empty()) << query->error;
    const double v = query->value;
    if (std::isinf(v)) continue;
    const double d = query->error_bound.value_or(0) + 1e-9 * std::max(1.0, v);
    SplitMix64 rng{seed};
    const double hi = top == 'R' ? std::max(2.0, 2 * v) : 1.0;
    for (const double bound : {v - d, v + d, hi * rng.uniform()}) {
      if (bound < 0 || bound > hi || std::abs(bound - v) <= d) continue;
      for (const char* op : {"<", "<=", ">", ">="}) {
        std::string body = p.body;
        body.replace(query_at, 2, std::string(op) + number_text(bound));
        const std::string text = p.declarations + body;
        const bool expected =
            op[0] == '<' ? (op[1] ? v <= bound : v < bound) : (op[1] ? v >= bound : v > bound);
        CheckOptions no_forward, gauss_seidel;
        no_forward.allow_forward = false;
        gauss_seidel.solver.method = Method::gauss_seidel;
        for (const auto& o : {CheckOptions{}, no_forward, gauss_seidel}) {
          const auto r = try_check(text, model, o);
          if (!r) continue;
          ASSERT_TRUE(r->error.empty()) << text << ": " << r->error;
          EXPECT_EQ(r->value, expected ? 1.0 : 0.0) << text << " (value " << std::setprecision(17)
                                                    << v << ", method " << r->method << ")";
          ++compared;
        }
      }
    }
  }
  EXPECT_GT(compared, 6000);
}

// ---- (d) the collision predictor against the general path -----------------------------------

using testing::ShoeCell;

/// `trials` random cell states (positions within 1.5 m of the robot's base, velocities and
/// accelerations anywhere on the grid) and plan times (anywhere in the plan, so that the horizon
/// ends inside it): the predictor without early exit against P=? [ F<=m "impact" ] on the
/// exported local DTMC, to 1e-12 (both sum the same products of at most m + 1 kernel
/// probabilities; they differ in order only). Returns how many had a non-zero answer.
int random_predictions_match(const ShoeCell& cell, int trials, std::uint64_t seed, std::size_t m) {
  PredictorOptions options = predictor_options(cell.scenario);
  options.steps = m;
  options.early_exit = false;
  const bool by_robot = cell.scenario.impact_rule == workcell::ImpactRule::robot_speed;
  const std::string impact =
      by_robot ? "moving & !\"truncated\"" : "occupied & relspeed > 0.25 & !\"truncated\"";
  const CollisionPredictor predictor(*cell.transitions, cell.robot, cell.plan, options);
  const auto& grid = cell.abs->grid();
  const int nv = grid.velocity_radius(), na = grid.accel_radius();
  const Eigen::Vector2d base = cell.robot.geometry().base;
  const double horizon = static_cast<double>(m + 2) * cell.scenario.dt;
  SplitMix64 rng{seed};
  auto in = [&](int lo, int hi) { return static_cast<int>(rng.between(0, hi - lo)) + lo; };
  int nonzero = 0;
  for (int trial = 0; trial < trials; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    models::CellState s;
    s.px = grid.position_cell(base.x() + 3.0 * (rng.uniform() - 0.5));
    s.py = grid.position_cell(base.y() + 3.0 * (rng.uniform() - 0.5));
    do {
      s.vx = in(-nv, nv);
      s.vy = in(-nv, nv);
    } while (!grid.has_velocity(s.vx, s.vy));
    s.ax = in(-na, na);
    s.ay = in(-na, na);
    double t0 = rng.uniform() * (cell.plan.duration() - horizon);
    if (by_robot) {
      // Under the robot-speed rule only a moving arm is bad: mostly start around the moves.
      for (int tries = 0; tries < 20 && !cell.plan.segment_at(t0 + 0.5).moving; ++tries)
        t0 = rng.uniform() * (cell.plan.duration() - horizon);
    }
    SCOPED_TRACE("cell (" + std::to_string(s.px) + "," + std::to_string(s.py) + "," +
                 std::to_string(s.vx) + "," + std::to_string(s.vy) + "," + std::to_string(s.ax) +
                 "," + std::to_string(s.ay) + ") t0 " + number_text(t0));
    std::string error;
    auto local = abstraction::build_local_dtmc(*cell.abs, {s.px, s.py, s.vx, s.vy, s.ax, s.ay}, m,
                                               std::nullopt, error);
    const auto fast = predictor.predict(s, t0);
    if (!local) {
      // The local DTMC refuses what the predictor cannot represent either.
      EXPECT_NE(fast.status, PredictionStatus::ok) << error;
      continue;
    }
    if (fast.status != PredictionStatus::ok) {
      ADD_FAILURE() << "the predictor refuses a state the local DTMC takes: " << fast.decided_by;
      continue;
    }
    auto env = workcell::make_robot_environment(cell.scenario, cell.plan, t0, local->dtmc, error,
                                                cell.transitions->dv());
    if (!env) {
      ADD_FAILURE() << error;
      continue;
    }
    const auto general = testing::check_text(
        "label \"impact\" = " + impact + "; P=? [ F<=" + std::to_string(m) + " \"impact\" ]",
        local->dtmc, &*env);
    EXPECT_TRUE(general.error.empty()) << general.error;
    EXPECT_NEAR(fast.bad, general.value, 1e-12);
    EXPECT_NEAR(fast.bad + fast.safe + fast.truncation, 1.0, 1e-12);
    nonzero += general.value > 1e-6;
  }
  return nonzero;
}

TEST(Differential, CollisionPredictorEqualsTheGeneralPathFromRandomCellStates) {
  {
    ShoeCell paper(1, 1, true);
    for (const std::size_t m : {1u, 2u, 3u}) {
      SCOPED_TRACE("paper's question, m = " + std::to_string(m) + ", seed " +
                   std::to_string(100 + m));
      EXPECT_GE(random_predictions_match(paper, 25, 100 + m, m), 2);
    }
  }
  ShoeCell go(1, 1, false);
  SCOPED_TRACE("a GO's commitment, m = 2, seed 200");
  EXPECT_GE(random_predictions_match(go, 8, 200, 2), 1);
}

}  // namespace
}  // namespace hrisk::workcell

namespace hrisk::workcell {
namespace {
using namespace hrisk::models;   // NOLINT: the DTMC types the cell is tested on
using namespace hrisk::checker;  // NOLINT

// ---- regressions found by the differential checks ---------------------------------------------

// Found by Differential.EveryGeneratedPropertyParsesChecksAndComputes (random_dtmc seed 19863
// with 12 states at most, no rewards, labels 3, no variables; reduced by hand): state 1 leaves
// its self-loop only for the absorbing state 0, so it ends in the BSCC {0} with probability 1
// and S=? [ true ] is exactly 1 there. long_run_average() computes the probability of ending in
// {0} by the one-state closed form b / (1 - P(1,1)), where 1 - 0.99924860535432614 cancels: it
// gives 1.0000000000000624 (280 ulps above 1), with a certified error bound of 0. until() is
// exact here because Prob1 finds the state first. Disabled until long_run_average settles the
// states that surely reach one BSCC by the graph (or the closed form divides by the row's
// off-diagonal sum instead of 1 - diagonal).
TEST(Regression, SteadyStateOfAChainThatSurelyEndsInOneBsccIsOne) {
  models::DtmcBuilder b(2);
  b.add_transition(0, 0, 1.0);
  b.add_transition(1, 0, 0.00075139464567391089);
  b.add_transition(1, 1, 0.99924860535432614);
  b.set_initial_states({1});
  const auto model = testing::build(std::move(b));
  const auto r = testing::check_text("S=? [ true ]", model);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(r.value, 1.0);
  for (double v : r.values) EXPECT_LE(v, 1.0);
  // The certificate claims no error: then the value must be exact.
  if (r.error_bound) {
    EXPECT_LE(std::abs(r.value - 1.0), *r.error_bound);
  }
}

}  // namespace
}  // namespace hrisk::workcell

namespace hrisk::workcell {
namespace {
using namespace hrisk::models;   // NOLINT: the DTMC types the cell is tested on
using namespace hrisk::checker;  // NOLINT

// Found by Differential.GeneratedPropertiesHaveTheSameValueWhicheverSolver (seed 10758: the
// random_dtmc of small_models() with max_states 40, the property
// S=? [ filter(...) & ("a" => x > 4.5) ] + R=? [ S ] * 6, reduced to S=? [ true ]). From state 0
// the chain stays in one transient component {0,2,3,5,6,8,16,17,18} for ~1e4 steps on average
// (its exits are rare: 18 -> 6 with 0.0032, then 6 -> 11) and ends in the absorbing state 11
// with probability 1, so S=? [ true ] is exactly 1 (as it is on every finite DTMC). With
// UMFPACK (and automatic) it is 0.99999999972218068 with a certified error bound of 0: the
// certificate excludes the exact value by 2.8e-10. Gauss-Seidel and Jacobi stop with "did not
// reach the error bound 1e-10 within 1000000 iterations" (a located error, so not wrong, but
// on 20 states). P=? [ F "goal" ] on such chains is exact: Prob1 settles the states first;
// long_run_average has no such step for the probabilities of ending in each BSCC.
TEST(Regression, SteadyStateCertificateHoldsTheValue) {
  static const struct {
    int from, to;
    double p;
  } rows[] = {{0, 17, 1},
              {1, 2, 0.55821675403320792},
              {1, 7, 0.00018329001692316422},
              {1, 19, 0.44159995594986889},
              {2, 5, 0.00055722394903198551},
              {2, 8, 0.71569576324228801},
              {2, 17, 0.28374701280868003},
              {3, 2, 0.0014134451682932259},
              {3, 3, 0.99858655483170677},
              {4, 2, 0.0010988932767898034},
              {4, 15, 0.9989011067232102},
              {5, 2, 0.99954921829735988},
              {5, 18, 0.00045078170264012396},
              {6, 0, 0.092555611574505703},
              {6, 11, 0.45840650982232417},
              {6, 17, 0.44903787860317007},
              {7, 0, 0.0025454136797273819},
              {7, 12, 0.99745458632027262},
              {8, 5, 0.17979379484541205},
              {8, 8, 0.43841972863718309},
              {8, 16, 0.38178647651740483},
              {9, 9, 1},
              {10, 10, 0.00016794366638436269},
              {10, 13, 0.9998320563336156},
              {11, 11, 1},
              {12, 2, 0.99879854995737638},
              {12, 18, 0.0012014500426236197},
              {13, 13, 1},
              {14, 2, 1},
              {15, 15, 1},
              {16, 5, 1},
              {17, 3, 0.99214302044318947},
              {17, 5, 0.0045753539432781109},
              {17, 16, 0.003281625613532417},
              {18, 5, 0.99678976534943331},
              {18, 6, 0.0032102346505666901},
              {19, 9, 0.29058711981392216},
              {19, 11, 0.70941288018607784}};
  models::DtmcBuilder b(20);
  for (const auto& r : rows) b.add_transition(r.from, r.to, r.p);
  b.set_initial_states({0});
  const auto model = testing::build(std::move(b));
  for (const auto method : {Method::automatic, Method::umfpack, Method::gauss_seidel}) {
    SCOPED_TRACE("method " + std::to_string(static_cast<int>(method)));
    CheckOptions o;
    o.solver.method = method;
    const auto r = testing::check_text("S=? [ true ]", model, nullptr, o);
    ASSERT_TRUE(r.error.empty()) << r.error;
    ASSERT_TRUE(r.error_bound);
    EXPECT_LE(std::abs(r.value - 1.0), *r.error_bound + 1e-15)
        << std::setprecision(17) << r.value << " " << r.method;
  }
}

}  // namespace
}  // namespace hrisk::workcell
