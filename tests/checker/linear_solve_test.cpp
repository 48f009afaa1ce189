#include "checker/linear_solve.hpp"

#include <random>

#include <gtest/gtest.h>

#include "checker/detail/graph.hpp"
#include "checker/until.hpp"
#include "tests/support/chains.hpp"

namespace hrisk::checker {
namespace {

/// A random DTMC: each state has 1-4 successors, mostly near it (so there are many small
/// components and some large ones), a few absorbing states labelled "goal" and "bad".
models::Dtmc random_chain(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  models::DtmcBuilder b(n);
  models::StateSet goal(n, false), bad(n, false);
  for (std::size_t s = 0; s < n; ++s) {
    if (rng() % 17 == 0) {
      b.add_transition(s, s, 1.0);
      (rng() % 2 ? goal : bad)[s] = true;
      continue;
    }
    const int k = 1 + static_cast<int>(rng() % 4);
    std::vector<std::size_t> targets;
    for (int i = 0; i < k; ++i) {
      const long offset = static_cast<long>(rng() % 9) - 3;  // mostly forward
      const long t = std::clamp<long>(static_cast<long>(s) + offset, 0, static_cast<long>(n) - 1);
      if (std::find(targets.begin(), targets.end(), static_cast<std::size_t>(t)) == targets.end())
        targets.push_back(static_cast<std::size_t>(t));
    }
    for (auto t : targets) b.add_transition(s, t, 1.0 / static_cast<double>(targets.size()));
  }
  b.set_label("goal", goal);
  b.set_label("bad", bad);
  return testing::build(std::move(b));
}

TEST(StronglyConnected, ComponentsComeAfterTheComponentsTheyReach) {
  auto chain = random_chain(400, 7);
  const auto n = chain.num_states();
  std::vector<int> states(n), local(n);
  for (std::size_t s = 0; s < n; ++s) states[s] = local[s] = static_cast<int>(s);
  auto c = detail::strongly_connected(chain.transitions(), states, local);
  ASSERT_EQ(c.members.size(), n);
  std::size_t nontrivial = 0;
  for (std::size_t k = 0; k < c.count(); ++k) nontrivial += c.start[k + 1] - c.start[k] > 1;
  EXPECT_GT(nontrivial, 3u);  // the test chain has real components
  const auto& P = chain.transitions();
  for (std::size_t s = 0; s < n; ++s)
    for (models::TransitionMatrix::InnerIterator it(P, static_cast<Eigen::Index>(s)); it; ++it)
      EXPECT_LE(c.of[static_cast<std::size_t>(it.col())], c.of[s])
          << s << " -> " << it.col() << " goes to a later component";
  // Each component is strongly connected: within one, every state reaches every other.
  // (Checked on the largest by a search restricted to it.)
  std::size_t big = 0;
  for (std::size_t k = 1; k < c.count(); ++k)
    if (c.start[k + 1] - c.start[k] > c.start[big + 1] - c.start[big]) big = k;
  const int root = c.members[static_cast<std::size_t>(c.start[big])];
  std::vector<bool> seen(n, false);
  std::vector<int> stack{root};
  seen[static_cast<std::size_t>(root)] = true;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (models::TransitionMatrix::InnerIterator it(P, v); it; ++it) {
      const auto w = static_cast<std::size_t>(it.col());
      if (!seen[w] && c.of[w] == static_cast<int>(big)) {
        seen[w] = true;
        stack.push_back(static_cast<int>(w));
      }
    }
  }
  for (int k = c.start[big]; k < c.start[big + 1]; ++k)
    EXPECT_TRUE(seen[static_cast<std::size_t>(c.members[static_cast<std::size_t>(k)])]);
}

TEST(LinearSolve, EveryMethodAgreesWithTheDirectSolutionOnRandomChains) {
  using Method = SolverOptions::Method;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    auto chain = random_chain(600, seed);
    models::StateSet phi = models::set_not(*chain.find_label("bad"));
    const auto& goal = *chain.find_label("goal");
    SolverOptions exact;
    exact.method = Method::umfpack;
    auto reference = until(chain.transitions(), phi, goal, exact);
    ASSERT_TRUE(reference.error.empty()) << reference.error;
    ASSERT_GT(reference.maybe, 100u);
    for (auto method : {Method::automatic, Method::gauss_seidel, Method::jacobi}) {
      SolverOptions options;
      options.method = method;
      options.epsilon = 1e-11;
      auto r = until(chain.transitions(), phi, goal, options);
      ASSERT_TRUE(r.error.empty()) << r.error;
      EXPECT_LE(r.error_bound, 1e-11);
      for (std::size_t s = 0; s < chain.num_states(); ++s) {
        EXPECT_NEAR(r.values[s], reference.values[s], 1e-11) << "seed " << seed << " state " << s;
        EXPECT_LE(r.lower[s], reference.values[s] + 1e-14);
        EXPECT_GE(r.upper[s], reference.values[s] - 1e-14);
      }
    }
  }
}

TEST(LinearSolve, ARewardSystemGetsAnUpperBoundWithoutAnyAPrioriOne) {
  // Expected steps of the gambler's ruin with p = 1/2 from i: i (n - i). Values go far above 1,
  // so a probability-style upper start (1) would be wrong; the certificate needs none.
  const int n = 40;
  auto chain = testing::gamblers_ruin(n, 0.5, n / 2);
  LinearSystem system{&chain.transitions(), {}, std::vector<int>(n + 1, -1), {}};
  for (int s = 1; s < n; ++s) {
    system.local[static_cast<std::size_t>(s)] = static_cast<int>(system.states.size());
    system.states.push_back(s);
    system.b.push_back(1.0);
  }
  for (auto method : {SolverOptions::Method::umfpack, SolverOptions::Method::gauss_seidel}) {
    SolverOptions options;
    options.method = method;
    options.epsilon = 1e-8;
    auto r = solve(system, options);
    ASSERT_TRUE(r.error.empty()) << r.error;
    for (int s = 1; s < n; ++s) {
      const double exact = static_cast<double>(s) * (n - s);
      const auto u = static_cast<std::size_t>(s - 1);
      EXPECT_LE(r.lower[u], exact * (1 + 1e-14)) << s;
      EXPECT_GE(r.upper[u], exact * (1 - 1e-14)) << s;
      EXPECT_NEAR(r.x[u], exact, 1e-8) << s;
    }
    EXPECT_LE(r.error_bound, 1e-8);
  }
}

}  // namespace
}  // namespace hrisk::checker
