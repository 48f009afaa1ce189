#include "models/prism_explicit.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <random>
#include <sstream>
#include <thread>

#include "models/detail/prism_explicit.hpp"

#include "tests/support/chains.hpp"
#include "tests/support/shared_data.hpp"
#include "tests/support/temp_dir.hpp"

namespace hrisk::models {
namespace {

using testing::TempDir;

/// Loads `tra` (and optional `lab`, `sta` texts) and returns the formatted issues, one a line.
struct Loaded {
  std::optional<Dtmc> model;
  std::string errors;
};

Loaded load_texts(const TempDir& dir, const std::string& tra, const std::string* lab = nullptr,
                  const std::string* sta = nullptr, BuildOptions options = {}) {
  ExplicitPaths paths{dir.write("m.tra", tra), std::nullopt, std::nullopt};
  if (lab) paths.lab = dir.write("m.lab", *lab);
  if (sta) paths.sta = dir.write("m.sta", *sta);
  auto r = load_prism_explicit(paths, options);
  Loaded out{std::move(r.model), {}};
  for (const auto& issue : r.issues) {
    auto text = headline(issue);
    // Show paths relative to the temp dir so that expectations are stable.
    auto pos = text.find(dir.path().string() + "/");
    if (pos != std::string::npos) text.erase(pos, dir.path().string().size() + 1);
    out.errors += text + "\n";
  }
  return out;
}

const std::string kTra = "# Transitions (DTMC)\n3 4\n0 1 0.5\n0 2 0.5\n1 1 1\n2 2 1\n";

TEST(PrismExplicit, LoadsTransitionsLabelsAndStates) {
  TempDir dir;
  std::string lab = "0=\"init\" 1=\"deadlock\" 2=\"goal\"\n0: 0\n2: 2\n";
  std::string sta = "(x,b,r)\n0:(0,false,0.5)\n1:(1,true,1)\n2:(-2,false,2.25)\n";
  auto r = load_texts(dir, kTra, &lab, &sta);
  ASSERT_TRUE(r.model) << r.errors;
  EXPECT_EQ(r.errors, "");
  EXPECT_EQ(r.model->num_states(), 3u);
  EXPECT_EQ(r.model->num_transitions(), 4u);
  EXPECT_EQ(*r.model->find_label("goal"), (StateSet{false, false, true}));
  ASSERT_EQ(r.model->variables().size(), 3u);
  EXPECT_EQ(r.model->variables()[0].type, StateVariable::Type::integer);
  EXPECT_EQ(r.model->variables()[1].type, StateVariable::Type::boolean);
  EXPECT_EQ(r.model->variables()[2].type, StateVariable::Type::real);
  EXPECT_EQ(r.model->variables()[0].values[2], -2);
  EXPECT_EQ(r.model->variables()[2].values[2], 2.25);
}

TEST(PrismExplicit, AcceptsActionsTabsAndUnsortedRows) {
  TempDir dir;
  auto r = load_texts(dir, "3 4\n2 2 1\n0\t2  0.5 send\n0 1 5e-1\n1 1 1.0\n");
  ASSERT_TRUE(r.model) << r.errors;
  EXPECT_EQ(r.model->transitions().coeff(0, 2), 0.5);
  EXPECT_EQ(r.model->initial_states(), std::vector<std::size_t>{0});
}

TEST(PrismExplicit, FixesDeadlocksWithAWarning) {
  TempDir dir;
  auto r = load_texts(dir, "3 2\n0 1 1\n1 0 1\n");
  ASSERT_TRUE(r.model);
  EXPECT_EQ(r.errors,
            "m.tra: warning: deadlocks detected and fixed in 1 states (self-loop added, labelled "
            "\"deadlock\"): 2\n");
  EXPECT_EQ(*r.model->find_label("deadlock"), (StateSet{false, false, true}));
}

struct BadCase {
  const char* name;
  std::string tra;
  std::string expected;
  friend void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }
};

class BadTra : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadTra, GivesOneClearError) {
  TempDir dir;
  auto r = load_texts(dir, GetParam().tra);
  EXPECT_FALSE(r.model);
  EXPECT_EQ(r.errors, GetParam().expected);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadTra,
    ::testing::Values(
        BadCase{"Empty", "",
                "m.tra: error: the file is empty; expected a header line 'STATES TRANSITIONS'\n"},
        BadCase{"OnlyComments", "# Transitions (DTMC)\n\n",
                "m.tra: error: the file is empty; expected a header line 'STATES TRANSITIONS'\n"},
        BadCase{"BadHeader", "3\n0 1 1\n",
                "m.tra:1: error: expected a header 'STATES TRANSITIONS' (two non-negative "
                "integers), found '3'\n"},
        BadCase{"Truncated", "3 4\n0 1 0.5\n0 2 0.5\n1 1 1\n",
                "m.tra:4: error: the file ends after 3 transitions, but the header (line 1) "
                "declares 4 (truncated file?)\n"},
        BadCase{"MoreLinesThanHeader", "2 2\n0 1 1\n1 1 1\n1 0 0\n",
                "m.tra:4: error: more transitions than the header (line 1) declares: expected 2\n"},
        BadCase{"ProbabilityAbove1", "2 2\n0 1 1.2\n1 1 1\n",
                "m.tra:2: error: probability 1.2 is outside [0, 1]\n"},
        BadCase{"ProbabilityNotANumber", "2 2\n0 1 abc\n1 1 1\n",
                "m.tra:2: error: expected a probability (a number in [0, 1]), found 'abc'\n"},
        BadCase{"NegativeProbability", "2 2\n0 1 -0.5\n1 1 1\n",
                "m.tra:2: error: probability -0.5 is outside [0, 1]\n"},
        BadCase{"NaNProbability", "2 2\n0 1 nan\n1 1 1\n",
                "m.tra:2: error: probability nan is outside [0, 1]\n"},
        BadCase{
            "StateOutOfRange", "2 2\n0 2 1\n1 1 1\n",
            "m.tra:2: error: state index 2 out of range: the header declares 2 states (0..1)\n"},
        BadCase{"MissingProbability", "2 2\n0 1\n1 1 1\n",
                "m.tra:2: error: expected 'SOURCE TARGET PROBABILITY', the line ends before the "
                "probability\n"},
        BadCase{
            "NegativeSource", "2 2\n-1 1 1\n1 1 1\n",
            "m.tra:2: error: expected a source state index (a non-negative integer), found '-1'\n"},
        BadCase{"TooManyFields", "1 1\n0 0 1 act extra\n",
                "m.tra:2: error: expected at most 4 fields 'SOURCE TARGET PROBABILITY [ACTION]'\n"},
        BadCase{"RowSumsTo093", "2 3\n0 0 0.5\n0 1 0.43\n1 1 1\n",
                "m.tra:2: error: the probabilities out of state 0 sum to 0.92999999999999994, "
                "expected 1 (tolerance 1.0000000000000001e-09)\n"},
        BadCase{"Duplicate", "1 2\n0 0 0.5\n0 0 0.5\n",
                "m.tra:2: error: duplicate transition 0 -> 0 (allow summing duplicates to add "
                "them up, as PRISM does)\n"},
        BadCase{"ZeroStates", "0 0\n",
                "m.tra:1: error: the header declares 0 states; a DTMC needs at least one\n"},
        BadCase{"BinaryGarbage",
                std::string("\x7f"
                            "ELF\x02\x01\x01\0\0\0",
                            10),
                "m.tra:1: error: expected a header 'STATES TRANSITIONS' (two non-negative "
                "integers), found '\\x7fELF\\x02\\x01\\x01\\x00\\x00\\x00'\n"}),
    [](const auto& case_info) { return std::string(case_info.param.name); });

