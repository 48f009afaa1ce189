// `hrisk simulate` end to end on a coarse abstraction: outputs, reproducibility, errors.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli/run.hpp"
#include "tests/support/shared_data.hpp"
#include "tests/support/temp_dir.hpp"

namespace hrisk::sim {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) { return ::hrisk::testing::read_file(p); }

/// The CSV without the columns that measure time (latencies, run time).
std::string without_timings(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out;
  std::vector<bool> keep;
  for (bool header = true; std::getline(in, line); header = false) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
    if (header)
      for (const auto& f : fields) keep.push_back(f.rfind("latency", 0) != 0 && f != "run_s");
    for (std::size_t i = 0; i < fields.size(); ++i)
      if (i < keep.size() && keep[i]) out += fields[i] + ",";
    out += "\n";
  }
  return out;
}

class SimulateCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(HRISK_BINARY)) << "hrisk not built at " HRISK_BINARY;
    ASSERT_EQ(hrisk("simulate --help"), 0) << "hrisk simulate is not registered: " << err_;
    // The bundled cell on a 10 cm grid, so that the abstraction builds in a moment.
    std::string cell = read(HRISK_SOURCE_DIR "/examples/shoe-cell.yaml");
    const auto at = cell.find("dx: 0.05");
    ASSERT_NE(at, std::string::npos);
    cell.replace(at, 8, "dx: 0.1");
    scenario_ = dir_.write("cell.yaml", cell).string();
    abstraction_ = (dir_.path() / "cell.hra").string();
    ASSERT_EQ(hrisk("abstract " HRISK_SOURCE_DIR "/examples/motion-model.json --dx 0.1 --dt 0.33 "
                    "--out " +
                    abstraction_),
              0)
        << err_;
  }
  int hrisk(const std::string& args) {
    const auto r = ::hrisk::testing::hrisk_apart(args, dir_.path());
    err_ = r.err;
    out_ = r.out;
    return r.exit_code;
  }
  std::string simulate(const std::string& out, const std::string& extra = "", int days = 2) {
    return "simulate --scenario " + scenario_ + " --abstraction " + abstraction_ +
           " --hours 0.3 --days " + std::to_string(days) +
           " --thresholds 0.01,0.1 --seed 3 --arrivals-per-hour 120 --model " +
           HRISK_SOURCE_DIR "/examples/motion-model.json --no-plot --out " +
           (dir_.path() / out).string() + extra;
  }
  testing::TempDir dir_;
  std::string scenario_, abstraction_, err_, out_;
};

