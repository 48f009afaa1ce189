// hrisk-mpi under mpirun, at the number of ranks in $HRISK_MPI_RANKS (the suite registers
// every test at 1 and 2 ranks): PRISM's results on the shared reference models, located
// errors of a bad .tra on a line that the last rank reads, and the serial `hrisk check`'s
// results on seeded random models.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "models/prism_explicit.hpp"
#include "tests/cli/run.hpp"
#include "tests/support/prism_reference.hpp"
#include "tests/support/random_models.hpp"
#include "tests/support/temp_dir.hpp"

namespace hrisk::distributed {
namespace {

using testing::TempDir;

int ranks() {
  const char* r = std::getenv("HRISK_MPI_RANKS");
  return r == nullptr ? 2 : std::atoi(r);
}

/// `mpirun -np N hrisk-mpi ARGS` with stdout and stderr apart, bounded by timeout(1): a rank
/// that hangs fails the test (exit 124) instead of stalling the suite. Open MPI refuses to
/// run as root (CI's user) without its two variables, and more ranks than cores without
/// oversubscription.
testing::RunApart mpi(const std::string& args, const std::filesystem::path& dir, int np = ranks()) {
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  setenv("OMPI_MCA_rmaps_base_oversubscribe", "1", 1);
  const std::string cmd = "timeout 120 " HRISK_MPIEXEC " " HRISK_MPIEXEC_NUMPROC_FLAG " " +
                          std::to_string(np) + " " HRISK_MPI_BINARY " check " + args + " > " +
                          (dir / "stdout").string() + " 2> " + (dir / "stderr").string();
  const int status = std::system(cmd.c_str());
  return {testing::exit_code_of(status), testing::read_file(dir / "stdout"),
          testing::read_file(dir / "stderr")};
}

using PrismReference = testing::PrismReferenceTest;

// Bounded and next to 1e-9, as the serial engine; unbounded within the certified bound the
// result states (plus the rounding of the decimal reference).
TEST_P(PrismReference, AgreesWithPrism) {
  TempDir dir;
  auto run =
      mpi(file(".tra").string() + " --props " + file(".pctl").string() + " --json", dir.path());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto doc = nlohmann::json::parse(run.out);
  const auto expected = testing::read_prism_results(file(".pctl"));
  ASSERT_EQ(doc["results"].size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const auto& r = doc["results"][i];
    const auto& e = expected[i];
    SCOPED_TRACE(model_name() + ": " + e.property);
    ASSERT_FALSE(r.contains("error")) << r.dump();
    if (e.result == "true" || e.result == "false") {
      EXPECT_EQ(r["value"].get<bool>(), e.result == "true");
      continue;
    }
    const double tolerance =
        r.contains("error_bound") ? r["error_bound"].get<double>() + 1e-15 : 1e-9;
    EXPECT_LE(tolerance, 1e-9);
    EXPECT_NEAR(r["value"].get<double>(), std::stod(e.result), tolerance) << r.dump();
  }
}

INSTANTIATE_TEST_SUITE_P(Prism, PrismReference,
                         ::testing::ValuesIn(testing::kPrismReferenceModels));

/// A chain of `rows` states, each row 0.5 to itself and 0.5 to the next (the last absorbing),
/// one line per transition, with `bad` replacing the text of line `line` (1-based; line 1 is
/// the header).
std::string chain(std::size_t rows, std::size_t line = 0, const std::string& bad = {}) {
  std::ostringstream out;
  out << rows << " " << 2 * rows - 1 << "\n";
  std::size_t ln = 1;
  auto put = [&](const std::string& text) {
    ++ln;
    out << (ln == line ? bad : text) << "\n";
  };
  for (std::size_t s = 0; s + 1 < rows; ++s) {
    put(std::to_string(s) + " " + std::to_string(s) + " 0.5");
    put(std::to_string(s) + " " + std::to_string(s + 1) + " 0.5");
  }
  put(std::to_string(rows - 1) + " " + std::to_string(rows - 1) + " 1");
  return out.str();
}

/// The serial reader's message for the same file (after "error: ").
std::string serial_message(const std::filesystem::path& tra, const TempDir& dir) {
  auto r = testing::hrisk_apart("info " + tra.string(), dir.path());
  EXPECT_NE(r.exit_code, 0);
  const auto at = r.err.find("error: ");
  return at == std::string::npos ? r.err : r.err.substr(at + 7, r.err.find('\n', at) - at - 7);
}

struct BadLine {
  const char* text;
  const char* message;  // the error's message (after "error: ")
  std::size_t column;   // 0: none
};

// Line 180 of 200 lies in the last rank's byte range: the error names that line (from the
// ranks' newline counts), the column of the bad field, the serial reader's words, and every
// rank exits.
TEST(DistributedImport, ReportsTheBadLineOfTheLastRank) {
  const std::vector<BadLine> cases = {
      {"89 90 0.5x", "expected a probability (a number in [0, 1]), found '0.5x'", 7},
      {"89 100 0.5", "state index 100 out of range: the header declares 100 states (0..99)", 4},
      {"89 90 1.5", "probability 1.5 is outside [0, 1]", 7},
      {"89 x 0.5", "expected a target state index (a non-negative integer), found 'x'", 4},
      {"89 90 0.5 act extra", "expected at most 4 fields 'SOURCE TARGET PROBABILITY [ACTION]'", 15},
      {"89 89 0.25",
       "the probabilities out of state 89 sum to 0.75, expected 1 (tolerance "
       "1.0000000000000001e-09)",
       0},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    TempDir dir;
    const auto tra = dir.write("m.tra", chain(100, 180, c.text));
    auto run = mpi(tra.string() + " --props " + dir.write("p.pctl", "P=? [ F<=3 true ]\n").string(),
                   dir.path());
    EXPECT_EQ(run.exit_code, 1) << run.err;
    EXPECT_EQ(run.out, "");
    // The row-sum problem is located at its row's first line (180 too), as the serial reader
    // locates it, without a column.
    const std::string where =
        tra.string() + ":180" + (c.column ? ":" + std::to_string(c.column) : "");
    EXPECT_EQ(run.err.substr(0, run.err.find('\n')), where + ": error: " + c.message);
    EXPECT_EQ(serial_message(tra, dir), c.message);
  }
}

/// The first line of `err` that reports an error, or all of it if none does.
std::string first_error(const std::string& err) {
  std::istringstream in(err);
  for (std::string line; std::getline(in, line);)
    if (line.find(": error: ") != std::string::npos) return line;
  return err;
}

// The .lab and .sta files are parsed by the serial reader's own functions: an error in
// either is `hrisk check`'s, word for word and at the same place (file:line, no column), at
// every number of ranks (state 99 and line 101 belong to the last rank).
TEST(DistributedImport, ReportsLabAndStaErrorsAsTheSerialReader) {
  std::string sta = "(x,b)\n";
  for (int s = 0; s < 100; ++s) sta += std::to_string(s) + ":(" + std::to_string(s) + ",true)\n";
  const auto with_line = [&](std::size_t k, const std::string& text) {  // line k (1-based)
    std::istringstream in(sta);
    std::string out, line;
    for (std::size_t ln = 1; std::getline(in, line); ++ln) out += (ln == k ? text : line) + "\n";
    return out;
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"m.lab", "0=\"init\" 1=\"a\"\n0: 0\n99: 1 7\n"},
      {"m.lab", "0=\"init\" 1=\"a\"\n0: 0\n100: 1\n"},
      {"m.lab", "0=\"init\" 1=\"a\" 1=\"b\"\n0: 0\n"},
      {"m.lab", "0=\"a\"\n99: 0\n"},
      {"m.sta", with_line(101, "99:(99,x)")},
      {"m.sta", with_line(101, "98:(98,true)")},
      {"m.sta", with_line(101, "99:(99,1)")},
      {"m.sta", with_line(101, "")},
  };
  for (const auto& [name, text] : cases) {
    SCOPED_TRACE(name + ":\n" + text.substr(0, 60));
    TempDir dir;
    const auto tra = dir.write("m.tra", chain(100));
    dir.write(name, text);
    const std::string args =
        tra.string() + " --props " + dir.write("p.pctl", "P=? [ F<=3 true ]\n").string();
    auto serial = testing::hrisk_apart("check " + args, dir.path());
    auto distributed = mpi(args, dir.path());
    EXPECT_NE(serial.exit_code, 0);
    EXPECT_EQ(distributed.exit_code, 1) << distributed.err;
    EXPECT_NE(first_error(serial.err).find(dir.path().string() + "/" + name + ":"),
              std::string::npos)
        << serial.err;
    EXPECT_EQ(first_error(distributed.err), first_error(serial.err));
  }
}

/// The states of `chain(100)` in order, or backwards.
std::vector<int> chain_states(bool backward) {
  std::vector<int> order(100);
  for (int s = 0; s < 100; ++s) order[static_cast<std::size_t>(s)] = backward ? 99 - s : s;
  return order;
}

/// `text` with the lines numbered in `replaced` (1-based) replaced, or dropped when empty.
std::string replace_lines(const std::string& text,
                          const std::map<std::size_t, std::string>& replaced) {
  std::istringstream in(text);
  std::string out, line;
  for (std::size_t ln = 1; std::getline(in, line); ++ln) {
    auto it = replaced.find(ln);
    if (it == replaced.end())
      out += line + "\n";
    else if (!it->second.empty())
      out += it->second + "\n";
  }
  return out;
}

/// `chain(100)` with the side file `name` holding `text`: hrisk-mpi fails, printing nothing,
/// with the first error `FILE` + `expected` (a prefix), the same as `hrisk check`'s.
void expect_serial_error(const std::string& name, const std::string& text,
                         const std::string& expected) {
  SCOPED_TRACE(expected);
  TempDir dir;
  const auto tra = dir.write("m.tra", chain(100));
  const auto side = dir.write(name, text);
  const std::string args =
      tra.string() + " --props " + dir.write("p.pctl", "P=? [ F<=3 true ]\n").string();
  auto serial = testing::hrisk_apart("check " + args, dir.path());
  auto distributed = mpi(args, dir.path());
  EXPECT_EQ(distributed.exit_code, 1) << distributed.err;
  EXPECT_EQ(distributed.out, "");
  EXPECT_EQ(first_error(distributed.err).rfind(side.string() + expected, 0), 0u) << distributed.err;
  EXPECT_EQ(first_error(distributed.err), first_error(serial.err));
}

/// PROPS checked on TRA by `hrisk check --no-forward` and by hrisk-mpi: both succeed with
/// `count` results of the same values (to 1e-12). Returns hrisk-mpi's results (empty if not).
nlohmann::json values_as_serial(const TempDir& dir, const std::filesystem::path& tra,
                                const std::filesystem::path& props, std::size_t count) {
  const std::string args = tra.string() + " --props " + props.string() + " --json";
  auto serial = testing::hrisk_apart("check --no-forward " + args, dir.path());
  auto distributed = mpi(args, dir.path());
  EXPECT_EQ(serial.exit_code, 0) << serial.err;
  EXPECT_EQ(distributed.exit_code, 0) << distributed.err;
  if (serial.exit_code != 0 || distributed.exit_code != 0) return nlohmann::json::array();
  const auto a = nlohmann::json::parse(serial.out)["results"];
  const auto b = nlohmann::json::parse(distributed.out)["results"];
  EXPECT_EQ(a.size(), count);
  if (a.size() != count || b.size() != count) return nlohmann::json::array();
  for (std::size_t i = 0; i < count; ++i)
    EXPECT_NEAR(a[i]["value"].get<double>(), b[i]["value"].get<double>(), 1e-12) << i;
  return b;
}

/// A `.lab` for `chain(100)` listing every state on its own line in `order` (the header on
/// line 1): "init" on state 0, "odd" on the odd states, "high" on states >= 90.
std::string chain_lab(const std::vector<int>& order) {
  std::string out = "0=\"init\" 1=\"odd\" 2=\"high\"\n";
  for (int s : order) {
    out += std::to_string(s) + ":";
    if (s == 0) out += " 0";
    if (s % 2 == 1) out += " 1";
    if (s >= 90) out += " 2";
    out += "\n";
  }
  return out;
}

// Each rank reads its own byte range of the .lab: with the states listed backwards, the
// states a rank reads are the other rank's rows and reach their owner by the exchange; the
// labels, so the values, are the serial reader's.
TEST(DistributedImport, ReadsTheLabByByteRangesInAnyStateOrder) {
  const auto forward = chain_states(false), backward = chain_states(true);
  for (const auto* order : {&forward, &backward}) {
    TempDir dir;
    const auto tra = dir.write("m.tra", chain(100));
    dir.write("m.lab", chain_lab(*order));
    const auto props = dir.write("p.pctl",
                                 "filter(count, \"odd\", true)\nfilter(count, \"high\" & "
                                 "\"odd\", true)\nP=? [ F<=60 \"high\" ]\n"
                                 "filter(sum, P=? [ X \"odd\" ], \"high\")\n");
    const auto b = values_as_serial(dir, tra, props, 4);
    ASSERT_EQ(b.size(), 4u);
    EXPECT_EQ(b[0]["value"].get<double>(), 50);
    EXPECT_EQ(b[1]["value"].get<double>(), 5);
  }
}

// A bad .lab line that the last rank reads (line 92 of 101) is located by the ranks'
// newline counts, in the serial reader's words; an "init" that no state carries is found
// over all ranks and reported at the header.
TEST(DistributedImport, ReportsTheBadLabLineOfTheLastRank) {
  const auto order = chain_states(false);
  const auto lab = chain_lab(order);
  const auto with_line = [&](std::size_t k, const std::string& text) {
    return replace_lines(lab, {{k, text}});
  };
  std::string no_init_state = lab;
  no_init_state.replace(no_init_state.find("\n0: 0\n"), 6, "\n0:\n");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {with_line(92, "90: 2 9"), ":92: error: label index 9 was never declared in the header"},
      {with_line(92, "90 2"), ":92: error: expected 'STATE: LABEL_INDEX ...', found '90 2'"},
      {with_line(92, "100: 2"), ":92: error: state index 100 out of range"},
      {no_init_state, ":1: error: no state carries the \"init\" label"},
  };
  for (const auto& [text, expected] : cases) expect_serial_error("m.lab", text, expected);
}

