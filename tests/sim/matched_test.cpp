// Paired bootstrap over days and matched-safety interpolation, on cases with known answers.
#include "sim/matched.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace hrisk::sim {
namespace {

// A proximity-like sweep: impacts fall and halted time rises as the range grows.
const std::vector<SweepPoint> kSweep = {
    {0.4, 20, 0.01}, {0.8, 10, 0.02}, {1.2, 4, 0.05}, {1.6, 2, 0.09}};

TEST(MatchedInterpolation, IsLinearBetweenNeighboursAndExactAtThePoints) {
  EXPECT_DOUBLE_EQ(halted_at_impacts(kSweep, 15).halted_fraction, 0.015);
  EXPECT_DOUBLE_EQ(halted_at_impacts(kSweep, 7).halted_fraction, 0.035);
  EXPECT_DOUBLE_EQ(halted_at_impacts(kSweep, 3).halted_fraction, 0.07);
  EXPECT_DOUBLE_EQ(halted_at_impacts(kSweep, 10).halted_fraction, 0.02);
  EXPECT_DOUBLE_EQ(halted_at_impacts(kSweep, 20).halted_fraction, 0.01);
  EXPECT_DOUBLE_EQ(halted_at_impacts(kSweep, 2).halted_fraction, 0.09);
  EXPECT_EQ(halted_at_impacts(kSweep, 2).out_of_range, 0);
  // The order of the sweep's points does not matter.
  const std::vector<SweepPoint> shuffled = {kSweep[2], kSweep[0], kSweep[3], kSweep[1]};
  EXPECT_DOUBLE_EQ(halted_at_impacts(shuffled, 7).halted_fraction, 0.035);
}

TEST(MatchedInterpolation, OutsideTheSweepIsFlaggedNeverExtrapolated) {
  const auto above = halted_at_impacts(kSweep, 25);
  EXPECT_TRUE(std::isnan(above.halted_fraction));
  EXPECT_EQ(above.out_of_range, 1);
  const auto below = halted_at_impacts(kSweep, 1.5);
  EXPECT_TRUE(std::isnan(below.halted_fraction));
  EXPECT_EQ(below.out_of_range, -1);
  EXPECT_EQ(halted_at_impacts({}, 3).out_of_range, 0);
  EXPECT_TRUE(std::isnan(halted_at_impacts({}, 3).halted_fraction));
  // A single point only answers its own impact rate.
  const std::vector<SweepPoint> one = {{1, 5, 0.03}};
  EXPECT_DOUBLE_EQ(halted_at_impacts(one, 5).halted_fraction, 0.03);
  EXPECT_EQ(halted_at_impacts(one, 4.9).out_of_range, -1);
}

TEST(MatchedInterpolation, NoiseThatBreaksMonotonicityDropsTheDominatedPoints) {
  // 0.8 m let more impacts through than 0.4 m while halting more: dominated, dropped.
  const std::vector<SweepPoint> noisy = {
      {0.4, 20, 0.01}, {0.8, 22, 0.02}, {1.2, 4, 0.05}, {1.6, 2, 0.09}};
  const auto env = monotone_envelope(noisy);
  ASSERT_EQ(env.size(), 3u);
  EXPECT_EQ(env[0].knob, 0.4);
  EXPECT_EQ(env[1].knob, 1.2);
  EXPECT_EQ(env[2].knob, 1.6);
  // Between 20 and 4 impacts the line from (20, 0.01) to (4, 0.05).
  EXPECT_DOUBLE_EQ(halted_at_impacts(noisy, 12).halted_fraction, 0.03);
  EXPECT_EQ(halted_at_impacts(noisy, 21).out_of_range, 1);  // 22 was dominated
}

TEST(MatchedInterpolation, TiesKeepTheCheaperPoint) {
  // Equal impacts: the lower halted time is the baseline's best at that rate.
  const std::vector<SweepPoint> tied_impacts = {{1, 10, 0.02}, {2, 10, 0.03}, {3, 0, 0.08}};
  EXPECT_DOUBLE_EQ(halted_at_impacts(tied_impacts, 10).halted_fraction, 0.02);
  EXPECT_DOUBLE_EQ(halted_at_impacts(tied_impacts, 5).halted_fraction, 0.05);
  // Equal halted time: the one with fewer impacts; reaching 0 impacts is in range.
  const std::vector<SweepPoint> tied_halted = {{1, 10, 0.02}, {2, 6, 0.02}, {3, 0, 0.08}};
  EXPECT_EQ(monotone_envelope(tied_halted).size(), 2u);
  EXPECT_DOUBLE_EQ(halted_at_impacts(tied_halted, 3).halted_fraction, 0.05);
  EXPECT_DOUBLE_EQ(halted_at_impacts(tied_halted, 0).halted_fraction, 0.08);
  EXPECT_EQ(halted_at_impacts(tied_halted, 8).out_of_range, 1);
}

TEST(PairedBootstrap, AConstantDifferenceHasAZeroWidthInterval) {
  std::vector<double> a, b;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(10, 3);
  for (int d = 0; d < 20; ++d) {
    a.push_back(n(rng));
    b.push_back(a.back() - 1.25);
  }
  const auto s = paired_bootstrap(a, b);
  EXPECT_NEAR(s.mean_difference, 1.25, 1e-12);
  EXPECT_NEAR(s.difference.low, 1.25, 1e-12);
  EXPECT_NEAR(s.difference.high, 1.25, 1e-12);
  EXPECT_LT(s.a.low, s.mean_a);
  EXPECT_GT(s.a.high, s.mean_a);
}

TEST(PairedBootstrap, CoversTheTrueMeanDifferenceAtTheNominalRate) {
  // a_d ~ N(10, 5²), b_d = a_d − D_d with D_d ~ N(0.5, 1): the days vary much more than the
  // difference, so resampling a and b apart would widen the interval (and cover ~100 %).
  const int trials = 400, days = 50;
  int covered_difference = 0, covered_a = 0;
  double width = 0;
  for (int t = 0; t < trials; ++t) {
    std::mt19937_64 rng(1000 + t);
    std::normal_distribution<double> day(10, 5), diff(0.5, 1);
    std::vector<double> a, b;
    for (int d = 0; d < days; ++d) {
      a.push_back(day(rng));
      b.push_back(a.back() - diff(rng));
    }
    BootstrapOptions o;
    o.seed = 77 + t;
    o.replicates = 1000;
    const auto s = paired_bootstrap(a, b, o);
    covered_difference += s.difference.low <= 0.5 && 0.5 <= s.difference.high;
    covered_a += s.a.low <= 10 && 10 <= s.a.high;
    width += (s.difference.high - s.difference.low) / trials;
  }
  // 95 % nominal; the percentile bootstrap at n = 50 covers ~94 %. Binomial sd at 400 trials
  // is 1.1 %: the band is about ±4 sd around 0.94.
  EXPECT_GE(covered_difference, static_cast<int>(0.895 * trials));
  EXPECT_LE(covered_difference, static_cast<int>(0.985 * trials));
  EXPECT_GE(covered_a, static_cast<int>(0.895 * trials));
  EXPECT_LE(covered_a, static_cast<int>(0.985 * trials));
  // 2 × 1.96 σ/√n = 0.554 for σ = 1.
  EXPECT_NEAR(width, 0.554, 0.06);
}

TEST(PairedBootstrap, IsSeededAndRefusesUnpairedInput) {
  std::vector<double> a, b;
  for (int d = 0; d < 20; ++d) {
    a.push_back(std::sin(d) * 10);
    b.push_back(std::cos(d));
  }
  const auto x = paired_bootstrap(a, b), y = paired_bootstrap(a, b);
  EXPECT_EQ(x.difference.low, y.difference.low);
  EXPECT_EQ(x.difference.high, y.difference.high);
  BootstrapOptions other;
  other.seed = 2;
  EXPECT_NE(paired_bootstrap(a, b, other).difference.low, x.difference.low);
  EXPECT_THROW(paired_bootstrap(a, std::vector<double>{1, 2}), std::invalid_argument);
}

TEST(PercentileInterval, InterpolatesBetweenOrderStatisticsAndKeepsInfinities) {
  std::vector<double> r;
  for (int i = 0; i <= 100; ++i) r.push_back(i);
  const auto i = percentile_interval(r, 0.9);
  EXPECT_DOUBLE_EQ(i.low, 5);
  EXPECT_DOUBLE_EQ(i.high, 95);
  r.back() = INFINITY;
  r[99] = INFINITY;
  EXPECT_DOUBLE_EQ(percentile_interval(r, 0.9).high, 95);
  EXPECT_TRUE(std::isinf(percentile_interval(r, 0.99).high));
}

TEST(RatioOfMeans, AConstantRatioPerDayHasAZeroWidthInterval) {
  std::vector<double> a, b;
  for (int d = 0; d < 15; ++d) {
    b.push_back(1 + d % 4);
    a.push_back(0.25 * b.back());
  }
  const auto resamples = bootstrap_resamples(15, {});
  const auto r = ratio_of_means(a, b, resamples, 0.95);
  EXPECT_DOUBLE_EQ(r.ratio, 0.25);
  EXPECT_DOUBLE_EQ(r.ci.low, 0.25);
  EXPECT_DOUBLE_EQ(r.ci.high, 0.25);
  // Resampled apart, a's and b's means would not keep the ratio.
  a[0] = 5;
  const auto s = ratio_of_means(a, b, resamples, 0.95);
  EXPECT_LT(s.ci.low, s.ratio);
  EXPECT_GT(s.ci.high, s.ratio);
  EXPECT_TRUE(std::isnan(ratio_of_means(a, std::vector<double>(15, 0.0), resamples, 0.95).ratio));
}

/// Per-day values of a sweep built around a predictor: setting 1 lets exactly the predictor's
/// impacts through on every day and halts twice as long.
struct Coupled {
  std::vector<double> impacts, halted;
  std::vector<SweepDays> sweep{{0.5, {}, {}}, {1.0, {}, {}}, {1.5, {}, {}}};
  explicit Coupled(int days, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<int> count(0, 30);
    std::uniform_real_distribution<double> frac(0.05, 0.1);
    for (int d = 0; d < days; ++d) {
      impacts.push_back(count(rng));
      halted.push_back(frac(rng));
      const double i = impacts.back(), h = halted.back();
      push(0, i + 1, 2 * h - 0.05);
      push(1, i, 2 * h);
      push(2, i - 1, 2 * h + 0.1);
    }
  }
  void push(int s, double i, double h) {
    sweep[s].impacts.push_back(i);
    sweep[s].halted.push_back(h);
  }
};

TEST(MatchedRatio, ResamplesTheDaysOnceForPredictorAndBaseline) {
  // In every replicate the predictor's mean impacts equal setting 1's, so the ratio is 1/2
  // exactly; resampling the predictor and the baseline apart would spread it.
  const Coupled c(25, 3);
  const auto m = matched_ratio(c.impacts, c.halted, c.sweep, bootstrap_resamples(25, {}), 0.95);
  EXPECT_EQ(m.out_of_range, 0);
  EXPECT_NEAR(m.ratio, 0.5, 1e-12);
  EXPECT_NEAR(m.ratio_ci.low, 0.5, 1e-12);
  EXPECT_NEAR(m.ratio_ci.high, 0.5, 1e-12);
  EXPECT_NEAR(m.baseline_halted_fraction, 2 * m.halted_fraction, 1e-12);
  EXPECT_EQ(m.replicates_out_of_range, 0);
  EXPECT_LT(m.impacts_ci.low, m.impacts_per_day);
  EXPECT_GT(m.impacts_ci.high, m.impacts_per_day);
}

TEST(MatchedRatio, ATargetBeyondTheSweepHasNoRatio) {
  Coupled c(25, 4);
  for (auto& i : c.impacts) i += 5;  // more than the least protective setting on every day
  const auto m = matched_ratio(c.impacts, c.halted, c.sweep, bootstrap_resamples(25, {}), 0.95);
  EXPECT_EQ(m.out_of_range, 1);
  EXPECT_TRUE(std::isnan(m.ratio));
  EXPECT_TRUE(std::isnan(m.baseline_halted_fraction));
  EXPECT_TRUE(std::isnan(m.ratio_ci.low));
  EXPECT_TRUE(std::isnan(m.ratio_ci.high));
  EXPECT_EQ(m.replicates_out_of_range, 1);
  EXPECT_THROW(matched_ratio(std::vector<double>{1}, std::vector<double>{0.1}, c.sweep, {}, 0.95),
               std::invalid_argument);
}

TEST(WilsonInterval, MatchesTheClosedForm) {
  // 3 of 10 at 95 %: [0.1078, 0.6032] (Brown, Cai & DasGupta 2001, Table-style check).
  const auto i = wilson_interval(3, 10);
  EXPECT_NEAR(i.low, 0.10779, 1e-5);
  EXPECT_NEAR(i.high, 0.60322, 1e-5);
  const auto zero = wilson_interval(0, 100);
  EXPECT_EQ(zero.low, 0);
  EXPECT_EQ(wilson_interval(7, 7).high, 1);
  EXPECT_NEAR(zero.high, 0.036995, 1e-5);
  EXPECT_EQ(wilson_interval(0, 0).high, 1);
}

}  // namespace
}  // namespace hrisk::sim
