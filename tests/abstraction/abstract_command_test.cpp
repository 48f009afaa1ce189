// `hrisk abstract` and `hrisk validate` end to end: exit codes and messages.
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace hrisk::abstraction {
namespace {

namespace fs = std::filesystem;

const std::string kModel = HRISK_SOURCE_DIR "/examples/motion-model.json";

class AbstractCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(HRISK_BINARY)) GTEST_SKIP() << "hrisk not built at " HRISK_BINARY;
    dir_ = fs::temp_directory_path() / ("hrisk_abstract_test_" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string read(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  int hrisk(const std::string& args) {
    const std::string cmd =
        std::string(HRISK_BINARY) + " " + args + " > " + path("stdout") + " 2> " + path("stderr");
    const int status = std::system(cmd.c_str());
    err_ = read(path("stderr"));
    out_ = read(path("stdout"));
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  fs::path dir_;
  std::string err_, out_;
};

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

}  // namespace
}  // namespace hrisk::abstraction