/// A `.sta` for `chain(100)` with the states in `order` (the header on line 1): x = s (an
/// integer), r = s / 4 (a real), b = s odd.
std::string chain_sta(const std::vector<int>& order) {
  std::string out = "(x,r,b)\n";
  for (int s : order)
    out += std::to_string(s) + ":(" + std::to_string(s) + "," + std::to_string(s / 4.0) + "," +
           (s % 2 == 1 ? "true" : "false") + ")\n";
  return out;
}

// Each rank reads its own byte range of the .sta: with the states listed backwards, every
// value a rank reads belongs to the other rank; the values and the variables' types are the
// serial reader's.
TEST(DistributedImport, ReadsTheStaByByteRangesInAnyStateOrder) {
  const auto forward = chain_states(false), backward = chain_states(true);
  for (const auto* order : {&forward, &backward}) {
    TempDir dir;
    const auto tra = dir.write("m.tra", chain(100));
    dir.write("m.sta", chain_sta(*order));
    const auto props = dir.write("p.pctl",
                                 "filter(sum, x, true)\nfilter(sum, r, x > 50)\n"
                                 "filter(count, b & x >= 90, true)\nP=? [ F<=60 x = 97 & b ]\n");
    const auto b = values_as_serial(dir, tra, props, 4);
    ASSERT_EQ(b.size(), 4u);
    EXPECT_EQ(b[0]["value"].get<double>(), 4950);
    EXPECT_EQ(b[2]["value"].get<double>(), 5);
  }
}

