#include "sim/operators.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Geometry>

namespace hrisk::sim {

namespace {

/// A uniform on [0, 1) from the top 53 bits: the same on every platform (unlike
/// std::uniform_real_distribution).
double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

std::vector<Eigen::Vector2d> resample_path(const std::vector<Eigen::Vector2d>& points, double dt_in,
                                           double dt_out) {
  std::vector<Eigen::Vector2d> out;
  if (points.empty()) return out;
  const double end = dt_in * static_cast<double>(points.size() - 1);
  for (std::size_t k = 0;; ++k) {
    const double t = static_cast<double>(k) * dt_out;
    if (t > end + 1e-9 * dt_in) break;
    const double u = t / dt_in;
    const auto j = std::min(static_cast<std::size_t>(u), points.size() - 1);
    if (j + 1 >= points.size()) {
      out.push_back(points.back());
      continue;
    }
    const double f = u - static_cast<double>(j);
    out.push_back((1 - f) * points[j] + f * points[j + 1]);
  }
  return out;
}

double path_length(const std::vector<Eigen::Vector2d>& points) {
  double length = 0;
  for (std::size_t j = 1; j < points.size(); ++j) length += (points[j] - points[j - 1]).norm();
  return length;
}

std::vector<SourcePath> recorded_paths(const std::vector<abstraction::Track>& tracks, double dt_in,
                                       double dt, double min_length) {
  std::vector<SourcePath> out;
  for (const auto& track : tracks) {
    std::vector<Eigen::Vector2d> raw;
    raw.reserve(track.samples.size());
    for (const auto& s : track.samples) raw.emplace_back(s.x, s.y);
    auto points = resample_path(raw, dt_in, dt);
    if (points.size() < 3 || path_length(points) < min_length) continue;
    std::string name = track.file + "#" + track.id;
    if (track.segment > 0) name += "." + std::to_string(track.segment);
    out.push_back({std::move(name), std::move(points)});
  }
  return out;
}

std::vector<SourcePath> model_paths(const models::HumanMotionModel& model, double dt,
                                    std::size_t count, double duration, double start_speed,
                                    std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const auto steps = static_cast<std::size_t>(std::ceil(duration / model.dt()));
  std::vector<SourcePath> out;
  for (std::size_t n = 0; n < count; ++n) {
    models::HumanState start;
    start.v = Eigen::Vector2d(start_speed, 0);
    const auto states = model.simulate(start, steps, rng);
    std::vector<Eigen::Vector2d> raw;
    raw.reserve(states.size());
    for (const auto& s : states) raw.push_back(s.p);
    out.push_back({"model#" + std::to_string(n), resample_path(raw, model.dt(), dt)});
  }
  return out;
}

std::vector<Operator> schedule_operators(const std::vector<SourcePath>& paths,
                                         const workcell::Scenario& scenario, std::size_t steps,
                                         const OperatorOptions& options, std::uint64_t seed) {
  std::vector<Operator> out;
  if (paths.empty() || options.arrivals_per_hour <= 0) return out;
  std::mt19937_64 rng(seed);
  const double rate = options.arrivals_per_hour / 3600.0;  // per second
  const double day = static_cast<double>(steps) * scenario.dt;
  const auto& ws = scenario.workspace;
  const Eigen::Vector2d base = scenario.robot.base;
  double t = 0;
  for (;;) {
    t += -std::log1p(-uniform(rng)) / rate;
    if (t >= day) break;
    // A placement: a path, a rotation and an anchor; redrawn while the person would appear
    // closer to the base than min_entry_distance.
    const SourcePath* chosen = nullptr;
    std::vector<Eigen::Vector2d>::const_iterator first, last;
    std::vector<Eigen::Vector2d> placed;
    for (int attempt = 0; attempt < 100 && chosen == nullptr; ++attempt) {
      const SourcePath& path = paths[static_cast<std::size_t>(uniform(rng) * paths.size())];
      const double angle = 2 * std::numbers::pi * uniform(rng);
      // The anchor: uniform in the disc around the base, redrawn until inside the workspace.
      Eigen::Vector2d anchor = base;
      for (int tries = 0; tries < 100; ++tries) {
        const double r = options.approach_radius * std::sqrt(uniform(rng));
        const double phi = 2 * std::numbers::pi * uniform(rng);
        anchor = base + r * Eigen::Vector2d(std::cos(phi), std::sin(phi));
        if (ws.contains(anchor.x(), anchor.y())) break;
      }
      // The path's middle by arc length.
      const double half = path_length(path.points) / 2;
      std::size_t mid = 0;
      for (double walked = 0; mid + 1 < path.points.size(); ++mid) {
        walked += (path.points[mid + 1] - path.points[mid]).norm();
        if (walked >= half) break;
      }
      const Eigen::Rotation2Dd rotation(angle);
      placed.clear();
      placed.reserve(path.points.size());
      for (const auto& p : path.points)
        placed.push_back(anchor + rotation * (p - path.points[mid]));
      // The tracker sees the operator from the first to the last sample inside the workspace.
      auto inside = [&](const Eigen::Vector2d& p) { return ws.contains(p.x(), p.y()); };
      first = std::find_if(placed.cbegin(), placed.cend(), inside);
      if (first == placed.cend()) {
        if (options.min_entry_distance <= 0) break;  // as before: this arrival never shows
        continue;
      }
      if ((*first - base).norm() < options.min_entry_distance) continue;
      last = std::find_if(placed.crbegin(), placed.crend(), inside).base();
      chosen = &path;
    }
    if (chosen == nullptr) continue;
    const SourcePath& path = *chosen;
    Operator op;
    op.id = out.size();
    op.enter_step = static_cast<std::size_t>(std::ceil(t / scenario.dt));
    op.source = path.name;
    op.p.assign(first, last);
    if (op.p.size() < 2 || op.enter_step >= steps) continue;
    out.push_back(std::move(op));
  }
  return out;
}

}  // namespace hrisk::sim