TEST(PrismExplicit, RefusesADirectory) {
  TempDir dir;
  std::filesystem::create_directory(dir.path() / "d.tra");
  auto r = load_prism_explicit({dir.path() / "d.tra", std::nullopt, std::nullopt});
  EXPECT_FALSE(r.model);
  ASSERT_EQ(r.issues.size(), 1u);
  EXPECT_EQ(r.issues[0].message, "is a directory, expected a file");
}

TEST(PrismExplicit, RefusesAHeaderWhoseModelWouldNotFitBeforeAllocatingIt) {
  TempDir dir;
  BuildOptions options;
  options.memory_limit = 10'000;  // bytes: 100 states need 12 * 101 + 40 * 100 = 5212
  EXPECT_TRUE(load_texts(dir, "100 1\n0 1 1\n", nullptr, nullptr, options).model);
  auto r = load_texts(dir, "# big\n200 1\n0 1 1\n", nullptr, nullptr, options);
  EXPECT_FALSE(r.model);
  EXPECT_EQ(r.errors,
            "m.tra:2: error: the header declares 200 states and 1 transitions: the model would "
            "need up to 1.04e-05 GB, more than the limit of 1e-05 GB; is the header right?\n");
  // Without a limit, the machine's memory: 2e9 states would need ~104 GB (it used to allocate
  // until the process died).
  auto huge = load_texts(dir, "2000000000 1\n0 0 1\n");
  EXPECT_FALSE(huge.model);
  EXPECT_NE(huge.errors.find("(this machine's memory); is the header right?"), std::string::npos)
      << huge.errors;
}