// The .sta checks that need other lines than the one at fault, made across the ranks: a
// state listed twice (its first listing in the first rank's range, the second in the last
// rank's), booleans and numbers mixed in a column, states missing, and the order of the
// checks within a line and between ranks: the error is the serial reader's first, word for
// word, at the same line.
TEST(DistributedImport, ReportsStaErrorsFoundAcrossRanksAsTheSerialReader) {
  const auto order = chain_states(false);
  const auto sta = chain_sta(order);
  const auto with_lines = [&](const std::map<std::size_t, std::string>& replaced) {
    return replace_lines(sta, replaced);
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {with_lines({{95, "10:(10,2.5,false)"}}), ":95: error: state 10 is listed twice"},
      {with_lines({{95, "10:(oops"}}), ":95: error: state 10 is listed twice"},
      {with_lines({{12, "93:(93,23.25,true)"}}), ":95: error: state 93 is listed twice"},
      {with_lines({{95, "93:(93,23.25,1)"}}), ":95: error: variable b mixes boolean and numeric"},
      {with_lines({{95, "93:(true,23.25,1)"}}), ":95: error: variable x mixes boolean and numeric"},
      {with_lines({{95, "93:(93,23.25,true,4)"}}), ":95: error: expected 3 values"},
      {with_lines({{30, "28:(28,7,x)"}, {95, "10:(10,2.5,false)"}}),
       ":30: error: expected a value"},
      {with_lines({{50, ""}}),
       ":100: error: the file lists 99 of the model's 100 states; state 48"},
      {with_lines({{50, ""}, {101, ""}}),
       ":99: error: the file lists 98 of the model's 100 states"},
      // Only the header, without a newline: the serial reader counts from the header's line.
      {"(x,r,b)", ":1: error: the file lists 0 of the model's 100 states; state 0 has no values"},
  };
  for (const auto& [text, expected] : cases) expect_serial_error("m.sta", text, expected);
}

