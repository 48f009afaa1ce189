#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "abstraction/trajectory.hpp"
#include "models/human_motion.hpp"
#include "workcell/scenario.hpp"

namespace hrisk::sim {

/// A walking path sampled every `dt` seconds, before it is placed in the cell (recorded or
/// simulated).
struct SourcePath {
  std::string name;  ///< "file#id" of a recorded track, "model#n" of a simulated one
  std::vector<Eigen::Vector2d> points;
};

/// Resamples positions taken every `dt_in` s to the step `dt_out` s by linear interpolation
/// between neighbouring samples, starting at the first sample and ending at the last sample
/// time reachable on the new grid. Coarser steps smooth the finite-difference velocities;
/// finer steps make them piecewise constant.
std::vector<Eigen::Vector2d> resample_path(const std::vector<Eigen::Vector2d>& points, double dt_in,
                                           double dt_out);

/// Length (m) of the polyline.
double path_length(const std::vector<Eigen::Vector2d>& points);

/// Recorded tracks (e.g. ETH/UCY), resampled from `dt_in` to `dt`, keeping those at least
/// `min_length` m long.
std::vector<SourcePath> recorded_paths(const std::vector<abstraction::Track>& tracks, double dt_in,
                                       double dt, double min_length);

/// `count` paths simulated from the motion model (at its own Δt, then resampled to `dt`): each
/// starts at the origin walking along +x at `start_speed` and lasts `duration` s.
std::vector<SourcePath> model_paths(const models::HumanMotionModel& model, double dt,
                                    std::size_t count, double duration, double start_speed,
                                    std::uint64_t seed);

/// One operator's true trajectory in the cell: sample j is the position at wall-clock time
/// (enter_step + j)·Δt; between samples the person walks the straight segment at constant
/// velocity (the trajectory is piecewise linear).
struct Operator {
  std::size_t id = 0;
  std::size_t enter_step = 0;
  std::string source;
  std::vector<Eigen::Vector2d> p;
  std::size_t leave_step() const { return enter_step + p.size() - 1; }
};

/// How operators come into the cell.
struct OperatorOptions {
  double arrivals_per_hour = 30;  ///< rate of the Poisson process of entries
  /// The middle (by arc length) of each path is placed uniformly in the disc of this radius
  /// around the robot's base (inside the workspace), the path rotated uniformly: paths pass
  /// near the robot, and those anchored inside its reach cross its working area.
  double approach_radius = 1.8;  ///< m
  /// m: the first tracked sample must be at least this far from the robot's base, so that a
  /// person walks into the tracker's view instead of appearing next to the arm (a recorded
  /// track may start anywhere in its scene). Placements are redrawn (path, rotation, anchor)
  /// up to 100 times; an arrival that finds none is dropped. 0: any start.
  double min_entry_distance = 0;
};

/// The operators of a day of `steps` steps of `dt`: entry times from a seeded Poisson process
/// (rounded up to the step grid), each on a path drawn uniformly from `paths`, rotated and
/// translated as OperatorOptions says, and cut to the part between its first and last sample
/// inside the workspace (the tracker's field of view). Operators whose path never enters the
/// workspace are dropped. Deterministic: std::mt19937_64 seeded with `seed`, 53-bit uniforms.
std::vector<Operator> schedule_operators(const std::vector<SourcePath>& paths,
                                         const workcell::Scenario& scenario, std::size_t steps,
                                         const OperatorOptions& options, std::uint64_t seed);

}  // namespace hrisk::sim
