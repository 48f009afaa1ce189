// Every numeric option's range: values outside it (nan, infinities, negatives for unsigned
// options, absurd sizes) are refused with the option's name and the range, before any work;
// work that follows from several options is estimated first and refused with the limit.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/cli_options.hpp"
#include "tests/cli/run.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using Outcome = hrisk::testing::Run;

// Every run is bounded by timeout(1): a regression that hangs fails (exit 124) instead of
// stalling the suite. The binary must exist: a missing one is a failure, never a skip.
Outcome hrisk(const std::string& args) { return hrisk::testing::hrisk(args, 60); }

const std::string kExamples = std::string(HRISK_SOURCE_DIR) + "/examples/";
const std::string kHelp = "Run with --help for more information.\n";

// A refused option: CLI11's exit code for a failed validation, and exactly this message.
void expect_refused(const std::string& args, const std::string& message) {
  SCOPED_TRACE(args);
  const Outcome r = hrisk(args);
  EXPECT_EQ(r.exit_code, 105) << r.out;
  EXPECT_EQ(r.out, message + "\n" + kHelp);
}

// Issue 26: exit codes 106, 109 and 114 where the docs said 105. docs/json-output.md's table
// of exit codes is the contract: every row's example exits with its code, and the table
// lists exactly the codes hrisk uses (CLI11's for a wrong command line, 0 and 1 otherwise).
TEST(Options, ExitCodesAreTheDocumentedOnes) {
  std::ifstream doc(std::string(HRISK_SOURCE_DIR) + "/docs/json-output.md");
  ASSERT_TRUE(doc) << "docs/json-output.md";
  std::string line;
  bool inside = false;
  std::vector<int> codes;
  while (std::getline(doc, line)) {
    if (line.rfind("## ", 0) == 0) inside = line == "## Exit codes";
    if (!inside || line.rfind("| ", 0) != 0 || line.rfind("| code", 0) == 0) continue;
    const int code = std::stoi(line.substr(2));
    const auto example = line.rfind("| `hrisk ");
    ASSERT_NE(example, std::string::npos) << line;
    std::string args = line.substr(example + 9);
    args = args.substr(0, args.find('`'));
    for (std::size_t at = 0; (at = args.find("examples/", at)) != std::string::npos;
         at += kExamples.size())
      args.replace(at, 9, kExamples);
    SCOPED_TRACE(args);
    const Outcome r = hrisk(args);
    EXPECT_EQ(r.exit_code, code) << r.out;
    // A refused command line: one line of why, then where to look.
    if (code >= 100) {
      ASSERT_GE(r.out.size(), kHelp.size());
      EXPECT_EQ(r.out.substr(r.out.size() - kHelp.size()), kHelp) << r.out;
      EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 2) << r.out;
    }
    codes.push_back(code);
  }
  EXPECT_EQ(codes, (std::vector<int>{0, 1, 104, 105, 106, 109, 114}));
  // The CLI11 codes are the library's own, not numbers copied by hand.
  EXPECT_EQ(static_cast<int>(CLI::ExitCodes::ConversionError), 104);
  EXPECT_EQ(static_cast<int>(CLI::ExitCodes::ValidationError), 105);
  EXPECT_EQ(static_cast<int>(CLI::ExitCodes::RequiredError), 106);
  EXPECT_EQ(static_cast<int>(CLI::ExitCodes::ExtrasError), 109);
  EXPECT_EQ(static_cast<int>(CLI::ExitCodes::ArgumentMismatch), 114);
  // No subcommand, an unknown one: a missing subcommand (106).
  EXPECT_EQ(hrisk("").exit_code, 106);
  EXPECT_EQ(hrisk("nosuch").exit_code, 106);
}