TEST(DistributedImport, RefusesRowsOutOfOrderAcrossRanks) {
  TempDir dir;
  // Rows 50.. first, then 0..49: the first rank reads rows 50.., the second rank's first row
  // (0) comes after row 99.
  auto text = chain(100);
  std::istringstream in(text);
  std::string header, line;
  std::getline(in, header);
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  std::string reordered = header + "\n";
  for (std::size_t i = 100; i < lines.size(); ++i) reordered += lines[i] + "\n";
  for (std::size_t i = 0; i < 100; ++i) reordered += lines[i] + "\n";
  const auto tra = dir.write("m.tra", reordered);
  auto run = mpi(tra.string() + " --props " + dir.write("p.pctl", "P=? [ F<=3 true ]\n").string(),
                 dir.path());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find(tra.string() + ":" + std::to_string(2 + lines.size() - 100) +
                         ":1: error: transitions out of order: state 0 after state 99"),
            std::string::npos)
      << run.err;
}

TEST(DistributedImport, CountsTransitionsAgainstTheHeader) {
  TempDir dir;
  auto text = chain(100);
  const auto more = dir.write("more.tra", "100 198" + text.substr(text.find('\n')));
  auto run = mpi(more.string() + " --props " + dir.write("p.pctl", "P=? [ X true ]\n").string(),
                 dir.path());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_EQ(run.err.substr(0, run.err.find('\n')),
            more.string() +
                ":200: error: more transitions than the header (line 1) declares: "
                "expected 198");
  const auto fewer = dir.write("fewer.tra", "100 200" + text.substr(text.find('\n')));
  run = mpi(fewer.string() + " --props " + dir.path().string() + "/p.pctl", dir.path());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_EQ(run.err.substr(0, run.err.find('\n')),
            fewer.string() +
                ":200: error: the file ends after 199 transitions, but the header "
                "(line 1) declares 200 (truncated file?)");
}

