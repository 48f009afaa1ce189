#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "models/cell_transitions.hpp"

namespace hrisk::abstraction {

/// What a grid is made from: the position cell size, the time step and the bounds.
struct GridSpec {
  double dx = 0.05;        ///< m; position cells are dx x dx
  double dt = 0.33;        ///< s
  double max_speed = 2.5;  ///< m/s: velocity cells with |centre| <= max_speed
  double max_accel = 0.0;  ///< m/s^2: acceleration cells cover [-max_accel, max_accel]^2
  int dv_factor = 1;       ///< velocity cells are dv_factor dx/dt wide (1: the paper's grid)
  int da_factor = 1;       ///< acceleration cells are da_factor dx/dt^2 wide (1: the paper's)
};

/// Largest accepted dv_factor and da_factor (the kernel stores offsets within a cell in 8 bits).
inline constexpr int kMaxGridFactor = 64;

/// The successor cells of one next acceleration, per axis, in units of dx/dt^2 (docs/
/// abstraction.md, "Coarse velocity and acceleration grids"): for alpha in [lo, hi) the position
/// moves into P + kv V + j, the velocity into V + m and the acceleration into A'.
struct AccelPiece {
  double lo = 0, hi = 0;  ///< dx/dt^2
  int j = 0, m = 0, a = 0;
};

/// The cell grid of the abstraction (docs/abstraction.md, "Grid conventions"):
/// position cell (i, j) covers [i dx, (i+1) dx) x [j dx, (j+1) dx), centre ((i+1/2) dx, ...);
/// velocity cell k covers [(k-1/2) dv, (k+1/2) dv), centre k dv, with dv = dx/dt; acceleration
/// cell k likewise with da = dx/dt^2. In these units eq. 4 is exact on integers: from
/// (P, V, A) with next acceleration cell A' the successor is (P + V + A', V + A', A').
/// Coarse grids have dv = kv dx/dt and da = ka dx/dt^2 (integers kv, ka >= 1): from (P, V, A)
/// a next acceleration alpha dx/dt^2 leads to (P + kv V + j, V + m, A'), see pieces().
class Grid {
 public:
  /// Checks the spec (dx > 0, dt > 0, finite, max_speed >= 0, max_accel > 0, factors in
  /// [1, kMaxGridFactor], index ranges fitting int16); on error returns nothing and sets `error`.
  static std::optional<Grid> make(const GridSpec& spec, std::string& error);

  const GridSpec& spec() const { return spec_; }
  double dx() const { return spec_.dx; }
  double dt() const { return spec_.dt; }
  double dv() const { return dv_; }
  double da() const { return da_; }
  int dv_factor() const { return spec_.dv_factor; }
  int da_factor() const { return spec_.da_factor; }
  /// Whether dv = dx/dt and da = dx/dt^2 (the paper's grid: dp = V' = V + A').
  bool aligned() const { return spec_.dv_factor == 1 && spec_.da_factor == 1; }
  /// dx/dt^2, the unit of the pieces: the acceleration that moves the position by one cell.
  double accel_unit() const { return unit_; }
  /// The pieces, in increasing order, of the common refinement of the position, velocity and
  /// acceleration partitions of the acceleration axis that meet [lo, hi] (units of dx/dt^2):
  /// every position cell [j - 1/2, j + 1/2), split at j when j is a velocity or acceleration
  /// cell edge (even factors). On the aligned grid piece j is [j - 1/2, j + 1/2) with m = a = j.
  std::vector<AccelPiece> pieces(double lo, double hi) const;
  /// The piece indices (j, m, a) of the acceleration alpha (units of dx/dt^2).
  AccelPiece piece_of(double alpha) const;
  /// A bound on the position cells moved per step: |kv V + j| <= max_step_cells().
  int max_step_cells() const {
    return spec_.dv_factor * nv_ + spec_.da_factor * na_ + spec_.da_factor / 2;
  }

  /// Velocity cells are the integer V with |V| dv <= max_speed: |Vx|, |Vy| <= velocity_radius().
  int velocity_radius() const { return nv_; }
  /// Acceleration cells are |Ax|, |Ay| <= accel_radius().
  int accel_radius() const { return na_; }

  bool has_velocity(int vx, int vy) const {
    return std::abs(vx) <= nv_ && std::abs(vy) <= nv_ &&
           static_cast<std::int64_t>(vx) * vx + static_cast<std::int64_t>(vy) * vy <= v2_max_;
  }
  bool has_accel(int ax, int ay) const { return std::abs(ax) <= na_ && std::abs(ay) <= na_; }
  /// Number of velocity cells and of acceleration cells.
  std::size_t num_velocities() const { return num_v_; }
  std::size_t num_accels() const { return static_cast<std::size_t>(2 * na_ + 1) * (2 * na_ + 1); }

  double position_centre(int i) const { return (i + 0.5) * spec_.dx; }
  double velocity_centre(int k) const { return k * dv_; }
  double accel_centre(int k) const { return k * da_; }
  int position_cell(double x) const { return static_cast<int>(std::floor(x / spec_.dx)); }
  int velocity_cell(double v) const { return static_cast<int>(std::floor(v / dv_ + 0.5)); }
  int accel_cell(double a) const { return static_cast<int>(std::floor(a / da_ + 0.5)); }

 private:
  GridSpec spec_;
  double dv_ = 0, da_ = 0, unit_ = 0;
  int nv_ = 0, na_ = 0;
  std::int64_t v2_max_ = 0;
  std::size_t num_v_ = 0;
};

/// A cell state of the abstraction: position, velocity and acceleration cell indices (the one
/// type, models::CellState, which the collision predictor takes too).
using models::CellState;

}  // namespace hrisk::abstraction
