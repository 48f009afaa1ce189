#pragma once
// The abstraction of a motion model in one call: grid, memory estimate, build — what `hrisk
// abstract` does, for the embedding API and the command line alike.

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "abstraction/grid.hpp"
#include "abstraction/kernel.hpp"
#include "abstraction/motion_model_file.hpp"
#include "abstraction/motion_model_fit.hpp"

namespace hrisk::abstraction {

struct AbstractionBuild;

/// The grid and build settings (`hrisk abstract`'s options and defaults).
struct AbstractionRequest {
  double dx = 0.05;        ///< m
  double dt = 0.33;        ///< s
  double max_speed = 2.5;  ///< m/s, the velocity grid's bound
  double max_accel = 0;    ///< m/s^2; 0: the motion model's support (nothing truncated)
  int dv_factor = 1, da_factor = 1;
  double cut = 1e-12;
  PdfChoice pdf = PdfChoice::selected;
  unsigned threads = 0;  ///< 0: the hardware's
  /// Bytes the build may take, checked against its estimate before anything is allocated;
  /// 0: the memory available now (MemAvailable).
  double memory_limit = 0;
  base::StageProgress progress;  ///< the kernel build's progress (KernelOptions::progress)
  /// Called once the estimate passed the memory check, before the kernels are built (the
  /// grid, the estimate and the warnings are set): `hrisk abstract` prints the grid there.
  std::function<void(const AbstractionBuild&)> before_build;
};

/// What build_abstraction did: the abstraction, or the error (nothing built).
struct AbstractionBuild {
  std::optional<Abstraction> abstraction;
  std::optional<Grid> grid;  ///< the grid (also when only the memory check failed)
  BuildEstimate estimate;
  BuildStats stats;
  double memory_limit = 0;            ///< the limit the estimate was checked against
  bool over_memory_limit = false;     ///< the error is the memory check's (estimate > limit)
  std::string error;                  ///< "the abstraction at dx = ... needs about ..."
  std::vector<std::string> warnings;  ///< e.g. a model fitted at another dt
};

/// The memory available now (Linux: MemAvailable), bytes; 0 when unknown.
double available_memory();

/// Builds the abstraction of `model` on the grid of `request` (kernels in parallel), refusing
/// with the estimate and the limit when it would need more memory than allowed.
AbstractionBuild build_abstraction(const MotionModelFile& model, const std::string& model_name,
                                   const AbstractionRequest& request);

}  // namespace hrisk::abstraction
