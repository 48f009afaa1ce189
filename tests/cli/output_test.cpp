// Every file the commands write (issue 26, item 7): written atomically through a temporary
// beside it, so a failed write is an error naming the path, exit 1, and the old file is left as
// it was; an output that is one of the inputs is refused. A full disk is simulated with
// `ulimit -f 0` (every write to a regular file fails with EFBIG, as root too), a full device
// with /dev/full.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "tests/cli/run.hpp"

namespace hrisk::testing {
namespace {

namespace fs = std::filesystem;

const std::string kExamples = HRISK_SOURCE_DIR "/examples/";
const std::string kModel = kExamples + "motion-model.json";

/// A command's exit code and interleaved output (`Run` is a member of a gtest fixture).
using CommandRun = Run;

class Writing : public CommandTest {
 protected:
  /// Runs hrisk with no room for a byte in any regular file (stdout and stderr are a pipe).
  static CommandRun full_disk(const std::string& args) {
    return sh("trap '' XFSZ; ulimit -f 0; " + hrisk_binary() + " " + args);
  }
  static bool has_full_device() { return fs::exists("/dev/full"); }
  /// The temporaries left in `dir` (none after a failure, or a success).
  static int temporaries(const fs::path& dir) {
    int n = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir))
      n += e.path().filename().string().find(".tmp.") != std::string::npos;
    return n;
  }
  /// Copies the example `name` into the test's folder; its new path.
  std::string copy_example(const std::string& name) const {
    fs::copy_file(kExamples + name, path(name), fs::copy_options::overwrite_existing);
    return path(name);
  }
  static bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
  }
};

TEST_F(Writing, CheckResultsOnAFullDiskFailAndKeepTheOldFile) {
  for (const char* name : {"r.csv", "r.json"}) {
    write(name, "old");
    const CommandRun r = full_disk("check " + kExamples + "die.tra --props " + kExamples +
                                   "die.pctl --export-results " + path(name));
    EXPECT_EQ(r.exit_code, 1) << r.out;
    EXPECT_TRUE(contains(r.out, path(name) + ": error: cannot write: File too large")) << r.out;
    EXPECT_EQ(read(path(name)), "old");
  }
  EXPECT_EQ(temporaries(dir_), 0);
}

TEST_F(Writing, CheckResultsToAFullDeviceFail) {
  if (!has_full_device()) GTEST_SKIP() << "no /dev/full on this machine";
  EXPECT_EQ(hrisk("check " + kExamples + "die.tra --props " + kExamples +
                  "die.pctl --export-results /dev/full"),
            1);
  EXPECT_TRUE(contains(err_, "/dev/full: error: cannot write: No space left on device")) << err_;
  EXPECT_TRUE(fs::is_character_file("/dev/full"));  // written in place, never renamed over
}

TEST_F(Writing, AnOutputUnderAFileOrThatIsAFolderFails) {
  write("f", "a file");
  const std::string check = "check " + kExamples + "die.tra --props " + kExamples + "die.pctl";
  EXPECT_EQ(hrisk(check + " --export-results " + path("f") + "/r.csv"), 1);
  EXPECT_TRUE(contains(err_, path("f") + "/r.csv: error: cannot write: Not a directory")) << err_;
  EXPECT_EQ(read(path("f")), "a file");
  fs::create_directory(path("d.csv"));
  EXPECT_EQ(hrisk(check + " --export-results " + path("d.csv")), 1);
  EXPECT_TRUE(contains(err_, path("d.csv") + ": error: cannot write: Is a directory")) << err_;
}

TEST_F(Writing, CheckRefusesAnInputAsItsResults) {
  const std::string tra = copy_example("die.tra"), lab = copy_example("die.lab");
  const std::string props = copy_example("die.pctl");
  copy_example("die.sta");
  const std::string before = read(props), labels = read(lab);
  EXPECT_EQ(hrisk("check " + tra + " --props " + props + " --export-results " + props), 1);
  EXPECT_EQ(err_,
            props + ": error: the output is the input " + props + "; write to another path\n");
  EXPECT_EQ(read(props), before);
  // The .lab read beside the model, named another way.
  EXPECT_EQ(hrisk("check " + tra + " --props " + props + " --export-results " + dir_.string() +
                  "/./die.lab"),
            1);
  EXPECT_TRUE(contains(err_, "error: the output is the input " + lab)) << err_;
  EXPECT_EQ(read(lab), labels);
  // A results file beside the model is no input.
  EXPECT_EQ(hrisk("check " + tra + " --props " + props + " --export-results " + path("die.csv")), 0)
      << err_;
  EXPECT_EQ(hrisk("check " + tra + " --props " + props + " --export-results " + path("die.csv")), 0)
      << err_;
}