// Issue 26: examples/collision.pctl uses the atom `moving`, which neither `predict --help` nor
// docs/property-language.md named. The robot's atoms (workcell::RobotEnvironment::atoms():
// occupied, relspeed, dist, moving) are each in the doc's table and in the help of --props.
TEST(Options, PredictHelpAndTheDocsNameEveryAtomOfTheRobot) {
  const Outcome help = hrisk("predict --help");
  EXPECT_EQ(help.exit_code, 0) << help.out;
  std::ifstream doc(std::string(HRISK_SOURCE_DIR) + "/docs/property-language.md");
  ASSERT_TRUE(doc);
  std::stringstream text;
  text << doc.rdbuf();
  const std::string docs = text.str();
  const auto section = docs.find("## 6. Time-varying atoms");
  ASSERT_NE(section, std::string::npos);
  const std::string table = docs.substr(section, docs.find("\n## ", section + 1) - section);
  for (const char* atom : {"occupied", "moving", "relspeed", "dist"}) {
    EXPECT_NE(table.find(std::string("| `") + atom + "` |"), std::string::npos) << atom;
    EXPECT_NE(help.out.find(std::string(atom) + " "), std::string::npos) << atom << help.out;
  }
  EXPECT_NE(help.out.find("moving = ... a part of it faster than thresholds.robot_speed"),
            std::string::npos)
      << help.out;
}

// --- The reproducers of issue 14 -------------------------------------------------------------

TEST(Options, RowToleranceNanIsRefused) {
  // Was accepted, and disabled the row check (P=? [X true] printed 1.8).
  expect_refused("info " + kExamples + "die.tra --row-tolerance nan",
                 "--row-tolerance: Value nan is not a finite number (expected one in [0, 1])");
  expect_refused(
      "check " + kExamples + "die.tra --props " + kExamples + "die.pctl --row-tolerance -1e-9",
      "--row-tolerance: Value -1e-9 not in range [0, 1]");
}

TEST(Options, PredictTimeIsFiniteAndBounded) {
  const std::string predict = "predict --scenario " + kExamples +
                              "shoe-cell.yaml --abstraction none.hra --state 0.6,1.0,0.5,0.3";
  // nan was decided on an arbitrary pose; 1e12 realised the plan up to 1e12 s (a hang).
  expect_refused(predict + " --time nan",
                 "--time: Value nan is not a finite number (expected one in [0, 1e+06])");
  expect_refused(predict + " --time 1e12",
                 "--time: Value 1e12 not in range [0, 1e+06]: the plan is realised up to this "
                 "time, in memory");
  expect_refused(predict + " --time -1",
                 "--time: Value -1 not in range [0, 1e+06]: the plan is realised up to this "
                 "time, in memory");
}

TEST(Options, AbstractCutIsAFractionBelowOne) {
  const std::string abstract = "abstract " + kExamples + "motion-model-0.33.json --out x.hra";
  expect_refused(abstract + " --cut nan",
                 "--cut: Value nan is not a finite number (expected one in [0, 1))");
  expect_refused(abstract + " --cut 1", "--cut: Value 1 not in range [0, 1)");
}

TEST(Options, AbstractGridStepsAreFiniteAndPositive) {
  // Checked by Grid::make, after the motion model is read (tests/abstraction has the rest).
  hrisk::testing::TempDir dir;
  const std::string abstract =
      "abstract " + kExamples + "motion-model-0.33.json --out " + (dir.path() / "x.hra").string();
  const Outcome dx = hrisk(abstract + " --dx nan");
  EXPECT_EQ(dx.exit_code, 1) << dx.out;
  EXPECT_EQ(dx.out, "error: --dx must be > 0 (found nan)\n");
  const Outcome dt = hrisk(abstract + " --dt inf");
  EXPECT_EQ(dt.exit_code, 1) << dt.out;
  EXPECT_EQ(dt.out, "error: --dt must be > 0 (found inf)\n");
}

TEST(Options, NegativeValuesOfUnsignedOptionsAreRefused) {
  // Were converted to 2^64 - 5 and 2^64 - 1 (and ran for hours).
  expect_refused("validate none.hra --model none.json --samples -5",
                 "--samples: Value -5 not in range [1, 1000000000]");
  expect_refused("simulate-trajectories --model none.json --tracks -1",
                 "--tracks: Value -1 not in range [1, 1000000]");
}

