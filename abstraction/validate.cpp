#include "abstraction/validate.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <unordered_map>

namespace hrisk::abstraction {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool standing_cell(const Abstraction& a, const CellState& s) {
  return models::standing_cell(s.vx, s.vy, a.grid().dv(), a.rule().standing_speed);
}

}  // namespace

Interval wilson_interval(std::size_t k, std::size_t n, double z) {
  if (n == 0) return {0, 1};
  const double p = static_cast<double>(k) / n, z2 = z * z, nn = static_cast<double>(n);
  const double d = 1 + z2 / nn;
  const double c = (p + z2 / (2 * nn)) / d;
  const double h = z / d * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn));
  return {std::max(0.0, c - h), std::min(1.0, c + h)};
}

models::HumanState cell_centre_state(const Grid& g, const CellState& s, double heading) {
  models::HumanState h;
  h.p = {g.position_centre(s.px), g.position_centre(s.py)};
  h.v = {g.velocity_centre(s.vx), g.velocity_centre(s.vy)};
  h.a = {g.accel_centre(s.ax), g.accel_centre(s.ay)};
  h.heading = (s.vx == 0 && s.vy == 0) ? heading : std::atan2(h.v.y(), h.v.x());
  return h;
}

OneStepComparison compare_one_step(const Abstraction& a, const models::HumanMotionModel& model,
                                   const CellState& s, std::size_t samples, std::uint64_t seed,
                                   double z) {
  const Grid& g = a.grid();
  OneStepComparison out;
  out.state = s;
  out.samples = samples;
  out.z = z;
  auto t0 = Clock::now();
  const KernelView k = a.successors(s.vx, s.vy, s.ax, s.ay);
  const int kv = g.dv_factor();
  using Key = std::array<int, 6>;  // dpx, dpy, vx', vy', ax', ay'
  std::map<Key, double> dtmc;
  for (const Successor& n : k) {
    const CellState t = n.next({0, 0, s.vx, s.vy, 0, 0}, kv);  // position relative to s
    dtmc[{t.px, t.py, t.vx, t.vy, t.ax, t.ay}] = n.probability;
  }
  out.dtmc_truncation = k.truncation();
  out.dtmc_seconds = since(t0);

  t0 = Clock::now();
  const bool standing = standing_cell(a, s);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 2 * std::numbers::pi);
  models::HumanState start = cell_centre_state(g, s);
  std::map<Key, std::size_t> counts;
  std::size_t truncated = 0;
  for (std::size_t i = 0; i < samples; ++i) {
    if (standing) start.heading = unit(rng);
    const Eigen::Vector2d u = model.sample_u(start, rng);
    const models::HumanState n = model.step(start, u);
    // The successor the abstraction assigns to this acceleration (eq. 4 from the cell centre).
    const AccelPiece x = g.piece_of(n.a.x() / g.accel_unit());
    const AccelPiece y = g.piece_of(n.a.y() / g.accel_unit());
    const Key key{kv * s.vx + x.j, kv * s.vy + y.j, s.vx + x.m, s.vy + y.m, x.a, y.a};
    if (!g.has_accel(key[4], key[5]) || !g.has_velocity(key[2], key[3])) {
      ++truncated;
      continue;
    }
    if (g.velocity_cell(n.v.x()) != key[2] || g.velocity_cell(n.v.y()) != key[3] ||
        g.accel_cell(n.a.x()) != key[4] || g.accel_cell(n.a.y()) != key[5] ||
        g.position_cell(n.p.x()) != s.px + key[0] || g.position_cell(n.p.y()) != s.py + key[1])
      ++out.inconsistent;
    ++counts[key];
  }
  out.mc_seconds = since(t0);
  out.mc_truncation = samples ? static_cast<double>(truncated) / samples : 0;

  std::map<Key, SuccessorComparison> rows;
  auto row = [](const Key& c) {
    SuccessorComparison r;
    r.dpx = c[0], r.dpy = c[1], r.vx = c[2], r.vy = c[3], r.ax = c[4], r.ay = c[5];
    return r;
  };
  for (auto [cell, p] : dtmc) {
    rows[cell] = row(cell);
    rows[cell].dtmc = p;
  }
  for (auto [cell, c] : counts) {
    auto it = rows.try_emplace(cell, row(cell)).first;
    it->second.mc = static_cast<double>(c) / samples;
  }
  for (auto& [cell, r] : rows) {
    const auto it = counts.find(cell);
    r.mc_interval = wilson_interval(it == counts.end() ? 0 : it->second, samples, z);
    out.max_abs_error = std::max(out.max_abs_error, std::abs(r.dtmc - r.mc));
    if (r.dtmc < r.mc_interval.low || r.dtmc > r.mc_interval.high) ++out.outside_interval;
    out.rows.push_back(r);
  }
  std::stable_sort(out.rows.begin(), out.rows.end(),
                   [](const auto& x, const auto& y) { return x.dtmc > y.dtmc; });
  return out;
}

