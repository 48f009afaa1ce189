// `hrisk abstract` and `hrisk validate` end to end: exit codes and messages.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/cli/run.hpp"

namespace hrisk::abstraction {
namespace {

namespace fs = std::filesystem;

const std::string kModel = HRISK_SOURCE_DIR "/examples/motion-model.json";

using AbstractCommand = ::hrisk::testing::CommandTest;

TEST_F(AbstractCommand, RefusesBadSteps) {
  EXPECT_EQ(hrisk("abstract " + kModel + " --dx 0 --dt 0.4 --out " + path("a.hra")), 1);
  EXPECT_EQ(err_, "error: --dx must be > 0 (found 0)\n");
  EXPECT_EQ(hrisk("abstract " + kModel + " --dx 0.1 --dt -0.4 --out " + path("a.hra")), 1);
  EXPECT_EQ(err_, "error: --dt must be > 0 (found -0.4)\n");
  EXPECT_FALSE(fs::exists(path("a.hra")));
}

TEST_F(AbstractCommand, RefusesAGridLargerThanTheMemoryBeforeAllocating) {
  EXPECT_EQ(hrisk("abstract " + kModel + " --dx 0.005 --dt 0.4 --memory-limit 1e9 --out " +
                  path("a.hra")),
            1);
  EXPECT_EQ(err_.rfind("error: the abstraction at dx = 0.005 m, dt = 0.4 s needs about ", 0), 0u)
      << err_;
  EXPECT_NE(err_.find("but 953.7 MiB are allowed (--memory-limit); use a coarser --dx or a lower "
                      "--max-speed\n"),
            std::string::npos)
      << err_;
  EXPECT_FALSE(fs::exists(path("a.hra")));
}

TEST_F(AbstractCommand, WarnsWhenTheModelStepDiffers) {
  EXPECT_EQ(hrisk("abstract " + kModel + " --dx 0.2 --dt 0.33 --out " + path("a.hra")), 0) << err_;
  EXPECT_EQ(err_.rfind("warning: " + kModel +
                           " was fitted at dt = 0.4 s, the abstraction uses dt = 0.33 s: its pdfs",
                       0),
            0u)
      << err_;
  EXPECT_TRUE(fs::exists(path("a.hra")));
}

TEST_F(AbstractCommand, BuildThenValidate) {
  ASSERT_EQ(hrisk("abstract " + kModel + " --dx 0.2 --dt 0.4 --out " + path("a.hra")), 0) << err_;
  EXPECT_EQ(err_.find("warning"), std::string::npos);
  ASSERT_EQ(hrisk("validate " + path("a.hra") + " --model " + kModel +
                  " --samples 2000 --steps 2 --sweep-dx 0.2 --csv " + path("g.csv")),
            0)
      << err_;
  EXPECT_NE(out_.find("one step from cell P=(0, 0) V=(2, 0) A=(0, 0)"), std::string::npos) << out_;
  EXPECT_NE(out_.find("grid study"), std::string::npos);
  EXPECT_EQ(read(path("g.csv")).rfind("dx,dtmc,dtmc_upper,mc,", 0), 0u);
}

// Issue 26: validate printed a DTMC value outside the MC interval without a verdict. Each
// comparison ends in a PASS or FAIL line that says why, the one the JSON's verdict gives.
TEST_F(AbstractCommand, ValidateSaysPassOrFailForEachComparison) {
  ASSERT_EQ(hrisk("abstract " + kModel + " --dx 0.2 --dt 0.4 --out " + path("a.hra")), 0) << err_;
  ASSERT_EQ(hrisk("validate " + path("a.hra") + " --model " + kModel +
                  " --samples 5000 --steps 2 --json"),
            0)
      << err_;
  const auto j = nlohmann::ordered_json::parse(out_);
  ASSERT_EQ(hrisk("validate " + path("a.hra") + " --model " + kModel + " --samples 5000 --steps 2"),
            0)
      << err_;
  const std::string one = j["one_step"]["verdict"] == "pass" ? "PASS" : "FAIL";
  EXPECT_NE(out_.find("one step: " + one + ": " +
                      std::to_string(j["one_step"]["outside_interval"].get<int>()) + " of " +
                      std::to_string(j["one_step"]["successors"].get<int>()) +
                      " DTMC values outside their 99% MC interval ("),
            std::string::npos)
      << out_;
  const auto& region = j["region"];
  const bool pass = region["verdict"] == "pass";
  EXPECT_NE(
      out_.find(pass ? "region: PASS: the DTMC interval [" : "region: FAIL: the DTMC interval ["),
      std::string::npos)
      << out_;
  EXPECT_NE(out_.find(pass ? "] meets the MC 99% interval [" : "] misses the MC 99% interval ["),
            std::string::npos)
      << out_;
  EXPECT_EQ(out_.find(pass ? "region: FAIL" : "region: PASS"), std::string::npos) << out_;
}

TEST_F(AbstractCommand, RefusesBadGridFactors) {
  const std::string base = "abstract " + kModel + " --dx 0.2 --dt 0.4 --out " + path("a.hra");
  for (const std::string v : {"0", "-1", "1.5", "65", "two", "2x"}) {
    EXPECT_EQ(hrisk(base + " --dv-factor " + v), 1) << v;
    EXPECT_EQ(err_, "error: --dv-factor must be an integer from 1 to 64 (found '" + v + "')\n");
  }
  EXPECT_EQ(hrisk(base + " --da-factor=-3"), 1);
  EXPECT_EQ(err_, "error: --da-factor must be an integer from 1 to 64 (found '-3')\n");
  EXPECT_FALSE(fs::exists(path("a.hra")));
}

TEST_F(AbstractCommand, BuildThenValidateACoarseGrid) {
  ASSERT_EQ(hrisk("abstract " + kModel + " --dx 0.1 --dt 0.4 --dv-factor 2 --da-factor 2 --out " +
                  path("a.hra")),
            0)
      << err_;
  EXPECT_NE(err_.find("dv = 0.5 m/s (2 dx/dt), da = 1.25 m/s^2 (2 dx/dt^2)"), std::string::npos)
      << err_;
  ASSERT_EQ(hrisk("validate " + path("a.hra") + " --model " + kModel +
                  " --samples 2000 --steps 2 --sweep-dx 0.1 --csv " + path("g.csv")),
            0)
      << err_;
  EXPECT_NE(out_.find("one step from cell P=(0, 0) V=(2, 0) A=(0, 0) [centre x=0.05 y=0.05 vx=1 "
                      "vy=0 ax=0 ay=0], dx = 0.1 m, dt = 0.4 s, dv = 2 dx/dt, da = 2 dx/dt^2"),
            std::string::npos)
      << out_;
  EXPECT_NE(out_.find(" dp x  dp y   v'x   v'y   a'x   a'y"), std::string::npos) << out_;
  EXPECT_NE(out_.find("0 samples off their acceleration's cell"), std::string::npos) << out_;
  EXPECT_NE(out_.find("grid study"), std::string::npos);
}

TEST_F(AbstractCommand, ValidateRefusesBadFiles) {
  ASSERT_EQ(hrisk("abstract " + kModel + " --dx 0.2 --dt 0.4 --out " + path("a.hra")), 0) << err_;
  std::string bytes = read(path("a.hra"));
  std::ofstream(path("t.hra"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  EXPECT_EQ(hrisk("validate " + path("t.hra") + " --model " + kModel), 1);
  EXPECT_EQ(err_.rfind(path("t.hra") + ": error: truncated abstraction file: ", 0), 0u) << err_;
  // A different motion model: one kernel centre changed.
  std::string json = read(kModel);
  const std::string from = "\"centre\": -0.2517423569151016";
  ASSERT_NE(json.find(from), std::string::npos);
  json.replace(json.find(from), from.size(), "\"centre\": -0.25");
  std::ofstream(path("other.json")) << json;
  EXPECT_EQ(hrisk("validate " + path("a.hra") + " --model " + path("other.json")), 1);
  EXPECT_EQ(
      err_.rfind(path("a.hra") +
                     ": error: the abstraction was built from a different motion model than " +
                     path("other.json") + " (model checksum ",
                 0),
      0u)
      << err_;
  EXPECT_EQ(hrisk("validate " + path("a.hra") + " --model " + kModel + " --state 0,0,9,0"), 1);
  EXPECT_EQ(err_.rfind("error: the state's cell (v cell (18, 0), a cell (0, 0)) is outside the "
                       "abstraction's grid",
                       0),
            0u)
      << err_;
}

/// The keys of a JSON object, in their order.
std::vector<std::string> keys(const nlohmann::ordered_json& j) {
  std::vector<std::string> k;
  for (auto it = j.begin(); it != j.end(); ++it) k.push_back(it.key());
  return k;
}

// docs/json-output.md, "hrisk abstract": one document on stdout, after the file is written.
TEST_F(AbstractCommand, JsonReportsTheBuild) {
  ASSERT_EQ(hrisk("abstract " + kModel + " --dx 0.2 --dt 0.4 --out " + path("a.hra") + " --json"),
            0)
      << err_;
  EXPECT_TRUE(fs::exists(path("a.hra")));
  const auto j = nlohmann::ordered_json::parse(out_);  // stdout holds the document only
  EXPECT_EQ(keys(j), (std::vector<std::string>{"model", "abstraction", "pdf", "grid", "estimate",
                                               "kernels", "successors", "successors_per_kernel",
                                               "bytes", "truncation", "max_integration_error",
                                               "heading_error", "reflection_symmetric", "time_s"}));
  EXPECT_EQ(keys(j["grid"]),
            (std::vector<std::string>{"dx_m", "dt_s", "dv_m_s", "da_m_s2", "dv_factor", "da_factor",
                                      "max_speed_m_s", "max_accel_m_s2", "velocity_cells",
                                      "accel_cells"}));
  EXPECT_EQ(keys(j["truncation"]),
            (std::vector<std::string>{"max", "speed", "accel", "cut", "cut_threshold"}));
  EXPECT_EQ(j["abstraction"], path("a.hra"));
  EXPECT_DOUBLE_EQ(j["grid"]["dx_m"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(j["grid"]["dv_m_s"].get<double>(), 0.5);  // dx / dt on the aligned grid
  EXPECT_EQ(j["grid"]["velocity_cells"], 81);
  EXPECT_GT(j["kernels"].get<int>(), 0);
  EXPECT_LE(j["kernels"].get<int>(), j["estimate"]["kernels"].get<int>());
  EXPECT_DOUBLE_EQ(j["successors_per_kernel"].get<double>(),
                   j["successors"].get<double>() / j["kernels"].get<double>());
  EXPECT_DOUBLE_EQ(j["truncation"]["cut_threshold"].get<double>(), 1e-12);
  EXPECT_GE(j["truncation"]["max"].get<double>(), j["truncation"]["speed"].get<double>());
  EXPECT_GE(j["time_s"].get<double>(), 0.0);
  // The truncation said for what it is (issue 26: "max truncation epsilon 0.319" did not).
  EXPECT_NE(err_.find("; truncation: up to "), std::string::npos) << err_;
  EXPECT_NE(err_.find(" of a kernel's probability is cut off (the worst kernel's; the worst per "
                      "cause: beyond the speed bound "),
            std::string::npos)
      << err_;
  EXPECT_EQ(err_.find("epsilon"), std::string::npos) << err_;
  // The same numbers as the text on stderr.
  EXPECT_NE(err_.find("built " + std::to_string(j["kernels"].get<int>()) + " kernels, " +
                      std::to_string(j["successors"].get<int>()) + " successors"),
            std::string::npos)
      << err_;
}

// docs/json-output.md, "hrisk validate": the text's numbers, every one-step row, no text.
TEST_F(AbstractCommand, ValidateJsonHoldsBothComparisonsTheirErrorsAndTimings) {
  ASSERT_EQ(hrisk("abstract " + kModel + " --dx 0.2 --dt 0.4 --out " + path("a.hra")), 0) << err_;
  ASSERT_EQ(hrisk("validate " + path("a.hra") + " --model " + kModel +
                  " --samples 2000 --steps 2 --sweep-dx 0.2 --json"),
            0)
      << err_;
  const auto j = nlohmann::ordered_json::parse(out_);
  EXPECT_EQ(keys(j), (std::vector<std::string>{"abstraction", "model", "pdf", "grid", "seed",
                                               "state", "one_step", "region", "grid_study"}));
  EXPECT_EQ(j["abstraction"]["file"], path("a.hra"));
  EXPECT_GE(j["abstraction"]["load_time_ms"].get<double>(), 0.0);
  const auto& one = j["one_step"];
  EXPECT_EQ(keys(one), (std::vector<std::string>{
                           "cell", "centre", "samples", "z", "rows", "successors", "max_abs_error",
                           "outside_interval", "expected_outside_interval",
                           "allowed_outside_interval", "verdict", "dtmc_truncation",
                           "mc_truncation", "inconsistent", "dtmc_time_s", "mc_time_s"}));
  // V=(2, 0) at 0.2/0.4; ordered_json: clang 14 finds json == ordered_json ambiguous.
  EXPECT_EQ(one["cell"], nlohmann::ordered_json::parse("[0, 0, 2, 0, 0, 0]"));
  EXPECT_EQ(one["samples"], 2000);
  ASSERT_EQ(one["rows"].size(), one["successors"].get<std::size_t>());
  double max_error = 0;
  std::size_t outside = 0;
  for (const auto& r : one["rows"]) {
    EXPECT_DOUBLE_EQ(r["abs_error"].get<double>(),
                     std::abs(r["dtmc"].get<double>() - r["mc"].get<double>()));
    max_error = std::max(max_error, r["abs_error"].get<double>());
    outside += r["outside_interval"].get<bool>();
  }
  EXPECT_DOUBLE_EQ(one["max_abs_error"].get<double>(), max_error);
  EXPECT_EQ(one["outside_interval"].get<std::size_t>(), outside);
  // Issue 26: a verdict. Pass while at most k rows lie outside, k the smallest count that a
  // Binomial(n, 0.01) exceeds with probability at most 1 %.
  const auto n = one["successors"].get<std::size_t>();
  std::size_t k = 0;
  for (double cumulative = 0; k <= n; ++k) {
    cumulative += std::exp(std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) +
                           k * std::log(0.01) + (n - k) * std::log(0.99));
    if (cumulative >= 0.99) break;
  }
  EXPECT_EQ(one["allowed_outside_interval"].get<std::size_t>(), k);
  EXPECT_EQ(one["verdict"], outside <= k ? "pass" : "fail");
  EXPECT_GE(one["dtmc_time_s"].get<double>(), 0.0);
  EXPECT_GE(one["mc_time_s"].get<double>(), 0.0);
  const auto& region = j["region"];
  EXPECT_EQ(keys(region), (std::vector<std::string>{"steps", "box_m", "dtmc", "mc", "abs_error",
                                                    "time_ratio", "verdict"}));
  const bool meets =
      region["dtmc"]["probability"].get<double>() <= region["mc"]["ci99"][1].get<double>() &&
      region["dtmc"]["upper"].get<double>() >= region["mc"]["ci99"][0].get<double>();
  EXPECT_EQ(region["verdict"], meets ? "pass" : "fail");
  EXPECT_EQ(region["steps"], 2);
  EXPECT_EQ(region["box_m"], nlohmann::ordered_json::parse("[0.8, 1.2, -0.2, 0.2]"));
  EXPECT_LE(region["dtmc"]["probability"].get<double>(), region["dtmc"]["upper"].get<double>());
  EXPECT_EQ(region["mc"]["samples"], 2000);
  EXPECT_LE(region["mc"]["ci99"][0].get<double>(), region["mc"]["probability"].get<double>());
  EXPECT_GE(region["mc"]["ci99"][1].get<double>(), region["mc"]["probability"].get<double>());
  EXPECT_DOUBLE_EQ(region["abs_error"].get<double>(),
                   std::abs(region["dtmc"]["probability"].get<double>() -
                            region["mc"]["probability"].get<double>()));
  EXPECT_GE(region["dtmc"]["time_s"].get<double>(), 0.0);
  EXPECT_GE(region["mc"]["time_s"].get<double>(), 0.0);
  ASSERT_EQ(j["grid_study"]["rows"].size(), 1u);
  const auto& row = j["grid_study"]["rows"][0];
  EXPECT_DOUBLE_EQ(row["dx_m"].get<double>(), 0.2);
  EXPECT_GT(row["kernels"].get<int>(), 0);
  EXPECT_GE(row["build_time_s"].get<double>(), 0.0);
  // Without --sweep-dx the study is null, the key still there.
  ASSERT_EQ(
      hrisk("validate " + path("a.hra") + " --model " + kModel + " --samples 500 --steps 1 --json"),
      0)
      << err_;
  EXPECT_TRUE(nlohmann::ordered_json::parse(out_)["grid_study"].is_null());
}

}  // namespace
}  // namespace hrisk::abstraction
