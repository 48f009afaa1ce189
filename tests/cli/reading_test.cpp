// What the commands read: a device is refused at once, an endless pipe stops at its first bad
// byte, `.sta` integers stay exact through check and export, a `.pctl` may start with a BOM, a
// sibling that is no regular file (a FIFO, a link to nothing) is named.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <string>

#include "tests/cli/run.hpp"

namespace hrisk::testing {
namespace {

namespace fs = std::filesystem;

const std::string kExamples = HRISK_SOURCE_DIR "/examples/";

class Reading : public CommandTest {};

TEST_F(Reading, AModelGivenAsADeviceIsRefusedAtOnce) {
  // It was read until "out of memory", 4 GB later; timeout(1) fails a hang.
  EXPECT_EQ(hrisk("info /dev/zero"), 1);
  EXPECT_EQ(err_, "/dev/zero: error: not a regular file or a pipe (a character device)\n");
  const auto r = sh("timeout 60 " + hrisk_binary() + " info /dev/urandom");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "/dev/urandom: error: not a regular file or a pipe (a character device)\n");
}

TEST_F(Reading, AnEndlessPipeStopsAtItsFirstByte) {
  const auto r =
      sh("head -c 10000000000 /dev/zero | timeout 60 " + hrisk_binary() + " info /dev/stdin");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out,
            "/dev/stdin:1: error: expected a header 'STATES TRANSITIONS' (two non-negative "
            "integers), found "
            "'\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00"
            "\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00...'\n");
}

TEST_F(Reading, StaIntegersAboveTwoToThe53AreExactInCheckAndExport) {
  write("m.tra", "2 2\n0 1 1\n1 1 1\n");
  write("m.lab", "0=\"init\" 1=\"deadlock\"\n0: 0\n");
  write("m.sta", "(x)\n0:(9007199254740993)\n1:(9007199254740992)\n");
  // ...993 was stored as the double 2^53: both held, from the initial state.
  write("p.pctl",
        "filter(forall, x = 9007199254740992, \"init\")\n"
        "filter(forall, x = 9007199254740993, \"init\")\n"
        "filter(forall, x > 9007199254740992, \"init\")\n");
  ASSERT_EQ(hrisk("check " + path("m.tra") + " --props " + path("p.pctl")), 0) << err_;
  EXPECT_NE(out_.find("filter(forall, x = 9007199254740992, \"init\")\nResult: false"),
            std::string::npos)
      << out_;
  EXPECT_NE(out_.find("filter(forall, x = 9007199254740993, \"init\")\nResult: true"),
            std::string::npos)
      << out_;
  EXPECT_NE(out_.find("filter(forall, x > 9007199254740992, \"init\")\nResult: true"),
            std::string::npos)
      << out_;
  ASSERT_EQ(hrisk("export " + path("m.tra") + " --to " + path("out")), 0) << err_;
  EXPECT_EQ(read(path("out/m.sta")), "# States\n(x)\n0:(9007199254740993)\n1:(9007199254740992)\n");
}

TEST_F(Reading, APropertyFileMayStartWithAByteOrderMark) {
  write("p.pctl", "\xEF\xBB\xBFP=? [ F \"six\" ]\n");
  EXPECT_EQ(hrisk("check " + std::string(HRISK_SOURCE_DIR) + "/examples/die.tra --props " +
                  path("p.pctl")),
            0)
      << err_;
  EXPECT_NE(out_.find("Result: 0.1666666"), std::string::npos) << out_;
}

// `mkfifo die.lab` beside die.tra made `info` and `check` wait forever; a dangling `die.lab`
// link was skipped silently (no labels, exit 0). Either sibling is now an error naming it.
TEST_F(Reading, ASiblingThatIsAFifoOrALinkToNothingIsAnErrorNamingIt) {
  fs::copy_file(kExamples + "die.tra", path("die.tra"));
  ASSERT_EQ(mkfifo(path("die.lab").c_str(), 0600), 0);
  const std::string fifo_error =
      path("die.lab") +
      ": error: not a regular file (a pipe); a file found beside the model is read only when it "
      "is a regular file (name it explicitly to read a pipe)\n";
  // timeout(1): a hang fails with 124 instead of stalling the suite.
  auto r = sh("timeout 60 " + hrisk_binary() + " info " + path("die.tra"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, fifo_error);
  r = sh("timeout 60 " + hrisk_binary() + " check " + path("die.tra") + " --props " + kExamples +
         "die.pctl");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, fifo_error);
  // --lab names another file: the FIFO is no sibling of this load.
  r = sh("timeout 60 " + hrisk_binary() + " info " + path("die.tra") + " --lab " + kExamples +
         "die.lab");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  fs::remove(path("die.lab"));
  fs::create_symlink("nowhere", path("die.lab"));
  EXPECT_EQ(hrisk("info " + path("die.tra")), 1);
  EXPECT_EQ(err_, path("die.lab") +
                      ": error: cannot open: a symbolic link to a missing file (nowhere)\n");
  fs::remove(path("die.lab"));
  fs::create_symlink("die.sta", path("die.sta"));
  EXPECT_EQ(hrisk("check " + path("die.tra") + " --props " + kExamples + "die.pctl"), 1);
  EXPECT_EQ(err_, path("die.sta") +
                      ": error: cannot open: a symbolic link that loops (too many levels of "
                      "symbolic links)\n");
}

}  // namespace
}  // namespace hrisk::testing
