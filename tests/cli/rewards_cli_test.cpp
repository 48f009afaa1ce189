// The CLI's reward options (PRISM .srew/.trew files), end to end on PRISM's exported die
// (tests/checker/data/prism-rewards; the reader itself is tested in tests/models).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/cli/run.hpp"
#include "tests/support/temp_dir.hpp"

namespace hrisk::models {
namespace {

using ::hrisk::testing::hrisk;

const std::filesystem::path kData =
    std::filesystem::path(HRISK_SOURCE_DIR) / "tests" / "checker" / "data" / "prism-rewards";

TEST(PrismRewards, CliReadsSiblingsOrTheGivenFiles) {
  ASSERT_TRUE(std::filesystem::exists(HRISK_BINARY)) << HRISK_BINARY << " is not built";
  const auto die = kData / "die";
  ASSERT_TRUE(std::filesystem::exists(die)) << die << " is absent (it is in the repository)";
  auto siblings = hrisk("info " + (die / "die.tra").string());
  EXPECT_EQ(siblings.exit_code, 0) << siblings.out;
  EXPECT_NE(siblings.out.find("Rewards:        2\n"
                              "  \"coin_flips\"         7 states, 0 transitions with a non-zero "
                              "reward\n"
                              "  \"steps\"              0 states, 14 transitions with a non-zero "
                              "reward\n"),
            std::string::npos)
      << siblings.out;
  // Given files replace the siblings; repeated options make structures 1, 2, ...
  auto given =
      hrisk("info " + (die / "die.tra").string() + " --state-rewards " +
            (die / "die2.srew").string() + " --trans-rewards " + (die / "die2.trew").string() +
            " --state-rewards " + (die / "die1.srew").string() + " --json");
  ASSERT_EQ(given.exit_code, 0) << given.out;
  EXPECT_NE(given.out.find(R"("rewards": [
    {
      "name": "steps",
      "state_rewards": 0,
      "transition_rewards": 14
    },
    {
      "name": "coin_flips",
      "state_rewards": 7,
      "transition_rewards": 0
    }
  ])"),
            std::string::npos)
      << given.out;
  auto wrong = hrisk("info " + (die / "die.tra").string() + " --trans-rewards " +
                     (die / "die1.srew").string());
  EXPECT_EQ(wrong.exit_code, 1);
  EXPECT_EQ(wrong.out, (die / "die1.srew").string() +
                           ":2: error: this is a state rewards file (its header says '# State "
                           "rewards'), expected transition rewards\n");
}

// Issue 26's step bounds on the die (each ran for hours) answer at once at a fixed point:
// under timeout(1) a hang is a failure (exit 124), not a stalled suite.
TEST(StepLimit, IssueTwentySixsBoundsOnTheDieAnswerAtAFixedPoint) {
  ::hrisk::testing::TempDir dir;
  const std::string src = HRISK_SOURCE_DIR;
  const auto props = dir.write("p.pctl",
                               "rewards \"flips\" !\"done\" : 1; endrewards\n"
                               "P=? [ F<=9223372036854775807 \"six\" ]\n"
                               "P=? [ G<=10000000000000 !\"six\" ]\n"
                               "P=? [ F[9223372036854775806, 9223372036854775807] \"six\" ]\n"
                               "R=? [ C<=9223372036854775807 ]\n"
                               "R=? [ I=9223372036854775807 ]\n");
  auto r = ::hrisk::testing::sh("timeout 10 " + ::hrisk::testing::hrisk_binary() + " check " + src +
                                "/examples/die.tra --props " + props.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const char* value : {"0.16666666666666", "0.83333333333333", "3.66666666666666"})
    EXPECT_NE(r.out.find(value), std::string::npos) << value << "\n" << r.out;
  EXPECT_EQ(r.out.find("error"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace hrisk::models
