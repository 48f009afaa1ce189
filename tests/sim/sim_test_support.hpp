#pragma once
// A synthetic abstraction and the bundled cell for the simulation tests.

#include <cmath>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "models/cell_transitions.hpp"
#include "tests/support/jitter_kernel.hpp"
#include "workcell/scenario.hpp"

namespace hrisk::sim::testing {

using hrisk::testing::JitterKernel;

/// examples/shoe-cell.yaml.
inline workcell::Scenario shoe_cell() {
  auto r = workcell::load_scenario(HRISK_SOURCE_DIR "/examples/shoe-cell.yaml");
  if (!r.scenario) throw std::runtime_error("examples/shoe-cell.yaml does not load");
  return *r.scenario;
}

}  // namespace hrisk::sim::testing
