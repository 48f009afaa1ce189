#include "abstraction/motion_model_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <vector>

#include "abstraction/fit_report.hpp"
#include "abstraction/kinematics.hpp"
#include "abstraction/write_trajectories.hpp"
#include "models/human_motion.hpp"

namespace hrisk::abstraction {
namespace {

// Tracks simulated from a one-class model, turned back into positions.
std::vector<Track> simulate_tracks(const models::HumanMotionModel& m, std::size_t n,
                                   std::size_t steps, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Track> tracks;
  for (std::size_t i = 0; i < n; ++i) {
    models::HumanState s;
    s.heading = 2 * std::numbers::pi * unit(rng);
    s.v = 1.2 * Eigen::Vector2d(std::cos(s.heading), std::sin(s.heading));
    const auto states = m.simulate(s, steps, rng);
    Track t{"sim", std::to_string(i), 0, {}};
    for (std::size_t k = 0; k < states.size(); ++k)
      t.samples.push_back({static_cast<double>(k) * m.dt(), states[k].p.x(), states[k].p.y(), k});
    tracks.push_back(std::move(t));
  }
  return tracks;
}

// The histograms' size is estimated before the fit allocates them: the 0.999 quantile of |U|
// over the width, whole bins on either side; nothing to estimate without transitions (it read
// the quantile of an empty list, a wrapped index, before).
TEST(HistogramBins, AreTheQuantileOverTheWidthAndZeroWithoutTransitions) {
  EXPECT_EQ(histogram_bins({}, 0.1, std::nullopt), 0);
  EXPECT_EQ(histogram_bins({}, 0.1, std::vector<double>{-1.0, 1.0}), 20);
  std::vector<Transition> ts(1000);
  for (std::size_t i = 0; i < ts.size(); ++i) ts[i].next_par = 0.001 * static_cast<double>(i);
  // 2,000 |U| (1,001 zeros, then 0.001 ... 0.999 m/s^2): the 0.999 quantile is 0.997, ten bins
  // of 0.1 a side and the middle one.
  EXPECT_EQ(histogram_bins(ts, 0.1, std::nullopt), 2 * 10 + 1);
}

TEST(MotionModelFit, RecoversTheModelThatGeneratedTheTrajectories) {
  const models::KernelSumPdf a_par({{0.25, -0.4, 0.3}, {0.6, 0.0, 0.1}, {0.15, 0.5, 0.2}}, -1.5,
                                   1.5);
  const models::KernelSumPdf a_perp({{1.0, 0.0, 0.35}}, -1.5, 1.5);
  models::HumanMotionParameters p;
  p.dt = 0.4;
  p.cell_pdf = {0};
  p.pdfs = {{a_par, a_perp}};
  const models::HumanMotionModel truth(p);
  const auto tracks = simulate_tracks(truth, 300, 60, 9);
  const auto transitions = extract_transitions(tracks, p.dt, p.standing_speed);
  ASSERT_EQ(transitions.size(), 300u * 58u);

  MotionModelFitOptions o;
  o.edges = BinEdges{};  // one moving cell
  o.min_samples = 100;
  o.support = std::pair{-1.5, 1.5};
  const MotionModelFit fit = fit_motion_model(transitions, p.dt, o);
  ASSERT_EQ(fit.cells.size(), 1u);
  const PdfFit& f = fit.pdfs[fit.cells[0].pdf];
  EXPECT_EQ(f.id, "v0.p0.n0");
  EXPECT_GT(f.test, 0.15 * f.samples);
  EXPECT_LT(f.test, 0.25 * f.samples);
  double d_par = 0.0, d_perp = 0.0;
  for (double x = -1.5; x <= 1.5; x += 0.01) {
    d_par = std::max(d_par, std::abs(f.a_par.kernels.pdf.cdf(x) - a_par.cdf(x)));
    d_perp = std::max(d_perp, std::abs(f.a_perp.gaussian.pdf.cdf(x) - a_perp.cdf(x)));
  }
  EXPECT_LT(d_par, 0.015);
  EXPECT_LT(d_perp, 0.015);
  EXPECT_TRUE(f.a_par.kernels_selected);  // the three-kernel truth wins on held-out data
  EXPECT_EQ(f.a_par.selection, "heldout");
  // The Gaussian cannot follow the three kernels.
  EXPECT_GT(f.a_par.gaussian_metrics.ks_binned, 2 * f.a_par.kernels_metrics.ks_binned);
  EXPECT_GT(f.a_par.gaussian_metrics.kl, 2 * f.a_par.kernels_metrics.kl);

  const models::HumanMotionParameters back = to_parameters(fit, PdfChoice::kernels);
  EXPECT_NO_THROW(models::HumanMotionModel{back});
  EXPECT_EQ(back.pdfs[0].a_par.kernels().size(), 3u);
  EXPECT_EQ(to_parameters(fit, PdfChoice::gaussian).pdfs[0].a_par.kernels().size(), 1u);
}

TEST(MotionModelFit, SparseCellsFallBackToPools) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> u(0.0, 0.3);
  std::vector<Transition> ts;
  std::size_t track = 0;
  auto add = [&](double speed, double ap, double an, int count, bool standing = false) {
    for (int i = 0; i < count; ++i)
      ts.push_back({speed, ap, an, std::clamp(u(rng), -1.0, 1.0), std::clamp(u(rng), -1.0, 1.0),
                    standing, track++});
  };
  add(0.5, -0.5, -0.5, 60);  // own fit
  add(0.5, -0.5, 0.5, 10);   // pooled over a_perp: 70
  add(0.5, 0.5, -0.5, 10);   // v0.p1.* has 20: pooled over v0: 90
  add(0.5, 0.5, 0.5, 10);
  add(1.5, -0.5, -0.5, 5);  // v1 has 20: everything
  add(1.5, -0.5, 0.5, 5);
  add(1.5, 0.5, -0.5, 5);
  add(1.5, 0.5, 0.5, 5);
  add(0.0, 0.0, 0.0, 30, true);  // standing: 30, everything
  MotionModelFitOptions o;
  o.edges = BinEdges{{1.0}, {0.0}, {0.0}};
  o.min_samples = 50;
  o.support = std::pair{-1.0, 1.0};
  const MotionModelFit fit = fit_motion_model(ts, 0.4, o);
  ASSERT_EQ(fit.cells.size(), 8u);
  std::vector<std::string> served;
  for (const auto& c : fit.cells) served.push_back(fit.pdfs[c.pdf].id);
  EXPECT_EQ(served, (std::vector<std::string>{"v0.p0.n0", "v0.p0.*", "v0.*.*", "v0.*.*", "all",
                                              "all", "all", "all"}));
  EXPECT_EQ(fit.pdfs[fit.standing_pdf].id, "all");
  EXPECT_EQ(fit.cells[1].samples, 10u);
  for (const auto& p : fit.pdfs) {
    if (p.id == "v0.p0.*") {
      EXPECT_EQ(p.samples, 70u);
    } else if (p.id == "v0.*.*") {
      EXPECT_EQ(p.samples, 90u);
    } else if (p.id == "all") {
      EXPECT_EQ(p.samples, 140u);
    }
  }
  EXPECT_EQ(fit.pdfs.size(), 4u);  // each pool fitted once
}

TEST(MotionModelFit, DefaultEdgesAndSupport) {
  std::vector<Transition> ts;
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> speed(0.2, 2.0);
  std::normal_distribution<double> u(0.0, 0.3);
  for (std::size_t i = 0; i < 3000; ++i)
    ts.push_back({speed(rng), u(rng), u(rng), u(rng), u(rng), false, i / 30});
  const BinEdges e = default_bin_edges(ts, {3, 3, 3});
  ASSERT_EQ(e.speed.size(), 2u);
  EXPECT_NEAR(e.speed[0], 0.8, 0.051);  // terciles of U(0.2, 2), rounded to 0.05
  EXPECT_NEAR(e.speed[1], 1.4, 0.051);
  // |a| has its 1/3-quantile at 0.43 sigma = 0.13: rounded up to 0.15.
  EXPECT_EQ(e.a_par, (std::vector<double>{-0.15, 0.15}));
  EXPECT_EQ(e.a_perp, (std::vector<double>{-0.15, 0.15}));
  const BinEdges e2 = default_bin_edges(ts, {2, 4, 1});
  ASSERT_EQ(e2.speed.size(), 1u);
  EXPECT_NEAR(e2.speed[0], 1.1, 0.051);
  ASSERT_EQ(e2.a_par.size(), 3u);  // even count: 0 and symmetric edges
  EXPECT_EQ(e2.a_par[1], 0.0);
  EXPECT_EQ(e2.a_par[0], -e2.a_par[2]);
  EXPECT_TRUE(e2.a_perp.empty());

  MotionModelFitOptions o;
  const MotionModelFit fit = fit_motion_model(ts, 0.4, o);
  EXPECT_DOUBLE_EQ(fit.histogram_width, 0.0625);
  EXPECT_DOUBLE_EQ(fit.min_width, 0.0625);
  // Symmetric, whole bins centred on multiples of 0.0625, covering 99.9 % of |U|.
  EXPECT_DOUBLE_EQ(fit.lower, -fit.upper);
  const double k = fit.upper / 0.0625 - 0.5;
  EXPECT_NEAR(k, std::round(k), 1e-9);
  EXPECT_GT(fit.upper, 0.9);  // 3.3 sigma
  EXPECT_LT(fit.upper, 1.3);
  EXPECT_LT(fit.outside_support, 20u);
}

TEST(MotionModelFit, RejectsEmptyInputAndBadEdges) {
  EXPECT_THROW(fit_motion_model({}, 0.4, {}), std::invalid_argument);
  const std::vector<Transition> ts(10, Transition{1.0, 0.0, 0.0, 0.1, -0.1, false, 0});
  MotionModelFitOptions o;
  o.edges = BinEdges{{0.05}, {}, {}};  // below the standing speed
  EXPECT_THROW(fit_motion_model(ts, 0.4, o), std::invalid_argument);
  o.edges = BinEdges{{}, {0.2, 0.1}, {}};
  EXPECT_THROW(fit_motion_model(ts, 0.4, o), std::invalid_argument);
}

TEST(WriteTrajectories, CsvFormat) {
  models::HumanState a, b;
  b.p = {1.5, -2.25};
  EXPECT_EQ(trajectories_csv({{a, b}}, 0.4),
            "t,id,x,y\n0.0000,1,0.0000,0.0000\n0.4000,1,1.5000,-2.2500\n");
}

}  // namespace
}  // namespace hrisk::abstraction
