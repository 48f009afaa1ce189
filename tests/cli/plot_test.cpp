// hrisk predict --plot FILE: the picture of a decision (cli/predict_plot.cpp, drawn by
// scripts/plot_predict.py), and its errors: a format it cannot write, an output that is an
// input, Python without matplotlib.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>

#include "tests/cli/run.hpp"
#include "tests/support/temp_dir.hpp"

namespace hrisk::testing {
namespace {

namespace fs = std::filesystem;

class PlotCommand : public CommandTest {
 protected:
  /// The shoe cell at 10 cm (examples/shoe-cell.yaml with dx 0.10) and the abstraction of
  /// examples/motion-model-0.33.json on its grid, built once for the suite (cheap under ASan).
  struct Coarse {
    TempDir dir;
    std::string scenario, abstraction, error;
    Coarse() {
      std::string yaml = read_file(HRISK_SOURCE_DIR "/examples/shoe-cell.yaml");
      const auto at = yaml.find("dx: 0.05");
      if (at == std::string::npos) {
        error = "examples/shoe-cell.yaml has no 'dx: 0.05'";
        return;
      }
      scenario = dir.write("cell.yaml", yaml.replace(at, 8, "dx: 0.10")).string();
      abstraction = (dir.path() / "cell.hra").string();
      const auto r = sh(hrisk_binary() +
                        " abstract " HRISK_SOURCE_DIR
                        "/examples/motion-model-0.33.json --dx 0.10 --dt 0.33 "
                        "--out " +
                        abstraction);
      if (r.exit_code != 0) error = "hrisk abstract failed: " + r.out;
    }
  };
  static const Coarse& coarse() {
    static const Coarse c;
    EXPECT_EQ(c.error, "");
    return c;
  }
  /// A prediction of `state` at plan time 3 s (by default the README's person: (0.6, 1.0) m
  /// walking at (0.5, 0.3) m/s).
  static std::string predict(const std::string& extra,
                             const std::string& state = "0.6,1.0,0.5,0.3") {
    return "predict --scenario " + coarse().scenario + " --abstraction " + coarse().abstraction +
           " --state " + state + " --time 3 " + extra;
  }
  static bool have_matplotlib() {
    return std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") == 0;
  }
};

TEST_F(PlotCommand, DrawsThePictureOfTheDecisionBesideItsReport) {
  if (!have_matplotlib()) GTEST_SKIP() << "python3-matplotlib is not installed";
  ASSERT_EQ(hrisk(predict("--plot " + path("halt.png"))), 0) << err_;
  EXPECT_NE(out_.find("Verdict: HALT"), std::string::npos) << out_;
  EXPECT_NE(out_.find("wrote " + path("halt.png") + "\n"), std::string::npos) << out_;
  const std::string png = read(path("halt.png"));
  ASSERT_GT(png.size(), 20000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  // No data file or temporary is left beside it.
  std::set<std::string> files;
  for (const auto& e : fs::directory_iterator(dir_)) files.insert(e.path().filename().string());
  EXPECT_EQ(files, (std::set<std::string>{"halt.png", "stderr", "stdout"}));
  // The JSON report is the same with or without the plot.
  ASSERT_EQ(hrisk(predict("--json --plot " + path("halt.svg"))), 0) << err_;
  const std::string with_plot = out_;
  ASSERT_EQ(hrisk(predict("--json")), 0) << err_;
  auto without_latency = [](std::string s) { return s.substr(0, s.find("\"latency_us\"")); };
  EXPECT_EQ(without_latency(with_plot), without_latency(out_));
  EXPECT_EQ(read(path("halt.svg")).find("<?xml"), 0u);
}

TEST_F(PlotCommand, AStateThePredictorCannotRepresentHasNoPicture) {
  EXPECT_EQ(hrisk(predict("--plot " + path("x.png"), "1,1,20,0")), 1);
  EXPECT_NE(out_.find("Verdict: HALT (cannot predict"), std::string::npos) << out_;
  EXPECT_EQ(err_, path("x.png") +
                      ": error: nothing to draw: the prediction did not run (outside the "
                      "velocity range: velocity (20, 0) m/s beyond the abstraction's range of "
                      "±2.424 m/s per axis)\n");
  EXPECT_FALSE(fs::exists(path("x.png")));
}

TEST_F(PlotCommand, AFormatItCannotWriteIsAnError) {
  if (!have_matplotlib()) GTEST_SKIP() << "python3-matplotlib is not installed";
  EXPECT_EQ(hrisk(predict("--plot " + path("halt.txt"))), 1);
  EXPECT_EQ(err_, path("halt.txt") +
                      ": error: the plot's format is its extension, and '.txt' is none (use "
                      ".png, .svg or .pdf)\n");
  EXPECT_FALSE(fs::exists(path("halt.txt")));
}

TEST_F(PlotCommand, AnOutputThatIsAnInputIsRefused) {
  write("s.yaml", read(coarse().scenario));
  const std::string before = read(path("s.yaml"));
  EXPECT_EQ(
      hrisk("predict --scenario " + path("s.yaml") + " --abstraction " + coarse().abstraction +
            " --state 0.6,1.0,0.5,0.3 --time 3 --plot " + path("s.yaml")),
      1);
  EXPECT_NE(err_.find("error: the output is the input"), std::string::npos) << err_;
  EXPECT_EQ(read(path("s.yaml")), before);
}

TEST_F(PlotCommand, PythonWithoutMatplotlibIsNamed) {
  // A matplotlib that cannot be imported, ahead of Debian's on the script's path.
  fs::create_directories(dir_ / "fake" / "matplotlib");
  write("fake/matplotlib/__init__.py", "raise ImportError('not here')\n");
  const hrisk::testing::Run r = sh("PYTHONPATH=" + path("fake") + " " + hrisk_binary() + " " +
                                   predict("--plot " + path("halt.png")));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("error: the plot needs Python 3 with matplotlib, which /usr/bin/python3 "
                       "cannot import (Debian: python3-matplotlib; or set HRISK_PYTHON)"),
            std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(path("halt.png")));
}

}  // namespace
}  // namespace hrisk::testing
