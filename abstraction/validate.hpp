#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "abstraction/grid.hpp"
#include "abstraction/kernel.hpp"
#include "abstraction/local_dtmc.hpp"
#include "models/human_motion.hpp"

namespace hrisk::abstraction {

/// z of the two-sided 99 % normal quantile, the default confidence of the comparisons.
inline constexpr double kZ99 = 2.5758293035489004;

/// Wilson score interval for k successes in n trials at normal quantile z.
struct Interval {
  double low = 0, high = 0;
};
Interval wilson_interval(std::size_t k, std::size_t n, double z);

/// The continuous state at the centre of a cell state (heading along v, or `heading` when the
/// cell is standing).
models::HumanState cell_centre_state(const Grid& grid, const CellState& s, double heading = 0);

/// One successor's probability, DTMC vs Monte Carlo.
struct SuccessorComparison {
  int dpx = 0, dpy = 0;  ///< position offset P' - P
  int vx = 0, vy = 0;    ///< the next velocity cell V'
  int ax = 0, ay = 0;    ///< the next acceleration cell A'
  double dtmc = 0;       ///< 0 for a cell the DTMC cut (its mass is in epsilon)
  double mc = 0;
  Interval mc_interval;
};

/// The one-step comparison from a cell centre.
struct OneStepComparison {
  CellState state;
  std::size_t samples = 0;
  double z = kZ99;
  std::vector<SuccessorComparison> rows;  ///< by decreasing DTMC probability, then MC-only cells
  double max_abs_error = 0;               ///< max |dtmc - mc| over the rows
  std::size_t outside_interval = 0;       ///< rows whose DTMC value is outside the MC interval
  double dtmc_truncation = 0;             ///< epsilon of the class
  double mc_truncation = 0;  ///< fraction of samples beyond the speed or acceleration bounds
  /// Samples whose p', v' or a' cell is not the one their acceleration's piece gives
  /// (P + kv V + j, V + m, A'; on the aligned grid P + V + A', V + A', A'): rounding.
  std::size_t inconsistent = 0;
  double dtmc_seconds = 0, mc_seconds = 0;
};

/// Simulates `samples` steps of `model` (its dt must be the grid's) from the cell centre of
/// `state` (a standing class: uniform random heading, as the kernel averages over headings) and
/// compares the frequencies of the successor cells (P', V', A') with the kernel.
OneStepComparison compare_one_step(const Abstraction& abstraction,
                                   const models::HumanMotionModel& model, const CellState& state,
                                   std::size_t samples, std::uint64_t seed, double z = kZ99);

/// P(F<=steps region) over the kernel, by forward propagation of the distribution from a cell
/// state (mass is absorbed when its position cell is in the region, at steps 0 .. steps).
struct RegionProbability {
  double probability = 0;  ///< lower bound: mass that entered the region
  double truncation = 0;   ///< mass lost to epsilon (and to kernels a restricted build lacks)
  double unexpanded = 0;   ///< of which: mass in classes whose kernel was not built
  std::size_t states = 0;  ///< distinct states before the last step + last-step successors
  double seconds = 0;
};
RegionProbability region_probability(const Abstraction& abstraction, const CellState& initial,
                                     std::size_t steps, const Box& region);

/// The same probability by Monte Carlo on the continuous model from a continuous state (a
/// standing start gets a uniform random heading when `random_heading` is set).
struct MonteCarloProbability {
  double probability = 0;
  Interval interval;
  std::size_t samples = 0;
  double seconds = 0;
};
MonteCarloProbability region_probability_mc(const models::HumanMotionModel& model,
                                            const models::HumanState& start, std::size_t steps,
                                            const Box& region, std::size_t samples,
                                            std::uint64_t seed, bool random_heading = true,
                                            double z = kZ99);

/// One row of the grid study: the DTMC at one dx against the (shared) Monte Carlo estimate.
struct GridStudyRow {
  double dx = 0;
  CellState initial;  ///< the cell of the continuous start state at this dx
  RegionProbability dtmc;
  std::size_t kernels = 0;
  double build_seconds = 0;
};

/// For each dx: builds the kernels needed within `steps` of the start (velocity cells within
/// (steps - 1) kernel reaches of the start's) and propagates. The start is the continuous state
/// `start`, discretised to its cell at each dx. `dv_factor`, `da_factor`: as GridSpec's.
std::vector<GridStudyRow> grid_study(const models::HumanMotionParameters& model, double dt,
                                     double max_speed, const std::vector<double>& dxs,
                                     const models::HumanState& start, std::size_t steps,
                                     const Box& region, const KernelOptions& options,
                                     int dv_factor = 1, int da_factor = 1);

}  // namespace hrisk::abstraction
