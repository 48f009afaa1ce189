// The .hra file: round trip, every refusal with its exact message, the XXH3-64 checksums of
// version 4 (against xxHash's published values and xxhsum), and the version 3 files written
// before it. Its load time is a benchmark (bench/abstraction_bench.cpp, BM_Load5cm).
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <fmt/format.h>

#include "abstraction/abstraction_file.hpp"
#include "abstraction/detail/kernel_tables.hpp"
#include "tests/abstraction/abstraction_test_support.hpp"

namespace hrisk::abstraction {
namespace {

namespace fs = std::filesystem;

// The header's layout (docs/file-formats.md): version, payload checksum, grid factors, header
// checksum (versions 3 and 4), payload.
constexpr std::size_t kVersionAt = 8, kPayloadChecksumAt = 208, kFactorsAt = 216,
                      kHeaderChecksumAt = 224, kPayloadAt = 256;

template <class T>
T read_at(const std::string& bytes, std::size_t at) {
  T v;
  std::memcpy(&v, bytes.data() + at, sizeof v);
  return v;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A version 3 file written by the hrisk before XXH3 (hrisk abstract examples/motion-model.json
// --dx 0.25 --dt 0.4 --max-speed 1.0 --da-factor 2): a coarse acceleration grid.
const std::string kVersion3File =
    HRISK_SOURCE_DIR "/tests/abstraction/data/v3-dx0.25-dt0.4-v1.0-ka2.hra";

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
                "versions 2, 3 and 4); rebuild it with 'hrisk abstract'");
  const std::uint32_t newer = 5;
  std::memcpy(bytes.data() + 8, &newer, 4);
  write(bytes);
  EXPECT_EQ(load_abstraction(path_).error,
            path_ +
                ": error: abstraction file version 5 is not supported (this hrisk reads "
                "versions 2, 3 and 4); rebuild it with 'hrisk abstract'");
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

// A version 4 file with one field changed and both checksums made right again, so that the
// change reaches the header's consistency checks and the tables (what fuzz_abstraction does).
template <class T>
std::string with_field(std::string bytes, std::size_t at, T value) {
  std::memcpy(bytes.data() + at, &value, sizeof value);
  const std::uint64_t payload = file_checksum(std::string_view(bytes).substr(kPayloadAt));
  std::memcpy(bytes.data() + kPayloadChecksumAt, &payload, sizeof payload);
  const std::uint64_t header = file_checksum(std::string_view(bytes).substr(0, kHeaderChecksumAt));
  std::memcpy(bytes.data() + kHeaderChecksumAt, &header, sizeof header);
  return bytes;
}

std::string parse_error(const std::string& bytes) {
  const AbstractionLoad l = parse_abstraction("a.hra", bytes);
  EXPECT_FALSE(l.abstraction);
  return l.error;
}

// The header's counts (docs/file-formats.md): grid radii, pdfs, then the table sizes.
constexpr std::size_t kNvAt = 64, kStandingPdfAt = 76, kNumPdfsAt = 72, kSpeedEdgesAt = 80,
                      kCellPdfAt = 104, kKernelOfAt = 112, kKernelsAt = 120, kSuccessorsAt = 128;

TEST_F(AbstractionFile, InconsistentHeaderIsRefused) {
  const std::string bytes = abstraction_bytes(*abs_);
  const std::string sizes = "a.hra: error: inconsistent header: table sizes do not add up";
  const auto count = [&](std::size_t at) { return read_at<std::uint64_t>(bytes, at); };
  EXPECT_EQ(parse_error(with_field(bytes, kSuccessorsAt, count(kSuccessorsAt) + 1)), sizes);
  EXPECT_EQ(parse_error(with_field(bytes, kCellPdfAt, count(kCellPdfAt) + 2)), sizes);
  EXPECT_EQ(
      parse_error(with_field(bytes, kStandingPdfAt, read_at<std::uint32_t>(bytes, kNumPdfsAt))),
      sizes);
  EXPECT_EQ(parse_error(with_field(bytes, kNvAt, read_at<std::int32_t>(bytes, kNvAt) + 1)),
            "a.hra: error: inconsistent header: the grid radii do not match dx, dt and the bounds");
  // Counts whose byte sizes wrap around 2^64 to the true sum: 2^61 more kernels (24 bytes
  // each) or 2^60 more successors (16 bytes each) would announce tables far past the file
  // (fuzz_abstraction found the first, with the offsets table left empty).
  EXPECT_EQ(parse_error(with_field(bytes, kKernelsAt, count(kKernelsAt) + (1ULL << 61))), sizes);
  EXPECT_EQ(parse_error(with_field(bytes, kSuccessorsAt, count(kSuccessorsAt) + (1ULL << 60))),
            sizes);
  EXPECT_EQ(parse_error(with_field(bytes, kKernelsAt, ~0ULL)), sizes);
  EXPECT_EQ(parse_error(with_field(bytes, kSpeedEdgesAt, count(kSpeedEdgesAt) + (1ULL << 61))),
            sizes);
}

TEST_F(AbstractionFile, OutOfRangeTableEntriesAreRefused) {
  const std::string bytes = abstraction_bytes(*abs_);
  const auto count = [&](std::size_t at) { return read_at<std::uint64_t>(bytes, at); };
  const auto padded = [](std::uint64_t n) { return (n + 7) / 8 * 8; };
  // The payload's tables in order: the three edge lists (8 bytes an entry), the cell pdfs and
  // the kernel of each class (4 bytes, padded to 8), then the successor offsets.
  const std::size_t cell_pdf = kPayloadAt + 8 * (count(kSpeedEdgesAt) + count(kSpeedEdgesAt + 8) +
                                                 count(kSpeedEdgesAt + 16));
  const std::size_t kernel_of = cell_pdf + padded(4 * count(kCellPdfAt));
  const std::size_t offsets = kernel_of + padded(4 * count(kKernelOfAt));
  EXPECT_EQ(parse_error(with_field(bytes, cell_pdf, read_at<std::uint32_t>(bytes, kNumPdfsAt))),
            "a.hra: error: inconsistent tables: a pdf index is out of range");
  const auto kernels = static_cast<std::int32_t>(count(kKernelsAt));
  EXPECT_EQ(parse_error(with_field(bytes, kernel_of, kernels)),
            "a.hra: error: inconsistent tables: a kernel index is out of range");
  EXPECT_EQ(parse_error(with_field(bytes, kernel_of, std::int32_t{-2})),
            "a.hra: error: inconsistent tables: a kernel index is out of range");
  const std::string offsets_error = "a.hra: error: inconsistent tables: successor offsets";
  EXPECT_EQ(parse_error(with_field(bytes, offsets, std::uint64_t{1})), offsets_error);
  EXPECT_EQ(parse_error(with_field(bytes, offsets + 8, count(kSuccessorsAt) + 1)), offsets_error);
  // The file itself, untouched but re-checksummed, still loads.
  EXPECT_TRUE(
      parse_abstraction("a.hra", with_field(bytes, kNvAt, read_at<std::int32_t>(bytes, kNvAt)))
          .abstraction);
}

// Checksums prove the bytes, not the meaning: a file whose checksums are right but whose
// probabilities or truncation masses are NaN, negative, above 1 or do not add up is refused with
// the kernel, the successor and the field named (issue "Nothing fails unsafe").
TEST_F(AbstractionFile, MeaninglessTablesAreRefused) {
  const std::string bytes = abstraction_bytes(*abs_);
  const auto count = [&](std::size_t at) { return read_at<std::uint64_t>(bytes, at); };
  const auto padded = [](std::uint64_t n) { return (n + 7) / 8 * 8; };
  const std::size_t cell_pdf = kPayloadAt + 8 * (count(kSpeedEdgesAt) + count(kSpeedEdgesAt + 8) +
                                                 count(kSpeedEdgesAt + 16));
  const std::size_t kernel_of = cell_pdf + padded(4 * count(kCellPdfAt));
  const std::size_t offsets = kernel_of + padded(4 * count(kKernelOfAt));
  const std::uint64_t kernels = count(kKernelsAt);
  const std::size_t epsilon = offsets + 8 * (kernels + 1), error = epsilon + 8 * kernels;
  const std::size_t successors = error + 8 * kernels;
  // The first kernel with successors, and its first successor's probability (byte 8 of 16).
  std::uint64_t k = 0;
  while (read_at<std::uint64_t>(bytes, offsets + 8 * (k + 1)) == 0) ++k;
  const std::size_t first = successors + 16 * read_at<std::uint64_t>(bytes, offsets + 8 * k) + 8;
  const std::string kernel = "a.hra: error: meaningless tables: kernel " + std::to_string(k) + ": ";
  EXPECT_EQ(parse_error(with_field(bytes, first, std::nan(""))),
            kernel + "successor 0: probability nan is not in [0, 1]");
  EXPECT_EQ(parse_error(with_field(bytes, first, -4.5)),
            kernel + "successor 0: probability -4.5 is not in [0, 1]");
  EXPECT_EQ(parse_error(with_field(bytes, first, 1.5)),
            kernel + "successor 0: probability 1.5 is not in [0, 1]");
  // A valid probability that leaves the kernel's mass short of 1 (its heaviest successor set
  // to 0): the risk it would hide.
  std::size_t heaviest = first;
  for (std::uint64_t i = read_at<std::uint64_t>(bytes, offsets + 8 * k);
       i < read_at<std::uint64_t>(bytes, offsets + 8 * (k + 1)); ++i)
    if (read_at<double>(bytes, successors + 16 * i + 8) > read_at<double>(bytes, heaviest))
      heaviest = successors + 16 * i + 8;
  const std::string zero = parse_error(with_field(bytes, heaviest, 0.0));
  EXPECT_EQ(zero.rfind(kernel + "its successors' probabilities (", 0), 0u) << zero;
  EXPECT_NE(zero.find("not 1 (tolerance"), std::string::npos) << zero;
  EXPECT_EQ(parse_error(with_field(bytes, epsilon + 8 * k, std::nan(""))),
            kernel + "truncation mass ε = nan is not a probability in [0, 1]");
  const std::string over = parse_error(with_field(bytes, epsilon + 8 * k, 0.5));
  EXPECT_NE(over.find("sum to"), std::string::npos) << over;
  EXPECT_EQ(parse_error(with_field(bytes, error + 8 * k, -1.0)),
            kernel + "integration error bound -1 is not in [0, 0.01]");
  // Header fields (docs/file-formats.md): cut at byte 48, standing_speed at 56.
  EXPECT_EQ(parse_error(with_field(bytes, 48, std::nan(""))),
            "a.hra: error: meaningless tables: header field cut = nan is not a probability in "
            "[0, 1]");
  EXPECT_EQ(parse_error(with_field(bytes, 56, -1.0))
                .rfind("a.hra: error: meaningless tables: header field standing_speed = -1 m/s", 0),
            0u);
  // A successor beyond the grid (acceleration cell, bytes 0-1 of the record).
  const std::string beyond = parse_error(with_field(
      bytes, first - 8, static_cast<std::int16_t>(read_at<std::int32_t>(bytes, kNvAt + 4) + 1)));
  EXPECT_NE(beyond.find("acceleration cell"), std::string::npos) << beyond;
}

// xxHash's own sanity check (cli/xsum_sanity_check.c, XSUM_XXH3_testdata, seed 0) over its
// test buffer: one length for each way XXH3 hashes (0, 1-3, 4-8, 9-16, 17-128, 129-240 bytes,
// then one to three blocks, the last stripe whole or overlapping).
TEST(FileChecksum, IsXxh3WithXxhashsPublishedValues) {
  std::string buffer(2367, '\0');
  std::uint64_t gen = 2654435761U;  // PRIME32
  for (char& c : buffer) {
    c = static_cast<char>(gen >> 56);
    gen *= 11400714785074694797ULL;  // PRIME64
  }
  const std::pair<std::size_t, std::uint64_t> known[] = {
      {0, 0x2D06800538D394C2ULL},    {1, 0xC44BDFF4074EECDBULL},    {6, 0x27B56A84CD2D7325ULL},
      {12, 0xA713DAF0DFBB77E7ULL},   {24, 0xA3FE70BF9D3510EBULL},   {48, 0x397DA259ECBA1F11ULL},
      {80, 0xBCDEFBBB2C47C90AULL},   {195, 0xCD94217EE362EC3AULL},  {403, 0xCDEB804D65C6DEA4ULL},
      {512, 0x617E49599013CB6BULL},  {2048, 0xDD59E2C3A5F038E0ULL}, {2099, 0xC6B9D9B3FC9AC765ULL},
      {2240, 0x6E73A90539CF2948ULL}, {2367, 0xCB37AEB9E5D361EDULL}};
  for (const auto& [n, value] : known)
    EXPECT_EQ(file_checksum(std::string_view(buffer).substr(0, n)), value) << n << " bytes";
  EXPECT_EQ(file_checksum("abc"), 0x78AF5F94892F3950ULL);  // printf abc | xxhsum -H3
}

TEST_F(AbstractionFile, WritesVersionFourWithXxh3Checksums) {
  const std::string bytes = abstraction_bytes(*abs_);
  EXPECT_EQ(kAbstractionFileVersion, 4u);
  EXPECT_EQ(read_at<std::uint32_t>(bytes, kVersionAt), 4u);
  EXPECT_EQ(read_at<std::uint64_t>(bytes, kPayloadChecksumAt),
            file_checksum(std::string_view(bytes).substr(kPayloadAt)));
  EXPECT_EQ(read_at<std::uint64_t>(bytes, kHeaderChecksumAt),
            file_checksum(std::string_view(bytes).substr(0, kHeaderChecksumAt)));
}

// What docs/file-formats.md tells a user to run: xxhsum -H3 over the payload (from byte 257,
// counted from 1, to the end) and over the header's first 224 bytes prints the stored values,
// which od prints in the same hex form.
TEST_F(AbstractionFile, XxhsumVerifiesBothChecksums) {
  if (std::system("command -v xxhsum > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "xxhsum is not on PATH (Debian: apt-get install xxhash)";
  ASSERT_FALSE(save_abstraction(*abs_, path_));
  const std::string bytes = read_file(path_);
  auto run = [](const std::string& command) {
    std::string out;
    if (FILE* p = popen(command.c_str(), "r")) {
      char buf[256];
      while (std::fgets(buf, sizeof buf, p)) out += buf;
      pclose(p);
    }
    return out;
  };
  auto hex = [&](const std::string& command) {
    std::smatch m;
    const std::string out = run(command);
    return std::regex_search(out, m, std::regex("[0-9a-f]{16}")) ? m.str() : "no hash in: " + out;
  };
  EXPECT_EQ(hex("tail -c +257 '" + path_ + "' | xxhsum -H3"),
            fmt::format("{:016x}", read_at<std::uint64_t>(bytes, kPayloadChecksumAt)));
  EXPECT_EQ(hex("head -c 224 '" + path_ + "' | xxhsum -H3"),
            fmt::format("{:016x}", read_at<std::uint64_t>(bytes, kHeaderChecksumAt)));
  EXPECT_EQ(hex("od -An -tx8 -j208 -N8 '" + path_ + "'"),
            hex("tail -c +257 '" + path_ + "' | xxhsum -H3"));
}

// The old checksum is still read: the file written before version 4 loads with the tables a
// rebuild gives, and writing it again changes only the version and the two checksums.
TEST(AbstractionFileVersion3, LoadsAndRewritesAsVersionFour) {
  const std::string old = read_file(kVersion3File);
  ASSERT_EQ(read_at<std::uint32_t>(old, kVersionAt), 3u);
  const AbstractionLoad l = load_abstraction(kVersion3File);
  ASSERT_TRUE(l.abstraction) << l.error;
  const Grid& g = l.abstraction->grid();
  EXPECT_EQ(g.dv_factor(), 1);
  EXPECT_EQ(g.da_factor(), 2);
  const Abstraction b = testing::expect_tables_as_rebuilt(*l.abstraction);
  EXPECT_EQ(l.abstraction->motion_model_checksum(), b.motion_model_checksum());

  const std::string now = abstraction_bytes(*l.abstraction);
  ASSERT_EQ(now.size(), old.size());
  EXPECT_EQ(read_at<std::uint32_t>(now, kVersionAt), 4u);
  EXPECT_EQ(now.substr(kPayloadAt), old.substr(kPayloadAt));
  EXPECT_EQ(now.substr(12, kPayloadChecksumAt - 12), old.substr(12, kPayloadChecksumAt - 12));
  EXPECT_EQ(now.substr(kFactorsAt, 8), old.substr(kFactorsAt, 8));
  EXPECT_NE(read_at<std::uint64_t>(now, kPayloadChecksumAt),
            read_at<std::uint64_t>(old, kPayloadChecksumAt));
  EXPECT_EQ(abstraction_bytes(b), now);
}

TEST(AbstractionFileVersion3, CorruptionIsRefused) {
  const std::string old = read_file(kVersion3File);
  std::string payload = old;
  payload[payload.size() - 3] ^= 0x10;  // a probability's bits
  EXPECT_EQ(parse_abstraction("v3.hra", payload).error,
            "v3.hra: error: corrupted payload (checksum mismatch)");
  std::string header = old;
  header[20] ^= 0x01;  // dx
  EXPECT_EQ(parse_abstraction("v3.hra", header).error,
            "v3.hra: error: corrupted header (checksum mismatch)");
  // A version 3 file relabelled 4 fails the XXH3 check: the version selects the checksum.
  std::string relabelled = old;
  const std::uint32_t v = 4;
  std::memcpy(relabelled.data() + kVersionAt, &v, 4);
  EXPECT_EQ(parse_abstraction("v3.hra", relabelled).error,
            "v3.hra: error: corrupted header (checksum mismatch)");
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
