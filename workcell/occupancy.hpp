#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "workcell/robot.hpp"
#include "workcell/robot_motion.hpp"
#include "workcell/task_program.hpp"

namespace hrisk::workcell {

/// A floor cell. Convention (shared with the abstraction): cell (i, j) covers
/// [i·Δx, (i+1)·Δx) × [j·Δx, (j+1)·Δx); its centre is ((i+½)Δx, (j+½)Δx).
struct Cell {
  int i = 0;
  int j = 0;
  friend bool operator==(const Cell&, const Cell&) = default;
};

/// The cell containing the point (x, y): (⌊x/Δx⌋, ⌊y/Δx⌋).
Cell cell_of(double x, double y, double dx);
Eigen::Vector2d cell_centre(const Cell& cell, double dx);

/// Columns lo..hi (inclusive) of one row.
struct CellInterval {
  int lo = 0;
  int hi = -1;
};

/// A set of cells as sorted, disjoint, non-adjacent column intervals per row.
class CellSet {
 public:
  CellSet() = default;
  /// From intervals of rows row_min, row_min + 1, …, in any order, overlapping or not.
  static CellSet from_rows(int row_min, std::vector<std::vector<CellInterval>> rows);

  bool empty() const { return intervals_.empty(); }
  /// Number of cells.
  std::size_t size() const;
  /// First and last row holding cells (meaningless when empty).
  int row_min() const { return row_min_; }
  int row_max() const { return row_min_ + static_cast<int>(offsets_.size()) - 2; }
  /// The intervals of row j (empty outside [row_min, row_max]).
  std::span<const CellInterval> row(int j) const {
    if (offsets_.empty() || j < row_min_ || j > row_max()) return {};
    const auto r = static_cast<std::size_t>(j - row_min_);
    return {intervals_.data() + offsets_[r], intervals_.data() + offsets_[r + 1]};
  }
  bool contains(int i, int j) const {
    // Rows hold one or a few intervals: a linear scan beats a binary search.
    for (const auto& iv : row(j)) {
      if (i < iv.lo) return false;
      if (i <= iv.hi) return true;
    }
    return false;
  }
  bool contains(const Cell& c) const { return contains(c.i, c.j); }
  std::vector<Cell> cells() const;
  CellSet united(const CellSet& other) const;

 private:
  int row_min_ = 0;
  std::vector<std::uint32_t> offsets_;  // row r: intervals_[offsets_[r] .. offsets_[r+1])
  std::vector<CellInterval> intervals_;
};

/// Every cell whose closed square meets the capsule {p : dist(p, [a, b]) ≤ radius}, and no
/// other (exact up to a 1e-9 m guard against rounding). A scanline over rows: the capsule is
/// convex, so each row is one interval, bounded by the end disks and the two side segments.
CellSet capsule_cells(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double radius, double dx);

/// The cells covered by the robot's link at pose q, inflated by the link's half width and the
/// human radius (PlanarRobot::inflation()).
CellSet occupancy(const PlanarRobot& robot, const JointState& q, double dx);

/// The cells covered by the inflated link at some time of [t0, t1] (plan time). Conservative:
/// poses are sampled so that no link point moves more than `tolerance` between samples (by
/// Plan::max_point_speed); covered as swept_cells does. tolerance ≤ 0: Δx/4.
CellSet swept_occupancy(const PlanarRobot& robot, const Plan& plan, double t0, double t1, double dx,
                        double tolerance = 0);

/// What the robot covers during one step: `occupied`, the cells the inflated link covers, and
/// `moving` ⊆ occupied, the cells covered by the inflated part of the link that moves faster
/// than a speed threshold (the link point at fraction λ moves at λ·S, S the tip's speed, so
/// that part is the sub-segment λ > threshold/S: a person there is touched by a link point
/// faster than the threshold). A contact in `moving` is one that halting can prevent.
struct StepCells {
  CellSet occupied;
  CellSet moving;
};

/// The cells of the inflated link at time τ of `motion` (an instant).
StepCells instant_cells(const PlanarRobot& robot, const RobotMotion& motion, double tau, double dx,
                        double speed_threshold);

/// The cells covered at some time of [τ0, τ1] of `motion`, sampled and inflated as
/// swept_occupancy is (the same sets for the plan). `moving` is judged at the sample instants,
/// which are at most `tolerance` of link travel apart: between samples the speed of a point
/// is not bounded, only its place.
StepCells swept_cells(const PlanarRobot& robot, const RobotMotion& motion, double tau0, double tau1,
                      double dx, double tolerance, double speed_threshold);

/// The person's motion inside a step (docs/prediction.md, "Inside a step"). A state at step
/// k ≥ 1 with the person in cell P at velocity cell V (centre v) came along the chord from
/// p(k) − vΔt to p(k), the finite difference that defines V. The continuous path is within
/// half_width (per axis) + deviation of the thin segment from c(P) − v_c·Δt to c(P) (c the
/// cell centre, v_c the velocity cell's centre): half a position cell, half a velocity cell ×
/// Δt, and the largest distance from the chord that an acceleration bounded by a_max allows over
/// Δt (a_max·Δt²/8). InStepWidening says how far, in cells, a robot cell may then lie from a
/// cell of the thin segment.
struct InStepWidening {
  double half_width = 0;  ///< m per axis: Δx/2 + Δv·Δt/2
  double deviation = 0;   ///< m: a_max·Δt²/8
  /// Cells (Chebyshev): a path point within half_width + deviation per axis of a point of a
  /// cell C lies in a closed cell square at most 1 + ⌊(half_width + deviation)/Δx⌋ from C.
  int cells = 0;
};
/// The widening for a grid Δx, velocity cells Δv, step Δt and acceleration bound a_max.
InStepWidening in_step_widening(double dx, double dv, double dt, double max_acceleration);

/// The thin segment of a state in cell `cell` with velocity `v` (m/s, the velocity cell's
/// centre): from c(cell) − vΔt to c(cell). One function for both paths (the same arithmetic).
std::pair<Eigen::Vector2d, Eigen::Vector2d> in_step_segment(const Cell& cell,
                                                            const Eigen::Vector2d& v, double dt,
                                                            double dx);

/// The cells at Chebyshev distance ≤ g (cells) from `cells` (g ≥ 0).
CellSet dilated(const CellSet& cells, int g);

/// Whether some cell of `cells` has a closed square that meets the segment [a, b] (with the
/// 1e-9 m guard of capsule_cells).
bool segment_meets(const CellSet& cells, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                   double dx);

/// One row of the cells a segment may meet: row j, columns [lo, hi] (empty when lo > hi).
struct SegmentRow {
  int j = 0;
  int lo = 0;
  int hi = -1;
  friend bool operator==(const SegmentRow&, const SegmentRow&) = default;
};

/// The rows and columns segment_meets tests for the segment [a, b], with its 1e-9 m guard
/// replaced by `guard`: with the default, segment_meets(cells, a, b, dx) is whether some cell
/// of `cells` lies in one of them (the same arithmetic). Lets a caller test one segment against
/// many cell sets, or (translated by whole cells) many segments of one shape.
std::vector<SegmentRow> segment_rows(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double dx,
                                     double guard = 1e-9);

}  // namespace hrisk::workcell
