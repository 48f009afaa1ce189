// PRISM reward files (.srew, .trew): what PRISM exported (tests/checker/data/prism-rewards),
// every error path with its full text, and the exporter (the CLI's reward options: tests/cli).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "models/prism_explicit.hpp"
#include "models/storm_drn.hpp"
#include "tests/support/temp_dir.hpp"

namespace hrisk::models {
namespace {

using testing::TempDir;

const std::filesystem::path kData =
    std::filesystem::path(HRISK_SOURCE_DIR) / "tests" / "checker" / "data" / "prism-rewards";

/// The reward of transition s -> t in structure `r` (its CSR slot), or -1 if no such transition.
double transition_reward(const Dtmc& m, const RewardStructure& r, int s, int t) {
  const auto& P = m.transitions();
  for (int k = P.outerIndexPtr()[s]; k < P.outerIndexPtr()[s + 1]; ++k)
    if (P.innerIndexPtr()[k] == t) return r.transition.empty() ? 0.0 : r.transition[k];
  return -1;
}

std::size_t nonzero(const std::vector<double>& v) {
  return static_cast<std::size_t>(
      std::count_if(v.begin(), v.end(), [](double x) { return x != 0; }));
}

std::string issues_text(const TempDir& dir, const LoadResult& r) {
  std::string out;
  for (const auto& issue : r.issues) {
    auto text = headline(issue);
    for (auto pos = text.find(dir.path().string() + "/"); pos != std::string::npos;
         pos = text.find(dir.path().string() + "/"))
      text.erase(pos, dir.path().string().size() + 1);
    out += text + "\n";
  }
  return out;
}

struct Expected {
  const char* model;
  const char* first;
  std::size_t first_state, first_transition;
  const char* second;
  std::size_t second_state, second_transition;
};

class PrismExported : public ::testing::TestWithParam<Expected> {};

// The names and entry counts of the data folder's README, found by sibling_paths as PRISM's
// -importmodel finds them (NAME1.srew, NAME2.srew, ...).
TEST_P(PrismExported, ReadsBothStructuresWithTheirNames) {
  const auto& e = GetParam();
  const auto tra = kData / e.model / (std::string(e.model) + ".tra");
  ASSERT_TRUE(std::filesystem::exists(tra)) << tra << " is absent (it is in the repository)";
  const auto paths = sibling_paths(tra);
  ASSERT_EQ(paths.state_rewards.size(), 2u);
  ASSERT_EQ(paths.transition_rewards.size(), 2u);
  EXPECT_EQ(paths.state_rewards[1].filename(), std::string(e.model) + "2.srew");
  auto r = load_prism_explicit(paths);
  ASSERT_TRUE(r.model) << format(r.issues.front());
  EXPECT_TRUE(r.issues.empty());
  const auto& rewards = r.model->rewards();
  ASSERT_EQ(rewards.size(), 2u);
  EXPECT_EQ(rewards[0].name, e.first);
  EXPECT_EQ(nonzero(rewards[0].state), e.first_state);
  EXPECT_EQ(nonzero(rewards[0].transition), e.first_transition);
  EXPECT_EQ(rewards[1].name, e.second);
  EXPECT_EQ(nonzero(rewards[1].state), e.second_state);
  EXPECT_EQ(nonzero(rewards[1].transition), e.second_transition);
}

INSTANTIATE_TEST_SUITE_P(Data, PrismExported,
                         ::testing::Values(Expected{"die", "coin_flips", 7, 0, "steps", 0, 14},
                                           Expected{"gambler", "steps", 9, 0, "wealth", 10, 18},
                                           Expected{"gambler_p04", "steps", 9, 0, "wealth", 10, 18},
                                           Expected{"birth_death", "cost", 5, 0, "busy", 5, 2},
                                           Expected{"multi_bscc", "r", 6, 4, "time", 8, 0},
                                           Expected{"random", "a", 23, 27, "b", 41, 48}),
                         [](const auto& case_info) { return std::string(case_info.param.model); });

TEST(PrismRewards, TransitionRewardsLandOnTheirTransitionsWhateverTheTraOrder) {
  const auto tra = kData / "random" / "random.tra";
  ASSERT_TRUE(std::filesystem::exists(tra)) << tra << " is absent (it is in the repository)";
  auto r = load_prism_explicit(sibling_paths(tra));
  ASSERT_TRUE(r.model);
  // random.tra lists 6 -> 7, 10, 39 (go) then 31, 36 (jump); random2.trew sorts by target.
  const auto& b = r.model->rewards()[1];
  EXPECT_EQ(transition_reward(*r.model, b, 6, 7), 0.5);
  EXPECT_EQ(transition_reward(*r.model, b, 6, 39), 0.5);
  EXPECT_EQ(transition_reward(*r.model, b, 6, 31), 2);
  EXPECT_EQ(transition_reward(*r.model, b, 6, 36), 2);
  const auto m = kData / "multi_bscc" / "multi_bscc.tra";
  auto mb = load_prism_explicit(sibling_paths(m));
  ASSERT_TRUE(mb.model);
  const auto& rr = mb.model->rewards()[0];
  EXPECT_EQ(rr.state, (std::vector<double>{0.25, 0, 0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(transition_reward(*mb.model, rr, 2, 5), 1);
  EXPECT_EQ(transition_reward(*mb.model, rr, 4, 3), 0.5);
  EXPECT_EQ(transition_reward(*mb.model, rr, 4, 4), 0.5);
  EXPECT_EQ(nonzero(rr.transition), 4u);
}

const std::string kTra = "3 4\n0 1 0.5\n0 2 0.5\n1 1 1\n2 2 1\n";

struct Files {
  std::vector<std::pair<std::string, std::string>> state, transition;  // (name, text)
};

LoadResult load_with(const TempDir& dir, const Files& files) {
  ExplicitPaths paths{dir.write("m.tra", kTra), std::nullopt, std::nullopt};
  for (const auto& [name, text] : files.state) paths.state_rewards.push_back(dir.write(name, text));
  for (const auto& [name, text] : files.transition)
    paths.transition_rewards.push_back(dir.write(name, text));
  return load_prism_explicit(paths);
}

TEST(PrismRewards, PairsTheIthStateAndTransitionFiles) {
  TempDir dir;
  auto r = load_with(dir, {{{"a.srew", "# Reward structure \"a\"\n# State rewards\n3 1\n1 2.5\n"},
                            {"b.srew", "3 1\n2 1\n"},
                            {"c.srew", "# Reward structure\n3 0\n"}},
                           {{"a.trew",
                             "# Reward structure \"a\"\n# Transition rewards\n3 2\n0 2 "
                             "4\n2 2 1e-1\n"}}});
  ASSERT_TRUE(r.model) << issues_text(dir, r);
  const auto& rw = r.model->rewards();
  ASSERT_EQ(rw.size(), 3u);
  EXPECT_EQ(rw[0].name, "a");
  EXPECT_EQ(rw[0].state, (std::vector<double>{0, 2.5, 0}));
  EXPECT_EQ(rw[0].transition, (std::vector<double>{0, 4, 0, 0.1}));
  EXPECT_EQ(rw[1].name, "");  // no name line: unnamed, as PRISM reads it
  EXPECT_EQ(rw[1].state, (std::vector<double>{0, 0, 1}));
  EXPECT_TRUE(rw[1].transition.empty());
  EXPECT_EQ(rw[2].name, "");
  EXPECT_TRUE(rw[2].state.empty());  // all zero is stored as none
  // A .trew alone makes a structure too, named by its header.
  TempDir dir2;
  auto t = load_with(dir2, {{}, {{"t.trew", "# Reward structure \"t\"\n3 1\n1 1 3\n"}}});
  ASSERT_TRUE(t.model) << issues_text(dir2, t);
  EXPECT_EQ(t.model->rewards().at(0).name, "t");
  EXPECT_EQ(t.model->rewards()[0].transition, (std::vector<double>{0, 0, 3, 0}));
}

struct BadCase {
  const char* name;
  Files files;
  std::string expected;
};

class BadRewards : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadRewards, GiveOneClearError) {
  TempDir dir;
  auto r = load_with(dir, GetParam().files);
  EXPECT_FALSE(r.model);
  EXPECT_EQ(issues_text(dir, r), GetParam().expected);
}

Files srew(std::string text) { return {{{"m.srew", std::move(text)}}, {}}; }
Files trew(std::string text) { return {{}, {{"m.trew", std::move(text)}}}; }

INSTANTIATE_TEST_SUITE_P(
    Cases, BadRewards,
    ::testing::Values(
        BadCase{"Empty", srew("# Reward structure \"r\"\n# State rewards\n"),
                "m.srew: error: the file is empty; expected a header line 'STATES ENTRIES'\n"},
        BadCase{"BadHeader", srew("3\n0 1\n"),
                "m.srew:1: error: expected a header 'STATES ENTRIES' (two non-negative "
                "integers), found '3'\n"},
        BadCase{"HeaderStates", srew("4 1\n0 1\n"),
                "m.srew:1: error: the header declares 4 states, but the model has 3\n"},
        BadCase{"StateOutOfRange", srew("3 1\n3 1\n"),
                "m.srew:2: error: state index 3 out of range: the model has 3 states (0..2)\n"},
        BadCase{"NegativeState", srew("3 1\n-1 1\n"),
                "m.srew:2: error: expected a state index (a non-negative integer), found '-1'\n"},
        BadCase{"NegativeReward", srew("3 1\n0 -2\n"),
                "m.srew:2: error: reward -2 is negative (PRISM refuses negative rewards too)\n"},
        BadCase{"InfiniteReward", srew("3 1\n0 inf\n"),
                "m.srew:2: error: reward inf is not a finite number\n"},
        BadCase{"NaNReward", srew("3 1\n0 nan\n"),
                "m.srew:2: error: reward nan is not a finite number\n"},
        BadCase{"RewardNotANumber", srew("3 1\n0 1/2\n"),
                "m.srew:2: error: expected a reward (a number), found '1/2'\n"},
        BadCase{"TooManyFields", srew("3 1\n0 1 2\n"),
                "m.srew:2: error: expected 'STATE REWARD' (2 fields), found '0 1 2'\n"},
        BadCase{"MoreThanTheHeader", srew("3 1\n0 1\n1 1\n"),
                "m.srew:3: error: more entries than the header (line 1) declares: expected 1\n"},
        BadCase{"Truncated", srew("# Reward structure \"r\"\n# State rewards\n3 3\n0 1\n1 1\n"),
                "m.srew:5: error: the file ends after 2 entries, but the header (line 3) "
                "declares 3 (truncated file?)\n"},
        BadCase{"DuplicateState", srew("3 3\n0 1\n1 1\n0 2\n"),
                "m.srew:4: error: state 0 is listed twice (first at line 2)\n"},
        BadCase{"TransitionFileAsStates",
                srew("# Reward structure \"r\"\n# Transition rewards\n3 1\n0 1 1\n"),
                "m.srew:2: error: this is a transition rewards file (its header says '# "
                "Transition rewards'), expected state rewards\n"},
        BadCase{"StateFileAsTransitions",
                trew("# Reward structure \"r\"\n# State rewards\n3 1\n0 1\n"),
                "m.trew:2: error: this is a state rewards file (its header says '# State "
                "rewards'), expected transition rewards\n"},
        BadCase{"BadName", srew("# Reward structure \"my-name\"\n3 0\n"),
                "m.srew:1: error: expected '# Reward structure \"NAME\"' (NAME an identifier) "
                "or '# Reward structure', found the name '\"my-name\"'\n"},
        BadCase{"TwoNames", srew("# Reward structure \"a\"\n# Reward structure \"b\"\n3 0\n"),
                "m.srew:2: error: a second '# Reward structure' line (the first is line 1)\n"},
        BadCase{"NoSuchTransition", trew("3 2\n0 1 1\n0 0 2\n"),
                "m.trew:3: error: state 0 has no transition to 0: a transition reward needs a "
                "transition\n"},
        BadCase{"TargetOutOfRange", trew("3 1\n0 7 1\n"),
                "m.trew:2: error: state index 7 out of range: the model has 3 states (0..2)\n"},
        BadCase{"DuplicateTransition", trew("3 3\n0 1 1\n1 1 1\n0 1 2\n"),
                "m.trew:4: error: transition 0 -> 1 is listed twice (first at line 2)\n"},
        BadCase{"ActionColumn", trew("3 1\n0 1 1 go\n"),
                "m.trew:2: error: expected 'SOURCE TARGET REWARD' (3 fields), found '0 1 1 "
                "go'\n"},
        BadCase{"NegativeTransitionReward", trew("3 1\n0 1 -0.5\n"),
                "m.trew:2: error: reward -0.5 is negative (PRISM refuses negative rewards "
                "too)\n"},
        BadCase{"NamesDoNotMatch",
                Files{{{"m.srew", "# Reward structure \"a\"\n3 0\n"}},
                      {{"m.trew", "# Reward structure \"b\"\n3 0\n"}}},
                "m.trew:1: error: reward structure 1: these transition rewards are \"b\", but "
                "the state rewards they pair with (m.srew) are \"a\" (the i-th state and "
                "transition reward files form structure i)\n"},
        BadCase{"NamedAndUnnamed",
                Files{{{"m.srew", "3 0\n"}}, {{"m.trew", "# Reward structure \"b\"\n3 0\n"}}},
                "m.trew:1: error: reward structure 1: these transition rewards are \"b\", but "
                "the state rewards they pair with (m.srew) are unnamed (the i-th state and "
                "transition reward files form structure i)\n"},
        BadCase{"TwoStructuresOneName",
                Files{{{"a.srew", "# Reward structure \"r\"\n3 0\n"},
                       {"b.srew", "# Reward structure \"r\"\n3 0\n"}},
                      {}},
                "b.srew: error: the model has two reward structures named \"r\"\n"}),
    [](const auto& case_info) { return std::string(case_info.param.name); });

TEST(PrismRewards, AMissingFileIsAnError) {
  TempDir dir;
  ExplicitPaths paths{dir.write("m.tra", kTra), std::nullopt, std::nullopt};
  paths.state_rewards.push_back(dir.path() / "none.srew");
  auto r = load_prism_explicit(paths);
  EXPECT_FALSE(r.model);
  EXPECT_EQ(issues_text(dir, r), "none.srew: error: cannot open: no such file\n");
}

TEST(PrismRewards, ExportWritesWhatPrismWritesAndReadsBack) {
  TempDir dir;
  auto r = load_with(
      dir, {{{"a.srew", "# Reward structure \"a\"\n3 2\n1 2.5\n0 0.1\n"}, {"b.srew", "3 0\n"}},
            {{"a.trew", "# Reward structure \"a\"\n3 1\n2 2 3\n"}, {"b.trew", "3 1\n0 1 7\n"}}});
  ASSERT_TRUE(r.model) << issues_text(dir, r);
  ASSERT_FALSE(save_prism_explicit(*r.model, dir.path() / "out", "m"));
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const auto out = dir.path() / "out";
  EXPECT_EQ(slurp(out / "m1.srew"),
            "# Reward structure \"a\"\n# State rewards\n3 2\n0 0.1\n1 2.5\n");
  EXPECT_EQ(slurp(out / "m1.trew"), "# Reward structure \"a\"\n# Transition rewards\n3 1\n2 2 3\n");
  EXPECT_EQ(slurp(out / "m2.srew"), "# Reward structure\n# State rewards\n3 0\n");
  EXPECT_EQ(slurp(out / "m2.trew"), "# Reward structure\n# Transition rewards\n3 1\n0 1 7\n");
  auto again = load_prism_explicit(sibling_paths(out / "m.tra"));
  ASSERT_TRUE(again.model) << issues_text(dir, again);
  ASSERT_EQ(again.model->rewards().size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(again.model->rewards()[k].name, r.model->rewards()[k].name);
    EXPECT_EQ(again.model->rewards()[k].state, r.model->rewards()[k].state);
    EXPECT_EQ(again.model->rewards()[k].transition, r.model->rewards()[k].transition);
  }
  // One structure: unnumbered files, as PRISM writes them.
  TempDir one;
  auto single = load_with(one, {{{"a.srew", "# Reward structure \"a\"\n3 1\n1 2\n"}}, {}});
  ASSERT_TRUE(single.model);
  ASSERT_FALSE(save_prism_explicit(*single.model, one.path() / "out", "m"));
  EXPECT_TRUE(std::filesystem::exists(one.path() / "out" / "m.srew"));
  EXPECT_TRUE(std::filesystem::exists(one.path() / "out" / "m.trew"));
  EXPECT_EQ(sibling_paths(one.path() / "out" / "m.tra").state_rewards.size(), 1u);
}

TEST(PrismRewards, PrismDataRoundTripsThroughDrn) {
  const auto tra = kData / "random" / "random.tra";
  ASSERT_TRUE(std::filesystem::exists(tra)) << tra << " is absent (it is in the repository)";
  auto prism = load_prism_explicit(sibling_paths(tra));
  ASSERT_TRUE(prism.model);
  TempDir dir;
  // random's structures give the go and jump targets of some states different rewards,
  // which DRN (one reward per state and action) cannot carry.
  auto err = save_storm_drn(*prism.model, dir.path() / "random.drn");
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("reward structure \"a\" gives the transitions out of state 38 different "
                      "rewards; DRN has one reward per state and action"),
            std::string::npos)
      << *err;
  auto die = load_prism_explicit(sibling_paths(kData / "die" / "die.tra"));
  ASSERT_TRUE(die.model);
  ASSERT_FALSE(save_storm_drn(*die.model, dir.path() / "die.drn"));
  auto drn = load_storm_drn(dir.path() / "die.drn");
  ASSERT_TRUE(drn.model) << format(drn.issues.front());
  ASSERT_EQ(drn.model->rewards().size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(drn.model->rewards()[k].name, die.model->rewards()[k].name);
    EXPECT_EQ(drn.model->rewards()[k].state, die.model->rewards()[k].state);
    EXPECT_EQ(drn.model->rewards()[k].transition, die.model->rewards()[k].transition);
  }
}

}  // namespace
}  // namespace hrisk::models