TEST(Options, ValidateStepsAreBoundedByThePredictorsHorizon) {
  // Hung: the DTMC's states grow about as (successors per kernel)^steps.
  expect_refused("validate none.hra --model none.json --steps 100",
                 "--steps: Value 100 not in range [0, 64]: the predictor's horizon is at most 64 "
                 "steps");
}

TEST(Options, FitHistogramWidthHasAFloor) {
  // Aborted (bad_alloc) at 1e-12.
  expect_refused("fit " + kExamples + "trajectories.csv --out m.json --hist-width 1e-12",
                 "--hist-width: Value 1e-12 is neither 0 nor in [1e-06, 1000]");
}

// --- Every other numeric option -------------------------------------------------------------

struct Case {
  std::string args;
  std::string message;  // after "--opt: "
};

TEST(Options, EveryNumericOptionHasARange) {
  const std::string model = kExamples + "motion-model.json";
  const std::string yaml = kExamples + "shoe-cell.yaml";
  const std::string fit = "fit " + kExamples + "trajectories.csv --out m.json";
  const std::string abstract = "abstract " + model + " --out x.hra";
  const std::string validate = "validate none.hra --model " + model;
  const std::string trajectories = "simulate-trajectories --model " + model;
  const std::string predict =
      "predict --scenario " + yaml + " --abstraction none.hra --state 0.6,1.0,0.5,0.3";
  const std::string monitor = "monitor --scenario " + yaml + " --abstraction none.hra";
  const std::string simulate =
      "simulate --scenario " + yaml + " --abstraction " + yaml + " --model " + model + " --out s";
  const std::string u64 = "[0, 18446744073709551615]";
  const std::vector<Case> cases = {
      {fit + " --dt 0", "--dt: Value 0 not in range [0.001, 3600]"},
      {fit + " --resample nan",
       "--resample: Value nan is not a finite number (expected one in [0.001, 3600])"},
      {fit + " --bins 3,-3,3", "--bins: Value -3 not in range [1, 100]"},
      {fit + " --speed-edges 0.5,inf",
       "--speed-edges: Value inf is not a finite number (expected one in [0, 100])"},
      {fit + " --apar-edges nan",
       "--apar-edges: Value nan is not a finite number (expected one in [-1000, 1000])"},
      {fit + " --aperp-edges -1e9", "--aperp-edges: Value -1e9 not in range [-1000, 1000]"},
      {fit + " --min-samples -1", "--min-samples: Value -1 not in range [1, 1000000000]"},
      {fit + " --standing-speed nan",
       "--standing-speed: Value nan is not a finite number (expected one in [0, 100])"},
      {fit + " --support nan,1",
       "--support: Value nan is not a finite number (expected one in [-1000, 1000])"},
      {fit + " --min-width -1", "--min-width: Value -1 is neither 0 nor in [1e-06, 1000]"},
      {fit + " --holdout 1", "--holdout: Value 1 not in range [0, 1)"},
      {fit + " --plot-pdfs 0", "--plot-pdfs: Value 0 not in range [1, 100]"},
      {fit + " --max-bins nan",
       "--max-bins: Value nan is not a finite number (expected one in [1, 1e+09])"},
      {abstract + " --max-speed nan",
       "--max-speed: Value nan is not a finite number (expected one in [0, 100])"},
      {abstract + " --max-accel -1", "--max-accel: Value -1 is neither 0 nor in [0.001, 1000]"},
      {abstract + " --threads -1", "--threads: Value -1 not in range [0, 1024]"},
      {abstract + " --memory-limit nan",
       "--memory-limit: Value nan is not a finite number (expected one in [0, 1e+18])"},
      {validate + " --samples 0", "--samples: Value 0 not in range [1, 1000000000]"},
      {validate + " --samples 3.5", "--samples: Value 3.5 is not an integer in [1, 1000000000]"},
      {validate + " --steps -1",
       "--steps: Value -1 not in range [0, 64]: the predictor's horizon is at most 64 steps"},
      {validate + " --seed -1", "--seed: Value -1 not in range " + u64},
      {validate + " --max-states 0", "--max-states: Value 0 not in range [1, 1e+15]"},
      {trajectories + " --steps -1", "--steps: Value -1 not in range [1, 1000000]"},
      {trajectories + " --seed -3", "--seed: Value -3 not in range " + u64},
      {trajectories + " --speed inf",
       "--speed: Value inf is not a finite number (expected one in [0, 100])"},
      {trajectories + " --area nan",
       "--area: Value nan is not a finite number (expected one in [0, 1e+06])"},
      {predict + " --seed -1", "--seed: Value -1 not in range " + u64},
      {monitor + " --seed -1", "--seed: Value -1 not in range " + u64},
      {monitor + " --deadline-ms nan",
       "--deadline-ms: Value nan is not a finite number (expected one in [0, 1e+06])"},
      {monitor + " --max-age -1", "--max-age: Value -1 not in range [0, 1e+06]"},
      {monitor + " --forget-after inf",
       "--forget-after: Value inf is not a finite number (expected one in [0, 1e+06])"},
      {monitor + " --border nan",
       "--border: Value nan is not a finite number (expected one in [0, 1000])"},
      {simulate + " --hours 0", "--hours: Value 0 not in range (0, 24]"},
      {simulate + " --hours 25", "--hours: Value 25 not in range (0, 24]"},
      {simulate + " --days -1", "--days: Value -1 not in range [0, 1000]"},
      {simulate + " --thresholds 0.1,nan",
       "--thresholds: Value nan is not a finite number (expected one in (0, 1])"},
      {simulate + " --fast-share 1.5", "--fast-share: Value 1.5 not in range [0, 1]"},
      {simulate + " --proximity-ranges 0", "--proximity-ranges: Value 0 not in range (0, 1000]"},
      {simulate + " --proximity-quantile nan",
       "--proximity-quantile: Value nan is not a finite number (expected one in (0, 1])"},
      {simulate + " --max-human-speed -1", "--max-human-speed: Value -1 not in range (0, 100]"},
      {simulate + " --ssm-speeds nan",
       "--ssm-speeds: Value nan is not a finite number (expected one in [0, 100])"},
      {simulate + " --seed -1", "--seed: Value -1 not in range " + u64},
      {simulate + " --arrivals-per-hour 0", "--arrivals-per-hour: Value 0 not in range (0, 3600]"},
      {simulate + " --approach-radius nan",
       "--approach-radius: Value nan is not a finite number (expected one in [0, 1000])"},
      {simulate + " --entry-distance -1", "--entry-distance: Value -1 not in range [0, 1000]"},
      {simulate + " --min-path-length inf",
       "--min-path-length: Value inf is not a finite number (expected one in [0, 1000])"},
      {simulate + " --braking-time nan",
       "--braking-time: Value nan is not a finite number (expected one in [0, 60])"},
      {simulate + " --resume-after 0", "--resume-after: Value 0 not in range [1, 1000000]"},
      {simulate + " --substeps -1", "--substeps: Value -1 not in range [1, 1000]"},
      {simulate + " --threads -1", "--threads: Value -1 not in range [0, 1024]"},
      {simulate + " --bootstrap -1", "--bootstrap: Value -1 not in range [1, 1000000]"},
  };
  for (const Case& c : cases) expect_refused(c.args, c.message);
}

