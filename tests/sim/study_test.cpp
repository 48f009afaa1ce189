// The study: the parallel loop, the paper's proximity range, paired days, calibration bins.
#include "sim/study.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "base/parallel_for.hpp"
#include "sim/policies.hpp"
#include "tests/sim/sim_test_support.hpp"

namespace hrisk::sim {
namespace {

using base::parallel_for;

TEST(ParallelFor, VisitsEveryIndexOnceAndPassesTheWorkersExceptionToTheCaller) {
  std::vector<std::atomic<int>> seen(1000);
  parallel_for(seen.size(), 4, [&](std::size_t i) { ++seen[i]; });
  for (const auto& s : seen) EXPECT_EQ(s.load(), 1);
  EXPECT_THROW(parallel_for(100, 4,
                            [](std::size_t i) {
                              if (i == 37) throw std::runtime_error("day 37");
                            }),
               std::runtime_error);
  try {
    parallel_for(10, 3, [](std::size_t i) {
      if (i == 5) throw std::invalid_argument("five");
    });
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "five");
  }
  parallel_for(0, 2, [](std::size_t) { ADD_FAILURE(); });
}

TEST(ParallelFor, ReportsProgressOncePerItemInOrderOfCompletion) {
  std::vector<std::size_t> done;
  parallel_for(
      50, 3, [](std::size_t) {},
      [&](std::size_t d, std::size_t total) {
        EXPECT_EQ(total, 50u);
        done.push_back(d);
      });
  ASSERT_EQ(done.size(), 50u);
  for (std::size_t i = 0; i < done.size(); ++i) EXPECT_EQ(done[i], i + 1);
}

TEST(PolicySettings, InTheStudysOrderWithTheirLabels) {
  const std::vector<double> ranges{1.0, 2.25}, speeds{1.6}, thetas{0.01};
  const auto s = policy_settings(ranges, speeds, true, thetas);
  std::vector<std::string> labels;
  for (const auto& x : s) labels.push_back(x.label());
  EXPECT_EQ(labels, (std::vector<std::string>{"none", "proximity@1m", "proximity@2.25m",
                                              "iso_ssm@1.6mps", "iso_ssm_measured", "hrisk@0.01"}));
  EXPECT_EQ(s.back().family(), "hrisk");
  EXPECT_EQ(s[1].family(), "proximity");
}

TEST(CoveredDistance, IsTheQuantileOverEveryWindowWithInterpolatedEnds) {
  // Walking along x at 1 m/s, sampled every 0.5 s: every 0.75 s window covers 0.75 m.
  SourcePath steady{"steady", {}};
  for (int j = 0; j <= 10; ++j) steady.points.emplace_back(0.5 * j, 0);
  EXPECT_NEAR(covered_distance_quantile({&steady, 1}, 0.5, 0.75, 0.999), 0.75, 1e-12);
  // Speeds 1 m/s then 3 m/s (samples 1 s apart), windows of 1 s: 5 windows of 1 m and 5 of
  // 3 m. The median is between the order statistics 4 and 5: (1 + 3) / 2; the max is 3.
  SourcePath two{"two", {}};
  for (int j = 0; j <= 5; ++j) two.points.emplace_back(j, 0);
  for (int j = 1; j <= 5; ++j) two.points.emplace_back(5 + 3 * j, 0);
  EXPECT_NEAR(covered_distance_quantile({&two, 1}, 1, 1, 0.5), 2, 1e-12);
  EXPECT_NEAR(covered_distance_quantile({&two, 1}, 1, 1, 1), 3, 1e-12);
  // 1.5-s windows end between samples: from 1.5 m (at 1 m/s) to 4.5 m (at 3 m/s).
  EXPECT_NEAR(covered_distance_quantile({&two, 1}, 1, 1.5, 0), 1.5, 1e-12);
  EXPECT_NEAR(covered_distance_quantile({&two, 1}, 1, 1.5, 1), 4.5, 1e-12);
  const SourcePath short_path{"short", {{0, 0}, {1, 0}}};
  EXPECT_EQ(covered_distance_quantile({&short_path, 1}, 1, 2, 0.5), 0);
}

TEST(CalibrationBins, CountTheImpactsThatFollowAGoWithinTheHorizon) {
  auto bins = calibration_bins(1);
  ASSERT_EQ(bins.size(), 7u);
  EXPECT_EQ(bins[0].low, 0);
  EXPECT_DOUBLE_EQ(bins[0].high, 1e-6);
  EXPECT_DOUBLE_EQ(bins[6].low, 0.1);
  EXPECT_EQ(bins[6].high, 1);
  auto go = [](std::size_t step, std::size_t op, double bad, double upper) {
    Decision d;
    d.step = step;
    d.operator_id = op;
    d.bad = bad;
    d.upper = upper;
    d.halt = false;
    return d;
  };
  std::vector<Decision> decisions = {
      go(10, 1, 0.0, 0.0),    // bin 0; operator 1 impacted at step 12: within 3 steps
      go(10, 2, 0.01, 0.02),  // bin 5; operator 2 impacted at step 13: too late
      go(20, 3, 0.1, 0.5),    // bin 6; operator 3 impacted at 20, the robot not moving
      go(30, 4, 0.5, 1.0),    // bin 6; impacted at 32
  };
  auto impact = [](std::size_t op, std::size_t step, bool moving) {
    ImpactEvent e;
    e.operator_id = op;
    e.step = step;
    e.moving = moving;
    return e;
  };
  const std::vector<ImpactEvent> impacts = {impact(1, 12, true), impact(2, 13, true),
                                            impact(3, 20, false), impact(4, 32, true)};
  // The counterfactual outcomes (what each GO committed to, on the true paths): the first
  // and the last were wrong.
  decisions[0].committed_impact = true;
  decisions[3].committed_impact = true;
  add_to_calibration(bins, decisions, impacts, 3);
  finish_calibration(bins);
  EXPECT_EQ(bins[0].decisions, 1u);
  EXPECT_EQ(bins[0].impacts, 1u);
  EXPECT_EQ(bins[0].realized_impacts, 1u);
  EXPECT_EQ(bins[5].decisions, 1u);
  EXPECT_EQ(bins[5].impacts, 0u);
  EXPECT_EQ(bins[5].realized_impacts, 0u);
  EXPECT_EQ(bins[6].decisions, 2u);
  EXPECT_EQ(bins[6].impacts, 1u);
  EXPECT_EQ(bins[6].realized_impacts, 1u);
  EXPECT_DOUBLE_EQ(bins[6].observed(), 0.5);
  EXPECT_DOUBLE_EQ(bins[6].sum_upper, 1.5);
  EXPECT_NEAR(bins[6].observed_ci.low, 0.0945, 1e-4);  // Wilson 1 of 2
  EXPECT_TRUE(std::isnan(bins[3].observed()));
}

/// A short study on the bundled cell with a synthetic abstraction.
struct SmallStudy {
  workcell::Scenario scenario = testing::shoe_cell();
  testing::JitterKernel kernel{0.02, 20, scenario.dx, scenario.dt};
  std::vector<SourcePath> paths;
  StudyCell cell;
  StudyOptions options;

