#pragma once
// `hrisk validate`'s comparisons as data: the abstraction against Monte Carlo simulation of the
// continuous model — one step from a cell centre, P(F<=m region), and the grid study over cell
// sizes — with the cost estimates checked before anything runs (docs/abstraction.md).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "abstraction/grid.hpp"
#include "abstraction/kernel.hpp"
#include "abstraction/local_dtmc.hpp"
#include "abstraction/validate.hpp"
#include "models/human_motion.hpp"

namespace hrisk::abstraction {

/// The states region_probability stores before its last step, estimated before it runs: about
/// s + s^2 + ... + s^(steps-1) for s successors per kernel (the reasoning is in the .cpp).
double stored_states(double successors_per_kernel, std::size_t steps);

/// The loaded abstraction's mean successors per kernel (1 without kernels).
double successors_per_kernel(const Abstraction& abstraction);

/// The grid study's cost at one dx, estimated before it runs.
struct GridStudyEstimate {
  double successors_per_kernel = 0;    ///< scaled from the loaded abstraction's by (dx0 / dx)^2
  double stored_states = 0;            ///< stored_states(max(1, successors_per_kernel), steps)
  bool over_states = false;            ///< stored_states > the limit: the build is not estimated
  std::optional<BuildEstimate> build;  ///< null when over_states or the grid is refused
};

/// Kernels have the same spread in m/s^2 at every dx, so a kernel's successors scale with
/// (dx0 / dx)^2 from the abstraction's dx0; the build's memory is Abstraction::estimate's for
/// the whole grid (the study builds only the velocities its steps reach: an upper bound).
GridStudyEstimate estimate_grid_study(const Abstraction& abstraction,
                                      const models::HumanMotionParameters& params, double dx,
                                      std::size_t steps, double max_states);

/// The start of the comparisons: the continuous state and its cell.
struct ValidationStart {
  models::HumanState state;  ///< heading along the velocity
  CellState cell;
  bool in_grid = false;  ///< the cell's velocity and acceleration have a kernel
};

/// `values`: x, y, vx, vy[, ax, ay] (m, m/s, m/s^2).
ValidationStart validation_start(const Abstraction& abstraction, const std::vector<double>& values);

/// What to compare.
struct ValidationRequest {
  std::size_t samples = 100000;  ///< Monte Carlo samples of each estimate
  std::size_t steps = 3;         ///< the horizon m of P(F<=m region)
  Box region;
  std::uint64_t seed = 1;        ///< one step: seed; the region: seed + 1; the grid study: seed + 2
  std::vector<double> sweep_dx;  ///< the grid study's cell sizes; empty: no grid study
  base::StageProgress progress;  ///< the grid study's kernel builds' progress
};

/// The grid study: Monte Carlo from the exact start state, the DTMC at each dx.
struct GridStudyReport {
  MonteCarloProbability mc;
  std::vector<GridStudyRow> rows;
};

/// The comparisons' results.
struct ValidationReport {
  OneStepComparison one_step;
  RegionProbability dtmc;    ///< P(F<=m region) on the abstraction, from the start's cell
  MonteCarloProbability mc;  ///< the same by Monte Carlo from the cell's centre
  std::optional<GridStudyReport> grid_study;
};

/// The parts of a validation, in the order they run.
enum class ValidationPart { one_step, region, grid_study };

/// Runs the comparisons from `start` (validation_start; in_grid). `params`: the motion model at
/// the abstraction's dt. `on_part` is called after each part (the CLI prints as it goes).
ValidationReport validate_abstraction(
    const Abstraction& abstraction, const models::HumanMotionParameters& params,
    const ValidationStart& start, const ValidationRequest& request,
    const std::function<void(ValidationPart, const ValidationReport&)>& on_part = {});

/// The grid study as CSV (`hrisk validate --csv`): full precision, one row per dx.
std::string grid_study_csv(const GridStudyReport& study);

}  // namespace hrisk::abstraction