TEST(PrismExplicit, ReadsAHeaderOfTwoHundredThousandLabelsInLinearTime) {
  // The duplicate-name checks were quadratic: this header took over a minute.
  TempDir dir;
  std::string lab = "0=\"init\"";
  for (int i = 1; i < 200'000; ++i)
    lab += " " + std::to_string(i) + "=\"l" + std::to_string(i) + "\"";
  lab += "\n0: 0 199999\n";
  auto r = load_texts(dir, "1 1\n0 0 1\n", &lab);
  ASSERT_TRUE(r.model) << r.errors;
  EXPECT_EQ(r.model->labels().size(), 200'000u + 1);  // and "deadlock"
  EXPECT_TRUE(r.model->find_label("l199999")->at(0));
}

TEST(PrismExplicit, RefusesAMissingFile) {
  TempDir dir;
  auto r = load_prism_explicit({dir.path() / "none.tra", std::nullopt, std::nullopt});
  EXPECT_FALSE(r.model);
  ASSERT_EQ(r.issues.size(), 1u);
  EXPECT_EQ(r.issues[0].message, "cannot open: no such file");
}

TEST(PrismExplicit, RefusesTwoGigabytesOfGarbageAtItsFirstLine) {
  TempDir dir;
  auto path = dir.write("big.tra", "this is not a transition file\n");
  // A sparse file: 2 GB long, costs no disk, and the loader must not read it all.
  std::filesystem::resize_file(path, 2ull << 30);
  auto r = load_prism_explicit({path, std::nullopt, std::nullopt});
  EXPECT_FALSE(r.model);
  ASSERT_EQ(r.issues.size(), 1u);
  EXPECT_EQ(r.issues[0].line, 1u);
}

struct BadAux {
  const char* name;
  std::string lab, sta;
  std::string expected;
  // gtest prints a parameter in the test's name as its bytes without this.
  friend void PrintTo(const BadAux& c, std::ostream* os) { *os << c.name; }
};

class BadLabSta : public ::testing::TestWithParam<BadAux> {};

TEST_P(BadLabSta, GivesOneClearError) {
  TempDir dir;
  const auto& c = GetParam();
  auto r =
      load_texts(dir, kTra, c.lab.empty() ? nullptr : &c.lab, c.sta.empty() ? nullptr : &c.sta);
  EXPECT_FALSE(r.model);
  EXPECT_EQ(r.errors, c.expected);
}

const std::string kLab = "0=\"init\" 1=\"deadlock\"\n0: 0\n";

INSTANTIATE_TEST_SUITE_P(
    Cases, BadLabSta,
    ::testing::Values(
        BadAux{"UndeclaredLabelIndex", "0=\"init\" 1=\"deadlock\"\n0: 0 7\n", "",
               "m.lab:2: error: label index 7 was never declared in the header (line 1)\n"},
        BadAux{"LabelStateOutOfRange", "0=\"init\"\n0: 0\n3: 0\n", "",
               "m.lab:3: error: state index 3 out of range: the model has 3 states (0..2)\n"},
        BadAux{"BadLabelHeader", "0=init\n", "",
               "m.lab:1: error: expected a label declaration INDEX=\"NAME\" (e.g. 0=\"init\"), "
               "found '0=init'\n"},
        BadAux{"NoInitialState", "0=\"init\" 1=\"goal\"\n1: 1\n", "",
               "m.lab:1: error: no state carries the \"init\" label: the model has no initial "
               "states\n"},
        BadAux{"EmptyLab", "\n", "",
               "m.lab: error: the file is empty; expected a header such as 0=\"init\" "
               "1=\"deadlock\"\n"},
        BadAux{"BadStaHeader", kLab, "x,y\n",
               "m.sta:1: error: expected a header naming the variables in parentheses, e.g. (x,y), "
               "found 'x,y'\n"},
        BadAux{"StaWrongArity", kLab, "(x,y)\n0:(1,2)\n1:(1)\n2:(1,2)\n",
               "m.sta:3: error: expected 2 values, as the header (line 1) names\n"},
        BadAux{"StaBadValue", kLab, "(x)\n0:(1)\n1:(abc)\n2:(1)\n",
               "m.sta:3: error: expected a value (integer, number, true or false) for variable x, "
               "found 'abc'\n"},
        BadAux{"StaMissingState", kLab, "(x)\n0:(1)\n2:(1)\n",
               "m.sta:3: error: the file lists 2 of the model's 3 states; state 1 has no values\n"},
        BadAux{"StaMixedTypes", kLab, "(x)\n0:(1)\n1:(true)\n2:(1)\n",
               "m.sta:3: error: variable x mixes boolean and numeric values\n"}),
    [](const auto& case_info) { return std::string(case_info.param.name); });

TEST(PrismExplicit, RoundTripIsLossless) {
  TempDir dir;
  // Probabilities that need 17 digits, and one in exponent form.
  DtmcBuilder b(3);
  b.add_transition(0, 1, 1.0 / 3);
  b.add_transition(0, 2, 1.0 - 1.0 / 3 - 7.4116124e-05);
  b.add_transition(0, 0, 7.4116124e-05);
  b.add_transition(1, 1, 1.0);
  b.add_transition(2, 2, 1.0);
  b.set_label("goal", {false, true, false});
  b.add_variable({"x", StateVariable::Type::integer, {0, 1, 2}});
  b.add_variable({"flag", StateVariable::Type::boolean, {1, 0, 1}});
  b.add_variable({"r", StateVariable::Type::real, {0.1, 1.0 / 7, -2.5}});
  std::vector<BuildProblem> problems;
  auto model = std::move(b).build({}, problems);
  ASSERT_TRUE(model);
  ASSERT_FALSE(save_prism_explicit(*model, dir.path() / "out", "m"));
  auto again = load_prism_explicit(sibling_paths(dir.path() / "out" / "m.tra"));
  ASSERT_TRUE(again.model);
  const auto& a = model->transitions();
  const auto& c = again.model->transitions();
  ASSERT_EQ(a.nonZeros(), c.nonZeros());
  for (Eigen::Index k = 0; k < a.nonZeros(); ++k) {
    EXPECT_EQ(a.valuePtr()[k], c.valuePtr()[k]);  // bit-exact
    EXPECT_EQ(a.innerIndexPtr()[k], c.innerIndexPtr()[k]);
  }
  EXPECT_EQ(again.model->labels(), model->labels());
  ASSERT_EQ(again.model->variables().size(), 3u);
  for (std::size_t v = 0; v < 3; ++v) {
    EXPECT_EQ(again.model->variables()[v].name, model->variables()[v].name);
    EXPECT_EQ(again.model->variables()[v].type, model->variables()[v].type);
    EXPECT_EQ(again.model->variables()[v].values, model->variables()[v].values);
  }
  // And a second export is byte-identical to the first.
  ASSERT_FALSE(save_prism_explicit(*again.model, dir.path() / "out2", "m"));
  auto slurp = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  for (const char* ext : {"m.tra", "m.lab", "m.sta"})
    EXPECT_EQ(slurp(dir.path() / "out" / ext), slurp(dir.path() / "out2" / ext)) << ext;
}

class Reference : public ::testing::TestWithParam<const char*> {};

TEST_P(Reference, LoadsWhatPrismExported) {
  const std::filesystem::path folder =
      std::filesystem::path(HRISK_SHARED_DIR) / "reference" / GetParam();
  HRISK_NEEDS_SHARED(folder, "no PRISM reference models");
  auto r = load_prism_explicit(sibling_paths(folder / (std::string(GetParam()) + ".tra")));
  ASSERT_TRUE(r.model) << (r.issues.empty() ? "" : format(r.issues.front()));
  EXPECT_TRUE(r.issues.empty());
  TempDir dir;
  ASSERT_FALSE(save_prism_explicit(*r.model, dir.path(), "m"));
  auto again = load_prism_explicit(sibling_paths(dir.path() / "m.tra"));
  ASSERT_TRUE(again.model);
  EXPECT_EQ(again.model->num_transitions(), r.model->num_transitions());
  EXPECT_EQ(again.model->initial_states(), r.model->initial_states());
  EXPECT_EQ(again.model->labels(), r.model->labels());
  for (Eigen::Index k = 0; k < r.model->transitions().nonZeros(); ++k)
    ASSERT_EQ(again.model->transitions().valuePtr()[k], r.model->transitions().valuePtr()[k]);
}

INSTANTIATE_TEST_SUITE_P(Prism, Reference,
                         ::testing::Values("dining_crypt", "phil", "csma", "firewire", "zeroconf",
                                           "channel"));

TEST(PrismExplicit, ReferenceCountsMatchTheReadme) {
  const std::filesystem::path folder =
      std::filesystem::path(HRISK_SHARED_DIR) / "reference" / "zeroconf";
  HRISK_NEEDS_SHARED(folder, "no PRISM reference models");
  auto r = load_prism_explicit(sibling_paths(folder / "zeroconf.tra"));
  ASSERT_TRUE(r.model);
  EXPECT_EQ(r.model->num_states(), 31954u);
  EXPECT_EQ(r.model->num_transitions(), 73318u);
  EXPECT_EQ(r.model->initial_states(), std::vector<std::size_t>{1});
  EXPECT_EQ(count(*r.model->find_label("configured")), 2140u);
  EXPECT_EQ(r.model->variables().size(), 22u);
}

// ---------------------------------------------------------------------------------------------
// The reader parses straight into the CSR arrays, by a sorted route (one pass) or a general one
// (rows in any order), with one or two threads. Below: every error through both thread counts,
// and the CSR against an independent reading (line by line with streams, then DtmcBuilder),
// which is how the first reader built its models.

/// Formats the issues of a load as load_texts does, paths relative to `dir`.
std::string issues_text(const TempDir& dir, const LoadResult& r) {
  std::string out;
  for (const auto& issue : r.issues) {
    auto text = headline(issue);
    auto pos = text.find(dir.path().string() + "/");
    if (pos != std::string::npos) text.erase(pos, dir.path().string().size() + 1);
    out += text + "\n";
  }
  return out;
}

TEST_P(BadTra, GivesTheSameErrorReadByTwoThreads) {
  TempDir dir;
  auto r = detail::load_prism_explicit(
      {dir.write("m.tra", GetParam().tra), std::nullopt, std::nullopt}, {}, 0);
  EXPECT_FALSE(r.model);
  EXPECT_EQ(issues_text(dir, r), GetParam().expected);
}

TEST_P(BadLabSta, GivesTheSameErrorReadByTwoThreads) {
  TempDir dir;
  const auto& c = GetParam();
  ExplicitPaths paths{dir.write("m.tra", kTra), std::nullopt, std::nullopt};
  if (!c.lab.empty()) paths.lab = dir.write("m.lab", c.lab);
  if (!c.sta.empty()) paths.sta = dir.write("m.sta", c.sta);
  auto r = detail::load_prism_explicit(paths, {}, 0);
  EXPECT_FALSE(r.model);
  EXPECT_EQ(issues_text(dir, r), c.expected);
}

/// The independent reading: istream fields, DtmcBuilder::build (counting sort, std::sort per
/// row), the same typing rules for .sta values. Only for files it is given valid.
std::optional<Dtmc> read_independently(const ExplicitPaths& paths, const BuildOptions& options,
                                       std::string* why = nullptr) {
  auto content_lines = [](const std::filesystem::path& p) {
    std::ifstream in(p);
    std::vector<std::string> out;
    for (std::string line; std::getline(in, line);) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      auto first = line.find_first_not_of(" \t");
      if (first == std::string::npos || line[first] == '#') continue;
      out.push_back(line);
    }
    return out;
  };
  auto tra = content_lines(paths.tra);
  std::size_t n = 0, m = 0;
  std::istringstream(tra.at(0)) >> n >> m;
  DtmcBuilder b(n);
  for (std::size_t k = 1; k < tra.size(); ++k) {
    std::istringstream line(tra[k]);
    std::size_t s = 0, t = 0;
    std::string p;
    line >> s >> t >> p;
    b.add_transition(s, t, std::stod(p));
  }
  if (paths.lab) {
    auto lab = content_lines(*paths.lab);
    std::map<std::size_t, std::string> names;
    std::istringstream header(lab.at(0));
    for (std::string decl; header >> decl;) {
      auto eq = decl.find('=');
      names[std::stoul(decl.substr(0, eq))] = decl.substr(eq + 2, decl.size() - eq - 3);
    }
    std::map<std::string, StateSet> sets;
    for (const auto& [index, name] : names) sets[name] = StateSet(n, false);
    for (std::size_t k = 1; k < lab.size(); ++k) {
      std::istringstream line(lab[k]);
      std::size_t s = 0;
      char colon = 0;
      line >> s >> colon;
      for (std::size_t index; line >> index;) sets[names.at(index)][s] = true;
    }
    for (const auto& [index, name] : names) b.set_label(name, sets[name]);
  }
  if (paths.sta) {
    auto sta = content_lines(*paths.sta);
    std::vector<std::string> names;
    {
      std::string h = sta.at(0).substr(1, sta[0].size() - 2);
      std::istringstream in(h);
      for (std::string name; std::getline(in, name, ',');) names.push_back(name);
    }
    std::vector<StateVariable> vars(names.size());
    std::vector<int> kind(names.size(), 0);  // 0 int, 1 real, 2 bool
    for (std::size_t v = 0; v < names.size(); ++v) vars[v] = {names[v], {}, std::vector<double>(n)};
    for (std::size_t k = 1; k < sta.size(); ++k) {
      const auto colon = sta[k].find(':');
      const std::size_t s = std::stoul(sta[k].substr(0, colon));
      std::istringstream in(sta[k].substr(colon + 2, sta[k].size() - colon - 3));
      std::size_t v = 0;
      for (std::string value; std::getline(in, value, ','); ++v) {
        if (value == "true" || value == "false") {
          kind[v] = 2;
          vars[v].values[s] = value == "true";
        } else {
          if (value.find_first_of(".eE") != std::string::npos) kind[v] = 1;
          vars[v].values[s] = std::stod(value);
        }
      }
    }
    for (std::size_t v = 0; v < names.size(); ++v) {
      vars[v].type = kind[v] == 1   ? StateVariable::Type::real
                     : kind[v] == 2 ? StateVariable::Type::boolean
                                    : StateVariable::Type::integer;
      b.add_variable(std::move(vars[v]));
    }
  }
  std::vector<BuildProblem> problems;
  auto model = std::move(b).build(options, problems);
  if (!model && why != nullptr && !problems.empty()) *why = problems.front().message;
  return model;
}

/// Everything a Dtmc holds, compared exactly (the CSR arrays bit for bit).
void expect_same_model(const Dtmc& a, const Dtmc& b) {
  const auto& p = a.transitions();
  const auto& q = b.transitions();
  ASSERT_EQ(p.rows(), q.rows());
  ASSERT_EQ(p.nonZeros(), q.nonZeros());
  ASSERT_TRUE(p.isCompressed() && q.isCompressed());
  for (Eigen::Index i = 0; i <= p.rows(); ++i)
    ASSERT_EQ(p.outerIndexPtr()[i], q.outerIndexPtr()[i]) << "outer " << i;
  for (Eigen::Index k = 0; k < p.nonZeros(); ++k) {
    ASSERT_EQ(p.innerIndexPtr()[k], q.innerIndexPtr()[k]) << "inner " << k;
    ASSERT_EQ(std::memcmp(&p.valuePtr()[k], &q.valuePtr()[k], sizeof(double)), 0) << "value " << k;
  }
  EXPECT_EQ(a.initial_states(), b.initial_states());
  EXPECT_EQ(a.labels(), b.labels());
  EXPECT_EQ(a.fixed_deadlocks(), b.fixed_deadlocks());
  ASSERT_EQ(a.variables().size(), b.variables().size());
  for (std::size_t v = 0; v < a.variables().size(); ++v) {
    EXPECT_EQ(a.variables()[v].name, b.variables()[v].name);
    EXPECT_EQ(a.variables()[v].type, b.variables()[v].type);
    EXPECT_EQ(a.variables()[v].values, b.variables()[v].values);
  }
}

TEST(PrismExplicit, EveryReferenceModelGivesTheCsrOfAnIndependentReading) {
  const auto root = std::filesystem::path(HRISK_SHARED_DIR) / "reference";
  HRISK_NEEDS_SHARED(root, "no PRISM reference models");
  std::size_t models = 0;
  for (const auto& entry : std::filesystem::directory_iterator(root)) {
    if (!entry.is_directory()) continue;
    const auto tra = entry.path() / (entry.path().filename().string() + ".tra");
    if (!std::filesystem::exists(tra)) continue;
    SCOPED_TRACE(tra.string());
    const auto paths = sibling_paths(tra);
    ASSERT_TRUE(paths.lab && paths.sta);
    auto expected = read_independently(paths, {});
    ASSERT_TRUE(expected);
    for (std::size_t threshold : {detail::kParallelParseBytes, std::size_t{0}}) {
      auto r = detail::load_prism_explicit(paths, {}, threshold);
      ASSERT_TRUE(r.model) << (r.issues.empty() ? "" : format(r.issues.front()));
      EXPECT_TRUE(r.issues.empty());
      expect_same_model(*r.model, *expected);
    }
    ++models;
  }
  EXPECT_GE(models, 6u);
}

/// A random model file: rows in or out of order, comments, blank lines, CRLF, tabs, actions,
/// deadlocks, duplicates (summed), targets in any order within a row.
std::string random_tra(std::mt19937_64& rng, std::size_t n, bool sorted, bool messy,
                       bool duplicates) {
  std::vector<std::string> lines;
  std::size_t m = 0;
  std::uniform_int_distribution<int> coin(0, 9);
  for (std::size_t s = 0; s < n; ++s) {
    if (coin(rng) == 0) continue;  // a deadlock
    const std::size_t k = 1 + rng() % 4;
    std::vector<std::size_t> targets;
    for (std::size_t j = 0; j < k; ++j) targets.push_back(rng() % n);
    if (!duplicates) {
      std::sort(targets.begin(), targets.end());
      targets.erase(std::unique(targets.begin(), targets.end()), targets.end());
      std::shuffle(targets.begin(), targets.end(), rng);
    }
    double rest = 1.0;
    for (std::size_t j = 0; j < targets.size(); ++j) {
      const double p = j + 1 == targets.size() ? rest : rest / 2;
      rest -= p;
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.17g", p);
      std::string line = std::to_string(s) + (messy && coin(rng) == 0 ? "\t " : " ") +
                         std::to_string(targets[j]) + " " + buf;
      if (messy && coin(rng) == 0) line += " act" + std::to_string(j);
      if (messy && coin(rng) == 0) line += "\r";
      lines.push_back(line);
      ++m;
    }
  }
  if (!sorted) std::shuffle(lines.begin(), lines.end(), rng);
  std::string text = messy ? "# Transitions (DTMC)\n" : "";
  text += std::to_string(n) + " " + std::to_string(m) + "\n";
  for (const auto& line : lines) {
    if (messy && coin(rng) == 0) text += coin(rng) < 5 ? "\n" : "# a comment\n";
    text += line + "\n";
  }
  return text;
}

TEST(PrismExplicit, RandomFilesGiveTheCsrOfAnIndependentReading) {
  std::mt19937_64 rng(20261215);
  for (int round = 0; round < 120; ++round) {
    TempDir dir;
    const bool sorted = round % 2 == 0, messy = round % 3 == 0, duplicates = round % 5 == 0;
    const std::size_t n = 1 + rng() % 300;
    ExplicitPaths paths{dir.write("m.tra", random_tra(rng, n, sorted, messy, duplicates)),
                        std::nullopt, std::nullopt};
    BuildOptions options;
    options.sum_duplicates = duplicates;
    SCOPED_TRACE("round " + std::to_string(round));
    std::string why;
    auto expected = read_independently(paths, options, &why);
    for (std::size_t threshold : {detail::kParallelParseBytes, std::size_t{0}}) {
      auto r = detail::load_prism_explicit(paths, options, threshold);
      ASSERT_EQ(r.model.has_value(), expected.has_value()) << why << issues_text(dir, r);
      if (expected) expect_same_model(*r.model, *expected);
    }
  }
}

TEST(PrismExplicit, ErrorsInTheSecondHalfKeepTheirLine) {
  TempDir dir;
  std::string tra = "1000 1000\n";
  for (int s = 0; s < 1000; ++s) tra += std::to_string(s) + " " + std::to_string(s) + " 1\n";
  // `text` with its line `line` (1-based) replaced.
  auto with = [](std::string text, std::size_t line, const std::string& replacement) {
    std::size_t at = 0;
    for (std::size_t l = 1; l < line; ++l) at = text.find('\n', at) + 1;
    return text.replace(at, text.find('\n', at) - at, replacement);
  };
  for (std::size_t threshold : {detail::kParallelParseBytes, std::size_t{0}}) {
    SCOPED_TRACE(threshold);
    auto load = [&](const std::string& text) {
      return issues_text(
          dir, detail::load_prism_explicit({dir.write("m.tra", text), std::nullopt, std::nullopt},
                                           {}, threshold));
    };
    EXPECT_EQ(load(with(tra, 901, "899 x 1")),
              "m.tra:901: error: expected a target state index (a non-negative integer), found "
              "'x'\n");
    // The first error in file order wins, whichever thread saw it first.
    EXPECT_EQ(load(with(with(tra, 901, "899 x 1"), 2, "0 0 7")),
              "m.tra:2: error: probability 7 is outside [0, 1]\n");
    // Out of order across the halves (the sorted route gives up), then a bad row sum.
    EXPECT_EQ(load(with(tra, 950, "3 4 1")),
              "m.tra:5: error: the probabilities out of state 3 sum to 2, expected 1 (tolerance "
              "1.0000000000000001e-09)\n");
    // A comment in the first half, an error in the second.
    EXPECT_EQ(load(with(with(tra, 800, "# note"), 1001, "999 9")),
              "m.tra:1001: error: expected 'SOURCE TARGET PROBABILITY', the line ends before the "
              "probability\n");
    // One transition too many, in the second half.
    EXPECT_EQ(load(with(tra, 1, "1000 999")),
              "m.tra:1001: error: more transitions than the header (line 1) declares: expected "
              "999\n");
  }
}

TEST(PrismExplicit, DeadlocksAnywhereGetTheirSelfLoop) {
  TempDir dir;
  // Deadlocks first, between rows, consecutive, and last; sorted and unsorted; 1 and 2 threads.
  for (const char* text : {"6 3\n1 2 1\n2 1 1\n4 1 1\n", "6 3\n4 1 1\n2 1 1\n1 2 1\n"}) {
    for (std::size_t threshold : {detail::kParallelParseBytes, std::size_t{0}}) {
      auto r = detail::load_prism_explicit({dir.write("m.tra", text), std::nullopt, std::nullopt},
                                           {}, threshold);
      ASSERT_TRUE(r.model) << issues_text(dir, r);
      EXPECT_EQ(r.model->fixed_deadlocks(), (std::vector<std::size_t>{0, 3, 5}));
      const auto& P = r.model->transitions();
      EXPECT_EQ(std::vector<int>(P.outerIndexPtr(), P.outerIndexPtr() + 7),
                (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
      EXPECT_EQ(std::vector<int>(P.innerIndexPtr(), P.innerIndexPtr() + 6),
                (std::vector<int>{0, 2, 1, 3, 1, 5}));
    }
  }
}

TEST(PrismExplicit, ReadsAPipe) {
  TempDir dir;
  const auto fifo = dir.path() / "m.tra";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] { std::ofstream(fifo) << kTra; });
  auto r = load_prism_explicit({fifo, std::nullopt, std::nullopt});
  writer.join();
  ASSERT_TRUE(r.model) << issues_text(dir, r);
  EXPECT_EQ(r.model->num_transitions(), 4u);
}

}  // namespace
}  // namespace hrisk::models
