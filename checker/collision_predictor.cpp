// The collision fast path: forward propagation with absorbing bad/safe states and a two-sided
// early exit (the paper's Section V, "bounded reachability with early exit"), over the
// translation-invariant kernel of the abstraction.
#include "checker/collision_predictor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace hrisk::checker {

namespace {

/// A state of the propagation: position and velocity cells and the class of the acceleration
/// (equal (P, V, class) evolve alike, so they are merged).
struct Key {
  int px, py, vx, vy;
  std::uint32_t cls;
};

/// Keys packed into 64 bits for sorting and merging: 16 bits per position coordinate, 8 per
/// velocity coordinate (biased), 16 for the class. The ranges are checked.
std::uint64_t pack(const Key& s) {
  auto field = [](long long v, long long bias, long long max) {
    if (v + bias < 0 || v + bias > max)
      throw std::out_of_range(
          "cell state outside the packable range (|P| < 32768 cells, |V| < 128, class < 65535)");
    return static_cast<std::uint64_t>(v + bias);
  };
  const long long cls = s.cls == models::CellTransitions::no_class ? 0xffff : s.cls;
  return field(s.px, 32768, 65535) << 48 | field(s.py, 32768, 65535) << 32 |
         field(s.vx, 128, 255) << 24 | field(s.vy, 128, 255) << 16 | field(cls, 0, 0xffff);
}

Key unpack(std::uint64_t k) {
  auto f = [&](int shift, int bits, int bias) {
    return static_cast<int>((k >> shift) & ((1ull << bits) - 1)) - bias;
  };
  const auto cls = static_cast<std::uint32_t>(k & 0xffff);
  return {f(48, 16, 32768), f(32, 16, 32768), f(24, 8, 128), f(16, 8, 128),
          cls == 0xffff ? models::CellTransitions::no_class : cls};
}

using Mass = std::vector<std::pair<std::uint64_t, double>>;

/// Sorts by state and adds up the mass of equal states.
void merge(Mass& mass) {
  std::sort(mass.begin(), mass.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::size_t out = 0;
  for (std::size_t i = 0; i < mass.size(); ++i) {
    if (out > 0 && mass[out - 1].first == mass[i].first)
      mass[out - 1].second += mass[i].second;
    else
      mass[out++] = mass[i];
  }
  mass.resize(out);
}

bool box_meets(const models::CellSet& cells, int x0, int y0, int x1, int y1) {
  if (cells.empty()) return false;
  const int r0 = std::max(y0, cells.row_min()), r1 = std::min(y1, cells.row_max());
  for (int j = r0; j <= r1; ++j)
    for (const auto& iv : cells.row(j))
      if (iv.lo <= x1 && iv.hi >= x0) return true;
  return false;
}

}  // namespace

models::CellState cell_state_of(const models::CellTransitions& t, double x, double y, double vx,
                                double vy, double ax, double ay) {
  const double dx = t.dx(), dv = t.dv(), da = t.da();
  auto centred = [](double v, double d) { return static_cast<int>(std::floor(v / d + 0.5)); };
  return {static_cast<int>(std::floor(x / dx)),
          static_cast<int>(std::floor(y / dx)),
          centred(vx, dv),
          centred(vy, dv),
          centred(ax, da),
          centred(ay, da)};
}

CollisionPredictor::CollisionPredictor(const models::CellTransitions& transitions,
                                       const models::PlanarRobot& robot, const models::Plan& plan,
                                       PredictorOptions options)
    : transitions_(transitions), robot_(robot), plan_(plan), options_(options) {}

Prediction CollisionPredictor::predict(const models::CellState& start, double t0) const {
  return predict(std::vector<std::pair<models::CellState, double>>{{start, 1.0}}, t0);
}

Prediction CollisionPredictor::predict(
    const std::vector<std::pair<models::CellState, double>>& start, double t0) const {
  const std::size_t m = options_.steps;
  const double dx = transitions_.dx(), dt = transitions_.dt(), dv = transitions_.dv();
  // The robot at every step of the horizon, as models::RobotEnvironment sees it.
  std::vector<models::CellSet> occupied(m + 1);
  std::vector<models::JointState> pose(m + 1);
  std::vector<models::JointRates> rates(m + 1);
  for (std::size_t k = 0; k <= m; ++k) {
    const double t = t0 + static_cast<double>(k) * dt;
    pose[k] = plan_.pose(t);
    rates[k] = plan_.velocity(t);
    occupied[k] = options_.swept ? models::swept_occupancy(robot_, plan_, t, t + dt, dx,
                                                           options_.sweep_tolerance)
                                 : models::occupancy(robot_, pose[k], dx);
  }
  // The link direction of each step, computed once (the hot loop below would otherwise call
  // sin and cos for every successor). The arithmetic is models::PlanarRobot's
  // nearest_fraction and point_velocity, operation for operation, so that the atoms agree
  // bit for bit with models::RobotEnvironment's.
  std::vector<Eigen::Vector2d> unit(m + 1), normal(m + 1);
  for (std::size_t k = 0; k <= m; ++k) {
    unit[k] = Eigen::Vector2d(std::cos(pose[k].theta), std::sin(pose[k].theta));
    normal[k] = Eigen::Vector2d(-unit[k].y(), unit[k].x());
  }
  const Eigen::Vector2d base = robot_.geometry().base;
  auto is_bad = [&](int px, int py, int vx, int vy, std::size_t k) {
    if (!occupied[k].contains(px, py)) return false;
    const Eigen::Vector2d p((px + 0.5) * dx, (py + 0.5) * dx);
    const auto& q = pose[k];
    const double lambda = q.rho <= 0 ? 0.0 : std::clamp((p - base).dot(unit[k]) / q.rho, 0.0, 1.0);
    const Eigen::Vector2d v_robot =
        lambda * (rates[k].rho * unit[k] + q.rho * rates[k].theta * normal[k]);
    return (Eigen::Vector2d(vx * dv, vy * dv) - v_robot).norm() > options_.relspeed_threshold;
  };
  auto is_safe = [&](const Key& s, std::size_t k) {
    if (k == m) return true;  // not bad at the horizon: no step left to go wrong
    if (!options_.safe_absorption || s.cls == models::CellTransitions::no_class) return false;
    const auto box = transitions_.reachable(s.vx, s.vy, s.cls, static_cast<int>(m - k));
    for (std::size_t j = k + 1; j <= m; ++j)
      if (box_meets(occupied[j], s.px + box.x0, s.py + box.y0, s.px + box.x1, s.py + box.y1))
        return false;
    return true;
  };

  Prediction out;
  const double theta = options_.halt_threshold;
  Mass mass, next;
  for (const auto& [s, w] : start)
    mass.emplace_back(pack({s.px, s.py, s.vx, s.vy, transitions_.class_of(s.vx, s.vy, s.ax, s.ay)}),
                      w);
  merge(mass);
  for (std::size_t k = 0;; ++k) {
    out.states_touched += mass.size();
    double undecided = 0;
    std::size_t kept = 0;
    for (const auto& [key, w] : mass) {
      const auto s = unpack(key);
      if (is_bad(s.px, s.py, s.vx, s.vy, k))
        out.bad += w;
      else if (is_safe(s, k))
        out.safe += w;
      else {
        undecided += w;
        mass[kept++] = {key, w};
      }
    }
    mass.resize(kept);
    out.undecided = undecided;
    out.steps_run = k;
    // Both bounds only move towards each other: bad + truncation grows, the upper bound
    // shrinks. So the verdict is known as soon as both fall on one side of the threshold.
    if (out.bad + out.truncation >= theta) {
      out.halt = true;
      out.decided_by = "threshold reached";
      if (options_.early_exit || mass.empty() || k == m) break;
    } else if (out.upper() < theta) {
      out.halt = false;
      out.decided_by = "cannot reach threshold";
      if (options_.early_exit || mass.empty() || k == m) break;
    }
    if (mass.empty() || k == m) {
      out.halt = out.bad + out.truncation >= theta;
      out.decided_by = "horizon";
      break;
    }
    // Successors that are bad or safe at step k + 1 are absorbed at once (the classification
    // is per state, so doing it before merging changes nothing but the order of the sums);
    // only the undecided ones are merged, and the verdict may be known before all are done.
    // At the last step every successor is bad or safe (positions and velocities decide), so
    // the states of step m are never built.
    next.clear();
    double remaining = undecided, pending = 0;
    bool decided = false;
    for (const auto& [key, w] : mass) {
      const auto s = unpack(key);
      double eps = 0;
      const auto succ = transitions_.successors(s.vx, s.vy, s.cls, eps);
      out.truncation += w * eps;
      for (const auto& a : succ) {
        const Key t{s.px + a.dpx, s.py + a.dpy, a.vx, a.vy, a.next_class};
        const double mass_t = w * a.probability;
        if (is_bad(t.px, t.py, t.vx, t.vy, k + 1))
          out.bad += mass_t;
        else if (is_safe(t, k + 1))
          out.safe += mass_t;
        else {
          next.emplace_back(pack(t), mass_t);
          pending += mass_t;
        }
      }
      if (k + 1 == m) out.states_touched += succ.size();
      remaining -= w;
      if (options_.early_exit && (out.bad + out.truncation >= theta ||
                                  out.bad + out.truncation + remaining + pending < theta)) {
        decided = true;
        break;
      }
    }
    if (decided) {
      // Rounding in the running difference must not leave a phantom undecided mass.
      out.undecided = remaining + pending > 1e-15 * undecided ? remaining + pending : 0;
      out.steps_run = k + 1;
      out.halt = out.bad + out.truncation >= theta;
      out.decided_by = out.halt ? "threshold reached" : "cannot reach threshold";
      out.states_touched += next.size();
      break;
    }
    merge(next);
    std::swap(mass, next);
  }
  // At the horizon every state left is safe (is_safe), so undecided mass remains only when the
  // verdict was known earlier.
  out.stopped_early = out.undecided > 0;
  return out;
}

}  // namespace hrisk::checker