TEST(DistributedImport, FixesDeadlocksAsTheSerialReader) {
  TempDir dir;
  // State 2 has no row: a self-loop and the "deadlock" label, with the serial warning.
  const auto tra = dir.write("m.tra", "4 4\n0 1 1\n1 2 1\n3 0 0.5\n3 3 0.5\n");
  auto run =
      mpi(tra.string() + " --props " +
              dir.write("p.pctl", "P=? [ F \"deadlock\" ]\nP=? [ F<=2 \"deadlock\" ]\n").string() +
              " --json",
          dir.path());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find("warning: deadlocks detected and fixed in 1 states (self-loop added, "
                         "labelled \"deadlock\"): 2"),
            std::string::npos)
      << run.err;
  const auto doc = nlohmann::json::parse(run.out);
  EXPECT_EQ(doc["model"]["transitions"], 5);
  EXPECT_EQ(doc["results"][0]["value"], 1.0);
}

TEST(DistributedCheck, RefusesSteadyStateWithALocatedError) {
  TempDir dir;
  const auto tra = dir.write("m.tra", chain(10));
  const auto props = dir.write("p.pctl", "P=? [ F<=2 true ]\nS=? [ \"init\" ]\n");
  auto run = mpi(tra.string() + " --props " + props.string() + " --json", dir.path());
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.err.find(props.string() + ":2:1: error: S operators (steady state) are not "
                                          "supported by the distributed engine"),
            std::string::npos)
      << run.err;
  const auto doc = nlohmann::json::parse(run.out);
  EXPECT_EQ(doc["results"][0]["value"], 1.0);
  EXPECT_TRUE(doc["results"][1].contains("error"));
}

