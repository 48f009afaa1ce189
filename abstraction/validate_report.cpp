#include "abstraction/validate_report.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <fmt/format.h>

namespace hrisk::abstraction {

// It expands every state by its kernel's successors and merges equal cells, so step t holds at
// most about s^t states for s successors per kernel (s^t is close while the reachable cells are
// not exhausted: the s^m successor terms of the last step, which it counts, were 1.9e5
// estimated against 1.7e5 counted at 5 cm and m = 3, 1.1e7 against 9.4e6 at m = 4; beyond,
// merging makes it an overestimate). The last step only sums successor probabilities (a few ns
// each) and stores nothing; a stored state costs about 1 us and 100 bytes (m = 5 at 5 cm: 1.1e7
// estimated, 13 s).
double stored_states(double successors_per_kernel, std::size_t steps) {
  double total = 0, layer = 1;
  for (std::size_t t = 1; t < steps && total < 1e300; ++t) total += layer *= successors_per_kernel;
  return total;
}

double successors_per_kernel(const Abstraction& abs) {
  return abs.num_kernels() ? static_cast<double>(abs.num_successors()) / abs.num_kernels() : 1.0;
}

GridStudyEstimate estimate_grid_study(const Abstraction& abs,
                                      const models::HumanMotionParameters& params, double dx,
                                      std::size_t steps, double max_states) {
  const Grid& g = abs.grid();
  GridStudyEstimate e;
  const double scale = g.dx() / dx;
  e.successors_per_kernel = successors_per_kernel(abs) * scale * scale;
  e.stored_states = stored_states(std::max(1.0, e.successors_per_kernel), steps);
  e.over_states = e.stored_states > max_states;
  if (e.over_states) return e;
  double reach_accel = 0;
  for (const auto& m : params.pdfs)
    reach_accel = std::max(reach_accel, std::hypot(std::max(-m.a_par.lower(), m.a_par.upper()),
                                                   std::max(-m.a_perp.lower(), m.a_perp.upper())));
  std::string err;
  const auto grid =
      Grid::make({dx, g.dt(), g.spec().max_speed, reach_accel, g.dv_factor(), g.da_factor()}, err);
  if (!grid) return e;  // the study skips it
  KernelOptions ko;
  ko.cut = abs.cut();
  e.build = Abstraction::estimate(*grid, params, ko);
  return e;
}

ValidationStart validation_start(const Abstraction& abs, const std::vector<double>& st) {
  const Grid& g = abs.grid();
  ValidationStart s;
  s.state.p = {st[0], st[1]};
  s.state.v = {st[2], st[3]};
  if (st.size() == 6) s.state.a = {st[4], st[5]};
  s.state.heading = std::atan2(s.state.v.y(), s.state.v.x());
  s.cell = CellState{g.position_cell(st[0]),         g.position_cell(st[1]),
                     g.velocity_cell(s.state.v.x()), g.velocity_cell(s.state.v.y()),
                     g.accel_cell(s.state.a.x()),    g.accel_cell(s.state.a.y())};
  const CellState& c = s.cell;
  s.in_grid = g.has_velocity(c.vx, c.vy) && g.has_accel(c.ax, c.ay) &&
              abs.has_kernel(c.vx, c.vy, c.ax, c.ay);
  return s;
}

ValidationReport validate_abstraction(
    const Abstraction& abs, const models::HumanMotionParameters& params,
    const ValidationStart& start, const ValidationRequest& r,
    const std::function<void(ValidationPart, const ValidationReport&)>& on_part) {
  const Grid& g = abs.grid();
  const models::HumanMotionModel model(params);
  ValidationReport out;
  auto done = [&](ValidationPart p) {
    if (on_part) on_part(p, out);
  };
  // 1. One step from the cell centre.
  out.one_step = compare_one_step(abs, model, start.cell, r.samples, r.seed);
  done(ValidationPart::one_step);
  // 2. m steps: P(F<=m region) from the cell centre.
  out.dtmc = region_probability(abs, start.cell, r.steps, r.region);
  const models::HumanState centre = cell_centre_state(g, start.cell, start.state.heading);
  out.mc = region_probability_mc(model, centre, r.steps, r.region, r.samples, r.seed + 1);
  done(ValidationPart::region);
  // 3. The grid study.
  if (r.sweep_dx.empty()) return out;
  GridStudyReport study;
  study.mc = region_probability_mc(model, start.state, r.steps, r.region, r.samples, r.seed + 2);
  KernelOptions ko;
  ko.cut = abs.cut();
  ko.progress = r.progress;
  study.rows = grid_study(params, g.dt(), g.spec().max_speed, r.sweep_dx, start.state, r.steps,
                          r.region, ko, g.dv_factor(), g.da_factor());
  out.grid_study = std::move(study);
  done(ValidationPart::grid_study);
  return out;
}

std::string grid_study_csv(const GridStudyReport& study) {
  const MonteCarloProbability& mc0 = study.mc;
  std::ostringstream csv;
  csv << "dx,dtmc,dtmc_upper,mc,mc_low,mc_high,kernels,build_seconds,dtmc_seconds,mc_seconds,"
         "states\n";
  for (const auto& r : study.rows)
    csv << fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{},{},{},{},{}\n", r.dx,
                       r.dtmc.probability, r.dtmc.probability + r.dtmc.truncation, mc0.probability,
                       mc0.interval.low, mc0.interval.high, r.kernels, r.build_seconds,
                       r.dtmc.seconds, mc0.seconds, r.dtmc.states);
  return csv.str();
}

}  // namespace hrisk::abstraction
