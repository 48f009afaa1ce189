// The hrisk executable end to end: output, exit codes, and error text on bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "models/prism_explicit.hpp"
#include "tests/cli/run.hpp"
#include "tests/support/shared_data.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

using hrisk::testing::hrisk;
using hrisk::testing::Run;

const std::string kExamples = std::string(HRISK_SOURCE_DIR) + "/examples/";

TEST(Cli, InfoPrintsCountsAndLabels) {
  auto r = hrisk("info " + kExamples + "die.tra");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("States:         13"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Transitions:    20"), std::string::npos);
  EXPECT_NE(r.out.find("Initial states: 1 (0)"), std::string::npos);
  EXPECT_NE(r.out.find("\"six\"                1 states"), std::string::npos) << r.out;
}

// Output that could not be written is an error: stdout on a full device (/dev/full) exits
// non-zero with a message, for every command that prints its result there.
TEST(Cli, AFullStdoutIsAnError) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this machine";
  const std::string die = HRISK_SOURCE_DIR "/examples/die.tra";
  for (const std::string& args :
       {"info " + die, "info " + die + " --json",
        "check " + die + " --props " HRISK_SOURCE_DIR "/examples/die.pctl"}) {
    // In a subshell: sh() sends stderr to the pipe after the subshell's stdout is redirected.
    const auto r =
        hrisk::testing::sh("(" + hrisk::testing::hrisk_binary() + " " + args + " > /dev/full)");
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.out;
    EXPECT_NE(r.out.find("hrisk: error: cannot write the output to stdout"), std::string::npos)
        << args << "\n"
        << r.out;
  }
}

