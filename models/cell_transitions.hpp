#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

namespace hrisk::models {

/// A state of the discrete human-motion abstraction in integer cell units
/// (docs/abstraction.md): position cell P, velocity cell V, acceleration cell A.
struct CellState {
  int px = 0, py = 0, vx = 0, vy = 0, ax = 0, ay = 0;
  friend bool operator==(const CellState&, const CellState&) = default;
};

/// A hash of cell states for unordered containers (FNV-1a over the six indices).
struct CellStateHash {
  std::size_t operator()(const CellState& s) const {
    std::uint64_t h = 0xcbf29ce484222325ULL;
    for (int v : {s.px, s.py, s.vx, s.vy, s.ax, s.ay})
      h = (h ^ static_cast<std::uint32_t>(v)) * 0x100000001b3ULL;
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

/// The speed of velocity cell V, |V| dv (m/s). The square root of the exact integer sum
/// V_x^2 + V_y^2 is correctly rounded (std::hypot is not always: one ulp off for ~0.6% of
/// cells), so every user classes a cell alike.
inline double cell_speed(int vx, int vy, double dv) {
  return std::sqrt(static_cast<double>(vx) * vx + static_cast<double>(vy) * vy) * dv;
}

/// The one "standing still" rule on cells: V = 0, or |V| dv below the motion model's standing
/// speed (its "standing" class, whose heading is undefined; HumanMotionModel::is_standing is
/// the same rule on a continuous speed).
inline bool standing_cell(int vx, int vy, double dv, double standing_speed) {
  return (vx == 0 && vy == 0) || cell_speed(vx, vy, dv) < standing_speed;
}

/// One successor of a cell class: from (P, V, A) it leads to (P + dp, V', A') with the class
/// `next_class` and the probability. On the paper's aligned grids (dv = dx/dt, da = dx/dt^2)
/// dp = V' = V + A'; on coarser velocity or acceleration grids one A' can lead to several
/// (dp, V'), each its own successor.
struct CellSuccessor {
  std::int16_t dpx = 0, dpy = 0;  ///< position offset, cells
  std::int16_t vx = 0, vy = 0;    ///< next velocity cell V'
  std::int16_t ax = 0, ay = 0;    ///< next acceleration cell A'
  std::uint32_t next_class = 0;
  double probability = 0;
};

/// Inclusive position-cell offsets [x0, x1] x [y0, y1].
struct CellOffsetBox {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool contains(int dx, int dy) const { return dx >= x0 && dx <= x1 && dy >= y0 && dy <= y1; }
  friend bool operator==(const CellOffsetBox&, const CellOffsetBox&) = default;
};

/// The on-the-fly DTMC view of a translation-invariant cell abstraction: what the checker's
/// collision predictor needs, implemented by abstraction/ (which models and checker never see).
///
/// The successor distribution of (P, V, A) depends on A only through a *class* (the motion
/// model's conditioning bin), so states with equal (P, V, class) evolve alike and can be
/// merged. Implementations are immutable and thread-safe.
class CellTransitions {
 public:
  static constexpr std::uint32_t no_class = 0xffffffffu;

  virtual ~CellTransitions() = default;
  virtual double dx() const = 0;  ///< m, position cell side
  virtual double dt() const = 0;  ///< s
  /// The velocity of velocity cell V is V dv (m/s); dx / dt on the paper's aligned grid.
  virtual double dv() const { return dx() / dt(); }
  /// The acceleration of acceleration cell A is A da (m/s^2); dx / dt^2 on the aligned grid.
  virtual double da() const { return dx() / (dt() * dt()); }
  /// Velocity cells lie within |Vx|, |Vy| <= velocity_radius(); classes are < num_classes().
  /// (For tables a user builds over every (V, class).)
  virtual int velocity_radius() const = 0;
  virtual std::uint32_t num_classes() const = 0;
  /// The class of (V, A), or no_class when V lies outside the abstraction (accelerations
  /// beyond its range belong to the class of the nearest edge: the conditioning bins are
  /// open-ended).
  virtual std::uint32_t class_of(int vx, int vy, int ax, int ay) const = 0;
  /// The successors of (V, class) and the class's truncation mass epsilon = 1 - the sum of
  /// their probabilities (all of it when the class is not in the abstraction: empty span).
  virtual std::span<const CellSuccessor> successors(int vx, int vy, std::uint32_t cls,
                                                    double& truncation) const = 0;
  /// The position offsets reachable from (V, class) within r steps (bounding box over steps
  /// 1..r and the successors kept; truncated mass is outside, accounted for by epsilon).
  virtual CellOffsetBox reachable(int vx, int vy, std::uint32_t cls, int r) const = 0;
};

}  // namespace hrisk::models
