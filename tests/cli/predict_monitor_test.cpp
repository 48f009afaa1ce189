// hrisk predict and hrisk monitor end to end on the shoe cell (at 10 cm, to keep it fast):
// output, the general path agreeing with the fast path, and the monitor's fail-safe rules.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <optional>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "abstraction/abstraction_file.hpp"
#include "tests/cli/run.hpp"
#include "tests/support/temp_dir.hpp"
#include "workcell/calibration.hpp"

namespace {

using hrisk::testing::sh;

/// One 10 cm abstraction and a matching copy of the shoe cell for the whole suite.
class Cell : public ::testing::Test {
 protected:
  // Built once, by the first test; a failure fails every test (gtest reports the tests of a
  // failed SetUpTestSuite as skipped, which ctest counts as passed).
  void SetUp() override {
    static const std::string error = build();
    ASSERT_EQ(error, "");
  }
  static std::string build() {
    dir_ = new hrisk::testing::TempDir;
    const std::string src = HRISK_SOURCE_DIR;
    std::ifstream in(src + "/examples/shoe-cell.yaml");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string yaml = ss.str();
    const auto pos = yaml.find("dx: 0.05");
    if (pos == std::string::npos) return "examples/shoe-cell.yaml has no 'dx: 0.05'";
    yaml.replace(pos, 8, "dx: 0.10");
    scenario_ = dir_->write("cell.yaml", yaml).string();
    abstraction_ = (dir_->path() / "cell.hra").string();
    auto r = sh(hrisk::testing::hrisk_binary() + " abstract " + src +
                "/examples/motion-model.json --dx 0.10 --dt 0.33 --out " + abstraction_);
    return r.exit_code == 0 ? "" : "hrisk abstract failed: " + r.out;
  }
  static void TearDownTestSuite() { delete dir_; }

  static std::string hrisk(const std::string& args) {
    return std::string(HRISK_BINARY) + " " + args + " --scenario " + scenario_ + " --abstraction " +
           abstraction_;
  }
  /// Feeds `input` to hrisk monitor; returns the decisions.
  static std::vector<nlohmann::json> monitor(const std::string& input,
                                             const std::string& extra = "") {
    auto file = dir_->write("in.txt", input);
    auto r = sh(hrisk("monitor " + extra) + " < " + file.string());
    EXPECT_EQ(r.exit_code, 0) << r.out;
    std::vector<nlohmann::json> out;
    std::istringstream lines(r.out);
    std::string line;
    while (std::getline(lines, line)) {
      auto j = nlohmann::json::parse(line, nullptr, false);
      EXPECT_FALSE(j.is_discarded()) << line;
      if (!j.is_discarded()) out.push_back(j);
    }
    return out;
  }
  /// A standing person at (x, y) sampled every 0.33 s from t0, `n` times.
  static std::string standing(double x, double y, int n, double t0 = 0, const char* id = "1") {
    std::string s;
    for (int k = 0; k < n; ++k)
      s += std::to_string(t0 + 0.33 * k) + "," + id + "," + std::to_string(x) + "," +
           std::to_string(y) + "\n";
    return s;
  }

