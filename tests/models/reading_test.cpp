// What the model readers read: regular files and pipes, nothing else; a pipe whose first byte
// cannot start the format stops at once, and one longer than the memory limit is refused; the
// `.sta` values kept exact (64-bit integers), its variable names once each; a reward file
// beside the model that is not read is named.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include "base/mapped_file.hpp"
#include "models/detail/prism_explicit_parts.hpp"
#include "models/detail/text_input.hpp"
#include "models/prism_explicit.hpp"
#include "models/storm_drn.hpp"
#include "tests/support/temp_dir.hpp"

namespace hrisk::models {
namespace {

using testing::TempDir;

std::string issues_text(const TempDir& dir, const LoadResult& r) {
  std::string out;
  for (const auto& issue : r.issues) {
    auto text = format(issue);
    for (auto pos = text.find(dir.path().string() + "/"); pos != std::string::npos;
         pos = text.find(dir.path().string() + "/"))
      text.erase(pos, dir.path().string().size() + 1);
    out += text;
  }
  return out;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

const std::string kTra = "2 2\n0 1 1\n1 1 1\n";

TEST(Reading, RefusesACharacterDeviceAtOnceForEveryModelFile) {
  // /dev/zero was read until "out of memory" (4 GB here): only regular files and pipes are read.
  auto only = [](const LoadResult& r) {
    EXPECT_FALSE(r.model);
    return r.issues.size() == 1 ? format(r.issues[0])
                                : "issues: " + std::to_string(r.issues.size());
  };
  EXPECT_EQ(only(load_prism_explicit({"/dev/zero", std::nullopt, std::nullopt})),
            "/dev/zero: error: not a regular file or a pipe (a character device)\n");
  EXPECT_EQ(only(load_storm_drn("/dev/urandom")),
            "/dev/urandom: error: not a regular file or a pipe (a character device)\n");
  TempDir dir;
  const auto tra = dir.write("m.tra", kTra);
  EXPECT_EQ(only(load_prism_explicit({tra, "/dev/zero", std::nullopt})),
            "/dev/zero: error: not a regular file or a pipe (a character device)\n");
  EXPECT_EQ(only(load_prism_explicit({tra, std::nullopt, "/dev/urandom"})),
            "/dev/urandom: error: not a regular file or a pipe (a character device)\n");
  ExplicitPaths rewards{tra, std::nullopt, std::nullopt};
  rewards.state_rewards = {"/dev/zero"};
  EXPECT_EQ(only(load_prism_explicit(rewards)),
            "/dev/zero: error: not a regular file or a pipe (a character device)\n");
  rewards.state_rewards.clear();
  rewards.transition_rewards = {"/dev/zero"};
  EXPECT_EQ(only(load_prism_explicit(rewards)),
            "/dev/zero: error: not a regular file or a pipe (a character device)\n");
}

/// A FIFO in `dir` fed by a thread with `head` and then `chunk` over and over, until the
/// reader closes it (the write then fails with EPIPE: SIGPIPE is ignored).
class Fifo {
 public:
  Fifo(const TempDir& dir, const std::string& name, std::string head, std::string chunk,
       bool endless)
      : path_(dir.path() / name) {
    std::signal(SIGPIPE, SIG_IGN);
    EXPECT_EQ(mkfifo(path_.c_str(), 0600), 0);
    writer_ = std::thread([this, head = std::move(head), chunk = std::move(chunk), endless] {
      const int fd = ::open(path_.c_str(), O_WRONLY);
      if (fd < 0) return;
      auto put = [&](const std::string& s) {
        for (std::size_t done = 0; done < s.size();) {
          const ssize_t n = ::write(fd, s.data() + done, s.size() - done);
          if (n <= 0) return false;
          done += static_cast<std::size_t>(n);
        }
        return true;
      };
      if (put(head))
        while (endless && put(chunk)) {
        }
      ::close(fd);
    });
  }
  ~Fifo() { writer_.join(); }
  Fifo(const Fifo&) = delete;
  Fifo& operator=(const Fifo&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::thread writer_;
};

TEST(Reading, ReadsAModelFromAPipe) {
  TempDir dir;
  Fifo fifo(dir, "m.tra", kTra, "", false);
  auto r = load_prism_explicit({fifo.path(), std::nullopt, std::nullopt});
  ASSERT_TRUE(r.model) << issues_text(dir, r);
  EXPECT_EQ(r.model->num_transitions(), 2u);
}

TEST(Reading, AnEndlessPipeWithABadFirstByteStopsAtItsFirstBlock) {
  // `cat /dev/zero | hrisk check /dev/stdin`: the header is not a number at byte 1.
  TempDir dir;
  Fifo fifo(dir, "m.tra", std::string(4096, '\0'), std::string(1 << 16, '\0'), true);
  auto r = load_prism_explicit({fifo.path(), std::nullopt, std::nullopt});
  EXPECT_FALSE(r.model);
  EXPECT_EQ(
      issues_text(dir, r),
      "m.tra:1: error: expected a header 'STATES TRANSITIONS' (two non-negative integers), "
      "found "
      "'\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00\\x00"
      "\\x00\\x00\\x00\\x00\\x00\\x00...'\n");
  TempDir sta_dir;
  const auto tra = sta_dir.write("m.tra", kTra);
  Fifo sta(sta_dir, "m.sta", "x,y\n", std::string(1 << 16, 'x'), true);
  auto s = load_prism_explicit({tra, std::nullopt, sta.path()});
  EXPECT_FALSE(s.model);
  EXPECT_NE(issues_text(sta_dir, s)
                .find("m.sta:1: error: expected a header naming the variables in parentheses"),
            std::string::npos)
      << issues_text(sta_dir, s);
}

TEST(Reading, AnEndlessPipeThatLooksRightStopsAtTheMemoryLimit) {
  TempDir dir;
  Fifo fifo(dir, "m.tra", "2 2\n", "# a comment line, again and again\n", true);
  BuildOptions options;
  options.memory_limit = std::size_t{1} << 20;
  auto r = load_prism_explicit({fifo.path(), std::nullopt, std::nullopt}, options);
  EXPECT_FALSE(r.model);
  EXPECT_EQ(issues_text(dir, r),
            "m.tra: error: the pipe gives more than 1 MiB, the limit for this input; is it the "
            "right file?\n");
}

TEST(Reading, StaIntegersAre64BitEndToEnd) {
  // 2^53 + 1 was stored as the double 2^53; the export then wrote ...992.
  TempDir dir;
  const auto tra = dir.write("m.tra", kTra);
  const auto sta = dir.write(
      "m.sta", "(x,y)\n0:(9007199254740993,-9223372036854775808)\n1:(9223372036854775807,0)\n");
  auto r = load_prism_explicit({tra, std::nullopt, sta});
  ASSERT_TRUE(r.model) << issues_text(dir, r);
  const auto* x = r.model->find_variable("x");
  ASSERT_NE(x, nullptr);
  EXPECT_EQ(x->type, StateVariable::Type::integer);
  EXPECT_EQ(x->integers, (std::vector<std::int64_t>{9007199254740993, INT64_MAX}));
  EXPECT_EQ(r.model->find_variable("y")->integers, (std::vector<std::int64_t>{INT64_MIN, 0}));
  ASSERT_FALSE(save_prism_explicit(*r.model, dir.path() / "out", "m"));
  EXPECT_EQ(slurp(dir.path() / "out" / "m.sta"),
            "# States\n(x,y)\n0:(9007199254740993,-9223372036854775808)\n"
            "1:(9223372036854775807,0)\n");
}

TEST(Reading, StaIntegerBeyond64BitsIsALocatedError) {
  // It used to become a double column silently.
  TempDir dir;
  const auto tra = dir.write("m.tra", kTra);
  const auto sta = dir.write("m.sta", "(x)\n0:(1)\n1:(9223372036854775808)\n");
  auto r = load_prism_explicit({tra, std::nullopt, sta});
  EXPECT_FALSE(r.model);
  EXPECT_EQ(issues_text(dir, r),
            "m.sta:3: error: integer 9223372036854775808 for variable x is outside the 64-bit "
            "range [-2^63, 2^63-1]\n");
}

TEST(Reading, AStaVariableNamedTwiceIsALocatedError) {
  TempDir dir;
  const auto tra = dir.write("m.tra", kTra);
  const auto sta = dir.write("m.sta", "# States\n( x, y,x )\n0:(1,2,3)\n1:(1,2,3)\n");
  auto r = load_prism_explicit({tra, std::nullopt, sta});
  EXPECT_FALSE(r.model);
  EXPECT_EQ(issues_text(dir, r),
            "m.sta:2:8: error: variable x is named twice in the header (first at column 3)\n"
            "  ( x, y,x )\n"
            "         ^\n");
}

TEST(Reading, ANumberedRewardFileBesideTheModelsOwnIsNamedNotIgnoredSilently) {
  TempDir dir;
  const auto tra = dir.write("m.tra", kTra);
  dir.write("m.srew", "2 1\n0 1\n");
  dir.write("m1.srew", "2 1\n1 5\n");
  dir.write("m.trew", "2 0\n");
  auto r = load_prism_explicit(sibling_paths(tra));
  ASSERT_TRUE(r.model) << issues_text(dir, r);
  EXPECT_EQ(r.model->rewards().size(), 1u);
  EXPECT_EQ(issues_text(dir, r),
            "m1.srew: warning: not read: m.srew is the model's state reward file, and a numbered "
            "file is read only where there is none (PRISM exports one or the other); give the "
            "reward files explicitly to read m1.srew\n");
}

/// Loads `paths` on a thread, failing (and unblocking it through a writer on `fifo`) if it does
/// not return within 30 s: a load that blocks on a FIFO must fail the test, not hang it.
LoadResult load_or_unblock(const ExplicitPaths& paths, const std::filesystem::path& fifo) {
  std::promise<LoadResult> promise;
  auto future = promise.get_future();
  std::thread loader([&] { promise.set_value(load_prism_explicit(paths)); });
  if (future.wait_for(std::chrono::seconds(30)) != std::future_status::ready) {
    ADD_FAILURE() << "the load blocked on " << fifo;
    ::close(::open(fifo.c_str(), O_WRONLY));  // the blocked open returns, then reads the end
  }
  loader.join();
  return future.get();
}

// A FIFO named like a sibling (`mkfifo die.lab`, no writer) blocked the load forever: a file
// found beside the model must be a regular file, and is opened without blocking.
TEST(Reading, ASiblingThatIsAFifoIsRefusedAtOnceAndNamed) {
  for (const std::string name : {"m.lab", "m.sta", "m.srew", "m.trew", "m1.srew"}) {
    TempDir dir;
    const auto tra = dir.write("m.tra", kTra);
    const auto fifo = dir.path() / name;
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    const LoadResult r = load_or_unblock(sibling_paths(tra), fifo);
    EXPECT_FALSE(r.model) << name;
    EXPECT_EQ(issues_text(dir, r),
              name +
                  ": error: not a regular file (a pipe); a file found beside the model is read "
                  "only when it is a regular file (name it explicitly to read a pipe)\n");
  }
  // Given, not found: a pipe is read as before, also under a sibling's name.
  TempDir dir;
  const auto tra = dir.write("m.tra", kTra);
  Fifo lab(dir, "m.lab", "0=\"init\" 1=\"deadlock\" 2=\"done\"\n0: 0 2\n", "", false);
  ExplicitPaths paths{tra, lab.path(), std::nullopt};
  const LoadResult r = load_prism_explicit(paths);
  ASSERT_TRUE(r.model) << issues_text(dir, r);
  EXPECT_NE(r.model->find_label("done"), nullptr);
}

// A sibling that is a dangling or looping symbolic link was skipped silently (the model loaded
// without its labels): the name is there, so the load says why it does not open.
TEST(Reading, ASiblingSymbolicLinkThatLeadsNowhereIsAnErrorNamingIt) {
  TempDir dir;
  const auto tra = dir.write("m.tra", kTra);
  std::filesystem::create_symlink("nowhere", dir.path() / "m.lab");
  LoadResult r = load_prism_explicit(sibling_paths(tra));
  EXPECT_FALSE(r.model);
  EXPECT_EQ(issues_text(dir, r),
            "m.lab: error: cannot open: a symbolic link to a missing file (nowhere)\n");
  std::filesystem::remove(dir.path() / "m.lab");
  std::filesystem::create_symlink("m.sta", dir.path() / "m.sta");
  r = load_prism_explicit(sibling_paths(tra));
  EXPECT_FALSE(r.model);
  EXPECT_EQ(issues_text(dir, r),
            "m.sta: error: cannot open: a symbolic link that loops (too many levels of symbolic "
            "links)\n");
  std::filesystem::remove(dir.path() / "m.sta");
  std::filesystem::create_symlink(dir.path() / "gone.srew", dir.path() / "m1.srew");
  r = load_prism_explicit(sibling_paths(tra));
  EXPECT_FALSE(r.model);
  EXPECT_EQ(issues_text(dir, r),
            "m1.srew: error: cannot open: a symbolic link to a missing file (gone.srew)\n");
  // A link to a regular file is read as the file.
  std::filesystem::remove(dir.path() / "m1.srew");
  dir.write("real.lab", "0=\"init\" 1=\"deadlock\" 2=\"done\"\n0: 0 2\n");
  std::filesystem::create_symlink("real.lab", dir.path() / "m.lab");
  r = load_prism_explicit(sibling_paths(tra));
  ASSERT_TRUE(r.model) << issues_text(dir, r);
  EXPECT_NE(r.model->find_label("done"), nullptr);
}

// A mapped model file truncated by another process while it is read (a 115 MB .tra cut 0.1 s
// into `hrisk info`) raised SIGBUS, rc 135. Made deterministic: the file is mapped, truncated
// by the test itself, and then read by the .lab parser, in a child process; the SIGBUS handler
// names the file and exits 1.
TEST(ReadingDeathTest, AFileTruncatedWhileItIsReadIsAnErrorNamingIt) {
  GTEST_FLAG_SET(death_test_style, "fast");  // forked: the child sees this TempDir
  TempDir dir;
  std::string text = "0=\"init\" 1=\"deadlock\" 2=\"done\"\n";
  for (std::size_t s = 0; text.size() < (std::size_t{1} << 16); ++s)
    text += std::to_string(s) + ": 2\n";
  const auto lab = dir.write("m.lab", text);
  // Matched whole: a Matcher from a string is equality (a bare string would be a regex).
  const ::testing::Matcher<const std::string&> message(
      lab.string() + ": error: the file changed (was truncated) while it was read\n");
  auto read_truncated = [&] {
    base::MappedFile file;
    if (file.open(lab) || !file.mapped()) _exit(2);
    if (::truncate(lab.c_str(), 0) != 0) _exit(3);
    std::vector<FileIssue> issues;
    detail::Reporter r{lab.string(), issues};
    (void)detail::parse_lab(file.text(), 1 << 20, r);
    _exit(4);  // read to the end without a fault: the test proves nothing
  };
  EXPECT_EXIT(read_truncated(), ::testing::ExitedWithCode(1), message);
}

#if defined(__SANITIZE_ADDRESS__)
#define HRISK_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define HRISK_TEST_ASAN 1
#endif
#endif

/// How a SIGBUS that is not the file's ends the process: by the action installed before
/// MappedFile's — the default (killed by SIGBUS), or under AddressSanitizer its own report
/// ("AddressSanitizer: BUS", exit 1).
bool died_of_the_previous_sigbus_action(int status) {
#ifdef HRISK_TEST_ASAN
  return ::testing::ExitedWithCode(1)(status);
#else
  return ::testing::KilledBySignal(SIGBUS)(status);
#endif
}

// Only a fault in a live mapping is the file's: any other SIGBUS keeps its previous action.
TEST(ReadingDeathTest, AnyOtherSigbusStillKillsTheProcess) {
  GTEST_FLAG_SET(death_test_style, "fast");  // forked: the child sees this TempDir
  TempDir dir;
  const auto path = dir.write("m.tra", std::string(1 << 16, '1'));
  EXPECT_EXIT(
      {
        base::MappedFile file;  // installs the handler
        if (file.open(path) || !file.mapped()) _exit(2);
        raise(SIGBUS);  // sent, not a fault
        _exit(3);
      },
      died_of_the_previous_sigbus_action, "");
  EXPECT_EXIT(
      {
        base::MappedFile file;
        if (file.open(path) || !file.mapped()) _exit(2);
        // A mapping of its own, not MappedFile's: its fault is not the handler's to explain.
        const int fd = ::open(path.c_str(), O_RDONLY);
        const void* mapping = mmap(nullptr, 1 << 16, PROT_READ, MAP_PRIVATE, fd, 0);
        const auto* p = static_cast<const volatile char*>(mapping);
        if (::truncate(path.c_str(), 0) != 0) _exit(3);
        (void)p[1 << 15];
        _exit(4);
      },
      died_of_the_previous_sigbus_action, "");
  // After a MappedFile is closed, its range is no longer the handler's: a raw mapping the
  // kernel places at the same address (it reuses the hole) faults as any other.
  dir.write("m.tra", std::string(1 << 16, '1'));  // the child above truncated it
  auto fault_where_a_closed_mapping_was = [&] {
    base::MappedFile file;
    if (file.open(path) || !file.mapped()) _exit(2);
    void* was = const_cast<char*>(file.text().data());
    file.close();
    const int fd = ::open(path.c_str(), O_RDONLY);
    const void* mapping = mmap(was, 1 << 16, PROT_READ, MAP_PRIVATE, fd, 0);
    if (mapping != was) _exit(3);  // the hint not taken: nothing to show
    if (::truncate(path.c_str(), 0) != 0) _exit(4);
    (void)static_cast<const volatile char*>(mapping)[1 << 15];
    _exit(5);
  };
  EXPECT_EXIT(fault_where_a_closed_mapping_was(), died_of_the_previous_sigbus_action, "");
}

}  // namespace
}  // namespace hrisk::models
