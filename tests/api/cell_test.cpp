// The predictor as a library (api/cell.hpp): the bundled cell loaded in-process, decisions as
// data, errors as data, and concurrent predictions.
#include "api/cell.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/temp_dir.hpp"

namespace hrisk {
namespace {

const std::string kExamples = std::string(HRISK_SOURCE_DIR) + "/examples/";

/// The bundled shoe cell at 5 cm, its abstraction built from the motion model (0.7 s).
const Cell& shoe_cell() {
  static const LoadedCell loaded =
      load_cell(kExamples + "shoe-cell.yaml", kExamples + "motion-model-0.33.json");
  EXPECT_TRUE(loaded) << (loaded.errors.empty() ? "" : loaded.errors.front());
  return *loaded.cell;
}

TEST(CellApi, FarAwayIsGoOnTheFastArmIsHaltAndEveryPersonCounts) {
  const Cell& cell = shoe_cell();
  const workcell::HumanState far{0.3, 2.8, 0, 0};
  const auto go = cell.decide({far}, 0);
  EXPECT_FALSE(go.halt) << go.message;
  EXPECT_EQ(go.reason, Reason::clear);
  EXPECT_TRUE(go.message.empty());
  ASSERT_EQ(go.people.size(), 1u);
  EXPECT_LT(go.upper, 0.05);
  // On the arc the link sweeps while the fast move runs (plan seed 1: t = 3.5 s), as
  // tests/cli/predict_monitor_test.cpp's predict does.
  const workcell::HumanState near{1.29, 2.21, 0, 0};
  const auto halt = cell.decide({far, near}, 3.5);
  EXPECT_TRUE(halt.halt);
  EXPECT_EQ(halt.reason, Reason::impact_bound);
  EXPECT_EQ(halt.message.rfind("person 1: impact probability may reach 0.05", 0), 0u)
      << halt.message;
  EXPECT_GT(halt.lower, 0.5);
  EXPECT_EQ(halt.people.size(), 2u);
  EXPECT_FALSE(cell.decide({}, 3.5).halt);  // nobody seen
}

TEST(CellApi, WhatItCannotPredictIsAHaltWithTheReason) {
  const Cell& cell = shoe_cell();
  const auto outside = cell.decide({{50, 50, 0, 0}}, 1);
  EXPECT_TRUE(outside.halt);
  EXPECT_EQ(outside.message, "person 0: outside the workspace at (50, 50)");
  ASSERT_EQ(outside.people.size(), 1u);
  EXPECT_EQ(outside.reason, Reason::outside_workspace);
  EXPECT_EQ(outside.people[0].reason, Reason::outside_workspace);
  const auto jump = cell.decide({{1, 1, 20, 0}}, 1);
  EXPECT_TRUE(jump.halt);
  EXPECT_NE(jump.message.find("beyond the abstraction's range"), std::string::npos) << jump.message;
  EXPECT_EQ(jump.upper, 1);
  const auto nan = cell.decide({{1, 1, std::nan(""), 0}}, 1);
  EXPECT_TRUE(nan.halt);
  EXPECT_NE(nan.message.find("not a finite number"), std::string::npos) << nan.message;
  const auto late = cell.decide({{0.3, 2.8, 0, 0}}, 1e9);
  EXPECT_TRUE(late.halt);
  EXPECT_NE(late.message.find("outside the plan"), std::string::npos) << late.message;
}

TEST(CellApi, ConcurrentDecisionsEqualSequentialOnes) {
  const Cell& cell = shoe_cell();
  std::vector<workcell::HumanState> people;
  for (int i = 0; i < 40; ++i) people.push_back({0.2 + 0.07 * i, 0.5 + 0.05 * i, 0.3, -0.2});
  std::vector<double> expected;
  for (const auto& p : people) expected.push_back(cell.decide({p}, 3.0).upper);
  std::vector<double> got(people.size());
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (std::size_t i = static_cast<std::size_t>(t); i < people.size(); i += 4)
        got[i] = cell.decide({people[i]}, 3.0).upper;
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(got, expected);
}

TEST(CellApi, TheMonitorRunsOverTheCell) {
  const Cell& cell = shoe_cell();
  Monitor m = cell.monitor();
  std::size_t n = 0;
  std::vector<TickDecision> d;
  for (const char* line : {"0,1,0.3,2.8", "0.33,1,0.3,2.8", "0.66,1,0.3,2.8"})
    for (auto& x : m.feed(line, ++n, 0.0)) d.push_back(std::move(x));  // one wall time
  if (auto last = m.finish()) d.push_back(std::move(*last));
  ASSERT_EQ(d.size(), 3u);
  // Velocity not known yet: walking at up to the abstraction's top speed from (0.3, 2.8) they
  // could not reach the moving arm within the horizon (the first-sighting rule), so GO.
  EXPECT_FALSE(d[0].halt) << d[0].reason;
  EXPECT_FALSE(d[0].tracks.at(0).latency_ms);  // decided without a prediction
  EXPECT_FALSE(d[2].halt) << d[2].reason;
  EXPECT_TRUE(d[2].tracks.at(0).latency_ms);
}

TEST(CellApi, TheRobotsStateDecides) {
  const Cell& cell = shoe_cell();
  // Beside the arc the link sweeps in the fast move from t = 3.5 s (plan seed 1).
  const PersonSeen person{"7", {1.29, 2.21, 0, 0}, 3, 0, {}};
  const auto running = cell.decide({&person, 1}, {RobotMode::running, 3.5, 1, std::nullopt});
  EXPECT_TRUE(running.halt);
  EXPECT_EQ(running.reason, Reason::impact_bound);
  // Held at rest by another device, and staying so: nothing this GO allows can move it.
  const auto held = cell.decide({&person, 1}, {RobotMode::held, 3.5, 0, std::nullopt});
  EXPECT_FALSE(held.halt) << held.message;
  EXPECT_EQ(held.reason, Reason::held);
  EXPECT_EQ(held.upper, 0);
  // Released and ramping up from rest into the fast move: HALT.
  const auto resuming = cell.decide({&person, 1}, {RobotMode::resuming, 3.5, 0, std::nullopt});
  EXPECT_TRUE(resuming.halt) << resuming.message;
  EXPECT_EQ(resuming.reason, Reason::impact_bound);
  // A robot whose drives say it moves while it is reported held is not the robot judged.
  const auto moving =
      cell.decide({&person, 1}, {RobotMode::held, 3.5, 0, workcell::JointRates{0.5, 0}});
  EXPECT_TRUE(moving.halt);
  EXPECT_EQ(moving.reason, Reason::robot_state);
  EXPECT_NE(moving.message.find("measured joint speeds"), std::string::npos) << moving.message;
  const auto bad_rate = cell.decide({&person, 1}, {RobotMode::running, 3.5, 1.5, std::nullopt});
  EXPECT_TRUE(bad_rate.halt);
  EXPECT_EQ(bad_rate.reason, Reason::robot_state);
  EXPECT_EQ(bad_rate.message,
            "the robot's rate 1.5 is outside [0, 1] (a fraction of the plan's speed)");
  const auto nan = cell.decide({&person, 1}, {RobotMode::running, std::nan(""), 1, std::nullopt});
  EXPECT_TRUE(nan.halt);
  EXPECT_EQ(nan.reason, Reason::robot_state);
}

TEST(CellApi, SeveralPeopleShareOneBound) {
  const Cell& cell = shoe_cell();
  const double theta = cell.scenario.halt_threshold;
  // Run to the horizon (no early exit), a person's impact probability lies in [bad, upper].
  workcell::PredictorOptions o = cell.predictor->options();
  o.early_exit = false;
  const workcell::CollisionPredictor exact(*cell.predictor, o);
  // A person whose probability is at least θ/2 (bad ≥ 0.5θ; 0.6θ, say) and below θ: alone a
  // GO; two of them may together reach θ (the union bound is at least 2·bad ≥ θ), so HALT — the
  // bound over the people, not the largest of them. The scan starts near the arc the link
  // sweeps at t = 3 s (x ≥ 1.2, y ≥ 1.5), where such places are.
  std::optional<PersonSeen> found;
  for (double x = 1.2; x < 3.0 && !found; x += 0.05)
    for (double y = 1.5; y < 3.0 && !found; y += 0.05) {
      const PersonSeen p{"a", {x, y, 0.5, 0.5}, 3, 0, {}};
      const workcell::RobotState at{3.0, 1, false};
      // The cell's own predictor (early exit) first, to skip the places that cannot qualify:
      // bad ≤ the true probability ≤ upper on any stop, so upper < θ/2 or bad ≥ θ rules it out.
      const auto fast = cell.predictor->predict(p.state, at);
      if (fast.status != workcell::PredictionStatus::ok || fast.upper() < 0.5 * theta ||
          fast.bad >= theta)
        continue;
      const auto q = exact.predict(p.state, at);
      if (q.status == workcell::PredictionStatus::ok && q.bad >= 0.5 * theta &&
          q.upper() < 0.95 * theta)
        found = p;
    }
  ASSERT_TRUE(found) << "no person with a probability in [θ/2, θ) on the scan";
  const RobotInput robot{RobotMode::running, 3.0, 1, std::nullopt};
  const auto one = cell.decide({&*found, 1}, robot);
  EXPECT_FALSE(one.halt) << one.message;
  EXPECT_LT(one.upper, theta);
  const PersonSeen two[] = {*found, {"b", found->state, 3, 0, {}}};
  const auto both = cell.decide(two, robot);
  EXPECT_TRUE(both.halt) << both.message;
  EXPECT_EQ(both.reason, Reason::impact_bound);
  EXPECT_GE(both.upper, theta);
  ASSERT_EQ(both.people.size(), 2u);
  EXPECT_FALSE(both.people[0].halt);  // neither alone halts: together they do
  EXPECT_FALSE(both.people[1].halt);
  EXPECT_NE(both.message.find("the 2 people together"), std::string::npos) << both.message;
}

TEST(CellApi, ErrorsComeBackAsData) {
  hrisk::testing::TempDir dir;
  const auto missing = load_cell(dir.path() / "none.yaml", kExamples + "motion-model-0.33.json");
  EXPECT_FALSE(missing);
  ASSERT_EQ(missing.errors.size(), 1u);
  EXPECT_NE(missing.errors[0].find("cannot open the file"), std::string::npos) << missing.errors[0];
  ASSERT_EQ(missing.diagnostics.size(), 1u);  // the same, as data
  EXPECT_EQ(missing.diagnostics[0].message, "cannot open the file");
  EXPECT_EQ(missing.diagnostics[0].file, (dir.path() / "none.yaml").string());
  const auto bad_model = load_cell(kExamples + "shoe-cell.yaml", dir.write("m.json", "{"));
  EXPECT_FALSE(bad_model);
  ASSERT_FALSE(bad_model.errors.empty());
  EXPECT_NE(bad_model.errors[0].find("m.json"), std::string::npos) << bad_model.errors[0];
  const auto bad_hra = load_cell(kExamples + "shoe-cell.yaml", dir.write("x.hra", "nonsense"));
  EXPECT_FALSE(bad_hra);
  ASSERT_FALSE(bad_hra.errors.empty());
  EXPECT_NE(bad_hra.errors[0].find("x.hra"), std::string::npos) << bad_hra.errors[0];
  ASSERT_EQ(bad_hra.diagnostics.size(), 1u);
  EXPECT_EQ(bad_hra.diagnostics[0].severity, Severity::error);
  EXPECT_EQ(bad_hra.diagnostics[0].file, (dir.path() / "x.hra").string());
  // Built from a model fitted at another dt: a warning, not an error.
  const auto other_dt = load_cell(kExamples + "shoe-cell.yaml", kExamples + "motion-model.json");
  EXPECT_TRUE(other_dt);
  ASSERT_EQ(other_dt.warnings.size(), 1u);
  EXPECT_NE(other_dt.warnings[0].find("was fitted at dt = 0.4 s"), std::string::npos)
      << other_dt.warnings[0];
}

}  // namespace
}  // namespace hrisk