const char* const kRandomProperties = R"(P=? [ X "a" ]
P=? [ F<=5 "b" ]
P=? [ "a" U<=7 "b" ]
P=? [ F[2,6] "c" ]
P=? [ G<=4 !"c" ]
P=? [ F "b" ]
P=? [ ("a" | "c") U "b" ]
P=? [ G !"a" ]
P=? [ F>=3 "a" ]
P>=0.5 [ F "b" & x>3 ]
filter(avg, P=? [ F<=3 "a" ], x>=2)
filter(max, P=? [ !"b" U "c" ], "init")
filter(forall, P>0.2 [ X flag ], "init")
filter(count, P>0.5 [ F<=2 "b" ], true)
filter(print, P=? [ F<=2 "a" ], x=3 & r<0.5)
P=? [ F<=4 P>0.3 [ X "a" ] ]
P=? [ "deadlock" | !"init" U "b" ]
)";

// The serial engine's results (without its forward path, which the distributed engine does
// not have) on seeded random models: the same values to 1e-9 and the same keys.
TEST(DistributedCheck, AgreesWithTheSerialEngineOnRandomModels) {
  testing::RandomModelOptions options;
  options.min_states = 30;
  options.max_states = 300;
  options.several_initial = 0.4;
  options.reward_structures = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    TempDir dir;
    const auto model = testing::random_dtmc(seed, options);
    ASSERT_EQ(models::save_prism_explicit(model, dir.path(), "m"), std::nullopt);
    const auto props = dir.write("p.pctl", kRandomProperties);
    const std::string args =
        (dir.path() / "m.tra").string() + " --props " + props.string() + " --json";
    auto serial = testing::hrisk_apart("check --no-forward " + args, dir.path());
    auto distributed = mpi(args, dir.path());
    ASSERT_EQ(serial.exit_code, 0) << serial.err;
    ASSERT_EQ(distributed.exit_code, 0) << distributed.err;
    const auto s = nlohmann::json::parse(serial.out), d = nlohmann::json::parse(distributed.out);
    EXPECT_EQ(s["model"], d["model"]);
    ASSERT_EQ(s["results"].size(), d["results"].size());
    for (std::size_t i = 0; i < s["results"].size(); ++i) {
      const auto& a = s["results"][i];
      const auto& b = d["results"][i];
      SCOPED_TRACE(a["property"].get<std::string>());
      std::set<std::string> keys_a, keys_b;
      for (const auto& [k, v] : a.items()) keys_a.insert(k);
      for (const auto& [k, v] : b.items()) keys_b.insert(k);
      EXPECT_EQ(keys_a, keys_b) << a.dump() << "\n" << b.dump();
      if (a["value"].is_boolean()) {
        EXPECT_EQ(a["value"], b["value"]);
      } else {
        EXPECT_NEAR(a["value"].get<double>(), b["value"].get<double>(), 1e-9);
      }
      if (a.contains("range")) {
        for (int k = 0; k < 2; ++k)
          EXPECT_NEAR(a["range"][k].get<double>(), b["range"][k].get<double>(), 1e-9);
      }
      if (a.contains("probability")) {
        EXPECT_NEAR(a["probability"].get<double>(), b["probability"].get<double>(), 1e-9);
      }
      if (a.contains("printed")) {
        ASSERT_EQ(a["printed"].size(), b["printed"].size());
        for (std::size_t k = 0; k < a["printed"].size(); ++k) {
          EXPECT_EQ(a["printed"][k]["state"], b["printed"][k]["state"]);
          EXPECT_NEAR(a["printed"][k]["value"].get<double>(),
                      b["printed"][k]["value"].get<double>(), 1e-9);
        }
      }
    }
  }
}

