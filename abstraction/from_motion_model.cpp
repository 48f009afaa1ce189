#include "abstraction/from_motion_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>

#include <fmt/format.h>

#include "base/system_memory.hpp"

namespace hrisk::abstraction {

namespace {

std::string bytes(double b) {
  if (b >= 1024.0 * 1024 * 1024) return fmt::format("{:.2f} GiB", b / (1024.0 * 1024 * 1024));
  if (b >= 1024.0 * 1024) return fmt::format("{:.1f} MiB", b / (1024.0 * 1024));
  return fmt::format("{:.0f} KiB", b / 1024.0);
}

}  // namespace

double available_memory() { return base::available_memory(); }

AbstractionBuild build_abstraction(const MotionModelFile& model, const std::string& model_name,
                                   const AbstractionRequest& r) {
  AbstractionBuild out;
  const models::HumanMotionParameters params = to_parameters(model.fit, r.pdf);
  // Nothing truncated by default: the acceleration grid covers the pdfs' support.
  double support = 0;
  for (const auto& m : params.pdfs)
    support = std::max(support, std::hypot(std::max(-m.a_par.lower(), m.a_par.upper()),
                                           std::max(-m.a_perp.lower(), m.a_perp.upper())));
  const GridSpec spec{r.dx,        r.dt,       r.max_speed, r.max_accel > 0 ? r.max_accel : support,
                      r.dv_factor, r.da_factor};
  out.grid = Grid::make(spec, out.error);
  if (!out.grid) return out;
  if (std::abs(params.dt - r.dt) > 1e-9 * std::max(1.0, r.dt))
    out.warnings.push_back(fmt::format(
        "{} was fitted at dt = {} s, the abstraction uses dt = {} s: its pdfs (of the next "
        "body-frame acceleration over one {} s step) are applied unchanged at every {} s step, "
        "which is a different motion (accelerations per step are not rescaled); refit the "
        "trajectories at {} s ('hrisk fit --resample {}') for a faithful model",
        model_name, params.dt, r.dt, params.dt, r.dt, r.dt, r.dt));
  KernelOptions opts;
  opts.cut = r.cut;
  opts.threads = r.threads;
  opts.progress = r.progress;
  out.estimate = Abstraction::estimate(*out.grid, params, opts);
  out.memory_limit = r.memory_limit > 0 ? r.memory_limit : available_memory();
  if (out.memory_limit > 0 && static_cast<double>(out.estimate.peak_bytes) > out.memory_limit) {
    out.over_memory_limit = true;
    out.error = fmt::format(
        "the abstraction at dx = {} m, dt = {} s needs about {} ({} kernels, about {} "
        "successors) but {} {}; use a coarser dx or a lower maximum speed",
        r.dx, r.dt, bytes(static_cast<double>(out.estimate.peak_bytes)), out.estimate.kernels,
        out.estimate.successors, bytes(out.memory_limit),
        r.memory_limit > 0 ? "are allowed" : "are available");
    return out;
  }
  if (r.before_build) r.before_build(out);
  try {
    out.abstraction = Abstraction::build(*out.grid, params, opts, &out.stats);
  } catch (const std::exception& e) {  // a worker's failure (memory) reaches us here
    out.error = fmt::format("building the abstraction failed: {}", e.what());
  }
  return out;
}

}  // namespace hrisk::abstraction