  SmallStudy() {
    for (int n = 0; n < 4; ++n) {
      SourcePath p{"walk#" + std::to_string(n), {}};
      for (int j = 0; j <= 40; ++j)
        p.points.emplace_back(0.33 * (0.8 + 0.2 * n) * j, 0.3 * std::sin(0.2 * j + n));
      paths.push_back(p);
    }
    cell.scenario = &scenario;
    cell.transitions = &kernel;
    cell.predictor = workcell::predictor_options(scenario);
    cell.ssm.stopping_time = scenario.stop_time;
    const std::vector<double> ranges{0.8, 1.6}, speeds{0.8, 1.6}, thetas{0.05};
    options.settings = policy_settings(ranges, speeds, false, thetas);
    options.fast_shares = {0.2};
    options.days = 3;
    options.hours = 0.1;
    options.threads = 2;
    options.operators.arrivals_per_hour = 120;
    options.day = day_options(scenario, 0);
  }
};

TEST(Study, DaysArePairedAcrossSettingsAndDifferBetweenDays) {
  SmallStudy s;
  const auto r = run_study(s.cell, s.paths, s.options);
  ASSERT_EQ(r.runs.size(), 3u * s.options.settings.size());
  ASSERT_EQ(r.operators.size(), 3u);
  EXPECT_EQ(r.steps, 1091u);
  // The same operators every setting (tracked steps do not depend on the policy) and another
  // day another schedule.
  for (std::size_t d = 0; d < r.days; ++d)
    for (std::size_t p = 0; p < r.settings.size(); ++p)
      EXPECT_EQ(r.run(0, p, d).outcome.tracked_steps, r.run(0, 0, d).outcome.tracked_steps);
  ASSERT_FALSE(r.operators[0].empty());
  ASSERT_FALSE(r.operators[1].empty());
  EXPECT_NE(r.operators[0].front().enter_step, r.operators[1].front().enter_step);
  // Day 0 is the single day of `seed`: the operators of schedule_operators(seed + 1).
  const auto day0 = schedule_operators(s.paths, s.scenario, r.steps, s.options.operators, 2);
  ASSERT_EQ(day0.size(), r.operators[0].size());
  EXPECT_EQ(day0.back().enter_step, r.operators[0].back().enter_step);
  // None never halts; the settings run in order; the trace is kept for share 0, day 0 only.
  EXPECT_EQ(r.run(0, 0, 1).outcome.halted_steps, 0u);
  EXPECT_EQ(r.run(0, 1, 0).outcome.policy, "proximity");
  EXPECT_EQ(r.run(0, 0, 0).halted.size(), r.steps);
  EXPECT_TRUE(r.run(0, 0, 1).halted.empty());
  const auto& predictor = r.run(0, r.settings.size() - 1, 0);
  EXPECT_FALSE(predictor.latencies_us.empty());
  // Calibration keeps the GO decisions at steps the robot was commanded to run on.
  ASSERT_FALSE(predictor.decisions.empty());
  EXPECT_LT(predictor.decisions.size(), predictor.latencies_us.size());
  for (const auto& d : predictor.decisions) {
    EXPECT_FALSE(d.halt);
    EXPECT_LT(d.upper, 0.05);
    ASSERT_LT(d.step, predictor.halted.size());
    EXPECT_EQ(predictor.halted[d.step], 0) << d.step;
  }
  // The same study again, on one thread: identical.
  s.options.threads = 1;
  const auto again = run_study(s.cell, s.paths, s.options);
  for (std::size_t i = 0; i < r.runs.size(); ++i) {
    EXPECT_EQ(again.runs[i].outcome.halted_steps, r.runs[i].outcome.halted_steps) << i;
    EXPECT_EQ(again.runs[i].outcome.impacts_robot_moving, r.runs[i].outcome.impacts_robot_moving);
  }
}

TEST(Study, SummarizesEverySettingAndMatchesThePredictorAgainstBothBaselines) {
  SmallStudy s;
  const auto r = run_study(s.cell, s.paths, s.options);
  const auto sum = summarize_study(r, {});
  ASSERT_EQ(sum.settings.size(), r.settings.size());
  for (const auto& x : sum.settings) {
    EXPECT_LE(x.halted_ci.low, x.halted_fraction + 1e-12) << r.settings[x.setting].label();
    EXPECT_GE(x.halted_ci.high, x.halted_fraction - 1e-12) << r.settings[x.setting].label();
  }
  // One predictor: compared with every other setting, and matched against the two sweeps.
  EXPECT_EQ(sum.paired.size(), r.settings.size() - 1);
  ASSERT_EQ(sum.matched.size(), 2u);
  EXPECT_EQ(sum.matched[0].baseline, PolicyKind::proximity);
  EXPECT_EQ(sum.matched[1].baseline, PolicyKind::iso_ssm);
  const auto& none_vs = sum.paired.front();
  EXPECT_EQ(r.settings[none_vs.setting].kind, PolicyKind::none);
  EXPECT_LE(none_vs.halted.mean_difference, 0);  // none never halts
  // An unreachable share is refused.
  s.options.fast_shares = {0.99};
  EXPECT_THROW(run_study(s.cell, s.paths, s.options), std::invalid_argument);
}

}  // namespace
}  // namespace hrisk::sim
