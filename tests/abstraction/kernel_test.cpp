// The transition kernel: row sums, signs, symmetries, deterministic limits, rotations.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "abstraction/detail/quadrature.hpp"
#include "abstraction/kernel.hpp"
#include "tests/abstraction/abstraction_test_support.hpp"

namespace hrisk::abstraction {
namespace {

using testing::example_model;
using testing::simple_model;

Grid make_grid(double dx, double dt, double max_speed, double max_accel) {
  std::string err;
  auto g = Grid::make({dx, dt, max_speed, max_accel}, err);
  EXPECT_TRUE(g) << err;
  return *g;
}

std::map<std::pair<int, int>, double> as_map(const KernelView& k) {
  std::map<std::pair<int, int>, double> m;
  for (const Successor& s : k) m[{s.ax, s.ay}] = s.probability;
  return m;
}

// Sum over successors + epsilon, and the checks every kernel must pass.
void check_all_rows(const Abstraction& a, double tol) {
  const Grid& g = a.grid();
  const int nv = g.velocity_radius(), na = g.accel_radius();
  std::size_t checked = 0;
  for (int vx = -nv; vx <= nv; ++vx)
    for (int vy = -nv; vy <= nv; ++vy) {
      if (!g.has_velocity(vx, vy)) continue;
      for (int ax = -na; ax <= na; ++ax)
        for (int ay = -na; ay <= na; ++ay) {
          if ((ax + ay) % 3 != 0) continue;  // a third of the classes is plenty
          const KernelView k = a.successors(vx, vy, ax, ay);
          double sum = 0;
          for (const Successor& s : k) {
            ASSERT_TRUE(std::isfinite(s.probability));
            ASSERT_GT(s.probability, a.cut());
            ASSERT_TRUE(g.has_accel(s.ax, s.ay));
            ASSERT_TRUE(g.has_velocity(vx + s.ax, vy + s.ay));
            sum += s.probability;
          }
          ASSERT_GE(k.truncation(), 0.0);
          ASSERT_NEAR(sum + k.truncation(), 1.0, tol) << vx << "," << vy << " " << ax << "," << ay;
          ++checked;
        }
    }
  EXPECT_GT(checked, 100u);
}

TEST(Grid, ConventionsAndRefusals) {
  const Grid g = make_grid(0.05, 0.25, 2.0, 1.0);
  EXPECT_DOUBLE_EQ(g.dv(), 0.2);
  EXPECT_DOUBLE_EQ(g.da(), 0.8);
  EXPECT_EQ(g.velocity_radius(), 10);
  EXPECT_TRUE(g.has_velocity(6, 8));  // |V| = 10 cells = 2 m/s: on the bound, inside
  EXPECT_FALSE(g.has_velocity(7, 8));
  EXPECT_EQ(g.accel_radius(), 1);  // cells of 0.8 m/s^2 centred on 0, +-0.8: cover [-1, 1]
  EXPECT_EQ(g.position_cell(0.0), 0);
  EXPECT_EQ(g.position_cell(0.0499), 0);
  EXPECT_EQ(g.position_cell(0.05), 1);
  EXPECT_EQ(g.position_cell(-0.01), -1);
  EXPECT_DOUBLE_EQ(g.position_centre(0), 0.025);
  EXPECT_EQ(g.velocity_cell(0.099), 0);
  EXPECT_EQ(g.velocity_cell(0.1), 1);  // [(k - 1/2) dv, (k + 1/2) dv)
  EXPECT_EQ(g.velocity_cell(-0.1), 0);
  EXPECT_EQ(g.velocity_cell(-0.1001), -1);
  std::string err;
  EXPECT_FALSE(Grid::make({0.0, 0.33, 2.5, 1.0}, err));
  EXPECT_EQ(err, "--dx must be > 0 (found 0)");
  EXPECT_FALSE(Grid::make({0.05, -1.0, 2.5, 1.0}, err));
  EXPECT_EQ(err, "--dt must be > 0 (found -1)");
  EXPECT_FALSE(Grid::make({std::nan(""), 0.33, 2.5, 1.0}, err));
  EXPECT_EQ(err, "--dx must be > 0 (found nan)");
}

TEST(Kernel, RowsSumToOneMinusEpsilonOnTheEthUcyModel) {
  const auto p = example_model();
  BuildStats st;
  const Abstraction a = Abstraction::build(make_grid(0.1, 0.4, 2.5, 2.6), p, {}, &st);
  EXPECT_GT(st.kernels, 100u);
  EXPECT_LT(st.max_integration_error, 1e-12);
  EXPECT_EQ(st.mass_accel, 0.0);  // the acceleration grid covers the support
  check_all_rows(a, 1e-12);
}

TEST(Kernel, TruncationByTheSpeedAndAccelerationBoundsIsKeptNotRenormalised) {
  const auto p = example_model();
  BuildStats st;
  // max speed 1 m/s and accelerations within +-0.7 m/s^2 cut real mass.
  const Abstraction a = Abstraction::build(make_grid(0.1, 0.4, 1.0, 0.7), p, {}, &st);
  EXPECT_GT(st.mass_speed, 0.01);
  EXPECT_GT(st.mass_accel, 0.01);
  check_all_rows(a, 1e-12);
  // At the rim of the speed disc, moving outwards, a large part goes to epsilon.
  const int nv = a.grid().velocity_radius();
  EXPECT_GT(a.truncation(nv, 0, 0, 0), 0.1);
  EXPECT_GT(a.truncation(0, 0, 0, 0), 0.0);  // the standing pdf reaches beyond 0.7 m/s^2
  EXPECT_LT(a.truncation(0, 0, 0, 0), a.truncation(nv, 0, 0, 0));
}

TEST(Kernel, ProbabilitiesMatchDirectIntegrationForEveryQuadrant) {
  const auto p = simple_model(0.2, 0.5, -0.3, 0.4);
  const Grid g = make_grid(0.1, 0.4, 2.5, 2.2);
  const Abstraction a = Abstraction::build(g, p);
  for (auto [vx, vy] :
       {std::pair{3, 2}, {-2, 3}, {-3, -2}, {2, -3}, {4, 0}, {0, 4}, {-4, 0}, {0, -4}}) {
    const double n = std::hypot(vx, vy);
    const KernelView k = a.successors(vx, vy, 0, 0);
    ASSERT_GT(k.size(), 10u);
    const double ux = vx / n, uy = vy / n, da = g.da();
    for (const Successor& s : k) {
      // Not the abstraction's integrator: a 240 x 240 midpoint rule over the acceleration cell
      // of the density f_par(a . u) f_perp(a . n), n = (-u_y, u_x) (turning left positive).
      // Measured: within 1.0e-6 of the abstraction's (the midpoint rule's error at the
      // support's edges, ±1.5 m/s^2).
      constexpr int kN = 240;
      const double h = da / kN;
      double sum = 0;
      for (int i = 0; i < kN; ++i)
        for (int j = 0; j < kN; ++j) {
          const double ax = (s.ax - 0.5) * da + (i + 0.5) * h;
          const double ay = (s.ay - 0.5) * da + (j + 0.5) * h;
          sum += p.pdfs[0].a_par.pdf(ax * ux + ay * uy) * p.pdfs[0].a_perp.pdf(-ax * uy + ay * ux);
        }
      const double direct = sum * h * h;
      EXPECT_NEAR(s.probability, direct, 2e-6)
          << vx << "," << vy << " cell " << s.ax << "," << s.ay;
    }
  }
}

TEST(Kernel, SignConventionTurningLeftIsPositiveNormal) {
  // a_perp centred at +0.4 m/s^2: heading +x turns towards +y; heading +y towards -x.
  const auto p = simple_model(0.0, 0.2, 0.4, 0.2);
  const Abstraction a = Abstraction::build(make_grid(0.1, 0.4, 2.5, 2.2), p);
  auto mean = [](const KernelView& k) {
    double mx = 0, my = 0;
    for (const Successor& s : k) mx += s.ax * s.probability, my += s.ay * s.probability;
    return std::pair{mx, my};
  };
  auto [x1, y1] = mean(a.successors(4, 0, 0, 0));
  EXPECT_GT(y1, 0.3);
  EXPECT_NEAR(x1, 0.0, 1e-9);
  auto [x2, y2] = mean(a.successors(0, 4, 0, 0));
  EXPECT_LT(x2, -0.3);
  EXPECT_NEAR(y2, 0.0, 1e-9);
}

TEST(Kernel, SymmetricPdfsGiveMirrorSymmetricKernels) {
  const auto p = simple_model(0.1, 0.5, 0.0, 0.4);
  EXPECT_TRUE(reflection_symmetric(p));
  const Abstraction a = Abstraction::build(make_grid(0.1, 0.4, 2.5, 2.2), p);
  for (auto [vx, vy] : {std::pair{3, 1}, {5, 2}, {4, 0}, {2, 2}}) {
    // Mirror in the x axis: V' = (vx, -vy), A' -> (ax, -ay).
    const auto k = as_map(a.successors(vx, vy, 0, 0));
    const auto m = as_map(a.successors(vx, -vy, 0, 0));
    ASSERT_EQ(k.size(), m.size());
    for (auto [c, pr] : k) {
      ASSERT_TRUE(m.count({c.first, -c.second}));
      EXPECT_NEAR(pr, m.at({c.first, -c.second}), 1e-13);
    }
    // Mirror in the diagonal: V' = (vy, vx), A' -> (ay, ax).
    const auto d = as_map(a.successors(vy, vx, 0, 0));
    for (auto [c, pr] : k) EXPECT_NEAR(pr, d.at({c.second, c.first}), 1e-13);
  }
  // The standing class is a heading average: invariant under all eight symmetries.
  const auto s = as_map(a.successors(0, 0, 0, 0));
  for (auto [c, pr] : s) {
    EXPECT_NEAR(pr, s.at({-c.first, c.second}), 1e-13);
    EXPECT_NEAR(pr, s.at({c.second, c.first}), 1e-13);
  }
}

TEST(Kernel, AsymmetricPdfsAreDetectedAndNotMirrored) {
  const auto p = simple_model(0.1, 0.5, 0.2, 0.4);
  EXPECT_FALSE(reflection_symmetric(p));
  EXPECT_FALSE(reflection_symmetric(example_model()));  // ETH/UCY: measured, not symmetric
  const Abstraction a = Abstraction::build(make_grid(0.1, 0.4, 2.5, 2.2), p);
  const auto k = as_map(a.successors(3, 1, 0, 0));
  const auto m = as_map(a.successors(3, -1, 0, 0));
  double worst = 0;
  for (auto [c, pr] : k)
    worst = std::max(
        worst, std::abs(pr - (m.count({c.first, -c.second}) ? m.at({c.first, -c.second}) : 0.0)));
  EXPECT_GT(worst, 0.01);
}

TEST(Kernel, NarrowPdfGivesTheDeterministicSuccessor) {
  const Grid g = make_grid(0.1, 0.4, 2.5, 2.2);
  // Heading +x, U = (da, 0): A' = (1, 0) exactly, on the CDF-difference path.
  {
    const auto p = simple_model(g.da(), 1e-4, 0.0, 1e-4);
    const Abstraction a = Abstraction::build(g, p);
    const KernelView k = a.successors(5, 0, 0, 0);
    ASSERT_EQ(k.size(), 1u);
    EXPECT_EQ(k[0].ax, 1);
    EXPECT_EQ(k[0].ay, 0);
    EXPECT_NEAR(k[0].probability, 1.0, 1e-12);
    // The same class rotated a quarter turn: heading +y, A' = (0, 1).
    const KernelView r = a.successors(0, 5, 0, 0);
    ASSERT_EQ(r.size(), 1u);
    EXPECT_EQ(r[0].ax, 0);
    EXPECT_EQ(r[0].ay, 1);
  }
  // Heading (3, 4)/5 with U = R^T (da, -da): A' = (1, -1), on the polygon path.
  {
    const double c = 0.6, s = 0.8, ax = g.da(), ay = -g.da();
    const auto p = simple_model(c * ax + s * ay, 1e-4, -s * ax + c * ay, 1e-4);
    const Abstraction a = Abstraction::build(g, p);
    const KernelView k = a.successors(3, 4, 0, 0);
    ASSERT_EQ(k.size(), 1u);
    EXPECT_EQ(k[0].ax, 1);
    EXPECT_EQ(k[0].ay, -1);
    EXPECT_NEAR(k[0].probability, 1.0, 1e-12);
  }
}

TEST(Kernel, ClassesShareKernelsByConditioningBin) {
  const auto p = example_model();
  const Abstraction a = Abstraction::build(make_grid(0.1, 0.4, 2.5, 2.6), p);
  // Two acceleration cells in the same bin of (|v|, a_par, a_perp) share one kernel.
  const KernelView k1 = a.successors(4, 0, 3, 3), k2 = a.successors(4, 0, 2, 4);
  EXPECT_EQ(a.pdf_of(4, 0, 3, 3), a.pdf_of(4, 0, 2, 4));
  EXPECT_EQ(k1.stored().data(), k2.stored().data());
  // Straight-on (a_par, a_perp) = 0 and turning left are different bins.
  EXPECT_NE(a.pdf_of(4, 0, 0, 0), a.pdf_of(4, 0, 0, 2));
  const BuildEstimate e = Abstraction::estimate(a.grid(), p);
  EXPECT_GE(e.kernels, a.num_kernels());
  EXPECT_GE(e.peak_bytes, a.memory_bytes());
}

}  // namespace
}  // namespace hrisk::abstraction