// --- Work estimated from several values, refused with the limit -----------------------------

/// A 20 cm abstraction (built in a fraction of a second) for the estimates of hrisk validate.
class Coarse : public ::testing::Test {
 protected:
  // Built once, by the first test; a failure fails every test (gtest reports the tests of a
  // failed SetUpTestSuite as skipped, which ctest counts as passed).
  void SetUp() override {
    static const std::string error = build();
    ASSERT_EQ(error, "");
  }
  static std::string build() {
    dir_ = new hrisk::testing::TempDir;
    hra_ = (dir_->path() / "coarse.hra").string();
    const Outcome r =
        hrisk("abstract " + kExamples + "motion-model-0.33.json --dx 0.2 --dt 0.33 --out " + hra_);
    return r.exit_code == 0 ? "" : "hrisk abstract failed: " + r.out;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string validate(const std::string& args) {
    return "validate " + hra_ + " --model " + kExamples + "motion-model-0.33.json --samples 100 " +
           args;
  }
  static inline hrisk::testing::TempDir* dir_ = nullptr;
  static inline std::string hra_;
};

TEST_F(Coarse, ValidateRefusesAHorizonWhoseStatesExceedTheLimit) {
  const Outcome r = hrisk(validate("--steps 5 --max-states 1000"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("error: P(F<=5 region) on the DTMC would store about "), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("the limit is 1000 (--max-states); use fewer --steps or raise --max-states"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("one step from cell"), std::string::npos) << "refused before any work";
  // Within the limit it runs.
  const Outcome ok = hrisk(validate("--steps 2"));
  EXPECT_EQ(ok.exit_code, 0) << ok.out;
  EXPECT_NE(ok.out.find("P(F<=2 region"), std::string::npos) << ok.out;
}

TEST_F(Coarse, ValidateRefusesAGridStudyBeyondTheLimits) {
  // At 1 mm a kernel has (0.2 / 0.001)^2 times the successors: the states of 3 steps are refused.
  const Outcome states = hrisk(validate("--sweep-dx 0.1,0.001"));
  EXPECT_EQ(states.exit_code, 1) << states.out;
  EXPECT_NE(states.out.find("error: P(F<=3 region) of the grid study at dx = 0.001 m on the DTMC "
                            "would store about "),
            std::string::npos)
      << states.out;
  EXPECT_EQ(states.out.find("one step from cell"), std::string::npos) << "refused before any work";
  // With one step nothing is stored, but building its abstraction needs terabytes.
  const Outcome memory = hrisk(validate("--steps 1 --sweep-dx 0.001"));
  EXPECT_EQ(memory.exit_code, 1) << memory.out;
  EXPECT_NE(memory.out.find("error: --sweep-dx 0.001: the abstraction at this dx needs up to "),
            std::string::npos)
      << memory.out;
  const Outcome tiny = hrisk(validate("--sweep-dx 0.1,1e-9"));
  EXPECT_EQ(tiny.exit_code, 1) << tiny.out;
  EXPECT_NE(tiny.out.find("error: --sweep-dx: every dx must be in [0.0001, 100] m (found 1e-09)"),
            std::string::npos)
      << tiny.out;
}

TEST_F(Coarse, ValidateRefusesStatesAndRegionsBeyondAnyGrid) {
  // 1e12 m overflowed the int position cells (and gave an answer).
  const Outcome state = hrisk(validate("--state 1e12,0,1,0"));
  EXPECT_EQ(state.exit_code, 1) << state.out;
  EXPECT_NE(state.out.find("error: --state: |x|, |y| must be <= 10000 m, |vx|, |vy| <= 100 m/s, "
                           "|ax|, |ay| <= 1000 m/s^2 (found 1000000000000)\n"),
            std::string::npos)
      << state.out;
  const Outcome region = hrisk(validate("--region 0,1e9,0,1"));
  EXPECT_EQ(region.exit_code, 1) << region.out;
  EXPECT_NE(region.out.find("error: --region: every bound must be within +-10000 m (found "
                            "1000000000)\n"),
            std::string::npos)
      << region.out;
}

TEST(Options, FitRefusesHistogramsOfTooManyBins) {
  hrisk::testing::TempDir dir;
  const std::string out = (dir.path() / "m.json").string();
  const Outcome r =
      hrisk("fit " + kExamples + "trajectories.csv --out " + out + " --hist-width 1e-5");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("error: the histograms would have about "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" bins per pdf (the acceleration support over the width 1e-05 m/s^2); the "
                       "limit is 100000 (--max-bins): use a wider --hist-width\n"),
            std::string::npos)
      << r.out;
  const Outcome support = hrisk("fit " + kExamples + "trajectories.csv --out " + out +
                                " --hist-width 1e-5 --support -1,1");
  EXPECT_EQ(support.exit_code, 1) << support.out;
  EXPECT_NE(support.out.find("about 2e+05 bins per pdf"), std::string::npos) << support.out;
  EXPECT_NE(support.out.find("or a narrower --support"), std::string::npos) << support.out;
  EXPECT_FALSE(std::filesystem::exists(out));
}

// The reproducers: a track with one sample far away (it used to abort with bad_alloc at
// x = 1e9 and hang at 1e6) is a located error; a tracker glitch of 2.5e9 m/s inside a track is
// an outlier the fit's quantile support ignores (the same model as without it), in well under
// the 60 s the helper allows.
TEST(Options, FitOnSamplesFarAwayIsAnErrorOrAnIgnoredOutlierNeverACrash) {
  hrisk::testing::TempDir dir;
  std::ifstream in(kExamples + "trajectories.csv");
  std::stringstream data;
  data << in.rdbuf();
  for (const char* x : {"1e9", "1e6"}) {
    const auto one = dir.write("one.csv", data.str() + "0,9999," + x + ",1.0\n");
    const Outcome r = hrisk("fit " + one.string() + " --out " + (dir.path() / "m.json").string());
    EXPECT_EQ(r.exit_code, 1) << r.out;
    EXPECT_NE(r.out.find("one.csv:2442: error: track 9999 has a single sample; a velocity needs "
                         "at least two"),
              std::string::npos)
        << r.out;
  }
  const auto glitch =
      dir.write("glitch.csv", data.str() + "0,9999,1.0,1.0\n0.4,9999,1e9,1.0\n0.8,9999,1e9,1.0\n");
  const std::string a = (dir.path() / "a.json").string(), b = (dir.path() / "b.json").string();
  ASSERT_EQ(hrisk("fit " + glitch.string() + " --out " + a).exit_code, 0);
  ASSERT_EQ(hrisk("fit " + kExamples + "trajectories.csv --out " + b).exit_code, 0);
  auto read = [](const std::string& path) {
    std::ifstream f(path);
    return nlohmann::json::parse(f);
  };
  auto ja = read(a), jb = read(b);
  // The fitted model is the same; only the provenance (generator, inputs) differs.
  for (const char* key : {"generator", "inputs"}) {
    ja.erase(key);
    jb.erase(key);
  }
  EXPECT_EQ(ja, jb);
}

TEST(Options, SimulateTrajectoriesRefusesMoreSamplesThanTheLimit) {
  const Outcome r = hrisk("simulate-trajectories --model " + kExamples +
                          "motion-model.json --tracks 1000000 --steps 1000");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_EQ(r.out,
            "error: 1000000 tracks of 1000 steps are 1e+09 samples, held in memory (about 93.23 "
            "GiB); at most 1e+07 (fewer --tracks or --steps; run it several times with different "
            "--seed for more)\n");
}

TEST(Options, SimulateRefusesABootstrapBeyondTheLimit) {
  const Outcome r = hrisk("simulate --scenario " + kExamples + "shoe-cell.yaml --abstraction " +
                          kExamples + "shoe-cell.yaml --model " + kExamples +
                          "motion-model.json --out s --bootstrap 1000000 --days 1000");
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_EQ(r.out,
            "hrisk simulate: error: the bootstrap would draw 1e+09 day indices (--bootstrap "
            "1000000 x --days 1000), held in memory (about 7.45 GiB); at most 1e+08: fewer "
            "--bootstrap replicates\n");
}

// --- The validators themselves --------------------------------------------------------------

std::string check(const CLI::Validator& v, std::string text) { return v(text); }

TEST(Validators, Cli11RangeLetsNanThrough) {
  // Why cli_options.hpp has its own validators: CLI11's Range compares `v < lo || v > hi`,
  // false for nan, so nan passes PositiveNumber and Range (CLI11 2.1). If this starts to fail,
  // CLI11 rejects nan itself and the note in cli_options.hpp can go.
  EXPECT_EQ(check(CLI::PositiveNumber, "nan"), "");
  EXPECT_EQ(check(CLI::Range(0.0, 1.0), "nan"), "");
  // And an unsigned option without a validator wraps -5 to 2^64 - 5.
  CLI::App app;
  std::size_t n = 0;
  app.add_option("--n", n);
  app.parse("--n -5", false);
  EXPECT_EQ(n, static_cast<std::size_t>(-5));
}

TEST(Validators, RealIn) {
  using hrisk::cli::Ends;
  using hrisk::cli::real_in;
  EXPECT_EQ(check(real_in(0, 1), "0"), "");
  EXPECT_EQ(check(real_in(0, 1), "1"), "");
  EXPECT_EQ(check(real_in(0, 1), "+0.5"), "");
  EXPECT_EQ(check(real_in(0, 1), "5e-1"), "");
  for (const char* bad : {"nan", "NaN", "-nan", "inf", "-inf", "infinity"})
    EXPECT_EQ(check(real_in(-1e308, 1e308), bad),
              std::string("Value ") + bad +
                  " is not a finite number (expected one in [-1e+308, 1e+308])");
  EXPECT_EQ(check(real_in(0, 1), "1.0000001"), "Value 1.0000001 not in range [0, 1]");
  EXPECT_EQ(check(real_in(0, 1, Ends::open_low), "0"), "Value 0 not in range (0, 1]");
  EXPECT_EQ(check(real_in(0, 1, Ends::open_high), "1"), "Value 1 not in range [0, 1)");
  EXPECT_EQ(check(real_in(0, 1, Ends::open), "0.5"), "");
  EXPECT_EQ(check(real_in(0, 1), "0.5x"), "Value 0.5x is not a number (expected one in [0, 1])");
  EXPECT_EQ(check(real_in(0, 1), ""), "Value  is not a number (expected one in [0, 1])");
  EXPECT_EQ(check(real_in(0, 1, Ends::closed, "because"), "2"),
            "Value 2 not in range [0, 1]: because");
  EXPECT_EQ(check(hrisk::cli::positive_up_to(2), "0"), "Value 0 not in range (0, 2]");
}

TEST(Validators, ZeroOrRealIn) {
  const auto v = hrisk::cli::zero_or_real_in(1e-6, 10);
  EXPECT_EQ(check(v, "0"), "");
  EXPECT_EQ(check(v, "1e-6"), "");
  EXPECT_EQ(check(v, "1e-7"), "Value 1e-7 is neither 0 nor in [1e-06, 10]");
  EXPECT_EQ(check(v, "nan"), "Value nan is not a finite number (expected 0 or [1e-06, 10])");
}

TEST(Validators, IntegerIn) {
  using hrisk::cli::integer_in;
  EXPECT_EQ(check(integer_in(1, 64), "1"), "");
  EXPECT_EQ(check(integer_in(1, 64), "64"), "");
  EXPECT_EQ(check(integer_in(1, 64), "+7"), "");
  EXPECT_EQ(check(integer_in(1, 64), "0x10"), "");  // as CLI11 converts it (strtoull, base 0)
  EXPECT_EQ(check(integer_in(1, 64), "65"), "Value 65 not in range [1, 64]");
  EXPECT_EQ(check(integer_in(1, 64), "0"), "Value 0 not in range [1, 64]");
  EXPECT_EQ(check(integer_in(0, 64), "-5"), "Value -5 not in range [0, 64]");
  EXPECT_EQ(check(integer_in(0, 64), "-0x5"), "Value -0x5 not in range [0, 64]");
  EXPECT_EQ(check(integer_in(0, 64), "1e30"), "Value 1e30 not in range [0, 64]");
  EXPECT_EQ(check(integer_in(0, 64), "2.5"), "Value 2.5 is not an integer in [0, 64]");
  EXPECT_EQ(check(integer_in(0, 64), "nan"), "Value nan is not an integer in [0, 64]");
  EXPECT_EQ(check(integer_in(0, 64), ""), "Value  is not an integer in [0, 64]");
  EXPECT_EQ(check(integer_in(0, 64, "why"), "65"), "Value 65 not in range [0, 64]: why");
  // Beyond 2^64 - 1: strtoull saturates (ERANGE); refused, not wrapped.
  EXPECT_EQ(check(hrisk::cli::seed(), "18446744073709551615"), "");
  EXPECT_EQ(check(hrisk::cli::seed(), "18446744073709551616"),
            "Value 18446744073709551616 not in range [0, 18446744073709551615]");
}

}  // namespace
