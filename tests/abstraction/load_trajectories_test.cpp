#include "abstraction/load_trajectories.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "abstraction/resample.hpp"

namespace hrisk::abstraction {
namespace {

std::string first_error(const LoadResult& r) {
  return r.errors.empty() ? std::string("(no error)") : format_error(r.errors.front());
}

TEST(LoadTrajectories, EthUcyFramesBecomeSecondsAtTheStatedStep) {
  const std::string text =
      "0\t1.0\t0.0\t0.0\n"
      "0\t2.0\t5.0\t5.0\n"
      "10\t1.0\t0.5\t0.0\n"
      "10\t2.0\t5.0\t5.5\n"
      "20\t1.0\t1.0\t0.0\n";
  const LoadResult r = load_trajectories_text("a.txt", text, {});
  ASSERT_TRUE(r.errors.empty()) << first_error(r);
  EXPECT_DOUBLE_EQ(r.set.dt, 0.4);
  ASSERT_EQ(r.set.tracks.size(), 2u);
  EXPECT_EQ(r.set.tracks[0].id, "1.0");
  ASSERT_EQ(r.set.tracks[0].samples.size(), 3u);
  EXPECT_DOUBLE_EQ(r.set.tracks[0].samples[2].t, 0.8);
  EXPECT_DOUBLE_EQ(r.set.tracks[0].samples[2].x, 1.0);
  EXPECT_EQ(r.set.tracks[0].samples[2].line, 5u);
  ASSERT_EQ(r.set.files.size(), 1u);
  EXPECT_EQ(r.set.files[0].format, TrajectoryFormat::ethucy);
  EXPECT_EQ(r.set.files[0].rows, 5u);
  EXPECT_EQ(r.set.files[0].tracks, 2u);

  LoadOptions o;
  o.dt = 0.1;
  const LoadResult r2 = load_trajectories_text("a.txt", text, o);
  ASSERT_TRUE(r2.errors.empty());
  EXPECT_DOUBLE_EQ(r2.set.tracks[0].samples[2].t, 0.2);
}

TEST(LoadTrajectories, CsvWithHeaderAndDefaultStep) {
  const std::string text = "t,id,x,y\n0,a,0,0\n0.5,a,1,0\n1.0,a,2,0\n0,b,3,3\n0.5,b,3,4\n";
  const LoadResult r = load_trajectories_text("a.csv", text, {});
  ASSERT_TRUE(r.errors.empty()) << first_error(r);
  EXPECT_DOUBLE_EQ(r.set.dt, 0.5);
  EXPECT_EQ(r.set.files[0].format, TrajectoryFormat::csv);
  ASSERT_EQ(r.set.tracks.size(), 2u);
  EXPECT_EQ(r.set.tracks[1].id, "b");
}

TEST(LoadTrajectories, TracksAreSplitAtGaps) {
  const std::string text = "t,id,x,y\n0,a,0,0\n1,a,1,0\n2,a,2,0\n5,a,5,0\n6,a,6,0\n8,a,8,0\n";
  const LoadResult r = load_trajectories_text("g.csv", text, {});
  ASSERT_TRUE(r.errors.empty()) << first_error(r);
  ASSERT_EQ(r.set.tracks.size(), 2u);  // [0,1,2], [5,6]; [8] is a lone sample, dropped
  EXPECT_EQ(r.set.tracks[0].samples.size(), 3u);
  EXPECT_EQ(r.set.tracks[1].samples.size(), 2u);
  EXPECT_EQ(r.set.tracks[1].segment, 1u);
  EXPECT_EQ(r.set.gaps, 2u);
  EXPECT_EQ(r.set.dropped_segments, 1u);
}

TEST(LoadTrajectories, ResampleInterpolatesLinearly) {
  const std::string text = "t,id,x,y\n0,a,0,0\n1,a,1,0\n2,a,4,2\n";
  const LoadResult r = load_trajectories_text("r.csv", text, {});
  ASSERT_TRUE(r.errors.empty());
  const TrajectorySet s = resample(r.set, 0.5);
  EXPECT_DOUBLE_EQ(s.dt, 0.5);
  ASSERT_EQ(s.tracks.size(), 1u);
  ASSERT_EQ(s.tracks[0].samples.size(), 5u);
  EXPECT_DOUBLE_EQ(s.tracks[0].samples[1].x, 0.5);
  EXPECT_DOUBLE_EQ(s.tracks[0].samples[3].x, 2.5);
  EXPECT_DOUBLE_EQ(s.tracks[0].samples[3].y, 1.0);
  EXPECT_DOUBLE_EQ(s.tracks[0].samples[4].x, 4.0);
  EXPECT_THROW(resample(r.set, 0.0), std::invalid_argument);
}

// Bad input: each error names the file and line and says what is wrong.
struct BadCase {
  const char* name;
  const char* text;
  const char* expected;
};

class LoadTrajectoriesBad : public ::testing::TestWithParam<BadCase> {};

TEST_P(LoadTrajectoriesBad, ReportsFileAndLine) {
  const BadCase& c = GetParam();
  const LoadResult r = load_trajectories_text(c.name, c.text, {});
  ASSERT_FALSE(r.errors.empty());
  EXPECT_EQ(format_error(r.errors.front()), c.expected);
}

INSTANTIATE_TEST_SUITE_P(
    BadInput, LoadTrajectoriesBad,
    ::testing::Values(
        BadCase{"nonnumeric.txt", "0 1 0.0 0.0\n10 1 abc 0.0\n",
                "nonnumeric.txt:2: error: field 3 (x) is not a number: 'abc'"},
        BadCase{"nan.csv", "t,id,x,y\n0,a,0,0\n0.4,a,nan,0\n",
                "nan.csv:3: error: field 3 (x) is not finite: 'nan'"},
        BadCase{"single.txt", "0 1 0 0\n10 1 1 0\n0 2 5 5\n",
                "single.txt:3: error: track 2 has a single sample; a velocity needs at least "
                "two"},
        BadCase{"dup.csv", "t,id,x,y\n0,a,0,0\n0.4,a,1,0\n0.4,a,2,0\n",
                "dup.csv:4: error: duplicate timestamp t=0.4 in track a (also on line 3)"},
        BadCase{"back.csv", "t,id,x,y\n0,a,0,0\n0.4,a,1,0\n0.8,a,2,0\n0.4,a,3,0\n",
                "back.csv:5: error: time goes backwards in track a: t=0.4 after t=0.8 (line 4)"},
        BadCase{"empty.txt", "", "empty.txt: error: empty file: no trajectory samples"},
        BadCase{"header_only.csv", "t,id,x,y\n", "header_only.csv: error: no trajectory samples"},
        BadCase{"fields.txt", "0 1 0.0\n",
                "fields.txt:1: error: expected 4 fields (frame id x y), found 3"},
        BadCase{"irregular.csv", "t,id,x,y\n0,a,0,0\n1,a,1,0\n2,a,2,0\n2.25,a,2,0\n",
                "irregular.csv:5: error: irregular sampling in track a: step 0.25 after line 4, "
                "expected 1"}));

TEST(LoadTrajectories, CsvHeaderIsRequiredWhenCsvIsForced) {
  LoadOptions o;
  o.format = TrajectoryFormat::csv;
  const LoadResult r = load_trajectories_text("h.csv", "0,a,0,0\n1,a,1,0\n2,a,2,0\n", o);
  ASSERT_EQ(r.errors.size(), 1u);  // not one per row
  EXPECT_EQ(format_error(r.errors.front()),
            "h.csv:1: error: expected the CSV header 't,id,x,y', found '0,a,0,0'");
}

TEST(LoadTrajectories, CsvStepMustMatchAStatedDt) {
  LoadOptions o;
  o.dt = 0.4;
  const LoadResult r = load_trajectories_text("s.csv", "t,id,x,y\n0,a,0,0\n1,a,1,0\n", o);
  ASSERT_FALSE(r.errors.empty());
  EXPECT_EQ(format_error(r.errors.front()),
            "s.csv: error: --dt 0.4 s does not match the data's time step 1 s (use --resample to "
            "change the step)");
}

TEST(LoadTrajectories, StepsInMessagesHaveTwelveSignificantDigits) {
  // The step 0.1 + 0.2 was printed as 0.30000000000000004.
  LoadOptions o;
  o.dt = 1.0;
  const LoadResult r =
      load_trajectories_text("s.csv", "t,id,x,y\n0,a,0,0\n0.30000000000000004,a,1,0\n", o);
  ASSERT_FALSE(r.errors.empty());
  EXPECT_EQ(format_error(r.errors.front()),
            "s.csv: error: --dt 1 s does not match the data's time step 0.3 s (use --resample to "
            "change the step)");
}

TEST(LoadTrajectories, RefusesADeviceAndAFileAboveOneGibibyte) {
  const LoadResult zero = load_trajectories({"/dev/zero"}, {});
  ASSERT_EQ(zero.errors.size(), 1u);
  EXPECT_EQ(format_error(zero.errors[0]),
            "/dev/zero: error: not a regular file or a pipe (a character device)");
  const auto big = std::filesystem::temp_directory_path() / "hrisk-h5-big-trajectories.csv";
  std::ofstream(big) << "t,id,x,y\n";
  std::filesystem::resize_file(big, (std::size_t{1} << 30) + 1);  // sparse: no disk
  const LoadResult r = load_trajectories({big.string()}, {});
  std::filesystem::remove(big);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(format_error(r.errors[0]),
            big.string() +
                ": error: the file holds more than 1 GiB, the limit for this input; is it the "
                "right file?");
}

TEST(LoadTrajectories, MissingFile) {
  const LoadResult r = load_trajectories({"/nonexistent/x.txt"}, {});
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(format_error(r.errors[0]), "/nonexistent/x.txt: error: cannot open the file");
}

}  // namespace
}  // namespace hrisk::abstraction