TEST_F(Writing, ExportRefusesToOverwriteItsModel) {
  const std::string tra = copy_example("die.tra"), lab = copy_example("die.lab");
  const std::string before = read(tra);
  EXPECT_EQ(hrisk("export " + tra + " --to " + dir_.string()), 1);
  EXPECT_TRUE(contains(err_, ": error: the output is the input ")) << err_;
  EXPECT_EQ(read(tra), before);
  EXPECT_EQ(temporaries(dir_), 0);
  EXPECT_EQ(hrisk("export " + tra + " --to " + dir_.string() + "/../" + dir_.filename().string() +
                  "/die.drn"),
            0)
      << err_;
  EXPECT_EQ(hrisk("export " + path("die.drn") + " --to " + path("die.drn")), 1);
  EXPECT_TRUE(contains(err_, path("die.drn") + ": error: the output is the input ")) << err_;
  // Another stem in the same folder is fine.
  EXPECT_EQ(hrisk("export " + tra + " --to " + dir_.string() + " --name copy"), 0) << err_;
  EXPECT_TRUE(fs::exists(path("copy.tra")));
  EXPECT_EQ(temporaries(dir_), 0);
}

TEST_F(Writing, ExportOnAFullDiskKeepsTheOldFiles) {
  fs::create_directory(path("out"));
  write("out/die.tra", "old");
  write("out/die.drn", "old drn");
  CommandRun r = full_disk("export " + kExamples + "die.tra --to " + path("out"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, "error: cannot write")) << r.out;
  EXPECT_FALSE(contains(r.out, "wrote")) << r.out;
  EXPECT_EQ(read(path("out/die.tra")), "old");
  r = full_disk("export " + kExamples + "die.tra --to " + path("out/die.drn"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, "error: cannot write")) << r.out;
  EXPECT_EQ(read(path("out/die.drn")), "old drn");
  EXPECT_EQ(temporaries(dir_), 0);
  for (const auto& e : fs::directory_iterator(path("out")))
    EXPECT_FALSE(contains(e.path().filename().string(), "hrisk-export")) << e.path();
}

TEST_F(Writing, FitRefusesAnInputAsItsOutputs) {
  ASSERT_EQ(hrisk("simulate-trajectories --model " + kModel + " --tracks 30 --steps 30 --out " +
                  path("a.csv")),
            0)
      << err_;
  const std::string data = read(path("a.csv"));
  EXPECT_EQ(hrisk("fit " + path("a.csv") + " --out " + path("a.csv")), 1);
  EXPECT_EQ(err_, path("a.csv") + ": error: the output is the input " + path("a.csv") +
                      "; write to another path\n");
  EXPECT_EQ(read(path("a.csv")), data);
  EXPECT_EQ(
      hrisk("fit " + path("a.csv") + " --out " + path("m.json") + " --plot " + path("m.json")), 1);
  EXPECT_TRUE(contains(err_, "error: the output is the input " + path("m.json"))) << err_;
  EXPECT_FALSE(fs::exists(path("m.json")));
}

TEST_F(Writing, FitOnAFullDiskKeepsTheOldModel) {
  ASSERT_EQ(hrisk("simulate-trajectories --model " + kModel + " --tracks 30 --steps 30 --out " +
                  path("a.csv")),
            0)
      << err_;
  write("m.json", "old");
  const CommandRun r =
      full_disk("fit " + path("a.csv") + " --min-samples 50 --out " + path("m.json"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, path("m.json") + ": error: cannot write: File too large")) << r.out;
  EXPECT_FALSE(contains(r.out, "wrote")) << r.out;
  EXPECT_EQ(read(path("m.json")), "old");
  EXPECT_EQ(temporaries(dir_), 0);
  if (!has_full_device()) return;
  EXPECT_EQ(hrisk("fit " + path("a.csv") + " --min-samples 50 --out /dev/full"), 1);
  EXPECT_TRUE(contains(err_, "/dev/full: error: cannot write: No space left on device")) << err_;
}

TEST_F(Writing, SimulateTrajectoriesRefusesItsModelAndFailsOnAFullDisk) {
  const std::string model = copy_example("motion-model.json");
  const std::string before = read(model);
  EXPECT_EQ(hrisk("simulate-trajectories --model " + model + " --out " + model), 1);
  EXPECT_TRUE(contains(err_, "error: the output is the input " + model)) << err_;
  EXPECT_EQ(read(model), before);
  write("t.csv", "old");
  const CommandRun r =
      full_disk("simulate-trajectories --model " + model + " --out " + path("t.csv"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, path("t.csv") + ": error: cannot write: File too large")) << r.out;
  EXPECT_EQ(read(path("t.csv")), "old");
  EXPECT_EQ(temporaries(dir_), 0);
}