TEST(Cli, InfoJson) {
  auto r = hrisk("info " + kExamples + "die.tra --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["states"], 13);
  EXPECT_EQ(j["transitions"], 20);
  EXPECT_EQ(j["labels"]["done"], 6);
  EXPECT_EQ(j["variables"][1]["name"], "d");
  EXPECT_TRUE(j["warnings"].empty());
}

TEST(Cli, InfoReportsBadInputAndFails) {
  hrisk::testing::TempDir dir;
  auto tra = dir.write("bad.tra", "2 2\n0 1 0.93\n1 1 1\n");
  auto r = hrisk("info " + tra.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, tra.string() +
                       ":2: error: the probabilities out of state 0 sum to 0.93000000000000005, "
                       "expected 1 (tolerance 1.0000000000000001e-09)\n");
  auto missing = hrisk("info " + (dir.path() / "none.tra").string());
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_EQ(missing.out,
            (dir.path() / "none.tra").string() + ": error: cannot open: no such file\n");
  auto directory = hrisk("info " + dir.path().string());
  EXPECT_EQ(directory.exit_code, 1);
  EXPECT_NE(directory.out.find("is a directory, expected a file"), std::string::npos);
}

TEST(Cli, InfoWarnsAboutFixedDeadlocks) {
  hrisk::testing::TempDir dir;
  auto tra = dir.write("dl.tra", "2 1\n0 1 1\n");
  auto r = hrisk("info " + tra.string());
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("warning: deadlocks detected and fixed in 1 states"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("Warnings:       1"), std::string::npos);
}

TEST(Cli, ExportRoundTrips) {
  hrisk::testing::TempDir dir;
  auto r = hrisk("export " + kExamples + "die.tra --to " + dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  auto a = hrisk::models::load_prism_explicit(hrisk::models::sibling_paths(kExamples + "die.tra"));
  auto b = hrisk::models::load_prism_explicit(hrisk::models::sibling_paths(dir.path() / "die.tra"));
  ASSERT_TRUE(a.model && b.model);
  EXPECT_TRUE(a.model->transitions().isApprox(b.model->transitions(), 0.0));
  EXPECT_EQ(a.model->labels(), b.model->labels());
}

// Storm's DRN is read wherever a model is read (info, check, export) and written by export.
TEST(Cli, ReadsAndWritesDrnWhereverAModelIsRead) {
  hrisk::testing::TempDir dir;
  const std::string drn = (dir.path() / "die.drn").string();
  auto w = hrisk("export " + kExamples + "die.tra --to " + drn);
  ASSERT_EQ(w.exit_code, 0) << w.out;
  auto info = hrisk("info " + drn);
  EXPECT_EQ(info.exit_code, 0) << info.out;
  EXPECT_NE(info.out.find("13"), std::string::npos) << info.out;  // states
  // DRN keeps the labels, not the state variables: properties over labels.
  const auto props = dir.write("labels.pctl",
                               "P=? [ F \"six\" ]\nP=? [ F<=3 \"done\" ]\n"
                               "P>=0.5 [ !\"six\" U \"done\" ]\n");
  auto tra = hrisk("check " + kExamples + "die.tra --props " + props.string());
  auto check = hrisk("check " + drn + " --props " + props.string());
  ASSERT_EQ(check.exit_code, 0) << check.out;
  // The same results (the timings differ).
  auto results = [](const std::string& out) {
    std::string r;
    for (std::size_t at = out.find("Result: "); at != std::string::npos;
         at = out.find("Result: ", at + 1))
      r += out.substr(at, out.find(" (", at) - at) + "\n";
    return r;
  };
  EXPECT_EQ(results(check.out), "Result: 0.16666666666666666\nResult: 0.75\nResult: true\n")
      << check.out;
  EXPECT_EQ(results(check.out), results(tra.out));
  auto back = hrisk("export " + drn + " --to " + dir.path().string() + " --name again");
  ASSERT_EQ(back.exit_code, 0) << back.out;
  auto a = hrisk::models::load_prism_explicit(hrisk::models::sibling_paths(kExamples + "die.tra"));
  auto b =
      hrisk::models::load_prism_explicit(hrisk::models::sibling_paths(dir.path() / "again.tra"));
  ASSERT_TRUE(a.model && b.model);
  EXPECT_TRUE(a.model->transitions().isApprox(b.model->transitions(), 0.0));
  auto side = hrisk("info " + drn + " --lab " + kExamples + "die.lab");
  EXPECT_EQ(side.exit_code, 1);
  EXPECT_NE(side.out.find("a DRN model holds its labels and rewards"), std::string::npos)
      << side.out;
  std::ofstream(dir.path() / "bad.drn") << "@type: DTMC\n@nr_states\nmany\n";
  auto bad = hrisk("info " + (dir.path() / "bad.drn").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.out.find("bad.drn:3:"), std::string::npos) << bad.out;
}

TEST(Cli, CheckPrintsEveryPropertyAndItsResult) {
  auto r = hrisk("check " + kExamples + "die.tra --props " + kExamples + "die.pctl");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("Model checking: P=? [ F \"six\" ]\nResult: 0.16666666666666666 "
                       "(closed-form+umfpack, certified exact up to rounding"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find(
                "Model checking: \"at_least_one_eighth\": P>=0.125 [ F<=3 \"six\" ]\nResult: true"),
            std::string::npos)
      << r.out;
}

// Issue 26: a row summing to 1 + 5e-10 (within the 1e-9 tolerance), left with 1.1e-9 a step,
// gave "P = 1, certified exact"; the renormalised chain gives 10/11. The certificate now holds
// the row error times the expected steps, and says so; a state the rows never let leave has no
// bound and is an error.
TEST(Cli, TheCertificateCountsRowsThatSumToOneOnlyWithinTheTolerance) {
  hrisk::testing::TempDir dir;
  const auto tra = dir.write("leak.tra",
                             "3 5\n0 0 0.9999999994\n0 1 0.000000001\n"
                             "0 2 0.0000000001\n1 1 1\n2 2 1\n");
  dir.write("leak.lab", "0=\"init\" 1=\"deadlock\" 2=\"goal\"\n0: 0\n1: 2\n");
  const auto props = dir.write("leak.pctl", "P=? [ F \"goal\" ]\n");
  auto r = hrisk("check " + tra.string() + " --props " + props.string());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("Result: 0.9166665977163633 (closed-form, certified error <= 0.083, of "
                       "which 0.083 from rows summing to 1 only within 5e-10 times the expected "
                       "steps to leave, "),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("exact"), std::string::npos) << r.out;
  auto json = hrisk("check " + tra.string() + " --props " + props.string() + " --json");
  const auto j = nlohmann::json::parse(json.out);
  const auto& result = j["results"][0];
  const double value = result["value"], bound = result["error_bound"];
  EXPECT_LE(value - bound, 10.0 / 11);
  EXPECT_GE(value + bound, 10.0 / 11);
  EXPECT_DOUBLE_EQ(result["row_sum_error"].get<double>(), bound);

  const auto stuck =
      dir.write("stuck.tra", "3 5\n0 0 1\n0 1 0.0000000004\n0 2 0.0000000001\n1 1 1\n2 2 1\n");
  dir.write("stuck.lab", "0=\"init\" 1=\"deadlock\" 2=\"goal\"\n0: 0\n1: 2\n");
  auto s = hrisk("check " + stuck.string() + " --props " + props.string());
  EXPECT_EQ(s.exit_code, 1) << s.out;
  EXPECT_NE(s.out.find("error: no error bound exists for state 0: its rows sum to up to 1 + "
                       "5e-10 (within the row-sum tolerance)"),
            std::string::npos)
      << s.out;
}

TEST(Cli, CheckJsonAndSelection) {
  auto r = hrisk("check " + kExamples + "die.tra --props " + kExamples +
                 "die.pctl --prop at_least_one_eighth --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["results"].size(), 1u);
  EXPECT_EQ(j["results"][0]["value"], true);
  EXPECT_EQ(j["results"][0]["method"], "bounded-forward");
  EXPECT_EQ(j["results"][0]["probability"], 0.125);
  auto by_index =
      hrisk("check " + kExamples + "die.tra --props " + kExamples + "die.pctl --prop 3 --json");
  ASSERT_EQ(by_index.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(by_index.out)["results"][0]["value"], 0.125);
  auto none = hrisk("check " + kExamples + "die.tra --props " + kExamples + "die.pctl --prop nope");
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.out.find("no property named 'nope'"), std::string::npos);
}

TEST(Cli, CheckExportsResultsAsCsvAndJson) {
  hrisk::testing::TempDir dir;
  auto csv = dir.path() / "r.csv";
  auto r = hrisk("check " + kExamples + "die.tra --props " + kExamples +
                 "die.pctl --export-results " + csv.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream in(csv);
  std::string header, first;
  std::getline(in, header);
  std::getline(in, first);
  EXPECT_EQ(header, "index,name,property,value,method,iterations,time_ms");
  EXPECT_EQ(first.rfind("1,,\"P=? [ F \"\"six\"\" ]\",0.16666666666666666,closed-form+umfpack,", 0),
            0u)
      << first;
}

TEST(Cli, CheckReportsPropertyErrorsWithFileLineAndColumn) {
  hrisk::testing::TempDir dir;
  auto props = dir.write("bad.pctl", "P=? [ F \"sixx\" ]\n");
  auto r = hrisk("check " + kExamples + "die.tra --props " + props.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out.rfind(props.string() + ":1:9: error:", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("six"), std::string::npos);  // the suggestion
}

TEST(Cli, CheckRefusesAPropertyFileThatNeverEnds) {
  // /dev/zero used to be read until the machine ran out of memory.
  auto r = hrisk("check " + kExamples + "die.tra --props /dev/zero");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out,
            "/dev/zero: error: the property file is longer than 64 MiB; is it the right file?\n");
}

TEST(Cli, CheckRefusesSolverOptionsOutOfRange) {
  for (const char* option :
       {"--epsilon nan", "--epsilon 0", "--epsilon 2", "--max-work -5", "--max-work 0"}) {
    auto r = hrisk("check " + kExamples + "die.tra --props " + kExamples + "die.pctl " + option);
    EXPECT_NE(r.exit_code, 0) << option;
    EXPECT_NE(r.out.find(std::string(option).substr(0, std::string(option).find(' '))),
              std::string::npos)
        << option << ": " << r.out;
  }
}

TEST(Cli, CheckPrintsTheCertifiedErrorAndInfinity) {
  auto r = hrisk("check " + kExamples + "die.tra --props " + kExamples + "die-rewards.pctl");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("Result: Infinity (graph"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("certified"), std::string::npos) << r.out;
}

TEST(Cli, CheckRefusesUnknownConstantNamesWithASuggestion) {
  hrisk::testing::TempDir dir;
  auto props = dir.write("c.pctl", "const int typo;\nP>=0.1 [ F<=typo \"six\" ]\n");
  auto r = hrisk("check " + kExamples + "die.tra --props " + props.string() + " --const tpyo=3");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "--const:1:1: error: no constant named 'tpyo' in " + props.string() +
                       "; did you mean 'typo'?\n  tpyo=3\n  ^~~~\n");
  // Located at each unknown name; a file without constants says so.
  auto none = hrisk("check " + kExamples + "die.tra --props " + kExamples +
                    "die.pctl --const 'm=1, zzz=2'");
  EXPECT_EQ(none.exit_code, 1);
  const std::string file = kExamples + "die.pctl";
  EXPECT_EQ(none.out, "--const:1:1: error: no constant named 'm' in " + file +
                          " (it declares no constants)\n  m=1, zzz=2\n  ^\n"
                          "--const:1:6: error: no constant named 'zzz' in " +
                          file + " (it declares no constants)\n  m=1, zzz=2\n       ^~~\n");
  // The declared name works.
  auto ok = hrisk("check " + kExamples + "die.tra --props " + props.string() + " --const typo=3");
  EXPECT_EQ(ok.exit_code, 0) << ok.out;
}

// The README's hrisk validate line, run as written (in a folder with examples/) on the
// abstraction its earlier line builds: it once named the 0.4 s model, which the abstraction was
// not built from, and failed.
TEST(Cli, ReadmeValidateLineWorksAsWritten) {
  std::ifstream in(std::string(HRISK_SOURCE_DIR) + "/README.md");
  const std::string prefix = "build/cli/hrisk ";
  std::string line, abstract, validate;
  while (std::getline(in, line)) {
    if (line.rfind(prefix + "abstract ", 0) == 0 &&
        line.find("--out shoe-5cm.hra") != std::string::npos && abstract.empty())
      abstract = line.substr(prefix.size());
    if (line.rfind(prefix + "validate shoe-5cm.hra ", 0) == 0)
      validate = line.substr(prefix.size());
  }
  ASSERT_FALSE(abstract.empty()) << "README: no 'hrisk abstract ... --out shoe-5cm.hra' line";
  ASSERT_FALSE(validate.empty()) << "README: no 'hrisk validate shoe-5cm.hra' line";
  hrisk::testing::TempDir dir;
  std::filesystem::create_directory_symlink(std::string(HRISK_SOURCE_DIR) + "/examples",
                                            dir.path() / "examples");
  auto version = hrisk("--version");  // the binary is there and runs
  ASSERT_EQ(version.exit_code, 0) << version.out;
  for (const std::string& args : {abstract, validate}) {
    const auto [exit_code, out] =
        hrisk::testing::sh("cd '" + dir.path().string() + "' && " + HRISK_BINARY + " " + args);
    EXPECT_TRUE(exit_code == 0) << args << "\n" << out;
    if (args == validate) {
      EXPECT_NE(out.find("P(F<=3 region [0.8, 1.2) x [-0.2, 0.2)) from the cell centre"),
                std::string::npos)
          << out;
    }
  }
}

TEST(Cli, CheckExplainsRobotAtomsOnAModelWithoutEnvironment) {
  auto r = hrisk("check " + kExamples + "die.tra --props " + kExamples + "collision.pctl");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(
      r.out.find("collision.pctl:12:19: error: unknown variable or constant 'occupied'; it is "
                 "a time-varying atom of the robot environment, which this model has none "
                 "of (check such properties with hrisk predict --props)"),
      std::string::npos)
      << r.out;
}

TEST(Cli, CheckNeedsAReadablePropertyFile) {
  auto r = hrisk("check " + kExamples + "die.tra --props /nonexistent.pctl");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "/nonexistent.pctl: error: cannot open the property file\n");
}

}  // namespace

namespace {

class CliReference : public ::testing::TestWithParam<const char*> {};

TEST_P(CliReference, InfoExportAndCheckWorkOnPrismModels) {
  const std::string name = GetParam();
  const auto folder = std::filesystem::path(HRISK_SHARED_DIR) / "reference" / name;
  HRISK_NEEDS_SHARED(folder, "no PRISM reference models");
  const auto tra = (folder / (name + ".tra")).string();
  EXPECT_EQ(hrisk("info " + tra + " --json").exit_code, 0);
  hrisk::testing::TempDir dir;
  EXPECT_EQ(hrisk("export " + tra + " --to " + dir.path().string()).exit_code, 0);
  auto r = hrisk("check " + (dir.path() / (name + ".tra")).string() + " --props " +
                 (folder / (name + ".pctl")).string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["results"].size(), 10u);
  for (const auto& result : j["results"]) EXPECT_FALSE(result.contains("error")) << result.dump();
}

INSTANTIATE_TEST_SUITE_P(Prism, CliReference,
                         ::testing::Values("dining_crypt", "phil", "csma", "firewire", "zeroconf",
                                           "channel"));

}  // namespace
