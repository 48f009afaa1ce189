#include "abstraction/grid.hpp"

#include <utility>

#include <fmt/format.h>

namespace hrisk::abstraction {

std::optional<Grid> Grid::make(const GridSpec& spec, std::string& error) {
  if (!std::isfinite(spec.dx) || !(spec.dx > 0)) {
    error = fmt::format("--dx must be > 0 (found {})", spec.dx);
    return std::nullopt;
  }
  if (!std::isfinite(spec.dt) || !(spec.dt > 0)) {
    error = fmt::format("--dt must be > 0 (found {})", spec.dt);
    return std::nullopt;
  }
  if (!std::isfinite(spec.max_speed) || !(spec.max_speed >= 0)) {
    error = fmt::format("--max-speed must be >= 0 (found {})", spec.max_speed);
    return std::nullopt;
  }
  if (!std::isfinite(spec.max_accel) || !(spec.max_accel > 0)) {
    error = fmt::format("the acceleration bound must be > 0 (found {})", spec.max_accel);
    return std::nullopt;
  }
  for (auto [name, k] :
       {std::pair{"--dv-factor", spec.dv_factor}, std::pair{"--da-factor", spec.da_factor}})
    if (k < 1 || k > kMaxGridFactor) {
      error = fmt::format("{} must be an integer from 1 to {} (found {})", name, kMaxGridFactor, k);
      return std::nullopt;
    }
  Grid g;
  g.spec_ = spec;
  // (k dx) / dt: with k = 1 bit for bit the aligned grid's dx / dt.
  g.dv_ = spec.dv_factor * spec.dx / spec.dt;
  g.da_ = spec.da_factor * spec.dx / (spec.dt * spec.dt);
  g.unit_ = spec.dx / (spec.dt * spec.dt);
  const double rv = spec.max_speed / g.dv_;
  const double na = std::ceil(spec.max_accel / g.da_ - 0.5);
  // Positions move by kv V + j per step and must stay far inside int16 over a horizon.
  if (rv * spec.dv_factor > 8000 || na * spec.da_factor > 8000) {
    error = fmt::format(
        "the grid is too fine: {:.0f} velocity cells and {:.0f} acceleration cells per axis "
        "(at most 8000)",
        2 * rv + 1, 2 * na + 1);
    return std::nullopt;
  }
  g.nv_ = static_cast<int>(std::floor(rv * (1 + 1e-12)));
  g.na_ = std::max(0, static_cast<int>(na));
  // |V| dv <= max_speed on integers, with a relative slack for rounding at exact radii.
  g.v2_max_ = static_cast<std::int64_t>(std::floor(rv * rv * (1 + 1e-12)));
  std::size_t n = 0;
  for (int vx = -g.nv_; vx <= g.nv_; ++vx)
    for (int vy = -g.nv_; vy <= g.nv_; ++vy) n += g.has_velocity(vx, vy) ? 1 : 0;
  g.num_v_ = n;
  return g;
}

namespace {

// floor(n / d) for d > 0.
int floor_div(int n, int d) { return n >= 0 ? n / d : -((-n + d - 1) / d); }

}  // namespace

std::vector<AccelPiece> Grid::pieces(double lo, double hi) const {
  std::vector<AccelPiece> out;
  const int kv = spec_.dv_factor, ka = spec_.da_factor;
  const int j0 = static_cast<int>(std::floor(lo + 0.5)),
            j1 = static_cast<int>(std::floor(hi + 0.5));
  // The cells (m, a) of a piece from its midpoint q / 4 (exact): floor(q / (4 k) + 1/2).
  auto add = [&](int j, double a, double b, int q) {
    if (b < lo || a > hi) return;
    out.push_back({a, b, j, floor_div(q + 2 * kv, 4 * kv), floor_div(q + 2 * ka, 4 * ka)});
  };
  // Velocity edges kv (n - 1/2) and acceleration edges ka (n - 1/2) are half-integers (position
  // edges) for odd factors, integers (position cell midpoints) for even ones.
  auto edge_at = [](int j, int k) {
    return k % 2 == 0 && floor_div(j + k / 2, k) * k == j + k / 2;
  };
  for (int j = j0; j <= j1; ++j) {
    if (edge_at(j, kv) || edge_at(j, ka)) {
      add(j, j - 0.5, j, 4 * j - 1);
      add(j, j, j + 0.5, 4 * j + 1);
    } else {
      add(j, j - 0.5, j + 0.5, 4 * j);
    }
  }
  return out;
}

AccelPiece Grid::piece_of(double alpha) const {
  const auto cell = [](double x) { return static_cast<int>(std::floor(x + 0.5)); };
  return {alpha, alpha, cell(alpha), cell(alpha / spec_.dv_factor), cell(alpha / spec_.da_factor)};
}

}  // namespace hrisk::abstraction