RegionProbability region_probability(const Abstraction& a, const CellState& init, std::size_t steps,
                                     const Box& region) {
  const auto t0 = Clock::now();
  const Grid& g = a.grid();
  const int kv = g.dv_factor();
  RegionProbability out;
  std::unordered_map<CellState, double, models::CellStateHash> cur, next;
  cur[init] = 1.0;
  std::unordered_map<CellState, char, models::CellStateHash> seen;
  for (std::size_t t = 0;; ++t) {
    // Absorb what is in the region at step t.
    for (auto it = cur.begin(); it != cur.end();) {
      seen.emplace(it->first, 0);
      if (region.contains(g.position_centre(it->first.px), g.position_centre(it->first.py))) {
        out.probability += it->second;
        it = cur.erase(it);
      } else {
        ++it;
      }
    }
    if (t == steps) break;
    next.clear();
    for (const auto& [s, p] : cur) {
      if (!a.has_kernel(s.vx, s.vy, s.ax, s.ay)) {
        out.unexpanded += p;
        continue;
      }
      const KernelView k = a.successors(s.vx, s.vy, s.ax, s.ay);
      out.truncation += p * k.truncation();
      const int px = s.px + kv * s.vx, py = s.py + kv * s.vy;
      if (t + 1 == steps) {
        // The last step needs positions only: absorb directly, without building the states.
        double in = 0;
        for (const Successor& n : k)
          if (region.contains(g.position_centre(px + n.jx), g.position_centre(py + n.jy)))
            in += n.probability;
        out.probability += p * in;
        out.states += k.size();
        continue;
      }
      for (const Successor& n : k)
        next[{px + n.jx, py + n.jy, s.vx + n.mx, s.vy + n.my, n.ax, n.ay}] += p * n.probability;
    }
    if (t + 1 == steps) break;
    std::swap(cur, next);
  }
  out.truncation += out.unexpanded;
  out.states += seen.size();
  out.seconds = since(t0);
  return out;
}

MonteCarloProbability region_probability_mc(const models::HumanMotionModel& model,
                                            const models::HumanState& start, std::size_t steps,
                                            const Box& region, std::size_t samples,
                                            std::uint64_t seed, bool random_heading, double z) {
  const auto t0 = Clock::now();
  MonteCarloProbability out;
  out.samples = samples;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 2 * std::numbers::pi);
  const bool standing = model.is_standing(start.v.norm());
  std::size_t hits = 0;
  for (std::size_t i = 0; i < samples; ++i) {
    models::HumanState s = start;
    if (standing && random_heading) s.heading = unit(rng);
    bool hit = region.contains(s.p.x(), s.p.y());
    for (std::size_t t = 0; t < steps && !hit; ++t) {
      s = model.step(s, model.sample_u(s, rng));
      hit = region.contains(s.p.x(), s.p.y());
    }
    hits += hit ? 1 : 0;
  }
  out.probability = samples ? static_cast<double>(hits) / samples : 0;
  out.interval = wilson_interval(hits, samples, z);
  out.seconds = since(t0);
  return out;
}

std::vector<GridStudyRow> grid_study(const models::HumanMotionParameters& model, double dt,
                                     double max_speed, const std::vector<double>& dxs,
                                     const models::HumanState& start, std::size_t steps,
                                     const Box& region, const KernelOptions& options, int dv_factor,
                                     int da_factor) {
  std::vector<GridStudyRow> rows;
  double reach_accel = 0;
  for (const auto& m : model.pdfs)
    reach_accel = std::max(reach_accel, std::hypot(std::max(-m.a_par.lower(), m.a_par.upper()),
                                                   std::max(-m.a_perp.lower(), m.a_perp.upper())));
  for (double dx : dxs) {
    std::string err;
    const auto grid = Grid::make({dx, dt, max_speed, reach_accel, dv_factor, da_factor}, err);
    if (!grid) continue;
    GridStudyRow row;
    row.dx = dx;
    row.initial = {
        grid->position_cell(start.p.x()),
        grid->position_cell(start.p.y()),
        grid->velocity_cell(start.v.x()),
        grid->velocity_cell(start.v.y()),
        std::clamp(grid->accel_cell(start.a.x()), -grid->accel_radius(), grid->accel_radius()),
        std::clamp(grid->accel_cell(start.a.y()), -grid->accel_radius(), grid->accel_radius())};
    KernelOptions o = options;
    o.velocities.clear();
    // Velocity cells change by at most reach_accel / (kv dx/dt^2) + 1 per step.
    const int reach =
        static_cast<int>(steps > 0 ? (steps - 1) : 0) *
        (static_cast<int>(std::ceil(reach_accel / (dv_factor * grid->accel_unit()))) + 1);
    const int nv = grid->velocity_radius();
    for (int x = -nv; x <= nv; ++x)
      for (int y = -nv; y <= nv; ++y) {
        const int ddx = x - row.initial.vx, ddy = y - row.initial.vy;
        if (ddx * ddx + ddy * ddy <= reach * reach && grid->has_velocity(x, y))
          o.velocities.emplace_back(x, y);
      }
    if (o.velocities.empty()) o.velocities.emplace_back(row.initial.vx, row.initial.vy);
    BuildStats st;
    const Abstraction a = Abstraction::build(*grid, model, o, &st);
    row.kernels = st.kernels;
    row.build_seconds = st.seconds;
    if (grid->has_velocity(row.initial.vx, row.initial.vy))
      row.dtmc = region_probability(a, row.initial, steps, region);
    rows.push_back(row);
  }
  return rows;
}

}  // namespace hrisk::abstraction