TEST_F(SimulateCommand, WritesOutcomesThatAddUpAndRepeatBitForBit) {
  ASSERT_EQ(hrisk(simulate("a")), 0) << err_;
  ASSERT_EQ(hrisk(simulate("b", " --threads 1")), 0) << err_;
  const fs::path a = dir_.path() / "a", b = dir_.path() / "b";
  // Any number of threads, the same numbers.
  for (const char* f : {"trace.csv", "impacts.csv", "ratios.csv", "summary.csv", "paired.csv",
                        "matched.csv", "matched.json", "calibration.csv"})
    EXPECT_EQ(read(a / f), read(b / f)) << f;
  EXPECT_EQ(without_timings(read(a / "outcomes.csv")), without_timings(read(b / "outcomes.csv")));
  const auto j = nlohmann::json::parse(read(a / "outcomes.json"));
  // none, 6 proximity ranges, 5 SSM speeds, SSM measured, two thresholds; two days each.
  ASSERT_EQ(j["settings"].size(), 15u);
  ASSERT_EQ(j["outcomes"].size(), 30u);
  bool tracked = false;
  for (const auto& o : j["outcomes"]) {
    EXPECT_DOUBLE_EQ(o["halted_s"].get<double>() + o["running_s"].get<double>(),
                     o["total_s"].get<double>())
        << o["setting"];
    EXPECT_LE(o["impacts_robot_moving"].get<int>(), o["contacts"].get<int>());
    tracked = tracked || o["tracked_steps"].get<int>() > 0;
    if (o["policy"] == "none") {
      EXPECT_EQ(o["halted_s"], 0);
    }
  }
  EXPECT_TRUE(tracked);
  // Paired days: every setting sees the same operators on day d (and day 1 is another day).
  for (const auto& o : j["outcomes"])
    EXPECT_EQ(o["tracked_steps"], j["outcomes"][o["day"].get<int>()]["tracked_steps"])
        << o["setting"] << " day " << o["day"];
  EXPECT_NE(j["outcomes"][0]["tracked_steps"], j["outcomes"][1]["tracked_steps"]);
  EXPECT_EQ(j["outcomes"][0]["setting"], "none");
  EXPECT_EQ(j["outcomes"][2]["policy"], "proximity");
  // The paper's range, from the paths, is one of the swept ranges.
  const double range = j["proximity"]["range_m"];
  EXPECT_GT(range, 1.0);
  EXPECT_LT(range, 4.0);
  EXPECT_DOUBLE_EQ(j["proximity"]["ranges_m"][3].get<double>(), range);
  EXPECT_EQ(j["ratios"].size(), 2u);
  EXPECT_TRUE(j["provenance"]["held_out"].is_null());
  EXPECT_EQ(j["provenance"]["operator_model"]["path"],
            HRISK_SOURCE_DIR "/examples/motion-model.json");
  // Matched safety: share × {proximity, iso_ssm} × θ, the keys in the documented order.
  const auto m = nlohmann::ordered_json::parse(read(a / "matched.json"));
  ASSERT_EQ(m.size(), 4u);
  const std::vector<std::string> keys = {"fast_share",      "baseline",
                                         "threshold",       "impacts_per_day",
                                         "halted_fraction", "baseline_halted_fraction",
                                         "ratio",           "ratio_ci95"};
  for (const auto& row : m) {
    std::vector<std::string> first;
    for (auto it = row.begin(); it != row.end() && first.size() < keys.size(); ++it)
      first.push_back(it.key());
    EXPECT_EQ(first, keys);
    EXPECT_EQ(row["ratio_ci95"].size(), 2u);
    // A ratio exactly when the predictor's impact rate lies inside the sweep.
    EXPECT_EQ(row["ratio"].is_null(), row["out_of_range"].get<bool>()) << row;
  }
  EXPECT_EQ(m[0]["baseline"], "proximity");
  EXPECT_EQ(m[1]["baseline"], "iso_ssm");
  EXPECT_EQ(read(a / "matched.csv").substr(0, read(a / "matched.csv").find('\n')),
            "fast_share,baseline,threshold,impacts_per_day,halted_fraction,"
            "baseline_halted_fraction,ratio,ratio_ci95_low,ratio_ci95_high,"
            "impacts_per_day_ci95_low,impacts_per_day_ci95_high,halted_fraction_ci95_low,"
            "halted_fraction_ci95_high,out_of_range,replicates_out_of_range");
  // Another seed, other days.
  ASSERT_EQ(hrisk(simulate("c").replace(simulate("c").find("--seed 3"), 8, "--seed 4")), 0);
  EXPECT_NE(read(a / "trace.csv"), read(dir_.path() / "c" / "trace.csv"));
}

// The figures of a study where a baseline's sweep matches no θ (the predictor's impact rate
// below it everywhere, as on every held-out scene with the in-step rule): the panel says so
// instead of the script failing on a log axis without data (README's simulate, exit 1).
TEST_F(SimulateCommand, TheFiguresDrawAStudyWithoutAMatchedValue) {
  if (std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "python3-matplotlib is not installed";
  ASSERT_EQ(hrisk(simulate("a")), 0) << err_;
  const fs::path a = dir_.path() / "a";
  // Every ratio of matched.csv missing (the columns after halted_fraction emptied).
  std::istringstream in(read(a / "matched.csv"));
  std::string line, out;
  std::getline(in, line);
  out = line + "\n";
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    for (std::size_t i = 5; i < 11 && i < f.size(); ++i) f[i].clear();
    for (std::size_t i = 0; i < f.size(); ++i) out += (i ? "," : "") + f[i];
    out += "\n";
  }
  std::ofstream(a / "matched.csv") << out;
  const auto r = ::hrisk::testing::sh(
      "/usr/bin/python3 " HRISK_SOURCE_DIR "/scripts/plot_simulate.py " + a.string() + " 2>&1");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(fs::exists(a / "fig_matched.png")) << r.out;
}

