// Abstraction::build and Abstraction::estimate: the kernels of every stored (velocity cell,
// pdf) class, integrated in parallel (abstraction/quadrature.cpp), and the size of a build.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <numbers>
#include <numeric>
#include <set>
#include <stdexcept>

#include "abstraction/detail/kernel_tables.hpp"
#include "abstraction/detail/quadrature.hpp"
#include "abstraction/kernel.hpp"
#include "base/parallel_for.hpp"

namespace hrisk::abstraction {

namespace {

using detail::FastPdf;
using detail::rect_probability_fast;

// Runs f(i) for i in [0, n) on `threads` threads (base::parallel_for: a worker's exception
// reaches the caller), reporting the stage's progress to `progress` if it is set.
void parallel_for(std::size_t n, unsigned threads, const base::StageProgress& progress,
                  const char* stage, const std::function<void(std::size_t)>& f) {
  base::Progress each;
  if (progress) each = [&](std::size_t done, std::size_t total) { progress(stage, done, total); };
  base::parallel_for(n, threads, f, each);
}

struct KernelResult {
  std::vector<StoredSuccessor> successors;
  double epsilon = 0, error = 0, speed = 0, accel = 0, cut = 0;
};

struct Job {
  int vx, vy;  // the stored (fundamental-quadrant) velocity cell
  std::uint32_t pdf;
  bool standing;
};

double support_radius(const models::MotionPdfs& m) {
  const double u1 = std::max(std::abs(m.a_par.lower()), std::abs(m.a_par.upper()));
  const double u2 = std::max(std::abs(m.a_perp.lower()), std::abs(m.a_perp.upper()));
  return std::hypot(u1, u2);
}

// The stored velocity cells: V = 0 and the quadrant Vx > 0, Vy >= 0.
std::vector<std::pair<int, int>> stored_velocities(const Grid& g, const KernelOptions& o) {
  std::vector<std::pair<int, int>> out;
  const int nv = g.velocity_radius();
  if (o.velocities.empty()) {
    for (int x = 0; x <= nv; ++x)
      for (int y = 0; y <= nv; ++y)
        if ((x > 0 || y == 0) && g.has_velocity(x, y)) out.emplace_back(x, y);
    return out;
  }
  std::set<std::pair<int, int>> s;
  for (auto [vx, vy] : o.velocities) {
    if (!g.has_velocity(vx, vy)) continue;
    int x = vx, y = vy;
    for (int r = 0; r < 4 && !((x > 0 && y >= 0) || (x == 0 && y == 0)); ++r) {
      const int t = x;  // rotate clockwise until in the quadrant
      x = y;
      y = -t;
    }
    s.emplace(x, y);
  }
  return {s.begin(), s.end()};
}

}  // namespace

BuildEstimate Abstraction::estimate(const Grid& g, const models::HumanMotionParameters& model,
                                    const KernelOptions& o) {
  BuildEstimate e;
  const ClassRule rule = ClassRule::from(model);
  const std::size_t np = rule.a_par_edges.size() + 1, nn = rule.a_perp_edges.size() + 1;
  const int nv = g.velocity_radius();
  std::size_t v0_count = 0, succ = 0;
  double widest = 0;
  for (const auto& m : model.pdfs)
    widest =
        std::max({widest, m.a_par.upper() - m.a_par.lower(), m.a_perp.upper() - m.a_perp.lower()});
  // Pieces per axis: the position cells across the support (within the acceleration grid),
  // a fraction of them halved on even-factor grids.
  const int kv = g.dv_factor(), ka = g.da_factor();
  const int period = std::lcm(kv, ka);
  int halved = 0;  // position cells j in one period split at j (an even factor's cell edge)
  for (int j = 0; j < period; ++j)
    halved += (kv % 2 == 0 && (j + kv / 2) % kv == 0) || (ka % 2 == 0 && (j + ka / 2) % ka == 0);
  const double split = static_cast<double>(halved) / period;
  const double side =
      std::min(widest / g.accel_unit() + 2, ka * (2.0 * g.accel_radius() + 1)) * (1 + split);
  const std::size_t per_kernel = static_cast<std::size_t>(side * side);
  // Distinct pdfs per speed bin.
  std::vector<std::size_t> per_speed(rule.speed_edges.size() + 1);
  for (std::size_t s = 0; s < per_speed.size(); ++s) {
    std::set<std::uint32_t> d(rule.cell_pdf.begin() + s * np * nn,
                              rule.cell_pdf.begin() + (s + 1) * np * nn);
    per_speed[s] = d.size();
  }
  if (o.velocities.empty()) {
    for (int x = 0; x <= nv; ++x)
      for (int y = 0; y <= nv; ++y) {
        if (!((x > 0 || y == 0) && g.has_velocity(x, y))) continue;
        ++v0_count;
        std::size_t k = 1;
        if (!models::standing_cell(x, y, g.dv(), rule.standing_speed)) {
          const double speed = models::cell_speed(x, y, g.dv());
          const auto s = std::upper_bound(rule.speed_edges.begin(), rule.speed_edges.end(), speed) -
                         rule.speed_edges.begin();
          k = per_speed[s];
        }
        e.kernels += k;
      }
  } else {
    const auto v = stored_velocities(g, o);
    v0_count = v.size();
    e.kernels = v.size() * np * nn;
  }
  succ = e.kernels * per_kernel;
  e.successors = succ;
  // Per-kernel lists, the final table and the file payload while saving (freed small blocks
  // stay in the allocator): three copies at the peak, measured 3.0 GiB at 1 cm.
  e.peak_bytes = 3 * succ * sizeof(StoredSuccessor) + e.kernels * 4 * sizeof(double) +
                 static_cast<std::size_t>(nv + 1) * (nv + 1) * rule.num_pdfs * sizeof(std::int32_t);
  (void)v0_count;
  return e;
}

// Long because its four phases (the jobs, the standing class averaged over headings, the kernels in
// parallel, the tables and stats) share the pdfs g1/g2, `unit`, the pieces `around` and the
// averaged standing kernel the kernel pass reads. The standing-class average could be split out;
// left inline because it hands `avg`, `avg_half` and its error to two later phases.
Abstraction Abstraction::build(const Grid& grid, const models::HumanMotionParameters& model,
                               const KernelOptions& o, BuildStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  if (o.headings < 8 || o.headings % 8 != 0)
    throw std::invalid_argument("KernelOptions::headings must be a positive multiple of 8");
  Abstraction a;
  a.grid_ = grid;
  a.rule_ = ClassRule::from(model);
  a.model_checksum_ = abstraction::motion_model_checksum(model);
  a.cut_ = o.cut;
  const int nv = grid.velocity_radius(), na = grid.accel_radius();
  const int kv = grid.dv_factor(), ka = grid.da_factor();
  // Integration cells are the pieces of the position/velocity/acceleration refinement, in
  // units of dx/dt^2 (on the aligned grid: the acceleration cells themselves).
  const double unit = grid.accel_unit();
  const std::uint32_t npdf = a.rule_.num_pdfs;
  Tables tab;
  tab.kernel_of.assign(static_cast<std::size_t>(nv + 1) * (nv + 1) * npdf, -1);

  std::vector<FastPdf> g1, g2;
  for (const auto& m : model.pdfs) {
    g1.emplace_back(m.a_par);
    g2.emplace_back(m.a_perp);
  }

  // Jobs: every (stored velocity cell, pdf) pair some acceleration cell of the grid selects.
  std::vector<Job> jobs;
  for (auto [x, y] : stored_velocities(grid, o)) {
    std::vector<bool> used(npdf, false);
    for (int ax = -na; ax <= na; ++ax)
      for (int ay = -na; ay <= na; ++ay) used[a.pdf_of(x, y, ax, ay)] = true;
    const bool standing = a.pdf_of(x, y, 0, 0) == a.rule_.standing_pdf &&
                          models::standing_cell(x, y, grid.dv(), a.rule_.standing_speed);
    for (std::uint32_t p = 0; p < npdf; ++p)
      if (used[p]) jobs.push_back({x, y, p, standing});
  }

  // The standing class: the kernel averaged over headings theta_k = 2 pi (k + 1/2) / N (a set
  // invariant under quarter turns), with the mean over every other heading as the error
  // estimate of the average.
  const std::uint32_t sp = a.rule_.standing_pdf;
  const int K = static_cast<int>(std::floor(support_radius(model.pdfs[sp]) / unit + 0.5)) + 1;
  const std::vector<AccelPiece> around = grid.pieces(-K, K);
  const int side = static_cast<int>(around.size());
  std::vector<double> avg, avg_half;
  double standing_int_error = 0;
  const bool any_standing =
      std::any_of(jobs.begin(), jobs.end(), [](const Job& j) { return j.standing; });
  if (any_standing) {
    const int n = o.headings;
    std::vector<std::vector<double>> per(n, std::vector<double>(side * side, 0.0));
    std::vector<double> errs(n, 0.0);
    parallel_for(n, o.threads, o.progress, "standing class", [&](std::size_t k) {
      const double th = 2 * std::numbers::pi * (k + 0.5) / n;
      const double c = std::cos(th), s = std::sin(th);
      for (int ix = 0; ix < side; ++ix)
        for (int iy = 0; iy < side; ++iy) {
          const AccelPiece &px = around[ix], &py = around[iy];
          per[k][ix * side + iy] =
              rect_probability_fast(g1[sp], g2[sp], c, s, px.lo * unit, px.hi * unit, py.lo * unit,
                                    py.hi * unit, o.tolerance, errs[k]);
        }
    });
    avg.assign(side * side, 0.0);
    avg_half.assign(side * side, 0.0);
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < side * side; ++i) {
        avg[i] += per[k][i] / n;
        if (k % 2 == 0) avg_half[i] += per[k][i] / (n / 2);
      }
    for (double e : errs) standing_int_error = std::max(standing_int_error, e);
  }

