// CollisionPredictor::trace: where a prediction's mass went, step by step (the data of
// `hrisk predict --plot`). It must add up to the prediction it explains, and leave predict()'s
// numbers as they are.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "tests/support/shoe_cell.hpp"
#include "workcell/collision_predictor.hpp"

namespace hrisk::workcell {
namespace {

using testing::ShoeCell;

// The bundled cell's question (a GO's commitment, swept, robot speed) at 10 cm.
const ShoeCell& go_cell() {
  static const ShoeCell cell(1, 1, false);
  return cell;
}

/// A person beside the moving arm: the first plan time (every 0.25 s) at which the arm moves
/// (cells where a contact is bad at step 1), and the person on a 0.2 m grid walking at
/// (0.5, 0.3) m/s whose run to the horizon touches the most states (over 200).
std::pair<HumanState, RobotState> beside_the_moving_arm(const CollisionPredictor& predictor) {
  for (double t = 0; t < 60; t += 0.25) {
    const RobotState robot{t, 1, false};
    const PredictionTrace far = predictor.trace(HumanState{0.3, 2.8, 0, 0}, robot);
    if (far.robot_cells.size() < 2 || far.robot_cells[1].empty()) continue;
    HumanState best;
    std::size_t most = 0;
    for (double x = 0.2; x < 3.8; x += 0.2)
      for (double y = 0.0; y < 3.0; y += 0.2) {
        const HumanState h{x, y, 0.5, 0.3};
        const PredictionTrace full = predictor.trace(h, robot);
        if (full.prediction.status == PredictionStatus::ok &&
            full.prediction.states_touched > most) {
          most = full.prediction.states_touched;
          best = h;
        }
      }
    if (most > 200) return {best, robot};
  }
  ADD_FAILURE() << "no plan time with the arm moving and a person near it";
  return {};
}

TEST(PredictionTrace, AddsUpToThePredictionRunToTheHorizon) {
  const ShoeCell& cell = go_cell();
  const auto options = predictor_options(cell.scenario);
  const CollisionPredictor predictor(*cell.transitions, cell.robot, cell.plan, options);
  auto full_options = options;
  full_options.early_exit = false;
  const CollisionPredictor full(predictor, full_options);
  // Beside the moving arm, and far from it.
  const auto [near, robot] = beside_the_moving_arm(predictor);
  bool some_bad = false;
  for (const HumanState h : {near, HumanState{0.3, 2.8, 0, 0}}) {
    const Prediction before = predictor.predict(h, robot);
    const PredictionTrace t = predictor.trace(h, robot);
    const Prediction after = predictor.predict(h, robot);
    // predict() is untouched by tracing.
    EXPECT_EQ(before.bad, after.bad);
    EXPECT_EQ(before.upper(), after.upper());
    // The traced run is the run to the horizon (up to the row sums' rounding).
    const Prediction expected = full.predict(h, robot);
    EXPECT_NEAR(t.prediction.bad, expected.bad, 1e-12);
    EXPECT_NEAR(t.prediction.upper(), expected.upper(), 1e-12);
    EXPECT_EQ(t.prediction.undecided, 0);
    ASSERT_EQ(t.steps.size(), options.steps + 1);
    ASSERT_EQ(t.robot_cells.size(), options.steps + 1);
    ASSERT_EQ(t.poses.size(), options.steps + 1);
    // Step 0: the person's own cell with all the mass.
    ASSERT_EQ(t.steps[0].size(), 1u);
    EXPECT_EQ(t.steps[0][0].i, static_cast<int>(std::floor(h.x / cell.scenario.dx)));
    EXPECT_EQ(t.steps[0][0].j, static_cast<int>(std::floor(h.y / cell.scenario.dx)));
    EXPECT_DOUBLE_EQ(t.steps[0][0].mass, 1.0);
    // Bad mass at a step lies in its robot cells or crossed the step before's (the in-step
    // rule), and all of it sums to the prediction's.
    double bad = 0;
    for (std::size_t k = 0; k < t.steps.size(); ++k)
      for (const auto& c : t.steps[k]) {
        EXPECT_GE(c.mass, c.bad);
        EXPECT_GE(c.bad, 0);
        if (c.bad > 0) {
          bad += c.bad;
          EXPECT_TRUE(t.robot_cells[k].contains(c.i, c.j) ||
                      (k > 0 && !t.robot_cells[k - 1].empty()))
              << k << ": " << c.i << ", " << c.j;
        }
      }
    EXPECT_NEAR(bad, t.prediction.bad, 1e-12);
    some_bad = some_bad || bad > 0;
    // The mass entering each step never grows (absorbed mass and truncation leave).
    double previous = 2;
    for (const auto& step : t.steps) {
      double total = 0;
      for (const auto& c : step) total += c.mass;
      EXPECT_LE(total, previous + 1e-12);
      previous = total;
    }
  }
  EXPECT_TRUE(some_bad);  // the person beside the arm has mass absorbed as bad
}

TEST(PredictionTrace, WhatCannotBePredictedHasNoSteps) {
  const ShoeCell& cell = go_cell();
  const CollisionPredictor predictor(*cell.transitions, cell.robot, cell.plan,
                                     predictor_options(cell.scenario));
  const PredictionTrace t = predictor.trace({1, 1, 20, 0}, {3.0, 1, false});
  EXPECT_EQ(t.prediction.status, PredictionStatus::outside_velocity_range);
  EXPECT_TRUE(t.steps.empty());
  EXPECT_TRUE(t.robot_cells.empty());
}

TEST(PredictionTrace, ARunToTheHorizonOverItsBudgetIsOverBudget) {
  const ShoeCell& cell = go_cell();
  const CollisionPredictor predictor(*cell.transitions, cell.robot, cell.plan,
                                     predictor_options(cell.scenario));
  // A run to the horizon that touches over 200 states, with a budget of 50.
  const auto [h, robot] = beside_the_moving_arm(predictor);
  ASSERT_GT(predictor.trace(h, robot).prediction.states_touched, 200u);
  const PredictionTrace t = predictor.trace(h, robot, 50);
  EXPECT_EQ(t.prediction.status, PredictionStatus::over_budget);
  EXPECT_TRUE(t.prediction.halt);
  EXPECT_EQ(t.prediction.decided_by,
            "the traced run to the horizon would classify more than 50 states");
  EXPECT_TRUE(t.steps.empty());
  EXPECT_TRUE(t.robot_cells.empty());
}

}  // namespace
}  // namespace hrisk::workcell