TEST_F(SimulateCommand, RefusesADayWithoutPathsAndAnUnreachableFastShare) {
  EXPECT_EQ(hrisk("simulate --scenario " + scenario_ + " --abstraction " + abstraction_ +
                  " --out " + (dir_.path() / "x").string()),
            1);
  EXPECT_EQ(err_,
            "hrisk simulate: error: give the operators' paths: --trajectories FILES (e.g. "
            "ETH/UCY) and/or --model motion-model.json\n");
  EXPECT_EQ(hrisk(simulate("y", " --fast-share 0.99")), 1);
  EXPECT_NE(err_.find("--fast-share 0.99: the task program of"), std::string::npos) << err_;
  EXPECT_EQ(hrisk(simulate("z", "", 0)), 1);
  EXPECT_EQ(err_, "hrisk simulate: error: --days must be at least 1\n");
  EXPECT_EQ(hrisk(simulate("w", " --predictor-model " HRISK_SOURCE_DIR "/examples/shoe-cell.yaml")),
            1);
}

TEST_F(SimulateCommand, SaysWhetherTheOperatorsAreHeldOutFromThePredictorsModel) {
  // The operators are simulated from the very model the abstraction was built from.
  ASSERT_EQ(
      hrisk(simulate("v", " --predictor-model " HRISK_SOURCE_DIR "/examples/motion-model.json", 1)),
      0)
      << err_;
  const auto j = nlohmann::json::parse(read(dir_.path() / "v" / "outcomes.json"));
  EXPECT_EQ(j["provenance"]["held_out"], false);
  EXPECT_FALSE(j["provenance"]["predictor_model"]["training_files"].empty());
}

TEST_F(SimulateCommand, LeaveOneSceneOutOperatorsAreHeldOutAndTheRangeIsThePapers) {
  const std::string data = HRISK_SHARED_DIR "/data/ethucy/";
  HRISK_NEEDS_SHARED(data + "biwi_hotel.txt", "ETH/UCY data");
  // A model fitted on three scenes; the operators walk the fourth.
  const std::string model = (dir_.path() / "loso.json").string();
  const std::string hra = (dir_.path() / "loso.hra").string();
  ASSERT_EQ(hrisk("fit " + data + "crowds_zara01.txt " + data + "crowds_zara03.txt " + data +
                  "students001.txt --out " + model),
            0)
      << err_;
  ASSERT_EQ(hrisk("abstract " + model + " --dx 0.1 --dt 0.33 --out " + hra), 0) << err_;
  auto run = [&](const std::string& out, const std::string& tracks) {
    return hrisk("simulate --scenario " + scenario_ + " --abstraction " + hra +
                 " --predictor-model " + model + " --trajectories " + tracks +
                 " --hours 0.2 --thresholds 0.01 --no-plot --out " + (dir_.path() / out).string());
  };
  ASSERT_EQ(run("held", data + "biwi_hotel.txt"), 0) << err_;
  auto j = nlohmann::json::parse(read(dir_.path() / "held" / "outcomes.json"));
  EXPECT_EQ(j["provenance"]["held_out"], true);
  EXPECT_EQ(j["provenance"]["operator_tracks"].size(), 1u);
  EXPECT_EQ(j["provenance"]["operator_tracks"][0]["sha256"].get<std::string>().size(), 64u);
  // The 99.9th percentile of the distance walked in T_stop = 1 s on the hotel scene: 2.2-2.3 m
  // (issue 12), not the 1.6 m of 1.6 m/s × 1 s.
  EXPECT_GT(j["proximity"]["range_m"].get<double>(), 2.2);
  EXPECT_LT(j["proximity"]["range_m"].get<double>(), 2.35);
  ASSERT_EQ(run("seen", data + "biwi_hotel.txt " + data + "students001.txt"), 0) << err_;
  j = nlohmann::json::parse(read(dir_.path() / "seen" / "outcomes.json"));
  EXPECT_EQ(j["provenance"]["held_out"], false);
  EXPECT_NE(j["provenance"]["held_out_reason"].get<std::string>().find("students001.txt"),
            std::string::npos);
}