  std::vector<KernelResult> results(jobs.size());
  auto classify = [&](KernelResult& r, std::vector<StoredSuccessor>& kept, int vx, int vy,
                      const AccelPiece& px, const AccelPiece& py, double p) {
    if (!grid.has_accel(px.a, py.a)) {
      r.accel += p;
    } else if (!grid.has_velocity(vx + px.m, vy + py.m)) {
      r.speed += p;
    } else if (p <= o.cut) {
      r.cut += p;
    } else {
      auto c = [](int v) { return static_cast<std::int16_t>(v); };
      kept.push_back(StoredSuccessor::encode(
          {c(px.a), c(py.a), c(px.j), c(py.j), c(px.m), c(py.m), p}, kv, ka));
    }
  };
  parallel_for(jobs.size(), o.threads, o.progress, "kernels", [&](std::size_t i) {
    const Job& j = jobs[i];
    KernelResult& r = results[i];
    // A per-thread scratch list, copied once at its final size (no growth slack kept).
    thread_local std::vector<StoredSuccessor> kept;
    kept.clear();
    if (j.standing) {
      for (int ix = 0; ix < side; ++ix)
        for (int iy = 0; iy < side; ++iy) {
          const double p = avg[ix * side + iy];
          if (p > 0) classify(r, kept, j.vx, j.vy, around[ix], around[iy], p);
        }
      r.error = standing_int_error;
    } else {
      const double norm = std::hypot(j.vx, j.vy);
      const double c = j.vy == 0 ? 1.0 : j.vx / norm, s = j.vy == 0 ? 0.0 : j.vy / norm;
      const FastPdf &f1 = g1[j.pdf], &f2 = g2[j.pdf];
      double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
      for (double u1 : {f1.lo, f1.hi})
        for (double u2 : {f2.lo, f2.hi}) {
          const double x = c * u1 - s * u2, y = s * u1 + c * u2;
          xmin = std::min(xmin, x), xmax = std::max(xmax, x);
          ymin = std::min(ymin, y), ymax = std::max(ymax, y);
        }
      const std::vector<AccelPiece> xs = grid.pieces(xmin / unit, xmax / unit);
      const std::vector<AccelPiece> ys = grid.pieces(ymin / unit, ymax / unit);
      for (const AccelPiece& px : xs)
        for (const AccelPiece& py : ys) {
          const double p = rect_probability_fast(f1, f2, c, s, px.lo * unit, px.hi * unit,
                                                 py.lo * unit, py.hi * unit, o.tolerance, r.error);
          if (p > 0) classify(r, kept, j.vx, j.vy, px, py, p);
        }
    }
    r.epsilon = r.accel + r.speed + r.cut;
    r.successors.assign(kept.begin(), kept.end());
  });