TEST_F(Writing, AbstractRefusesItsModelAsOutput) {
  const std::string model = copy_example("motion-model.json");
  const std::string before = read(model);
  EXPECT_EQ(hrisk("abstract " + model + " --dx 0.2 --dt 0.4 --out " + model), 1);
  EXPECT_EQ(err_,
            model + ": error: the output is the input " + model + "; write to another path\n");
  EXPECT_EQ(read(model), before);
}

TEST_F(Writing, AbstractOnAFullDiskKeepsTheOldFile) {
  write("a.hra", "old");
  const CommandRun r =
      full_disk("abstract " + kModel + " --dx 0.2 --dt 0.4 --out " + path("a.hra"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, path("a.hra") + ": error: cannot write: File too large")) << r.out;
  EXPECT_FALSE(contains(r.out, "wrote")) << r.out;
  EXPECT_EQ(read(path("a.hra")), "old");
  EXPECT_EQ(temporaries(dir_), 0);
  if (!has_full_device()) return;
  EXPECT_EQ(hrisk("abstract " + kModel + " --dx 0.2 --dt 0.4 --out /dev/full"), 1);
  EXPECT_TRUE(contains(err_, "/dev/full: error: cannot write: No space left on device")) << err_;
}

TEST_F(Writing, ValidateRefusesItsAbstractionAsCsvAndFailsOnAFullDisk) {
  ASSERT_EQ(hrisk("abstract " + kModel + " --dx 0.2 --dt 0.4 --out " + path("a.hra")), 0) << err_;
  const std::string hra = read(path("a.hra"));
  const std::string validate = "validate " + path("a.hra") + " --model " + kModel +
                               " --samples 2000 --steps 2 --sweep-dx 0.2 --csv ";
  EXPECT_EQ(hrisk(validate + path("a.hra")), 1);
  EXPECT_EQ(err_, path("a.hra") + ": error: the output is the input " + path("a.hra") +
                      "; write to another path\n");
  EXPECT_EQ(read(path("a.hra")), hra);
  write("g.csv", "old");
  const CommandRun r = full_disk(validate + path("g.csv"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, path("g.csv") + ": error: cannot write: File too large")) << r.out;
  EXPECT_EQ(read(path("g.csv")), "old");
  EXPECT_EQ(temporaries(dir_), 0);
  if (!has_full_device()) return;
  EXPECT_EQ(hrisk(validate + "/dev/full"), 1);
  EXPECT_TRUE(contains(err_, "/dev/full: error: cannot write: No space left on device")) << err_;
}