namespace replay {

/// A decision line without its timings (the replay's wall clock is another).
nlohmann::json without_latency(nlohmann::json j) {
  j.erase("latency_ms");
  if (j.contains("tracks"))
    for (auto& t : j["tracks"]) t.erase("latency_ms");
  return j;
}

std::vector<nlohmann::json> lines_of(const std::string& text) {
  std::vector<nlohmann::json> out;
  std::stringstream ss(text);
  for (std::string line; std::getline(ss, line);)
    if (!line.empty()) out.push_back(without_latency(nlohmann::json::parse(line)));
  return out;
}

}  // namespace replay

// What the simulation evaluates is what a controller runs: the recorded stream of the first day,
// fed to `hrisk monitor` with the command the recording names, gives the same decision at every
// tick (issue "One decision, as a controller runs it").
TEST_F(SimulateCommand, TheMonitorReplaysTheRecordedDayToTheSameDecisions) {
  const fs::path record = dir_.path() / "rec";
  // Operators on recorded paths from a scene when the shared data is there (held-out style),
  // else on the bundled simulated ones.
  const std::string hotel = HRISK_SHARED_DIR "/data/ethucy/biwi_hotel.txt";
  const std::string paths =
      fs::exists(hotel) ? hotel : std::string(HRISK_SOURCE_DIR "/examples/trajectories.csv");
  const std::string cmd = "simulate --scenario " + scenario_ + " --abstraction " + abstraction_ +
                          " --hours 0.3 --days 1 --thresholds 0.01,0.1 --seed 5 "
                          "--arrivals-per-hour 120 --fast-share 0.4 --trajectories " +
                          paths + " --no-plot --out " + (dir_.path() / "out").string() +
                          " --record " + record.string();
  ASSERT_EQ(hrisk(cmd), 0) << err_;
  std::size_t settings = 0;
  for (const char* setting : {"hrisk@0.01", "hrisk@0.1"}) {
    const fs::path folder = record / setting;
    ASSERT_TRUE(fs::exists(folder / "stream.jsonl")) << folder;
    std::string replay = ::hrisk::testing::read_file(folder / "replay.txt");
    ASSERT_EQ(replay.rfind("hrisk monitor ", 0), 0u) << replay;
    replay.replace(0, 5, HRISK_BINARY);
    while (!replay.empty() && replay.back() == '\n') replay.pop_back();
    const auto run = ::hrisk::testing::sh(replay);
    ASSERT_EQ(run.exit_code, 0) << replay << "\n" << run.out;
    const auto recorded = replay::lines_of(::hrisk::testing::read_file(folder / "decisions.jsonl"));
    const auto replayed = replay::lines_of(run.out);
    ASSERT_EQ(replayed.size(), recorded.size()) << setting;
    ASSERT_GT(recorded.size(), 3000u);  // 0.3 h of 0.33 s ticks
    std::size_t halts = 0, people = 0;
    for (std::size_t k = 0; k < recorded.size(); ++k) {
      ASSERT_EQ(replayed[k], recorded[k]) << setting << " tick " << k;
      halts += recorded[k]["decision"] == "HALT";
      people += recorded[k]["tracks"].size();
    }
    EXPECT_GT(people, 100u) << setting;  // the day had people in it
    EXPECT_GT(halts, 0u) << setting;
    ++settings;
  }
  EXPECT_EQ(settings, 2u);
}

