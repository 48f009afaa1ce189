#include "checker/bounded_until.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <stdexcept>
#include <utility>

// The checker links OpenMP privately; this binary is not compiled with it, but it links the
// runtime through the checker and can set the number of threads.
#if __has_include(<omp.h>)
#include <omp.h>
#define HRISK_TEST_OPENMP 1
#endif

#include "checker/until.hpp"
#include "tests/support/chains.hpp"

namespace hrisk::checker {
namespace {

models::StateSet all(std::size_t n) { return models::StateSet(n, true); }

TEST(BoundedUntil, KnuthYaoByHand) {
  auto die = testing::knuth_yao_die();
  const auto& six = *die.find_label("six");
  // 0 -> 2 -> 6 -> 12 is the only way in 3 steps; the loop 6 -> 2 -> 6 adds 2 steps.
  EXPECT_DOUBLE_EQ(bounded_until(die.transitions(), all(13), six, 0, 2)[0], 0.0);
  EXPECT_DOUBLE_EQ(bounded_until(die.transitions(), all(13), six, 0, 3)[0], 1.0 / 8);
  EXPECT_DOUBLE_EQ(bounded_until(die.transitions(), all(13), six, 0, 4)[0], 1.0 / 8);
  EXPECT_DOUBLE_EQ(bounded_until(die.transitions(), all(13), six, 0, 5)[0], 5.0 / 32);
  EXPECT_DOUBLE_EQ(bounded_until(die.transitions(), all(13), six, 0, 0)[12], 1.0);
}

TEST(BoundedUntil, IntervalNeedsPsiInsideTheWindow) {
  auto die = testing::knuth_yao_die();
  const auto& six = *die.find_label("six");
  // F[4,4] six: six is absorbing, so being there at step 4 = reached by step 4: 1/8.
  EXPECT_DOUBLE_EQ(bounded_until(die.transitions(), all(13), six, 4, 4)[0], 1.0 / 8);
  // With phi = !six, psi must first hold inside [a, b]: !six U[4,5] six = reached exactly at 5.
  auto not_six = models::set_not(six);
  EXPECT_DOUBLE_EQ(bounded_until(die.transitions(), not_six, six, 4, 5)[0], 1.0 / 32);
  EXPECT_DOUBLE_EQ(bounded_until(die.transitions(), not_six, six, 3, 3)[0], 1.0 / 8);
  // From state 12 (already six), !six U[1,2] six fails: phi does not hold at step 0.
  EXPECT_DOUBLE_EQ(bounded_until(die.transitions(), not_six, six, 1, 2)[12], 0.0);
}

TEST(BoundedUntil, IncreasesWithTheBoundAndConvergesToUnbounded) {
  auto chain = testing::gamblers_ruin(10, 0.45, 5);
  const auto& rich = *chain.find_label("rich");
  auto unbounded = until(chain.transitions(), all(11), rich).values;
  EXPECT_NEAR(unbounded[5], testing::gamblers_ruin_win(10, 0.45, 5), 1e-12);
  double previous = -1;
  for (std::size_t k : {0, 1, 5, 10, 20, 50, 100, 1000}) {
    double v = bounded_until(chain.transitions(), all(11), rich, 0, k)[5];
    EXPECT_GE(v, previous);
    EXPECT_LE(v, unbounded[5] + 1e-15);
    previous = v;
  }
  EXPECT_NEAR(bounded_until(chain.transitions(), all(11), rich, 0, 3000)[5], unbounded[5], 1e-12);
}

TEST(BoundedUntil, TimeVaryingTargetMovesOneStatePerStep) {
  // A deterministic ring 0 -> 1 -> 2 -> 3 -> 0; the target at step t is state (t+1) mod 4.
  models::DtmcBuilder b(4);
  for (int s = 0; s < 4; ++s) b.add_transition(s, (s + 1) % 4, 1.0);
  auto ring = testing::build(std::move(b));
  std::vector<models::StateSet> moving;
  for (int t = 0; t <= 6; ++t) {
    models::StateSet set(4, false);
    set[(t + 1) % 4] = true;
    moving.push_back(set);
  }
  auto psi = StepSets::per_step(moving);
  auto x = bounded_until(ring.transitions(), all(4), psi, 0, 6);
  // Walker from s is at (s + t) mod 4; target (t + 1) mod 4: meets iff s == 1 (at t = 0).
  EXPECT_EQ(x, (std::vector<double>{0, 1, 0, 0}));
  // A target that stands still at 3 from step 2 on, absent before: from 0 reached at t=3.
  std::vector<models::StateSet> late(3, models::StateSet(4, false));
  late[2][3] = true;
  auto y = bounded_until(ring.transitions(), all(4), StepSets::per_step(late), 0, 3);
  // From s the walker is at (s + t) mod 4 and must be in 3 at t = 2 or 3: s = 1 or s = 0.
  EXPECT_EQ(y, (std::vector<double>{1, 1, 0, 0}));
}

/// The product with a step counter: state (s, t) for t = 0..k, static labels. The bounded
/// until with time-varying sets must equal the static one on the product from (s, 0).
TEST(BoundedUntil, TimeVaryingEqualsProductWithStepCounter) {
  std::mt19937 rng(7);
  const std::size_t n = 30, k = 6;
  models::DtmcBuilder b(n);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  for (std::size_t s = 0; s < n; ++s) {
    b.add_transition(s, pick(rng), 0.3);
    b.add_transition(s, pick(rng), 0.7);
  }
  std::vector<models::BuildProblem> problems;
  auto base = std::move(b).build({1e-9, true}, problems);
  ASSERT_TRUE(base);
  std::bernoulli_distribution coin(0.15), phi_coin(0.8);
  std::vector<models::StateSet> phis, psis;
  for (std::size_t t = 0; t <= k; ++t) {
    models::StateSet f(n), g(n);
    for (std::size_t s = 0; s < n; ++s) {
      f[s] = phi_coin(rng);
      g[s] = coin(rng);
    }
    phis.push_back(f);
    psis.push_back(g);
  }
  auto varying =
      bounded_until(base->transitions(), StepSets::per_step(phis), StepSets::per_step(psis), 0, k);
  // Product: index (t, s) = t * n + s; the last layer loops on itself.
  const std::size_t N = n * (k + 1);
  models::DtmcBuilder pb(N);
  models::StateSet pphi(N), ppsi(N);
  for (std::size_t t = 0; t <= k; ++t) {
    for (std::size_t s = 0; s < n; ++s) {
      const std::size_t from = t * n + s;
      pphi[from] = phis[t][s];
      ppsi[from] = psis[t][s];
      if (t == k) {
        pb.add_transition(from, from, 1.0);
        continue;
      }
      for (models::TransitionMatrix::InnerIterator it(base->transitions(), s); it; ++it)
        pb.add_transition(from, (t + 1) * n + it.col(), it.value());
    }
  }
  auto product = std::move(pb).build({1e-9, true}, problems);
  ASSERT_TRUE(product);
  auto stat = bounded_until(product->transitions(), pphi, ppsi, 0, k);
  auto unbounded = until(product->transitions(), pphi, ppsi).values;
  for (std::size_t s = 0; s < n; ++s) {
    EXPECT_NEAR(varying[s], stat[s], 1e-14) << s;
    EXPECT_NEAR(varying[s], unbounded[s], 1e-12) << s;  // the product's horizon is k
  }
}

/// A random DTMC big enough for the products to run on several threads (rows of 1 to 16
/// successors, so that a split by rows differs from a split by non-zeros).
models::Dtmc random_chain(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> length(1, 16), pick(0, n - 1);
  std::uniform_real_distribution<double> weight(0.01, 1.0);
  models::DtmcBuilder b(n);
  for (std::size_t s = 0; s < n; ++s) {
    std::vector<std::size_t> to(length(rng));
    std::vector<double> w(to.size());
    double total = 0;
    for (std::size_t i = 0; i < to.size(); ++i) {
      to[i] = pick(rng);
      total += w[i] = weight(rng);
    }
    for (std::size_t i = 0; i < to.size(); ++i) b.add_transition(s, to[i], w[i] / total);
  }
  std::vector<models::BuildProblem> problems;
  auto m = std::move(b).build({1e-9, true}, problems);
  if (!m) throw std::runtime_error("random chain does not build");
  return std::move(*m);
}

std::vector<models::StateSet> random_sets(std::size_t n, std::size_t count, double p,
                                          std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution coin(p);
  std::vector<models::StateSet> sets(count, models::StateSet(n));
  for (auto& set : sets)
    for (std::size_t s = 0; s < n; ++s) set[s] = coin(rng);
  return sets;
}

/// The textbook iteration, one thread, every row at every step, summed in index order.
std::vector<double> serial_reference(const models::TransitionMatrix& P, const StepSets& phi,
                                     const StepSets& psi, std::size_t lower, std::size_t upper) {
  const std::size_t n = static_cast<std::size_t>(P.rows());
  std::vector<double> x(n), y(n);
  for (std::size_t s = 0; s < n; ++s) x[s] = psi.at(upper)[s] ? 1.0 : 0.0;
  for (std::size_t t = upper; t-- > 0;) {
    for (std::size_t s = 0; s < n; ++s) {
      if (t >= lower && psi.at(t)[s]) {
        y[s] = 1.0;
      } else if (phi.at(t)[s]) {
        double sum = 0.0;
        for (models::TransitionMatrix::InnerIterator it(P, static_cast<Eigen::Index>(s)); it; ++it)
          sum += it.value() * x[static_cast<std::size_t>(it.col())];
        y[s] = sum;
      } else {
        y[s] = 0.0;
      }
    }
    std::swap(x, y);
  }
  return x;
}

/// Runs `f` with 1, 2 and 3 OpenMP threads (3: more threads than this machine has cores).
/// With more than one, the steps run in blocks, some on all threads and some on one.
template <class F>
void for_thread_counts(F f) {
#ifdef HRISK_TEST_OPENMP
  const int saved = omp_get_max_threads();
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    f(threads);
  }
  omp_set_num_threads(saved);
#else
  f(1);
#endif
}

TEST(BoundedUntil, ParallelStaticSetsAreBitIdenticalToTheSerialIteration) {
  const std::size_t n = 40000;  // ~340,000 non-zeros: enough work per step for threads
  auto chain = random_chain(n, 1234);
  const auto& P = chain.transitions();
  ASSERT_GT(P.nonZeros(), 300000);
  const auto phi = random_sets(n, 1, 0.9, 5)[0];
  const auto psi = random_sets(n, 1, 0.01, 6)[0];
  // Not structured bindings: the lambda below captures the bounds (clang before 16 cannot).
  for (auto bounds : {std::pair<std::size_t, std::size_t>{0, 0},
                      {0, 1},
                      {0, 25},
                      {0, 100},
                      {3, 3},
                      {1, 2},
                      {4, 30},
                      {7, 40}}) {
    const std::size_t lower = bounds.first, upper = bounds.second;
    const auto expected = serial_reference(P, phi, psi, lower, upper);
    for_thread_counts([&](int threads) {
      EXPECT_EQ(bounded_until(P, phi, psi, lower, upper), expected)
          << "U[" << lower << "," << upper << "] with " << threads << " threads";
    });
  }
  // A value that really took many products: not all zeros and ones.
  auto x = bounded_until(P, phi, psi, 0, 100);
  EXPECT_GT(std::count_if(x.begin(), x.end(), [](double v) { return v > 0 && v < 1; }), 1000);
}

TEST(BoundedUntil, ParallelTimeVaryingSetsAreBitIdenticalToTheSerialIteration) {
  const std::size_t n = 40000, k = 24;
  auto chain = random_chain(n, 99);
  const auto& P = chain.transitions();
  // A phi and psi per step for steps 0 .. k-3: the last sets repeat up to k.
  const auto phi = StepSets::per_step(random_sets(n, k - 2, 0.85, 7));
  const auto psi = StepSets::per_step(random_sets(n, k - 2, 0.02, 8));
  for (auto bounds :
       {std::pair<std::size_t, std::size_t>{0, 1}, {0, 2}, {0, k}, {2, 2}, {5, k}, {0, k + 7}}) {
    const std::size_t lower = bounds.first, upper = bounds.second;
    const auto expected = serial_reference(P, phi, psi, lower, upper);
    for_thread_counts([&](int threads) {
      EXPECT_EQ(bounded_until(P, phi, psi, lower, upper), expected)
          << "U[" << lower << "," << upper << "] with " << threads << " threads";
    });
  }
}

/// A long chain (0 -> 1 -> ... -> n-1, each step taken with probability 1/2): the
/// search for the states that can reach psi in time takes one level per state, so it gives up
/// the bottom-up search for the predecessor graph; the values must not change.
TEST(BoundedUntil, LongChainEqualsTheSerialIteration) {
  const std::size_t n = 3000;
  models::DtmcBuilder b(n);
  for (std::size_t s = 0; s + 1 < n; ++s) {
    b.add_transition(s, s, 0.5);
    b.add_transition(s, s + 1, 0.5);
  }
  b.add_transition(n - 1, n - 1, 1.0);
  auto chain = testing::build(std::move(b));
  const auto& P = chain.transitions();
  models::StateSet psi(n, false), phi(n, true);
  psi[n - 1] = true;
  phi[n / 2] = false;  // states below n/2 cannot get through
  for (std::size_t k : {0, 1, 3, 10, 400, 2000, 5000}) {
    EXPECT_EQ(bounded_until(P, phi, psi, 0, k), serial_reference(P, phi, psi, 0, k)) << k;
    EXPECT_EQ(bounded_until(P, all(n), psi, 2, k + 2), serial_reference(P, all(n), psi, 2, k + 2))
        << k;
  }
  auto x = bounded_until(P, all(n), psi, 0, 5000);
  EXPECT_GT(x[0], 0.0);
  EXPECT_LT(x[0], 1.0);
}

TEST(ForwardBoundedUntil, EqualsBackwardOnARandomModel) {
  const std::size_t n = 40000, k = 60;
  auto chain = random_chain(n, 4321);
  const auto& P = chain.transitions();
  const auto phi = random_sets(n, 1, 0.95, 11)[0];
  const auto psi = random_sets(n, 1, 0.002, 12)[0];
  const auto backward = bounded_until(P, phi, psi, 0, k);
  for (std::size_t s : {0, 17, 20000, 39999}) {
    std::vector<double> init(n, 0.0);
    init[s] = 1.0;
    EXPECT_NEAR(forward_bounded_until(P, init, phi, psi, k).reached, backward[s], 1e-12) << s;
  }
}

TEST(ForwardBoundedUntil, EqualsBackwardAtTheInitialState) {
  auto chain = testing::gamblers_ruin(20, 0.48, 10);
  const auto& rich = *chain.find_label("rich");
  std::vector<double> init(21, 0.0);
  init[10] = 1.0;
  for (std::size_t k : {0, 5, 10, 37, 200}) {
    auto backward = bounded_until(chain.transitions(), all(21), rich, 0, k);
    auto forward = forward_bounded_until(chain.transitions(), init, all(21), rich, k);
    EXPECT_NEAR(forward.reached, backward[10], 1e-13) << k;
    EXPECT_EQ(forward.reached_per_step.size(), std::min<std::size_t>(k, forward.steps) + 1);
    EXPECT_FALSE(forward.stopped_early);
  }
}

TEST(ForwardBoundedUntil, EarlyExitGivesTheSameVerdictInFewerSteps) {
  auto chain = testing::gamblers_ruin(20, 0.48, 10);
  const auto& rich = *chain.find_label("rich");
  std::vector<double> init(21, 0.0);
  init[10] = 1.0;
  const std::size_t k = 400;
  const double exact = bounded_until(chain.transitions(), all(21), rich, 0, k)[10];
  std::size_t early = 0;
  for (double p : {0.01, 0.1, 0.2, 0.3, exact - 1e-6, exact + 1e-6, 0.5, 0.9}) {
    for (auto op : {Threshold::Op::ge, Threshold::Op::gt, Threshold::Op::lt, Threshold::Op::le}) {
      Threshold t{op, p};
      auto r = forward_bounded_until(chain.transitions(), init, all(21), rich, k, t);
      ASSERT_TRUE(r.verdict);
      EXPECT_EQ(*r.verdict, t.holds(exact)) << p;
      EXPECT_LE(r.reached, exact + 1e-13);
      EXPECT_GE(r.reached + r.undecided, exact - 1e-13);
      if (r.stopped_early) {
        ++early;
        EXPECT_LT(r.steps, k);
      }
    }
  }
  EXPECT_GE(early, 16u);  // the thresholds far from the value are decided early
}

TEST(ForwardBoundedUntil, DropsMassThatCanNoLongerReachTheGoal) {
  auto chain = testing::absorbing_and_unreachable();
  const auto& goal = *chain.find_label("goal");
  std::vector<double> init{1, 0, 0, 0, 0};
  auto r = forward_bounded_until(chain.transitions(), init, all(5), goal, 10,
                                 Threshold{Threshold::Op::ge, 0.6});
  ASSERT_TRUE(r.verdict);
  EXPECT_FALSE(*r.verdict);
  EXPECT_TRUE(r.stopped_early);
  EXPECT_EQ(r.steps, 1u);  // after one step: 0.5 reached, trap mass is dead
  EXPECT_DOUBLE_EQ(r.reached, 0.5);
  EXPECT_DOUBLE_EQ(r.undecided, 0.0);
}

}  // namespace
}  // namespace hrisk::checker

