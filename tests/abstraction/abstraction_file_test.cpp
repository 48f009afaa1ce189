// The .hra file: round trip, load time, and every refusal with its exact message.
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "abstraction/abstraction_file.hpp"
#include "abstraction/detail/kernel_tables.hpp"
#include "tests/abstraction/abstraction_test_support.hpp"

namespace hrisk::abstraction {
namespace {

namespace fs = std::filesystem;

class AbstractionFile : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string err;
    const auto g = Grid::make({0.1, 0.4, 2.0, 2.6}, err);
    params_ = new models::HumanMotionParameters(testing::example_model());
    abs_ = new Abstraction(Abstraction::build(*g, *params_));
  }
  static void TearDownTestSuite() {
    delete abs_;
    delete params_;
  }
  void SetUp() override {
    path_ = (fs::temp_directory_path() / ("hrisk_hra_test_" + std::to_string(getpid()) + ".hra"))
                .string();
  }
  void TearDown() override { fs::remove(path_); }
  void write(const std::string& bytes) const {
    std::ofstream(path_, std::ios::binary).write(bytes.data(), bytes.size());
  }
  static models::HumanMotionParameters* params_;
  static Abstraction* abs_;
  std::string path_;
};
models::HumanMotionParameters* AbstractionFile::params_ = nullptr;
Abstraction* AbstractionFile::abs_ = nullptr;

TEST_F(AbstractionFile, RoundTripKeepsEveryTable) {
  ASSERT_FALSE(save_abstraction(*abs_, path_));
  const AbstractionLoad l = load_abstraction(path_);
  ASSERT_TRUE(l.abstraction) << l.error;
  const Abstraction& b = *l.abstraction;
  EXPECT_EQ(b.motion_model_checksum(), abs_->motion_model_checksum());
  EXPECT_EQ(b.num_kernels(), abs_->num_kernels());
  EXPECT_EQ(b.num_successors(), abs_->num_successors());
  EXPECT_EQ(b.grid().dx(), 0.1);
  EXPECT_EQ(b.grid().dt(), 0.4);
  const auto t1 = abs_->tables(), t2 = b.tables();
  EXPECT_EQ(t1.kernel_of, t2.kernel_of);
  EXPECT_EQ(t1.offsets, t2.offsets);
  EXPECT_EQ(t1.epsilon, t2.epsilon);
  ASSERT_EQ(t1.successors.size(), t2.successors.size());
  for (std::size_t i = 0; i < t1.successors.size(); ++i) {
    ASSERT_EQ(t1.successors[i].ax, t2.successors[i].ax);
    ASSERT_EQ(t1.successors[i].ay, t2.successors[i].ay);
    ASSERT_EQ(t1.successors[i].probability, t2.successors[i].probability);
  }
  EXPECT_FALSE(check_motion_model(b, *params_, "a.hra", "m.json"));
  // Writing is deterministic (padding zeroed).
  EXPECT_EQ(abstraction_bytes(*abs_), abstraction_bytes(b));
}

TEST_F(AbstractionFile, LoadsInMilliseconds) {
  ASSERT_FALSE(save_abstraction(*abs_, path_));
  const auto t0 = std::chrono::steady_clock::now();
  const AbstractionLoad l = load_abstraction(path_);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(l.abstraction);
  EXPECT_LT(s, 0.1);
}

TEST_F(AbstractionFile, MissingFile) {
  const AbstractionLoad l = load_abstraction(path_ + ".missing");
  EXPECT_EQ(l.error,
            path_ + ".missing: error: cannot open the abstraction file: No such file or directory");
}

TEST_F(AbstractionFile, TruncatedFileIsRefused) {
  const std::string bytes = abstraction_bytes(*abs_);
  write(bytes.substr(0, bytes.size() - 100));
  EXPECT_EQ(load_abstraction(path_).error,
            fmt::format("{}: error: truncated abstraction file: {} bytes, the header announces {}",
                        path_, bytes.size() - 100, bytes.size()));
  write(bytes.substr(0, 100));
  EXPECT_EQ(load_abstraction(path_).error,
            path_ + ": error: truncated abstraction file: 100 bytes, the header alone needs 256");
  write("");
  EXPECT_EQ(load_abstraction(path_).error, path_ + ": error: truncated abstraction file: 0 bytes");
}

TEST_F(AbstractionFile, OtherVersionIsRefused) {
  std::string bytes = abstraction_bytes(*abs_);
  const std::uint32_t v = 1;  // the unaligned layout of the first builds
  std::memcpy(bytes.data() + 8, &v, 4);
  write(bytes);
  EXPECT_EQ(load_abstraction(path_).error,
            path_ +
                ": error: abstraction file version 1 is not supported (this hrisk reads "
                "versions 2 and 3); rebuild it with 'hrisk abstract'");
}

TEST_F(AbstractionFile, CorruptionIsRefused) {
  std::string bytes = abstraction_bytes(*abs_);
  std::string payload = bytes;
  payload[payload.size() - 3] ^= 0x10;  // a probability's bits
  write(payload);
  EXPECT_EQ(load_abstraction(path_).error,
            path_ + ": error: corrupted payload (checksum mismatch)");
  std::string header = bytes;
  header[20] ^= 0x01;  // dx
  write(header);
  EXPECT_EQ(load_abstraction(path_).error, path_ + ": error: corrupted header (checksum mismatch)");
  std::string magic = bytes;
  magic[0] = 'X';
  write(magic);
  EXPECT_EQ(load_abstraction(path_).error,
            path_ + ": error: not an hrisk abstraction file (bad magic)");
}

TEST_F(AbstractionFile, MismatchedMotionModelIsRefused) {
  models::HumanMotionParameters other = *params_;
  auto k = other.pdfs[0].a_par.kernels();
  k[0].centre += 0.01;
  other.pdfs[0].a_par =
      models::KernelSumPdf(k, other.pdfs[0].a_par.lower(), other.pdfs[0].a_par.upper());
  const std::string c = motion_model_checksum(other);
  const auto e = check_motion_model(*abs_, other, "human.hra", "other.json");
  ASSERT_TRUE(e);
  EXPECT_EQ(*e,
            "human.hra: error: the abstraction was built from a different motion model than "
            "other.json (model checksum " +
                abs_->motion_model_checksum().substr(0, 12) + " in the file, " + c.substr(0, 12) +
                " for other.json)");
  // dt is not part of the model's identity (the abstraction may use another step).
  models::HumanMotionParameters same = *params_;
  same.dt = 0.33;
  EXPECT_FALSE(check_motion_model(*abs_, same, "human.hra", "m.json"));
}

}  // namespace
}  // namespace hrisk::abstraction
