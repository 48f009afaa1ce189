#include "checker/until.hpp"

#include <gtest/gtest.h>

#include <random>

#include "tests/support/chains.hpp"

namespace hrisk::checker {
namespace {

models::StateSet all(std::size_t n) { return models::StateSet(n, true); }

TEST(Until, KnuthYaoDieIsOneSixthForEveryFace) {
  auto die = testing::knuth_yao_die();
  for (const char* face : {"one", "two", "three", "four", "five", "six"}) {
    auto r = until(die.transitions(), all(13), *die.find_label(face));
    ASSERT_TRUE(r.error.empty());
    EXPECT_NEAR(r.values[0], 1.0 / 6, 1e-15) << face;
    // The maybe states are 0 and one loop ({1,3} or {2,6}): the loop goes to UMFPACK, the
    // start state is a single state.
    EXPECT_EQ(r.method, "closed-form+umfpack");
    EXPECT_LE(r.lower[0], 1.0 / 6);
    EXPECT_GE(r.upper[0], 1.0 / 6);
  }
}

TEST(Until, GamblersRuinMatchesTheFormulaWithinTheCertifiedInterval) {
  for (auto method : {SolverOptions::Method::automatic, SolverOptions::Method::umfpack,
                      SolverOptions::Method::gauss_seidel, SolverOptions::Method::jacobi}) {
    auto chain = testing::gamblers_ruin(30, 0.47, 15);
    SolverOptions options;
    options.method = method;
    options.epsilon = 1e-9;
    auto r = until(chain.transitions(), all(31), *chain.find_label("rich"), options);
    ASSERT_TRUE(r.error.empty()) << r.error;
    EXPECT_EQ(r.yes, 1u);
    EXPECT_EQ(r.no, 1u);
    EXPECT_EQ(r.maybe, 29u);
    EXPECT_EQ(r.components, 1u);  // 1..29 is one component
    EXPECT_LE(r.error_bound, 1e-9);
    for (int i = 0; i <= 30; ++i) {
      const double exact = testing::gamblers_ruin_win(30, 0.47, i);
      // The interval holds the exact value (with a few ulps for the formula's own rounding)
      // and is at most 2 epsilon wide.
      EXPECT_LE(r.lower[i], exact + 1e-15) << i;
      EXPECT_GE(r.upper[i], exact - 1e-15) << i;
      EXPECT_LE(r.upper[i] - r.lower[i], 2e-9) << i;
      EXPECT_NEAR(r.values[i], exact, 1e-9) << i;
    }
  }
}

TEST(Until, GraphPrecomputationSettlesAbsorbingAndUnreachableParts) {
  auto chain = testing::absorbing_and_unreachable();
  const auto& goal = *chain.find_label("goal");
  auto no = prob0(chain.transitions(), all(5), goal);
  EXPECT_EQ(no, (models::StateSet{false, false, true, false, true}));
  auto yes = prob1(chain.transitions(), all(5), goal, no);
  EXPECT_EQ(yes, (models::StateSet{false, true, false, true, false}));
  auto r = until(chain.transitions(), all(5), goal);
  EXPECT_EQ(r.values, (std::vector<double>{0.5, 1, 0, 1, 0}));
  EXPECT_EQ(r.maybe, 1u);
}

TEST(Until, PhiRestrictsThePaths) {
  auto chain = testing::gamblers_ruin(10, 0.5 + 1e-3, 5);
  // !"money=3" U rich: the walker must not touch 3. From 5: ruin-like chain on 3..10.
  models::StateSet phi(11, true);
  phi[3] = false;
  auto r = until(chain.transitions(), phi, *chain.find_label("rich"));
  // On 3..10 with 3 absorbing as failure, from 5 = position 2 of 7.
  EXPECT_NEAR(r.values[5], testing::gamblers_ruin_win(7, 0.5 + 1e-3, 2), 1e-12);
  EXPECT_EQ(r.values[3], 0.0);
  EXPECT_EQ(r.values[1], 0.0);  // must pass 3
}

TEST(Until, GaussSeidelReportsWhatItDidNotReach) {
  auto chain = testing::gamblers_ruin(200, 0.5 + 1e-6, 100);
  SolverOptions options;
  options.method = SolverOptions::Method::gauss_seidel;
  options.max_iterations = 3;
  options.epsilon = 1e-12;
  auto r = until(chain.transitions(), all(201), *chain.find_label("rich"), options);
  EXPECT_TRUE(r.values.empty());
  EXPECT_EQ(r.error, "Gauss-Seidel did not reach the error bound 1e-12 within 3 iterations");
}

TEST(Until, TheAutomaticMethodIteratesWhereTheFactorisationWouldCostTooMuch) {
  auto chain = testing::gamblers_ruin(60, 0.45, 30);
  SolverOptions options;
  options.direct_flops = 0;  // no factorisation is cheap enough
  auto r = until(chain.transitions(), all(61), *chain.find_label("rich"), options);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(r.method, "gauss-seidel");
  EXPECT_NEAR(r.values[30], testing::gamblers_ruin_win(60, 0.45, 30), 1e-10);
  options.direct_flops = 1e9;
  EXPECT_EQ(until(chain.transitions(), all(61), *chain.find_label("rich"), options).method,
            "umfpack");
}

// Issue 26: a row that sums to 1 only within the loader's tolerance (1e-9), multiplied by the
// expected time spent in the state, moved the answer far from the renormalised chain's while
// the certificate said "exact". 0 stays with a, reaches the goal (1) with g, the trap (2) with
// f: as loaded P = g / (1 - a); renormalised g / (g + f).
models::Dtmc leaky_state(double a, double g, double f) {
  models::DtmcBuilder b(3);
  b.add_transition(0, 0, a);
  b.add_transition(0, 1, g);
  b.add_transition(0, 2, f);
  b.add_transition(1, 1, 1.0);
  b.add_transition(2, 2, 1.0);
  b.set_label("goal", {false, true, false});
  return testing::build(std::move(b));
}

TEST(Until, RowsThatSumToOneOnlyWithinTheToleranceWidenTheCertificate) {
  struct Case {
    double a, g, f, renormalised;
  };
  // 1 + 5e-10: as loaded 1.67 (clamped to 1, "exact"); renormalised 10/11. 1 - 3e-10: as
  // loaded 0.2, renormalised 0.5.
  for (const Case c :
       {Case{1 - 6e-10, 1e-9, 1e-10, 10.0 / 11}, Case{1 - 5e-10, 1e-10, 1e-10, 0.5}}) {
    auto chain = leaky_state(c.a, c.g, c.f);
    auto r = until(chain.transitions(), all(3), *chain.find_label("goal"));
    ASSERT_TRUE(r.error.empty()) << r.error;
    const double defect = std::abs(1 - (c.a + c.g + c.f));
    EXPECT_NEAR(r.row_defect, defect, 1e-16);
    EXPECT_LE(r.lower[0], c.renormalised) << c.g;
    EXPECT_GE(r.upper[0], c.renormalised) << c.g;
    EXPECT_GE(r.error_bound, std::abs(r.values[0] - c.renormalised)) << c.g;
    // The bound is what the derivation gives, delta / (1 - a), cut to [0, 1].
    const double loaded = c.g / (1 - c.a), gain = defect / (1 - c.a);
    EXPECT_NEAR(r.defect[0], gain, 1e-6 * gain);
    EXPECT_NEAR(r.lower[0], std::max(0.0, loaded - gain), 1e-6);
    EXPECT_NEAR(r.upper[0], std::min(1.0, loaded + gain), 1e-6);
    EXPECT_GT(r.error_bound, 0.08);  // no longer "exact"
  }
  // Rows that sum to 1 exactly (0.5 + 0.25 + 0.25) add nothing.
  auto exact = leaky_state(0.5, 0.25, 0.25);
  auto r = until(exact.transitions(), all(3), *exact.find_label("goal"));
  EXPECT_EQ(r.row_defect, 0);
  EXPECT_EQ(r.defect[0], 0);
  EXPECT_EQ(r.error_bound, 0);
  EXPECT_EQ(r.values[0], 0.5);
}

TEST(Until, AStateThatIsNeverLeftAsLoadedHasNoBoundAndSaysWhy) {
  // 1 + 5e-10: a self-loop of 1 and a way out; as loaded the state is never left.
  auto chain = leaky_state(1.0, 4e-10, 1e-10);
  auto r = until(chain.transitions(), all(3), *chain.find_label("goal"));
  EXPECT_TRUE(r.values.empty());
  EXPECT_EQ(r.error,
            "no error bound exists for state 0: its rows sum to up to 1 + 5e-10 (within the "
            "row-sum tolerance) and, as loaded, it is left with less probability than that, so "
            "the time spent in it is unbounded; make the rows sum to 1 (or refuse such rows with "
            "a smaller --row-tolerance)");
}

// Gambler's ruin (p = 1/2) with every row scaled by its own 1 + eps, |eps| < 1e-9 (inside the
// tolerance): the renormalised chain's value, start / n, lies within the certified interval,
// by every method (the defect's gain is propagated through UMFPACK's, Gauss-Seidel's and
// Jacobi's certificates alike).
TEST(Until, TheRenormalisedChainLiesWithinTheCertifiedIntervalOfAPerturbedOne) {
  const int n = 40;
  std::mt19937_64 random(26);
  std::uniform_real_distribution<double> eps(-9e-10, 9e-10);
  models::DtmcBuilder b(static_cast<std::size_t>(n + 1));
  b.add_transition(0, 0, 1.0);
  b.add_transition(n, n, 1.0);
  for (int i = 1; i < n; ++i) {
    const double scale = 1 + eps(random);
    b.add_transition(i, i + 1, 0.5 * scale);
    b.add_transition(i, i - 1, 0.5 * scale);
  }
  models::StateSet rich(n + 1, false);
  rich[n] = true;
  auto chain = testing::build(std::move(b));
  for (auto method : {SolverOptions::Method::automatic, SolverOptions::Method::gauss_seidel,
                      SolverOptions::Method::jacobi}) {
    SolverOptions options;
    options.method = method;
    auto r = until(chain.transitions(), all(n + 1), rich, options);
    ASSERT_TRUE(r.error.empty()) << r.error;
    double widest = 0;
    for (int i = 1; i < n; ++i) {
      const double renormalised = static_cast<double>(i) / n;
      EXPECT_LE(r.lower[i], renormalised) << i;
      EXPECT_GE(r.upper[i], renormalised) << i;
      // Expected time i (n - i) steps: the gain is of the order of 400 * 9e-10, not more.
      EXPECT_LE(r.defect[i], 2 * 9e-10 * i * (n - i)) << i;
      widest = std::max(widest, r.defect[i]);
    }
    EXPECT_GT(widest, 1e-8);
    EXPECT_GE(r.error_bound, widest);
  }
}

}  // namespace
}  // namespace hrisk::checker
