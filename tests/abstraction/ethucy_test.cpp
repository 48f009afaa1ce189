// The identification on real pedestrian data (../shared/data/ethucy, read-only, not shipped).
#include <gtest/gtest.h>

#include <filesystem>

#include "abstraction/kinematics.hpp"
#include "abstraction/load_trajectories.hpp"
#include "abstraction/motion_model_fit.hpp"
#include "tests/support/shared_data.hpp"

namespace hrisk::abstraction {
namespace {

const char* const kFiles[] = {"biwi_hotel.txt", "crowds_zara01.txt", "crowds_zara03.txt",
                              "students001.txt"};

std::vector<std::string> ethucy_paths() {
  const std::filesystem::path dir = std::filesystem::path(HRISK_SHARED_DIR) / "data" / "ethucy";
  std::vector<std::string> paths;
  for (const char* f : kFiles)
    if (std::filesystem::exists(dir / f)) paths.push_back((dir / f).string());
  return paths;
}

TEST(EthUcy, LoadsAllFiles) {
  const auto paths = ethucy_paths();
  for (const char* f : kFiles)
    HRISK_NEEDS_SHARED(std::filesystem::path(HRISK_SHARED_DIR) / "data" / "ethucy" / f,
                       "ETH/UCY data");
  const LoadResult r = load_trajectories(paths, {});
  ASSERT_TRUE(r.errors.empty()) << format_error(r.errors.front());
  EXPECT_DOUBLE_EQ(r.set.dt, 0.4);
  EXPECT_EQ(r.set.tracks.size(), 389u + 148u + 137u + 415u);  // README; no gaps
  EXPECT_EQ(r.set.gaps, 0u);
  std::size_t rows = 0;
  for (const auto& f : r.set.files) rows += f.rows;
  EXPECT_EQ(rows, 6543u + 5153u + 5005u + 21813u);
}

// The paper's claim, measured on held-out tracks: the three-kernel pdf beats the single
// Gaussian in the majority of the populated bins. Measured (defaults, 28 pdfs = 27 moving
// cells + standing, each component): 3 kernels better in 56 of 56.
TEST(EthUcy, ThreeKernelsBeatTheGaussianOnHeldOutLikelihood) {
  const auto paths = ethucy_paths();
  for (const char* f : kFiles)
    HRISK_NEEDS_SHARED(std::filesystem::path(HRISK_SHARED_DIR) / "data" / "ethucy" / f,
                       "ETH/UCY data");
  const LoadResult r = load_trajectories(paths, {});
  ASSERT_TRUE(r.errors.empty());
  const MotionModelFitOptions o;
  const auto transitions = extract_transitions(r.set.tracks, r.set.dt, o.standing_speed);
  const MotionModelFit fit = fit_motion_model(transitions, r.set.dt, o);
  std::size_t populated = 0, wins = 0;
  for (const PdfFit& p : fit.pdfs) {
    ASSERT_GT(p.test, 0u) << p.id;
    for (const ComponentFit* c : {&p.a_par, &p.a_perp}) {
      ++populated;
      if (c->kernels_metrics.heldout_loglik > c->gaussian_metrics.heldout_loglik) ++wins;
    }
  }
  std::cout << "[ETH/UCY] three kernels better on held-out log-likelihood in " << wins << " of "
            << populated << " (pdf, component) pairs\n";
  EXPECT_EQ(fit.pdfs.size(), 28u);
  EXPECT_GT(2 * wins, populated);  // the majority
  EXPECT_EQ(wins, populated);      // what we measured: every one
}

}  // namespace
}  // namespace hrisk::abstraction