namespace hrisk::checker {
namespace {

// The die's values stop changing after some 60 products: the iteration stops there with the
// full iteration's values, bit for bit, with and without a lower bound, on the static path
// and on the time-varying one (sets that stop changing after step 5).
TEST(BoundedUntil, AFixedPointEndsTheIterationWithTheFullIterationsValues) {
  auto die = testing::knuth_yao_die();
  const auto& P = die.transitions();
  const auto& six = *die.find_label("six");
  models::StateSet not_six = six;
  not_six.flip();
  std::vector<models::StateSet> late(5, models::StateSet(13, false));
  late.push_back(six);
  const auto varying = StepSets::per_step(late);
  for (std::size_t k : {100, 1000, 5000}) {
    for (std::size_t lower : {std::size_t{0}, std::size_t{3}, k / 2, k}) {
      SCOPED_TRACE("U[" + std::to_string(lower) + "," + std::to_string(k) + "]");
      const auto full = serial_reference(P, all(13), six, lower, k);
      const auto r = bounded_until(P, all(13), six, lower, k, 1'000'000);
      EXPECT_TRUE(r.complete);
      EXPECT_EQ(r.values, full);
      EXPECT_LT(r.products, 300u);
      EXPECT_EQ(bounded_until(P, not_six, six, lower, k, 1'000'000).values,
                serial_reference(P, not_six, six, lower, k));
      const auto v = bounded_until(P, all(13), varying, lower, k, 1'000'000);
      EXPECT_EQ(v.values, serial_reference(P, all(13), varying, lower, k));
      EXPECT_LT(v.products, 400u);
    }
  }
}

TEST(BoundedUntil, ABoundWithoutAFixedPointWithinTheBudgetIsIncomplete) {
  auto chain = testing::gamblers_ruin(400, 0.5, 200);
  const auto& rich = *chain.find_label("rich");
  const auto r = bounded_until(chain.transitions(), all(401), rich, 0, 5000, 1000);
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(r.products, 1000u);
  EXPECT_TRUE(bounded_until(chain.transitions(), all(401), rich, 0, 1000, 1000).complete);
  EXPECT_FALSE(bounded_until(chain.transitions(), all(401), rich, 2, 1001, 1000).complete);
}

// On a model big enough for threads: the fixed point is found at the same step whatever the
// number of threads, and the values are the full iteration's.
TEST(BoundedUntil, ParallelFixedPointIsBitIdenticalToTheSerialIteration) {
  const std::size_t n = 40000;
  auto chain = random_chain(n, 1234);
  const auto& P = chain.transitions();
  const auto phi = random_sets(n, 1, 0.5, 5)[0];
  const auto psi = random_sets(n, 1, 0.05, 6)[0];
  const std::size_t k = 400;
  const auto expected = serial_reference(P, phi, psi, 0, k);
  std::size_t products = 0;
  for_thread_counts([&](int threads) {
    const auto r = bounded_until(P, phi, psi, 0, k, k);
    EXPECT_EQ(r.values, expected) << threads << " threads";
    EXPECT_LT(r.products, k) << threads << " threads";
    if (products == 0) products = r.products;
    EXPECT_EQ(r.products, products) << threads << " threads";
  });
}

}  // namespace
}  // namespace hrisk::checker