TEST_F(Writing, SimulateOnAFullDiskFailsAndKeepsTheOldOutputs) {
  // The bundled cell on a 10 cm grid, so that the abstraction builds in a moment.
  std::string cell = read(kExamples + "shoe-cell.yaml");
  const auto at = cell.find("dx: 0.05");
  ASSERT_NE(at, std::string::npos);
  cell.replace(at, 8, "dx: 0.1");
  write("cell.yaml", cell);
  ASSERT_EQ(hrisk("abstract " + kModel + " --dx 0.1 --dt 0.33 --out " + path("cell.hra")), 0)
      << err_;
  const std::string simulate = "simulate --scenario " + path("cell.yaml") + " --abstraction " +
                               path("cell.hra") +
                               " --hours 0.05 --days 1 --thresholds 0.1 --arrivals-per-hour 120 "
                               "--bootstrap 10 --no-plot --model ";
  fs::create_directory(path("out"));
  write("out/outcomes.json", "old");
  write("out/trace.csv", "old trace");
  CommandRun r = full_disk(simulate + kModel + " --out " + path("out"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, path("out") + "/trace.csv: error: cannot write: File too large"))
      << r.out;
  EXPECT_FALSE(contains(r.out, "wrote")) << r.out;
  EXPECT_EQ(read(path("out/outcomes.json")), "old");
  EXPECT_EQ(read(path("out/trace.csv")), "old trace");
  EXPECT_EQ(temporaries(dir_), 0);
  // The --record streams too.
  r = full_disk(simulate + kModel + " --record " + path("rec") + " --out " + path("out"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_TRUE(contains(r.out, "error: cannot write")) << r.out;
  EXPECT_FALSE(contains(r.out, "wrote")) << r.out;
  // An output that is an input: the operators' model given as out/outcomes.json.
  fs::copy_file(kModel, path("out/outcomes.json"), fs::copy_options::overwrite_existing);
  EXPECT_EQ(hrisk(simulate + path("out/outcomes.json") + " --out " + path("out")), 1);
  EXPECT_TRUE(contains(err_, path("out") + "/outcomes.json: error: the output is the input " +
                                 path("out/outcomes.json")))
      << err_;
  EXPECT_EQ(read(path("out/outcomes.json")), read(kModel));
}

// `fit --plot /sys/p.png` and `validate --plot DIR` printed a Python traceback and "it needs
// Python 3 with matplotlib" although matplotlib was there: the cause was the write. A target that
// cannot be written, a failed write inside the script, a missing matplotlib and a format the
// extension does not name each say so.
TEST_F(Writing, APlotThatCannotBeWrittenSaysWhyNotThatMatplotlibIsMissing) {
  const std::string fit =
      "fit " + kExamples + "trajectories.csv --out " + path("m.json") + " --plot ";
  fs::create_directory(path("folder"));
  write("afile", "");
  for (const auto& [target, why] : {std::pair{path("folder"), "it is a folder"},
                                    std::pair{path("afile/p.png"), "Not a directory"},
                                    std::pair{path("nowhere/p.png"), "No such file or directory"},
                                    std::pair{std::string("/dev/null"), "not a regular file"}}) {
    EXPECT_EQ(hrisk(fit + target), 1) << target;
    EXPECT_EQ(err_, target + ": error: cannot write the plot: " + why + "\n");
  }
  EXPECT_EQ(temporaries(dir_), 0);
  // validate: the same, after its grid study.
  ASSERT_EQ(hrisk("abstract " + kModel + " --dx 0.2 --dt 0.4 --out " + path("a.hra")), 0) << err_;
  EXPECT_EQ(hrisk("validate " + path("a.hra") + " --model " + kModel +
                  " --samples 2000 --steps 2 --sweep-dx 0.2 --plot " + path("folder")),
            1);
  EXPECT_TRUE(err_.ends_with(path("folder") + ": error: cannot write the plot: it is a folder\n"))
      << err_;
  if (std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "python3-matplotlib is not installed";
  // A Python without matplotlib (no site-packages), and one that cannot write a byte to a file
  // (its stderr is a pipe here, through sh()).
  write("bare-python", "#!/bin/sh\nexec /usr/bin/python3 -S \"$@\"\n");
  write("full-python", "#!/bin/sh\nulimit -f 0\ntrap '' XFSZ\nexec /usr/bin/python3 \"$@\"\n");
  fs::permissions(path("bare-python"), fs::perms::owner_all);
  fs::permissions(path("full-python"), fs::perms::owner_all);
  // In a subshell: sh() sends stderr to the pipe after the subshell's stdout is redirected.
  CommandRun r = sh("(HRISK_PYTHON=" + path("bare-python") + " " + hrisk_binary() + " " + fit +
                    path("p.png") + " > /dev/null)");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.out, "error: the plot needs Python 3 with matplotlib, which " +
                                  path("bare-python") + " cannot import"))
      << r.out;
  r = sh("(HRISK_PYTHON=" + path("full-python") + " " + hrisk_binary() + " " + fit + path("p.png") +
         " > /dev/null)");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out,
            "plot_fit.py: cannot write the plot: File too large\n"
            "error: the plot could not be written to " +
                path("p.png") + "\n");
  EXPECT_FALSE(fs::exists(path("p.png")));
  // The format comes from the extension.
  EXPECT_EQ(hrisk(fit + path("plot")), 1);
  EXPECT_EQ(err_, path("plot") +
                      ": error: the plot's format is its extension, and it has none (use .png, "
                      ".svg or .pdf)\n");
  EXPECT_EQ(hrisk(fit + path("plot.docx")), 1);
  EXPECT_EQ(err_, path("plot.docx") +
                      ": error: the plot's format is its extension, and '.docx' is none (use "
                      ".png, .svg or .pdf)\n");
  EXPECT_EQ(temporaries(dir_), 0);
}

// --help and --version print to stdout too: a full device there is an error, as for any command
// (they exited 0 with nothing written), while to a working stdout they still succeed.
TEST_F(Writing, HelpAndVersionToAFullDeviceFail) {
  if (!has_full_device()) GTEST_SKIP() << "no /dev/full on this machine";
  for (const std::string args : {"--help", "check --help", "--version", "info -h"}) {
    const CommandRun r = sh("(" + hrisk_binary() + " " + args + " > /dev/full)");
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.out;
    EXPECT_EQ(r.out,
              "hrisk: error: cannot write the output to stdout (a full device or a closed "
              "pipe?)\n")
        << args;
    EXPECT_EQ(hrisk(args), 0) << args << "\n" << err_;
    EXPECT_FALSE(out_.empty()) << args;
  }
}

}  // namespace
}  // namespace hrisk::testing