// The one step-limit rule (checker/step_limit.hpp) in both engines: issue 26's step bounds on
// the die end at a fixed point with the serial engine's value, and a bound that reaches none
// within --max-work is refused by both with the same message (mpi()'s timeout turns an
// iteration that runs for hours into a failure).
TEST(DistributedCheck, StepBoundsEndAtAFixedPointOrAreRefusedAsByTheSerialEngine) {
  TempDir dir;
  const std::string die = std::string(HRISK_SOURCE_DIR) + "/examples/die.tra";
  const auto props = dir.write("p.pctl",
                               "P=? [ F<=9223372036854775807 \"six\" ]\n"
                               "P=? [ G<=10000000000000 !\"six\" ]\n"
                               "P=? [ F[9223372036854775806, 9223372036854775807] \"six\" ]\n"
                               "P>=0.1 [ F<=9223372036854775807 \"six\" ]\n"
                               "P=? [ F>=9223372036854775807 \"six\" ]\n");
  // A chain 0 -> 399 that takes some 800 steps: no fixed point within 1000 products.
  const auto tra = dir.write("m.tra", chain(400));
  dir.write("m.lab", "0=\"init\" 1=\"end\"\n0: 0\n399: 1\n");
  const auto slow = dir.write("q.pctl",
                              "P=? [ F<=5000 \"end\" ]\nP=? [ F[10,5000] \"end\" ]\n"
                              "P=? [ F<=1000 \"end\" ]\n");
  for (const auto& args : {die + " --props " + props.string() + " --json",
                           tra.string() + " --props " + slow.string() + " --json --max-work 1"}) {
    SCOPED_TRACE(args);
    auto serial = testing::hrisk_apart("check " + args, dir.path());
    auto distributed = mpi(args, dir.path());
    const auto s = nlohmann::json::parse(serial.out), d = nlohmann::json::parse(distributed.out);
    EXPECT_EQ(serial.exit_code, distributed.exit_code) << serial.err << distributed.err;
    ASSERT_EQ(s["results"].size(), d["results"].size());
    for (std::size_t i = 0; i < s["results"].size(); ++i) {
      const auto& a = s["results"][i];
      const auto& b = d["results"][i];
      SCOPED_TRACE(a["property"].get<std::string>());
      ASSERT_EQ(a.contains("error"), b.contains("error")) << a.dump() << "\n" << b.dump();
      if (a.contains("error")) {
        EXPECT_EQ(a["error"], b["error"]);
        EXPECT_NE(a["error"].get<std::string>().find(
                      "needs more than 1000 matrix-vector products on this model (799 "
                      "transitions) and no fixed point ended them sooner"),
                  std::string::npos)
            << a.dump();
      } else if (a["value"].is_boolean()) {
        EXPECT_EQ(a["value"], b["value"]);
      } else {
        EXPECT_NEAR(a["value"].get<double>(), b["value"].get<double>(), 1e-15);
      }
    }
  }
}

}  // namespace
}  // namespace hrisk::distributed