// The calibration layer end to end: a run writes the table of its GO decisions; a second run
// on other days decides on it, and every decision's bound is at least its bin's.
TEST_F(SimulateCommand, WritesACalibrationTableAndDecidesOnIt) {
  const fs::path table = dir_.path() / "cal.json";
  ASSERT_EQ(hrisk(simulate("a", " --write-calibration " + table.string())), 0) << err_;
  EXPECT_NE(out_.find("wrote the calibration table " + table.string()), std::string::npos) << out_;
  const auto j = nlohmann::json::parse(read(table));
  EXPECT_EQ(j["format"], "hrisk-calibration");
  EXPECT_EQ(j["confidence"], 0.95);
  ASSERT_EQ(j["bins"].size(), 7u);
  // Its counts are the GO decisions of calibration.csv, the two θ pooled, a (day, person,
  // step) that both decided counted once: at least the larger setting's, at most their sum.
  std::size_t pooled = 0, in_csv = 0, largest = 0;
  for (const auto& b : j["bins"]) pooled += b["decisions"].get<std::size_t>();
  std::map<std::string, std::size_t> per_theta;
  std::istringstream csv(read(dir_.path() / "a" / "calibration.csv"));
  std::string line;
  std::getline(csv, line);
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    per_theta[f[1]] += std::stoull(f[4]);
    in_csv += std::stoull(f[4]);
  }
  for (const auto& [theta, n] : per_theta) largest = std::max(largest, n);
  EXPECT_GT(pooled, 0u);
  EXPECT_GE(pooled, largest);
  EXPECT_LE(pooled, in_csv);
  // Other days, deciding on the table: the bounds of calibration.csv are the calibrated ones.
  const fs::path record = dir_.path() / "rec";
  const std::string again =
      simulate("b", " --calibration " + table.string() + " --record " + record.string())
          .replace(simulate("b").find("--seed 3"), 8, "--seed 5");
  ASSERT_EQ(hrisk(again), 0) << err_;
  const double least = j["bins"][0]["bound"];
  std::istringstream csv2(read(dir_.path() / "b" / "calibration.csv"));
  std::getline(csv2, line);
  std::size_t decided = 0;
  while (std::getline(csv2, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (std::stoull(f[4]) == 0) continue;
    decided += std::stoull(f[4]);
    EXPECT_GE(std::stod(f[7]), least * (1 - 1e-5)) << line;  // mean_upper, 6 digits
  }
  EXPECT_GT(decided, 0u);
  // The monitor with the same table replays the recorded day to the same decisions, and says
  // both bounds.
  std::string replay = ::hrisk::testing::read_file(record / "hrisk@0.01" / "replay.txt");
  ASSERT_NE(replay.find(" --calibration " + table.string()), std::string::npos) << replay;
  replay.replace(0, 5, HRISK_BINARY);
  while (!replay.empty() && replay.back() == '\n') replay.pop_back();
  const auto run = ::hrisk::testing::sh(replay);
  ASSERT_EQ(run.exit_code, 0) << replay << "\n" << run.out;
  const auto recorded =
      replay::lines_of(::hrisk::testing::read_file(record / "hrisk@0.01" / "decisions.jsonl"));
  const auto replayed = replay::lines_of(run.out);
  ASSERT_EQ(replayed.size(), recorded.size());
  std::size_t calibrated = 0;
  for (std::size_t k = 0; k < recorded.size(); ++k) {
    ASSERT_EQ(replayed[k], recorded[k]) << "tick " << k;
    for (const auto& tr : recorded[k]["tracks"])
      if (tr.contains("model_upper")) {
        ++calibrated;
        EXPECT_GE(tr["probability"][1].get<double>(), least * (1 - 1e-9)) << tr;
        EXPECT_GE(tr["probability"][1].get<double>(), tr["model_upper"].get<double>()) << tr;
      }
  }
  EXPECT_GT(calibrated, 0u);
  // A table is an input: writing it over one is refused; a damaged one is located.
  EXPECT_EQ(hrisk(simulate("c", " --write-calibration " + abstraction_)), 1);
  EXPECT_NE(err_.find(abstraction_), std::string::npos) << err_;
  const auto bad = dir_.write("bad.json", "{\"format\": \"hrisk-calibration\"}");
  EXPECT_EQ(hrisk(simulate("d", " --calibration " + bad.string())), 1);
  EXPECT_NE(err_.find(bad.string() + ": error: $.version: missing field"), std::string::npos)
      << err_;
}

}  // namespace
}  // namespace hrisk::sim
