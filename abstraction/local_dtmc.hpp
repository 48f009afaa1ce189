#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "abstraction/grid.hpp"
#include "abstraction/kernel.hpp"
#include "models/dtmc.hpp"

namespace hrisk::abstraction {

/// An axis-aligned box of the floor, metres, half-open [x_min, x_max) x [y_min, y_max): a
/// position cell is in it when its centre is.
struct Box {
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;
  bool contains(double x, double y) const {
    return x >= x_min && x < x_max && y >= y_min && y < y_max;
  }
};

/// The states reachable within a horizon from one cell state, as an explicit DTMC.
struct LocalDtmc {
  models::Dtmc dtmc;
  std::vector<CellState> states;     ///< per DTMC state (the truncated state repeats the initial)
  std::vector<std::uint32_t> depth;  ///< BFS depth: the first step at which a state is reachable
  std::size_t truncated = 0;         ///< index of the absorbing "truncated" state (the last one)
};

/// The states reachable from `initial` within `horizon` steps, generated from the kernel
/// shifted by position. States first reached at the horizon are absorbing (self-loop), so any
/// property bounded by `horizon` steps has its exact value; each expanded state's truncation
/// mass goes to one absorbing state labelled "truncated". Labels: "init", "horizon", "truncated"
/// and, with `region`, "region". Variables: x, y, vx, vy, ax, ay (real: metres, m/s, m/s^2 at
/// cell centres), px_cell, py_cell, vx_cell, vy_cell, ax_cell, ay_cell, depth (integer).
/// On error (initial state outside the grid, a kernel not built) returns nothing and sets
/// `error`.
std::optional<LocalDtmc> build_local_dtmc(const Abstraction& abstraction, const CellState& initial,
                                          std::size_t horizon, const std::optional<Box>& region,
                                          std::string& error);

/// Offsets of position cells, inclusive: P + [x0, x1] x [y0, y1] (the one type,
/// models::CellOffsetBox, which CellTransitions::reachable returns).
using CellBox = models::CellOffsetBox;

/// The reachable regions of the collision predictor (issue 6): for every class (V, pdf) and
/// remaining-step count r, the bounding box of the position-cell offsets reachable within r
/// steps (over the kept successors; the truncated mass is outside, accounted for by epsilon).
/// A state (P, V, A) with r steps left cannot reach any cell outside P + within(V, A, r).
class ReachableRegions {
 public:
  /// Computes boxes for r = 0 .. max_steps (r = 0: the cell itself). Successor classes whose
  /// kernel was not built (restricted builds) get the speed-bound box r Grid::max_step_cells()
  /// (conservative; r (nv + na) on the aligned grid).
  static ReachableRegions compute(const Abstraction& abstraction, int max_steps);

  int max_steps() const { return max_steps_; }
  /// Offsets reachable within r steps from class (V, A), 0 <= r <= max_steps(); throws
  /// std::out_of_range outside the grid or for r > max_steps().
  CellBox within(int vx, int vy, int ax, int ay, int r) const;
  /// The same by pdf index (as Abstraction::pdf_of gives it).
  CellBox within_pdf(int vx, int vy, std::uint32_t pdf, int r) const;
  std::size_t memory_bytes() const;

 private:
  const Abstraction* abstraction_ = nullptr;
  int max_steps_ = 0;
  int nv_ = 0;
  std::uint32_t npdf_ = 0;
  std::vector<std::vector<CellBox>> boxes_;  // per r >= 1: ((vx+nv)(2nv+1) + vy+nv) npdf + pdf
};

}  // namespace hrisk::abstraction