  static hrisk::testing::TempDir* dir_;
  static std::string scenario_, abstraction_;
};

hrisk::testing::TempDir* Cell::dir_ = nullptr;
std::string Cell::scenario_, Cell::abstraction_;

TEST_F(Cell, PredictFarAwayIsGoAndNearTheFastArmIsHalt) {
  auto far = sh(hrisk("predict --state 0.3,2.8,0,0 --time 0 --json"));
  ASSERT_EQ(far.exit_code, 0) << far.out;
  auto j = nlohmann::json::parse(far.out);
  EXPECT_EQ(j["verdict"], "GO");
  EXPECT_LT(j["probability"][1].get<double>(), 0.05);
  // Standing on the arc the link sweeps from the conveyor (180 deg) to the laser (90 deg), 1 m
  // from the base, while that fast move runs (plan seed 1: t = 3.5 s).
  auto near = sh(hrisk("predict --state 1.29,2.21,0,0 --time 3.5 --json"));
  ASSERT_EQ(near.exit_code, 0) << near.out;
  auto n = nlohmann::json::parse(near.out);
  EXPECT_TRUE(n["robot_fast"].get<bool>());
  EXPECT_EQ(n["verdict"], "HALT");
  EXPECT_GT(n["bad"].get<double>(), 0.5);
}

// predict and monitor with a calibration table (docs/prediction.md): the verdict on the larger
// of the model's bound and its bin's; a table of another abstraction refused.
TEST_F(Cell, PredictAndMonitorDecideOnTheCalibratedBound) {
  const auto hra = hrisk::abstraction::load_abstraction(abstraction_);
  ASSERT_TRUE(hra.abstraction) << hra.error;
  hrisk::workcell::Calibration c;
  c.abstraction_checksum = hrisk::workcell::abstraction_checksum(*hra.abstraction);
  // The checksum is the file's own XXH3 (what `xxhsum -H3 cell.hra` prints).
  std::ifstream in(abstraction_, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(c.abstraction_checksum, hrisk::abstraction::file_checksum(bytes));
  c.bins = hrisk::workcell::calibration_bins();
  auto table = [&](std::size_t decisions, const std::string& name) {
    for (auto& b : c.bins) b.decisions = decisions;
    hrisk::workcell::set_bounds(c.bins, c.confidence);
    return dir_->write(name, hrisk::workcell::calibration_json(c)).string();
  };
  const std::string rich = table(1000000, "rich.json");
  const double least = c.bins[0].bound;             // 4.9e-6
  const std::string poor = table(50, "poor.json");  // 0.094: above θ = 0.05
  auto go = sh(hrisk("predict --state 0.3,2.8,0,0 --time 0 --json --calibration " + rich));
  ASSERT_EQ(go.exit_code, 0) << go.out;
  auto j = nlohmann::json::parse(go.out);
  EXPECT_EQ(j["verdict"], "GO");
  EXPECT_GE(j["calibrated_upper"].get<double>(), least);
  EXPECT_GE(j["calibrated_upper"].get<double>(), j["model_upper"].get<double>());
  auto halt = sh(hrisk("predict --state 0.3,2.8,0,0 --time 0 --json --calibration " + poor));
  ASSERT_EQ(halt.exit_code, 0) << halt.out;
  EXPECT_EQ(nlohmann::json::parse(halt.out)["verdict"], "HALT");
  auto text = sh(hrisk("predict --state 0.3,2.8,0,0 --time 0 --calibration " + poor));
  EXPECT_NE(text.out.find("Calibrated (--calibration): P(impact) <= 0.094"), std::string::npos)
      << text.out;
  EXPECT_NE(text.out.find("Verdict: HALT"), std::string::npos) << text.out;
  // The monitor: every track's probability is calibrated, model_upper beside it.
  const auto d = monitor(standing(0.3, 2.8, 4), "--calibration " + rich);
  ASSERT_EQ(d.size(), 4u);
  const auto& tr = d[3]["tracks"][0];
  ASSERT_TRUE(tr.contains("model_upper")) << d[3];
  EXPECT_GE(tr["probability"][1].get<double>(), least);
  EXPECT_EQ(monitor(standing(0.3, 2.8, 4), "--calibration " + poor)[3]["decision"], "HALT");
  // Another abstraction's table: refused by both, naming the file and the field.
  c.abstraction_checksum ^= 1;
  const std::string other = table(1000000, "other.json");
  auto refused = sh(hrisk("predict --state 0.3,2.8,0,0 --time 0 --calibration " + other));
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.out.find(other + ": error: $.abstraction_checksum: the table was made with"),
            std::string::npos)
      << refused.out;
  auto m = sh(hrisk("monitor --calibration " + other) + " < /dev/null");
  EXPECT_EQ(m.exit_code, 1);
  EXPECT_NE(m.out.find("$.abstraction_checksum"), std::string::npos) << m.out;
  // A table made with an ideal tracker (tracker_sigma 0) for a noisy one: refused by both.
  const std::string mismatch = rich +
                               ": error: the calibration was made for a tracker noise of "
                               "0 m and this run assumes 0.05 m (--tracker-sigma)";
  auto p = sh(hrisk("predict --state 0.3,2.8,0,0 --tracker-sigma 0.05 --calibration " + rich));
  EXPECT_EQ(p.exit_code, 1);
  EXPECT_NE(p.out.find(mismatch), std::string::npos) << p.out;
  auto mm = sh(hrisk("monitor --tracker-sigma 0.05 --calibration " + rich) + " < /dev/null");
  EXPECT_EQ(mm.exit_code, 1);
  EXPECT_NE(mm.out.find(mismatch), std::string::npos) << mm.out;
}

TEST_F(Cell, PredictGeneralPathAgreesWithTheFastPath) {
  const std::string src = HRISK_SOURCE_DIR;
  for (const char* state : {"1.5,1.2,0.5,0.3", "2.6,2.0,-0.4,-0.6", "1.0,1.5,1.0,0"}) {
    for (const char* time : {"3", "9"}) {
      auto r = sh(hrisk(std::string("predict --state ") + state + " --time " + time +
                        " --no-early-exit --json --props " + src + "/examples/collision.pctl"));
      ASSERT_EQ(r.exit_code, 0) << r.out;
      auto j = nlohmann::json::parse(r.out);
      // collision.pctl: 0 "halt" (P>=0.05), 1 F impact_relative, 2 !contact U impact,
      // 3 G !impact = 1 - F impact.
      EXPECT_NEAR(1.0 - j["properties"][3]["value"].get<double>(), j["bad"].get<double>(), 1e-12)
          << state << " " << time;
      EXPECT_EQ(j["properties"][0]["value"].get<bool>(), j["bad"].get<double>() >= 0.05);
    }
  }
}

// The local DTMC holds the predictor's horizon of steps: a bound beyond it is an error for
// that property (its states at the horizon are absorbing), not a number; within it, a value.
TEST_F(Cell, PredictRefusesABoundBeyondTheLocalDtmcsHorizon) {
  hrisk::testing::TempDir dir;
  const auto props = dir.write("p.pctl",
                               "label \"impact\" = moving & !\"truncated\";\n"
                               "P=? [ F<=100000000 \"impact\" ]\nP=? [ F<=2 \"impact\" ]\n");
  auto r = sh("timeout 60 " +
              hrisk("predict --state 1.5,1.2,0.5,0.3 --time 3 --json --props " + props.string()));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  const auto error = j["properties"][0]["error"].get<std::string>();
  EXPECT_EQ(error.rfind("a step bound of 100000000 is beyond the horizon of ", 0), 0u) << error;
  EXPECT_NE(error.find(" steps this model was built for (its states at that step are absorbing)"),
            std::string::npos)
      << error;
  EXPECT_FALSE(j["properties"][0].contains("value"));
  EXPECT_TRUE(j["properties"][1].contains("value")) << j.dump();
}

TEST_F(Cell, PredictRejectsBadStatesAndMismatchedFiles) {
  auto bad = sh(hrisk("predict --state 1,2,nan,0"));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.out.find("--state expects x,y,vx,vy"), std::string::npos) << bad.out;
  auto outside = sh(hrisk("predict --state 10,10,0,0"));
  EXPECT_EQ(outside.exit_code, 1);
  EXPECT_NE(outside.out.find("outside the workspace"), std::string::npos) << outside.out;
  const std::string src = HRISK_SOURCE_DIR;
  auto mismatch = sh(std::string(HRISK_BINARY) + " predict --state 1,1,0,0 --scenario " + src +
                     "/examples/shoe-cell.yaml --abstraction " + abstraction_);
  EXPECT_EQ(mismatch.exit_code, 1);
  EXPECT_NE(mismatch.out.find("the abstraction was built for dx = 0.1 m"), std::string::npos)
      << mismatch.out;
}

