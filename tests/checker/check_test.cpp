#include "checker/check.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/chains.hpp"
#include "tests/support/check_text.hpp"

namespace hrisk::checker {
namespace {

using testing::check_text;

TEST(Check, EveryOperatorOnTheDie) {
  auto die = testing::knuth_yao_die();
  EXPECT_NEAR(check_text("P=? [ F \"six\" ]", die).value, 1.0 / 6, 1e-15);
  EXPECT_NEAR(check_text("P=? [ true U \"six\" ]", die).value, 1.0 / 6, 1e-15);
  EXPECT_DOUBLE_EQ(check_text("P=? [ F<=3 \"six\" ]", die).value, 1.0 / 8);
  EXPECT_DOUBLE_EQ(check_text("P=? [ F<4 \"six\" ]", die).value, 1.0 / 8);
  EXPECT_DOUBLE_EQ(check_text("P=? [ F<3 \"six\" ]", die).value, 0.0);
  EXPECT_DOUBLE_EQ(check_text("P=? [ F<=5 d=6 ]", die).value, 5.0 / 32);
  EXPECT_DOUBLE_EQ(check_text("P=? [ F[4,5] d=6 ]", die).value, 5.0 / 32);  // absorbing
  EXPECT_DOUBLE_EQ(check_text("P=? [ !\"six\" U[4,5] \"six\" ]", die).value, 1.0 / 32);
  // U>=k and U>k: six reached at step >= 4 while not six before: (1/6 - 1/8).
  EXPECT_NEAR(check_text("P=? [ !\"six\" U>=4 \"six\" ]", die).value, 1.0 / 6 - 1.0 / 8, 1e-15);
  EXPECT_NEAR(check_text("P=? [ !\"six\" U>3 \"six\" ]", die).value, 1.0 / 6 - 1.0 / 8, 1e-15);
  EXPECT_NEAR(check_text("P=? [ F>=3 \"six\" ]", die).value, 1.0 / 6, 1e-15);
  EXPECT_DOUBLE_EQ(check_text("P=? [ G<=3 !\"done\" ]", die).value, 0.25);
  EXPECT_NEAR(check_text("P=? [ G !\"six\" ]", die).value, 5.0 / 6, 1e-15);
  EXPECT_DOUBLE_EQ(check_text("P=? [ X s=2 ]", die).value, 0.5);
  EXPECT_EQ(check_text("P=? [ s=1 | s=2 U d>0 ]", die).value, 0.0);  // 0 is neither
  EXPECT_DOUBLE_EQ(check_text("filter(avg, d, \"done\")", die).value, 3.5);
  EXPECT_DOUBLE_EQ(check_text("filter(max, d, true)", die).value, 6);
  EXPECT_DOUBLE_EQ(check_text("filter(sum, d, \"done\")", die).value, 21);
  EXPECT_DOUBLE_EQ(check_text("filter(count, d>3, true)", die).value, 3);
  EXPECT_DOUBLE_EQ(check_text("filter(min, P=? [ F \"six\" ], s<=6)", die).value, 0);
  EXPECT_EQ(check_text("filter(forall, P>=0 [ F \"six\" ], true)", die).value, 1);
  EXPECT_EQ(check_text("filter(exists, P>0.5 [ F \"six\" ], true)", die).value, 1);
  EXPECT_EQ(check_text("filter(state, d, s=7 & d=2)", die).value, 2);
  EXPECT_DOUBLE_EQ(check_text("filter(first, P=? [ F \"six\" ], s=6)", die).value, 2.0 / 3);
  EXPECT_DOUBLE_EQ(check_text("max(2, abs(-3), min(5, 4))", die).value, 4);
}

TEST(Check, FilterErrorsAreResultsNotCrashes) {
  auto die = testing::knuth_yao_die();
  EXPECT_EQ(check_text("filter(state, d, \"done\")", die).error,
            "filter(state, ...) needs exactly one state, but its state formula holds in 6");
  EXPECT_EQ(check_text("filter(min, d, false)", die).error,
            "the filter's state formula holds in no state");
}

TEST(Check, NestedProbabilityOperator) {
  auto die = testing::knuth_yao_die();
  // States from which six is likely within 2 steps: 6 (1/2) and 12 (1). P>0.4 holds in {6, 12};
  // from 0 they are reached in F<=2 only via 0 -> 2 -> 6: 1/4.
  EXPECT_DOUBLE_EQ(check_text("P=? [ F<=2 P>0.4 [ F<=2 \"six\" ] ]", die).value, 0.25);
}

TEST(Check, BoundedThresholdRunsForwardWithEarlyExit) {
  auto die = testing::knuth_yao_die();
  auto r = check_text("P>=0.1 [ F<=50 \"six\" ]", die);
  EXPECT_EQ(r.method, "bounded-forward");
  EXPECT_TRUE(r.boolean);
  EXPECT_EQ(r.value, 1);
  EXPECT_TRUE(r.stopped_early);
  EXPECT_EQ(r.steps, 3u);  // 1/8 >= 0.1 is known after 3 steps
  CheckOptions backward;
  backward.allow_forward = false;
  auto b = check_text("P>=0.1 [ F<=50 \"six\" ]", die, nullptr, backward);
  EXPECT_EQ(b.method, "bounded-backward");
  EXPECT_EQ(b.value, 1);
  // G through the complement, decided both ways.
  EXPECT_EQ(check_text("P>0.9 [ G<=50 !\"six\" ]", die).value, 0);  // P(G) -> 5/6
  EXPECT_EQ(check_text("P>0.8 [ G<=50 !\"six\" ]", die).value, 1);
  auto g = check_text("P<0.5 [ G<=2 !\"done\" ]", die);
  EXPECT_EQ(g.value, 0);  // P(G<=2 !done) = 1
  EXPECT_EQ(*g.probability, 1.0);
}

TEST(Check, SeveralInitialStatesGiveARange) {
  models::DtmcBuilder b(3);
  b.add_transition(0, 2, 0.25);
  b.add_transition(0, 0, 0.75);
  b.add_transition(1, 2, 1.0);
  b.add_transition(2, 2, 1.0);
  b.set_label("goal", {false, false, true});
  b.set_initial_states({0, 1});
  auto m = testing::build(std::move(b));
  auto r = check_text("P=? [ X \"goal\" ]", m);
  ASSERT_TRUE(r.range);
  EXPECT_EQ(r.range->first, 0.25);
  EXPECT_EQ(r.range->second, 1.0);
  auto verdict = check_text("P>=0.5 [ X \"goal\" ]", m);
  EXPECT_EQ(verdict.value, 0);  // must hold in every initial state
  EXPECT_EQ(*verdict.probability, 0.25);
  EXPECT_DOUBLE_EQ(check_text("filter(avg, P=? [ X \"goal\" ], \"init\")", m).value, 0.625);
}

/// A synthetic environment on a ring 0 -> 1 -> 2 -> 3 -> 0 (deterministic): the atom `here`
/// holds in state (t + 1) mod 4 at step t (a label moving one state per step), and `dist` is
/// the ring distance from the state to that moving state.
class MovingTarget : public models::Environment {
 public:
  std::vector<models::AtomInfo> atoms() const override { return {{"here", true}, {"dist", false}}; }
  void evaluate(std::size_t atom, std::size_t step, std::span<double> values) const override {
    const std::size_t target = (step + 1) % 4;
    for (std::size_t s = 0; s < values.size(); ++s) {
      const std::size_t d = (target + 4 - s) % 4;
      values[s] = atom == 0 ? (s == target) : static_cast<double>(std::min(d, 4 - d));
    }
  }
};

models::Dtmc lazy_ring() {
  // Moves on with probability 1/2, stays with 1/2.
  models::DtmcBuilder b(4);
  for (int s = 0; s < 4; ++s) {
    b.add_transition(s, s, 0.5);
    b.add_transition(s, (s + 1) % 4, 0.5);
  }
  return testing::build(std::move(b));
}

TEST(Check, TimeVaryingTargetsByHand) {
  auto ring = lazy_ring();
  MovingTarget env;
  // From 0 the walker is at w <= t at step t; the target (t + 1) mod 4 runs ahead and first
  // comes round to w = 0 at t = 3: met iff the walker stayed three times, 1/8.
  EXPECT_EQ(check_text("P=? [ F<=2 here ]", ring, &env).value, 0.0);
  EXPECT_DOUBLE_EQ(check_text("P=? [ F<=3 here ]", ring, &env).value, 0.125);
  EXPECT_EQ(check_text("P>=0.1 [ F<=3 here ]", ring, &env).value, 1.0);
  EXPECT_EQ(check_text("P>=0.2 [ F<=3 here ]", ring, &env).value, 0.0);
  // dist <= 1 at step t: from 0, the walker at w in {0..t}, target t+1: d = t+1-w (mod ring).
  // t=0: d(0,1) = 1 -> holds immediately.
  EXPECT_EQ(check_text("P=? [ F<=3 dist<=1 ]", ring, &env).value, 1.0);
  // dist = 0 | dist >= 2 first ... G<=2 dist>=1: the target is never reached, so 1.
  EXPECT_EQ(check_text("P=? [ G<=2 dist>=1 ]", ring, &env).value, 1.0);
  // X: at step 1 the target is 2; from 0 the walker is at 1 or 0: dist 1 or 2.
  EXPECT_DOUBLE_EQ(check_text("P=? [ X dist=2 ]", ring, &env).value, 0.5);
  // dist=2 within 2 steps: t=0 d=1; t=1 walker {0,1} target 2: d=2 w.p. 1/2;
  // t=2 (if moved at t=1: walker {1,2}, target 3, d = 2 or 1) -> from w=1 (stayed) d=2.
  // P = 1/2 + 1/2 * 1/2 = 3/4.
  EXPECT_DOUBLE_EQ(check_text("P=? [ F<=2 dist=2 ]", ring, &env).value, 0.75);
  EXPECT_DOUBLE_EQ(check_text("P>=0.7 [ F<=2 dist=2 ]", ring, &env).value, 1.0);
}

TEST(Check, UnboundedOperatorOverTimeVaryingAtomIsAnError) {
  auto ring = lazy_ring();
  MovingTarget env;
  EXPECT_EQ(check_text("P=? [ F here ]", ring, &env).error,
            "an unbounded temporal operator needs static labels: bound it by the horizon (e.g. "
            "F<=m) to use time-varying atoms");
}

TEST(Check, StepBoundsAtTheEndOfTheIntegersNeitherOverflowNorHang) {
  auto die = testing::knuth_yao_die();
  // k + 1 used to overflow to a negative lower bound (the answer was 1).
  EXPECT_EQ(check_text("P=? [ F>9223372036854775807 \"init\" ]", die).value, 0.0);
  // The products after the unbounded solve stop at a fixed point: a 2^63 lower bound is quick.
  auto r = check_text("P=? [ F>=9223372036854775807 \"six\" ]", die);
  EXPECT_EQ(r.error, "");
  EXPECT_NEAR(r.value, 1.0 / 6, 1e-15);
  EXPECT_LT(r.iterations, 2000u);
}

TEST(Check, AStepBoundBeyondTheWorkLimitIsRefusedWithTheLimit) {
  // A fair gambler's ruin on 0..400 converges too slowly to reach a fixed point in 1000 steps.
  auto chain = testing::gamblers_ruin(400, 0.5, 200);
  CheckOptions options;
  options.max_work = 1;  // the floor: 1000 products
  auto r = check_text("P=? [ F>=5000 \"rich\" ]", chain, nullptr, options);
  EXPECT_EQ(r.error,
            "a step bound of 5000 needs more than 1000 matrix-vector products on this model (800 "
            "transitions) and no fixed point ended them sooner; raise --max-work (now 1 matrix "
            "entries) if that is meant");
}

const char* const kFlips = "rewards \"flips\" !\"done\" : 1; endrewards\n";

// Issue 26's step bounds on the die, each of which ran for hours: the values stop changing,
// the iteration stops there (the iterations reported prove it, no clock needed) and the
// answer is the limit's.
TEST(Check, StepBoundsAtTheEndOfTheIntegersEndAtAFixedPoint) {
  auto die = testing::knuth_yao_die();
  auto expect = [&](const std::string& text, double value, std::size_t most) {
    SCOPED_TRACE(text);
    const auto r = check_text(text, die);
    EXPECT_EQ(r.error, "");
    EXPECT_NEAR(r.value, value, 1e-15);
    EXPECT_LE(r.iterations, most);
    return r;
  };
  expect("P=? [ F<=9223372036854775807 \"six\" ]", 1.0 / 6, 200);
  expect("P=? [ G<=10000000000000 !\"six\" ]", 5.0 / 6, 200);
  expect("P=? [ F[9223372036854775806, 9223372036854775807] \"six\" ]", 1.0 / 6, 400);
  // (The probability of not yet six decays to 0 through the subnormals: some 1,100 products.)
  expect("P=? [ !\"six\" U[9223372036854775806, 9223372036854775807] \"six\" ]", 0.0, 1200);
  expect(std::string(kFlips) + "R=? [ C<=9223372036854775807 ]", 11.0 / 3, 300);
  // (1/4)^(k/3) reaches 0 (below the smallest subnormal) after some 1,100 products.
  expect(std::string(kFlips) + "R=? [ I=9223372036854775807 ]", 0.0, 2000);
  // A top-level bound beyond the limit goes backward (the forward path has no fixed point).
  const auto r = check_text("P>=0.1 [ F<=9223372036854775807 \"six\" ]", die);
  EXPECT_EQ(r.value, 1.0);
  EXPECT_EQ(r.method, "bounded-backward");
  EXPECT_NEAR(*r.probability, 1.0 / 6, 1e-15);
}

// Where both are feasible, the fixed point's answer is the full iteration's, bit for bit:
// the die's values are constant from some 60 products on.
TEST(Check, TheFixedPointGivesTheFullIterationsValue) {
  auto die = testing::knuth_yao_die();
  for (const char* bound : {"F<=", "G<="}) {
    const std::string op = std::string(bound) == "F<=" ? "\"six\" ]" : "!\"six\" ]";
    const auto at_200 = check_text("P=? [ " + std::string(bound) + "200 " + op, die);
    const auto at_big = check_text("P=? [ " + std::string(bound) + "1000000000 " + op, die);
    EXPECT_EQ(at_200.values, at_big.values) << bound;
    EXPECT_EQ(at_200.iterations, at_big.iterations) << bound;
    EXPECT_LT(at_200.iterations, 200u) << bound;
  }
  const auto c_200 = check_text(std::string(kFlips) + "R=? [ C<=200 ]", die);
  const auto c_big = check_text(std::string(kFlips) + "R=? [ C<=1000000000 ]", die);
  EXPECT_EQ(c_200.values, c_big.values);
  EXPECT_LT(c_200.iterations, 200u);
}

// --max-work bounds every step-bounded operator: on a chain whose values keep changing for
// longer than the 1000 products of the floor, each is refused with the one message.
TEST(Check, MaxWorkBoundsEveryStepBoundedOperator) {
  auto chain = testing::gamblers_ruin(400, 0.5, 200);
  CheckOptions options;
  options.max_work = 1;
  auto message = [](const std::string& bound) {
    return "a step bound of " + bound +
           " needs more than 1000 matrix-vector products on this model (800 transitions) and "
           "no fixed point ended them sooner; raise --max-work (now 1 matrix entries) if that "
           "is meant";
  };
  const std::string rewards = "rewards \"r\" \"rich\" : 1; endrewards\n";
  for (const auto& [text, bound] : std::vector<std::pair<std::string, std::string>>{
           {"P=? [ F<=1000000 \"rich\" ]", "1000000"},
           {"P>=0.5 [ F<=1000000 \"rich\" ]", "1000000"},
           {"P=? [ G<=5000 !\"rich\" ]", "5000"},
           {"P=? [ F[10, 5000] \"rich\" ]", "5000"},
           {"P=? [ F>=5000 \"rich\" ]", "5000"},
           {rewards + "R=? [ C<=5000 ]", "5000"},
           {rewards + "R=? [ I=5000 ]", "5000"},
       }) {
    SCOPED_TRACE(text);
    EXPECT_EQ(check_text(text, chain, nullptr, options).error, message(bound));
  }
  // Within the limit they answer.
  EXPECT_EQ(check_text("P=? [ F<=1000 \"rich\" ]", chain, nullptr, options).error, "");
  EXPECT_EQ(check_text(rewards + "R=? [ C<=1000 ]", chain, nullptr, options).error, "");
}

// Time-varying sets are computed per step up to the bound, and a fixed point counts only
// where they stop changing: beyond the limit the bound is refused before any is allocated.
TEST(Check, ATimeVaryingBoundBeyondTheLimitIsRefusedAtOnce) {
  auto ring = lazy_ring();
  MovingTarget env;
  CheckOptions options;
  options.max_work = 1;
  EXPECT_EQ(check_text("P=? [ F<=9223372036854775807 here ]", ring, &env, options).error,
            "a step bound of 9223372036854775807 needs more than 1000 matrix-vector products on "
            "this model (8 transitions) and no fixed point ended them sooner; raise --max-work "
            "(now 1 matrix entries) if that is meant");
  EXPECT_NE(
      check_text("rewards \"d\" true : dist; endrewards\nR=? [ C<=5000 ]", ring, &env, options)
          .error.find("a step bound of 5000 needs more than 1000"),
      std::string::npos);
  EXPECT_EQ(check_text("P=? [ F<=1000 here ]", ring, &env, options).error, "");
}

// U[a, inf)'s further products run over every phi row, not only the linear system's: a prob1
// state whose row sums to 1 - 8e-10 (inside the tolerance) moves the value, and the certificate
// must hold it (review of the certificate widening).
models::Dtmc defective_prob1(double to_goal) {
  models::DtmcBuilder b(4);
  b.add_transition(0, 0, 0.5);  // unknown: the linear system's
  b.add_transition(0, 1, 0.25);
  b.add_transition(0, 3, 0.25);
  b.add_transition(1, 2, to_goal);  // prob1, its row short of 1 by 1 - to_goal
  b.add_transition(2, 2, 1.0);      // goal
  b.add_transition(3, 3, 1.0);      // trap
  b.set_label("goal", {false, false, true, false});
  return testing::build(std::move(b));
}

TEST(Check, TheStepsOfUFromAHoldEveryRowsDefect) {
  const auto loaded = defective_prob1(1 - 8e-10);
  const auto renormalised = defective_prob1(1.0);
  for (const char* text : {"P=? [ true U>=3 \"goal\" ]", "P=? [ true U>=40 \"goal\" ]"}) {
    const auto a = check_text(text, loaded);
    const auto b = check_text(text, renormalised);
    ASSERT_TRUE(a.error.empty()) << a.error;
    ASSERT_TRUE(a.error_bound) << text;
    EXPECT_GT(std::abs(a.value - b.value), 1e-11) << text;  // the defect shows
    EXPECT_GE(*a.error_bound, std::abs(a.value - b.value)) << text;
  }
}

}  // namespace
}  // namespace hrisk::checker