  std::size_t total = 0;
  for (const auto& r : results) total += r.successors.size();
  tab.successors.reserve(total);
  tab.offsets.reserve(jobs.size() + 1);
  tab.offsets.push_back(0);
  BuildStats st;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const Job& j = jobs[i];
    const std::size_t v0 = static_cast<std::size_t>(j.vx) * (nv + 1) + j.vy;
    tab.kernel_of[v0 * npdf + j.pdf] = static_cast<std::int32_t>(i);
    KernelResult& r = results[i];
    tab.successors.insert(tab.successors.end(), r.successors.begin(), r.successors.end());
    tab.offsets.push_back(tab.successors.size());
    tab.epsilon.push_back(r.epsilon);
    tab.error.push_back(r.error);
    st.max_integration_error = std::max(st.max_integration_error, r.error);
    st.max_truncation = std::max(st.max_truncation, r.epsilon);
    st.mass_speed = std::max(st.mass_speed, r.speed);
    st.mass_accel = std::max(st.mass_accel, r.accel);
    st.mass_cut = std::max(st.mass_cut, r.cut);
    std::vector<StoredSuccessor>().swap(r.successors);
  }
  if (any_standing)
    for (std::size_t i = 0; i < avg.size(); ++i) st.heading_error += std::abs(avg[i] - avg_half[i]);
  a.bind(std::make_shared<const Tables>(std::move(tab)));
  st.kernels = a.num_kernels();
  st.successors = a.num_successors();
  st.bytes = a.memory_bytes();
  st.reflection_symmetric = reflection_symmetric(model);
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (stats) *stats = st;
  return a;
}

}  // namespace hrisk::abstraction