// A tracker's estimate with noise: predict and monitor start from the cells its error allows
// (DecisionOptions::tracker_sigma); --props, which checks from one cell, is refused beside it.
TEST_F(Cell, PredictAndMonitorTakeTheTrackersNoise) {
  // 3 m out, walking past at 0.3 m/s: the point's bound is ~1e-8; 0.1 m of noise per sample
  // makes the differenced velocity uncertain by ~0.43 m/s, and some of it reaches the arm.
  auto point = sh(hrisk("predict --state 3,3,0.3,0 --time 3 --json --no-early-exit"));
  auto noisy =
      sh(hrisk("predict --state 3,3,0.3,0 --time 3 --json --no-early-exit --tracker-sigma 0.1"));
  ASSERT_EQ(point.exit_code, 0) << point.out;
  ASSERT_EQ(noisy.exit_code, 0) << noisy.out;
  const auto p = nlohmann::json::parse(point.out), n = nlohmann::json::parse(noisy.out);
  EXPECT_EQ(p["start_cells"], 1);
  EXPECT_GT(n["start_cells"].get<int>(), 9);
  EXPECT_EQ(n["tracker_sigma"], 0.1);
  EXPECT_LT(p["probability"][1].get<double>(), 1e-6) << point.out;
  EXPECT_GT(n["probability"][1].get<double>(), 1e-3) << noisy.out;
  auto text = sh(hrisk("predict --state 0.3,2.8,0,0 --tracker-sigma 0.1"));
  EXPECT_NE(text.out.find("a tracker's estimate with 0.1 m of noise: the prediction starts from"),
            std::string::npos)
      << text.out;
  auto props = sh(hrisk("predict --state 0.3,2.8,0,0 --tracker-sigma 0.1 --props " +
                        std::string(HRISK_SOURCE_DIR) + "/examples/collision.pctl"));
  EXPECT_EQ(props.exit_code, 1);
  EXPECT_NE(props.out.find("with --tracker-sigma the prediction starts from several"),
            std::string::npos)
      << props.out;
  for (const char* bad : {"-0.1", "nan", "2"}) {
    auto r = sh(hrisk(std::string("predict --state 0.3,2.8,0,0 --tracker-sigma ") + bad));
    EXPECT_NE(r.exit_code, 0) << bad;
    EXPECT_NE(r.out.find("--tracker-sigma"), std::string::npos) << r.out;
    auto m = sh(hrisk(std::string("monitor --tracker-sigma ") + bad) + " < /dev/null");
    EXPECT_NE(m.exit_code, 0) << bad;
    EXPECT_NE(m.out.find("--tracker-sigma"), std::string::npos) << m.out;
  }
  // The monitor with the noise: the same stream decides, the predictions from the spread.
  const auto d = monitor("t,id,x,y\n" + standing(0.3, 2.8, 3), "--tracker-sigma 0.05");
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[2]["decision"], "GO") << d[2].dump();
}

