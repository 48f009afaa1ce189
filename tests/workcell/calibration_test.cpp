// The calibration table (workcell/calibration.hpp): Clopper–Pearson bounds against closed
// forms, the bound a decision uses, the model threshold that stands for θ, and the file's
// schema errors, each located.
#include "workcell/calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/support/temp_dir.hpp"

namespace hrisk::workcell {
namespace {

TEST(Calibration, ClopperPearsonAgreesWithClosedForms) {
  // No impact in n: the upper limit solves (1 − p)^n = 1 − level.
  for (const std::size_t n : {1u, 10u, 1000u, 100000u})
    for (const double level : {0.9, 0.95, 0.99})
      EXPECT_NEAR(clopper_pearson_upper(0, n, level),
                  1 - std::pow(1 - level, 1.0 / static_cast<double>(n)), 1e-12)
          << n << " " << level;
  // One in n: (1 − p)^n + n p (1 − p)^(n − 1) = 1 − level at the limit.
  const double p = clopper_pearson_upper(1, 10, 0.95);
  EXPECT_NEAR(std::pow(1 - p, 10) + 10 * p * std::pow(1 - p, 9), 0.05, 1e-12);
  EXPECT_NEAR(p, 0.3941633, 1e-6);                  // scipy.stats.beta.ppf(0.95, 2, 9)
  EXPECT_EQ(clopper_pearson_upper(0, 0, 0.95), 1);  // no data: no claim
  EXPECT_EQ(clopper_pearson_upper(5, 5, 0.95), 1);
}

TEST(Calibration, BoundsAreSimultaneousAndNonDecreasing) {
  auto bins = calibration_bins();
  ASSERT_EQ(bins.size(), 7u);
  EXPECT_EQ(bins.front().low, 0);
  EXPECT_EQ(bins.back().high, 1);
  for (std::size_t i = 1; i < bins.size(); ++i) EXPECT_EQ(bins[i].low, bins[i - 1].high);
  const std::size_t n[] = {500000, 6000, 7000, 100, 8000, 11000, 3000};
  const std::size_t k[] = {0, 0, 3, 0, 2, 1, 40};
  for (std::size_t i = 0; i < bins.size(); ++i) {
    bins[i].decisions = n[i];
    bins[i].impacts = k[i];
  }
  set_bounds(bins, 0.95);
  const double level = 1 - 0.05 / 7;  // Bonferroni over the 7 bins
  EXPECT_DOUBLE_EQ(bins[0].bound, clopper_pearson_upper(0, 500000, level));
  EXPECT_DOUBLE_EQ(bins[2].bound, clopper_pearson_upper(3, 7000, level));
  // The 100-decision bin says less than the one below it: it takes its own, larger limit, and
  // every bin above keeps at least that.
  EXPECT_DOUBLE_EQ(bins[3].bound, clopper_pearson_upper(0, 100, level));
  for (std::size_t i = 4; i < 6; ++i) EXPECT_DOUBLE_EQ(bins[i].bound, bins[3].bound);
  for (std::size_t i = 1; i < bins.size(); ++i) EXPECT_GE(bins[i].bound, bins[i - 1].bound);
}

Calibration table() {
  Calibration c;
  c.abstraction_checksum = 0x0123456789abcdef;
  c.scenario = "cell.yaml";
  c.source = "hrisk simulate ...";
  c.bins = calibration_bins();
  const std::size_t n[] = {400000, 9000, 8000, 7000, 6000, 5000, 900};
  const std::size_t k[] = {0, 0, 0, 1, 3, 20, 100};
  for (std::size_t i = 0; i < c.bins.size(); ++i) {
    c.bins[i].decisions = n[i];
    c.bins[i].impacts = k[i];
  }
  set_bounds(c.bins, c.confidence);
  return c;
}

TEST(Calibration, ADecisionTakesTheLargerOfTheModelAndItsBin) {
  const Calibration c = table();
  EXPECT_DOUBLE_EQ(c.bound(1e-9), c.bins[0].bound);
  EXPECT_DOUBLE_EQ(c.bound(0), c.bins[0].bound);
  EXPECT_DOUBLE_EQ(c.bound(2e-6), c.bins[1].bound);
  EXPECT_DOUBLE_EQ(c.bound(1e-6), c.bins[1].bound);  // the low edge belongs to its bin
  EXPECT_DOUBLE_EQ(c.bound(0.5), std::max(0.5, c.bins[6].bound));
  EXPECT_DOUBLE_EQ(c.bound(1), 1);
  // The model's own claim is never lowered.
  for (double u = 1e-8; u < 1; u *= 1.7) EXPECT_GE(c.bound(u), u);
  EXPECT_EQ(c.bound(std::nan("")), 1);
  EXPECT_EQ(c.bound(-0.1), 1);
  EXPECT_EQ(c.bound(1.5), 1);
  EXPECT_EQ(Calibration{}.bound(1e-9), 1);  // no bins: nothing calibrated
}

TEST(Calibration, TheModelThresholdStandsForTheta) {
  const Calibration c = table();
  // u < model_threshold(θ) ⇔ bound(u) < θ, on a fine grid of u and every θ around the bounds.
  std::vector<double> thetas{1e-7, 1e-5, 1e-4, 1e-3, 0.01, 0.05, 0.1, 0.5, 1};
  for (const auto& b : c.bins) {
    thetas.push_back(b.bound);
    thetas.push_back(std::nextafter(b.bound, 1.0));
    thetas.push_back(b.low);
  }
  std::vector<double> us{0, 1};
  for (double u = 1e-9; u < 1; u *= 1.01) us.push_back(u);
  for (const auto& b : c.bins)
    for (const double e : {b.low, b.high, b.bound})
      for (const double u : {e, std::nextafter(e, 0.0), std::nextafter(e, 1.0)}) us.push_back(u);
  for (const double theta : thetas) {
    const double t = c.model_threshold(theta);
    for (const double u : {t, std::nextafter(t, 0.0), std::nextafter(t, 1.0)}) us.push_back(u);
    for (const double u : us) {
      if (u < 0 || u > 1) continue;
      ASSERT_EQ(u < t, c.bound(u) < theta) << "theta " << theta << " u " << u << " t " << t;
    }
  }
  EXPECT_EQ(c.model_threshold(c.bins[0].bound), 0);  // even u = 0 reaches it
}

TEST(Calibration, TheFileRoundTrips) {
  Calibration c = table();
  c.tracker_sigma = 0.05;
  const auto back = parse_calibration("c.json", calibration_json(c));
  ASSERT_TRUE(back.calibration) << back.error;
  EXPECT_EQ(back.calibration->tracker_sigma, 0.05);
  EXPECT_EQ(back.calibration->abstraction_checksum, c.abstraction_checksum);
  EXPECT_EQ(back.calibration->scenario, c.scenario);
  EXPECT_EQ(back.calibration->confidence, c.confidence);
  ASSERT_EQ(back.calibration->bins.size(), c.bins.size());
  for (std::size_t i = 0; i < c.bins.size(); ++i) {
    EXPECT_EQ(back.calibration->bins[i].bound, c.bins[i].bound);
    EXPECT_EQ(back.calibration->bins[i].decisions, c.bins[i].decisions);
  }
}

/// The error of the table with one edit at a JSON pointer.
std::string error_with(const std::string& pointer, const nlohmann::json& value) {
  auto j = nlohmann::json::parse(calibration_json(table()));
  if (value.is_discarded())
    j.erase(pointer.substr(1));
  else
    j[nlohmann::json::json_pointer(pointer)] = value;
  return parse_calibration("c.json", j.dump()).error;
}

TEST(Calibration, EveryBadFieldIsLocated) {
  using nlohmann::json;
  EXPECT_EQ(error_with("/format", "x"), "c.json: error: $.format: expected \"hrisk-calibration\"");
  EXPECT_EQ(error_with("/version", 2), "c.json: error: $.version: expected 1, found 2");
  EXPECT_EQ(error_with("/confidence", 1),
            "c.json: error: $.confidence: must be in [0.95, 1) (found 1)");
  // A lower confidence would pass the recomputed bounds at that level: refused.
  EXPECT_EQ(error_with("/confidence", 0.5),
            "c.json: error: $.confidence: must be in [0.95, 1) (found 0.5)");
  EXPECT_EQ(error_with("/abstraction_checksum", "0x23456789abcdef"),
            "c.json: error: $.abstraction_checksum: expected 16 hex digits, found "
            "\"0x23456789abcdef\"");
  EXPECT_EQ(error_with("/bins", json::array()),
            "c.json: error: $.bins: expected a non-empty array of bins");
  EXPECT_EQ(error_with("/bins/2/low", 2e-5),
            "c.json: error: $.bins[2].low: expected 1e-05 (the bins cover [0, 1] without gaps), "
            "found 2e-05");
  EXPECT_EQ(error_with("/bins/6/high", 0.9),
            "c.json: error: $.bins[6].high: the last bin must end at 1 (found 0.9)");
  EXPECT_EQ(error_with("/bins/3/impacts", 8000),
            "c.json: error: $.bins[3].impacts: 8000 impacts in 7000 decisions");
  EXPECT_EQ(error_with("/bins/3/decisions", -1),
            "c.json: error: $.bins[3].decisions: expected a non-negative integer, found -1");
  EXPECT_EQ(error_with("/bins/4/bound", "x"),
            "c.json: error: $.bins[4].bound: expected a number, found \"x\"");
  EXPECT_EQ(error_with("/bins/4/bound", 1.5),
            "c.json: error: $.bins[4].bound: must be in [0, 1] (found 1.5)");
  EXPECT_EQ(error_with("/bins/1/low", json(nullptr)),
            "c.json: error: $.bins[1].low: expected a number, found null");
  EXPECT_EQ(error_with("/scenario", json(json::value_t::discarded)),
            "c.json: error: $.scenario: missing field");
  EXPECT_EQ(error_with("/tracker_sigma", -0.01),
            "c.json: error: $.tracker_sigma: must be in [0, 1) m (found -0.01)");
  EXPECT_EQ(error_with("/tracker_sigma", "5 cm"),
            "c.json: error: $.tracker_sigma: expected a number, found \"5 cm\"");
  // A table written before the field: made with the point (0).
  {
    auto j = nlohmann::json::parse(calibration_json(table()));
    j.erase("tracker_sigma");
    const auto old = parse_calibration("c.json", j.dump());
    ASSERT_TRUE(old.calibration) << old.error;
    EXPECT_EQ(old.calibration->tracker_sigma, 0);
  }
  // A table serves a rule that assumes the tracker noise it was made with only.
  Calibration noisy = table();
  noisy.tracker_sigma = 0.05;
  EXPECT_FALSE(tracker_mismatch(noisy, "c.json", 0.05));
  EXPECT_EQ(tracker_mismatch(noisy, "c.json", 0).value_or(""),
            "c.json: error: the calibration was made for a tracker noise of 0.05 m and this run "
            "assumes 0 m (--tracker-sigma): its bins were counted on other bounds; make one with "
            "the same noise");
  // A bound lowered by hand (or by another rule) below what its counts give is refused.
  const std::string lowered = error_with("/bins/0/bound", 1e-9);
  EXPECT_EQ(lowered.rfind("c.json: error: $.bins[0].bound: 1e-09 is below ", 0), 0u) << lowered;
  EXPECT_NE(lowered.find("what 0 impacts in 400000 decisions give at confidence 0.95"),
            std::string::npos)
      << lowered;
  EXPECT_EQ(parse_calibration("c.json", "{").error.rfind("c.json: error: not valid JSON", 0), 0u);
  hrisk::testing::TempDir dir;
  EXPECT_EQ(load_calibration((dir.path() / "none.json").string()).error,
            (dir.path() / "none.json").string() + ": error: cannot open the file");
}

}  // namespace
}  // namespace hrisk::workcell
