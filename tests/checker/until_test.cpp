#include "checker/until.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace hrisk::checker