// A state the predictor cannot represent (20 m/s) is a HALT with its status, not an abort.
TEST_F(Cell, PredictBeyondTheVelocityRangeIsAHaltWithTheReason) {
  auto r = sh(hrisk("predict --state 1,1,20,0 --json"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["verdict"], "HALT");
  EXPECT_EQ(j["status"], "outside the velocity range");
  EXPECT_NE(j["decided_by"].get<std::string>().find("velocity (20, 0) m/s beyond"),
            std::string::npos)
      << j.dump();
  EXPECT_EQ(j["probability"], nlohmann::json::array({0.0, 1.0}));
  auto text = sh(hrisk("predict --state 1,1,20,0"));
  EXPECT_NE(text.out.find("Verdict: HALT (cannot predict: outside the velocity range"),
            std::string::npos)
      << text.out;
  auto general = sh(hrisk("predict --state 1,1,20,0 --props " + std::string(HRISK_SOURCE_DIR) +
                          "/examples/collision.pctl"));
  EXPECT_EQ(general.exit_code, 1);
  EXPECT_NE(general.out.find("the general path cannot start from this state either"),
            std::string::npos)
      << general.out;
}

TEST_F(Cell, MonitorGoesOnceItKnowsTheVelocityOfAPersonFarAway) {
  auto d = monitor("t,id,x,y\n" + standing(0.3, 2.8, 5));
  ASSERT_EQ(d.size(), 5u);
  // A new track, velocity unknown: walking at up to the abstraction's top speed it could not
  // reach the moving arm within the horizon from there (the first-sighting rule), so GO without
  // a prediction.
  EXPECT_EQ(d[0]["decision"], "GO") << d[0].dump();
  EXPECT_FALSE(d[0]["tracks"][0].contains("latency_ms")) << d[0].dump();
  for (std::size_t k = 1; k < d.size(); ++k) EXPECT_EQ(d[k]["decision"], "GO") << d[k].dump();
  EXPECT_TRUE(d[1]["tracks"][0].contains("latency_ms"));
}

TEST_F(Cell, MonitorHaltsOnEveryKindOfBadInput) {
  auto first_halt_reason = [](const std::vector<nlohmann::json>& d) -> std::string {
    for (const auto& j : d)
      if (j["decision"] == "HALT" && j.contains("reason") &&
          j["reason"].get<std::string>().find("new track") == std::string::npos)
        return j["reason"].get<std::string>();
    return "";
  };
  const std::string good = standing(0.3, 2.8, 3);
  EXPECT_EQ(first_halt_reason(monitor(good + "1.0,1,nan,2.8\n")),
            "bad input at line 4: t, x and y must be finite (found NaN or infinity)");
  EXPECT_EQ(first_halt_reason(monitor(good + "garbage\n")),
            "bad input at line 4: expected 4 comma-separated fields t,id,x,y, found 1");
  EXPECT_EQ(first_halt_reason(monitor(good + "0.1,1,0.3,2.8\n")),
            "time went backwards at line 4: 0.1 after 0.66");
  EXPECT_EQ(first_halt_reason(monitor(good + "{\"t\": 0.99, \"id\": 1}\n")),
            "bad input at line 4: expected a number for \"x\"");
  EXPECT_NE(
      first_halt_reason(monitor(good + standing(9.0, 9.0, 1, 0.99))).find("outside the workspace"),
      std::string::npos);
  // A second person keeps the ticks going while the first one vanishes in mid-floor.
  std::string both;
  for (int k = 0; k < 8; ++k) {
    const std::string t = std::to_string(0.33 * k);
    if (k < 3) both += t + ",a,2.0,2.0\n";
    both += t + ",b,0.3,0.3\n";
  }
  auto stale = monitor(both);
  EXPECT_NE(first_halt_reason(stale).find("person a: stale track"), std::string::npos)
      << first_halt_reason(stale);
  auto slow = monitor(standing(0.3, 2.8, 3), "--deadline-ms 0.000001");
  EXPECT_NE(first_halt_reason(slow).find("deadline overrun"), std::string::npos);
}

// Three ticks, then silence with stdin open: the last tick's decision (by the tick timer,
// dt/2 after its line) and the watchdog's HALT (max age 1.5 dt after it) come without further
// input, on a real pipe in wall-clock time (the ticks are written once the monitor has had 3 s
// to load its cell, so that a slow machine or a sanitizer measures the loop, not the loading).
TEST_F(Cell, MonitorDecidesTheLastTickAndHaltsOnASilentTrackerWithoutInput) {
  const auto stamp = dir_->path() / "written";
  const std::string cmd =
      "{ sleep 3; printf '" + standing(0.3, 2.8, 3) + "'; date +%s.%N > " + stamp.string() +
      "; sleep 3; } | " + hrisk("monitor") +
      " | while IFS= read -r l; do printf '%s %s\\n' \"$(date +%s.%N)\" \"$l\"; done";
  const auto r = sh(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const double written = std::stod(hrisk::testing::read_file(stamp));
  std::istringstream lines(r.out);
  std::string line;
  std::optional<double> last_tick, watchdog;
  while (std::getline(lines, line)) {
    const auto space = line.find(' ');
    const double at = std::stod(line.substr(0, space));
    const auto j = nlohmann::json::parse(line.substr(space + 1));
    // The monitor loads its cell during the first 3 s (its watchdog halts meanwhile: no
    // tracker yet); the clock starts when the three ticks are written.
    if (j["t"] == 0.66 && j.contains("plan_time") && !last_tick) last_tick = at - written;
    if (last_tick && j["code"] == "watchdog" && !watchdog) {
      watchdog = at - written;
      EXPECT_EQ(j["decision"], "HALT");
      EXPECT_NE(j["reason"].get<std::string>().find("no complete tick for"), std::string::npos);
    }
  }
  ASSERT_TRUE(last_tick) << r.out;
  ASSERT_TRUE(watchdog) << r.out;
  EXPECT_LT(*last_tick, 1.5) << r.out;
  EXPECT_LT(*watchdog, 1.5) << r.out;
  EXPECT_GT(*watchdog, 0.4) << r.out;  // not before the max age (0.495 s after the last tick)
}

// Robot lines: beside the arc the link sweeps from t = 3.5 s (plan seed 1), a robot another
// device holds at rest, and that stays held, gives GO; the same robot resuming gives HALT.
TEST_F(Cell, MonitorJudgesTheRobotItIsToldAbout) {
  auto stream = [](const std::string& mode) {
    std::string s;
    for (int k = 0; k < 4; ++k) {
      const std::string t = std::to_string(0.33 * k);
      s += "{\"t\": " + t + ", \"robot\": {\"mode\": \"" + mode +
           "\", \"plan_time\": 3.5, \"rate\": 0}}\n";
      s += t + ",7,1.29,2.21\n";
      s += "{\"t\": " + t + ", \"end\": true}\n";
    }
    return s;
  };
  const auto held = monitor(stream("held"));
  ASSERT_EQ(held.size(), 4u);
  for (const auto& j : held) {
    EXPECT_EQ(j["decision"], "GO") << j.dump();
    EXPECT_EQ(j["code"], "held") << j.dump();
    EXPECT_EQ(j["robot_mode"], "held") << j.dump();
  }
  const auto resuming = monitor(stream("resuming"));
  ASSERT_EQ(resuming.size(), 4u);
  for (const auto& j : resuming) EXPECT_EQ(j["decision"], "HALT") << j.dump();
  EXPECT_EQ(resuming[3]["code"], "impact_bound") << resuming[3].dump();
}

TEST_F(Cell, MonitorFollowsTheCommittedTrajectoryOfARobotWithoutAProgram) {
  // The arm at the conveyor (θ = π, ρ = 1.2): swung towards the person beside the arc at
  // 1.4 rad/s, or held where it is, sampled every 10 ms over 1.5 s; or a malformed trajectory.
  auto trajectory = [](double speed) {
    std::string q;
    for (int i = 0; i <= 150; ++i)
      q += (i ? ", [" : "[") + std::to_string(3.141592653589793 - speed * 0.01 * i) + ", 1.2]";
    return R"({"dt": 0.01, "q": [)" + q + "]}";
  };
  auto stream = [](const std::string& traj) {
    std::string s;
    for (int k = 0; k < 4; ++k) {
      const std::string t = std::to_string(0.33 * k);
      s += "{\"t\": " + t + R"(, "robot": {"mode": "running", "trajectory": )" + traj + "}}\n";
      s += t + ",7,1.29,2.21\n";
      s += "{\"t\": " + t + ", \"end\": true}\n";
    }
    return s;
  };
  const auto towards = monitor(stream(trajectory(1.4)));
  ASSERT_EQ(towards.size(), 4u);
  for (const auto& j : towards) EXPECT_EQ(j["decision"], "HALT") << j.dump();
  EXPECT_EQ(towards[0]["code"], "unknown_velocity") << towards[0].dump();
  EXPECT_EQ(towards[3]["code"], "impact_bound") << towards[3].dump();
  EXPECT_EQ(towards[3]["plan_time"], 0) << towards[3].dump();
  const auto still = monitor(stream(trajectory(0)));
  ASSERT_EQ(still.size(), 4u);
  for (const auto& j : still) EXPECT_EQ(j["decision"], "GO") << j.dump();
  const auto zero_dt = monitor(stream(R"({"dt": 0, "q": [[3.14, 1.2], [3.14, 1.2]]})"));
  ASSERT_FALSE(zero_dt.empty());
  for (const auto& j : zero_dt) EXPECT_EQ(j["decision"], "HALT") << j.dump();
  EXPECT_EQ(zero_dt[0]["code"], "bad_input");
  EXPECT_EQ(zero_dt[0]["reason"],
            R"(bad input at line 1: "robot"."trajectory"."dt" must be finite and positive, )"
            R"(found 0)");
  std::string beyond = trajectory(0);
  beyond.replace(beyond.rfind("1.2]"), 3, "1.5");  // the last sample beyond the reach
  const auto out_of_reach = monitor(stream(beyond));
  ASSERT_EQ(out_of_reach.size(), 4u);
  for (const auto& j : out_of_reach) {
    EXPECT_EQ(j["decision"], "HALT") << j.dump();
    EXPECT_EQ(j["code"], "robot_state") << j.dump();
  }
  EXPECT_EQ(out_of_reach[1]["reason"],
            "robot line 4: trajectory q[150]: rho = 1.5 m is outside the robot's reach [0.3, 1.4] "
            "m");
}

TEST_F(Cell, MonitorNeverCrashesOnRandomBytes) {
  std::mt19937 rng(3);
  std::string junk;
  for (int i = 0; i < 20000; ++i) junk += static_cast<char>(rng() % 256);
  auto d = monitor(standing(0.3, 2.8, 3) + junk);
  ASSERT_FALSE(d.empty());
  for (const auto& j : d) EXPECT_TRUE(j["decision"] == "HALT" || j["decision"] == "GO");
  EXPECT_EQ(d.back()["decision"], "HALT");
}

// A tracker jump across the view in one period (an ID swap), 42 m/s, on the shipped 5 cm cell:
// beyond the speeds the predictor can represent, while the arm moves. The monitor answers HALT
// with the reason and keeps running (it used to die on an uncaught exception).
/// The shipped cell's abstraction (5 cm) in `dir`, built by hrisk abstract; its path.
std::string shipped_abstraction(const hrisk::testing::TempDir& dir) {
  const std::string hra = (dir.path() / "cell.hra").string();
  const auto r = sh(std::string(HRISK_BINARY) + " abstract " + HRISK_SOURCE_DIR +
                    "/examples/motion-model-0.33.json --dx 0.05 --dt 0.33 --out " + hra);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return hra;
}

TEST(Monitor, ATrackerJumpIsAHaltWithItsReasonNotACrash) {
  hrisk::testing::TempDir dir;
  const std::string src = HRISK_SOURCE_DIR;
  const std::string hra = shipped_abstraction(dir);
  const auto input = dir.write("in.csv",
                               "3.00,1,-2.9,-3.4\n3.33,1,-2.9,-3.4\n3.66,1,-2.9,-3.4\n"
                               "3.99,1,6.9,6.4\n4.32,1,6.9,6.4\n4.65,1,6.9,6.4\n");
  const auto r = sh(std::string(HRISK_BINARY) + " monitor --scenario " + src +
                    "/examples/shoe-cell.yaml --abstraction " + hra + " < " + input.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::vector<nlohmann::json> lines;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] == '{') lines.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(lines.size(), 6u) << r.out;
  EXPECT_EQ(lines[3]["decision"], "HALT");
  EXPECT_NE(lines[3]["reason"].get<std::string>().find("cannot predict this state"),
            std::string::npos)
      << lines[3].dump();
}

// The issue's reproducer: `stop_time: 3` on the shipped 5 cm cell is a horizon of 11 steps,
// whose prediction used to take 30 s and 1 GB without a word. It is a HALT over the
// predictor's work budget.
TEST(Predict, AHorizonTooLongForTheGridIsAHaltOverBudgetNotHalfAMinute) {
  hrisk::testing::TempDir dir;
  const std::string src = HRISK_SOURCE_DIR;
  const std::string hra = shipped_abstraction(dir);
  std::ifstream in(src + "/examples/shoe-cell.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string yaml = ss.str();
  const auto pos = yaml.find("stop_time: 1.0");
  ASSERT_NE(pos, std::string::npos);
  yaml.replace(pos, 14, "stop_time: 3.0");
  const auto scenario = dir.write("long.yaml", yaml);
  const auto r = sh(std::string(HRISK_BINARY) + " predict --state 2,2,1,0 --time 2 --json" +
                    " --scenario " + scenario.string() + " --abstraction " + hra);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  EXPECT_EQ(j["steps"], 11);
  EXPECT_EQ(j["verdict"], "HALT");
  EXPECT_EQ(j["status"], "over budget");
  // How soon it stops is a benchmark's claim, not this test's (about 0.5 s in Release, 1.4 s
  // under ASan): here, that the budget stopped it.
  EXPECT_NE(j["decided_by"].get<std::string>().find("more than 2e+06 states over its 11 steps"),
            std::string::npos)
      << j.dump();
}

}  // namespace
