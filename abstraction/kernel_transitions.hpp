#pragma once

#include <cstdint>
#include <vector>

#include "abstraction/kernel.hpp"
#include "abstraction/local_dtmc.hpp"
#include "models/cell_transitions.hpp"

namespace hrisk::abstraction {

/// The abstraction as the checker's on-the-fly DTMC view (models::CellTransitions). The class
/// of a state is its pdf index (Abstraction::pdf_of). At construction every kernel is unrolled
/// for every velocity cell (the stored quadrant rotated) with the class of each successor
/// precomputed, so that a lookup is one index and no pdf_of runs in the predictor's loop; the
/// reachable regions are precomputed for up to `max_steps` remaining steps.
class KernelTransitions final : public models::CellTransitions {
 public:
  /// Keeps a reference to `abstraction`: it must outlive this view.
  KernelTransitions(const Abstraction& abstraction, int max_steps);

  double dx() const override { return abstraction_.grid().dx(); }
  double dt() const override { return abstraction_.grid().dt(); }
  double dv() const override { return abstraction_.grid().dv(); }
  double da() const override { return abstraction_.grid().da(); }
  int velocity_radius() const override { return nv_; }
  std::uint32_t num_classes() const override { return npdf_; }
  std::uint32_t class_of(int vx, int vy, int ax, int ay) const override;
  std::span<const models::CellSuccessor> successors(int vx, int vy, std::uint32_t cls,
                                                    double& truncation) const override;
  models::CellOffsetBox reachable(int vx, int vy, std::uint32_t cls, int r) const override;

  const Abstraction& abstraction() const { return abstraction_; }
  /// Memory of the unrolled tables and the reachable regions.
  std::size_t memory_bytes() const;

 private:
  std::size_t slot(int vx, int vy, std::uint32_t cls) const {
    const int side = 2 * nv_ + 1;
    return (static_cast<std::size_t>(vx + nv_) * side + static_cast<std::size_t>(vy + nv_)) *
               npdf_ +
           cls;
  }

  const Abstraction& abstraction_;
  ReachableRegions regions_;
  int nv_ = 0;
  std::uint32_t npdf_ = 0;
  std::vector<std::uint64_t> offsets_;  // slot -> first successor (size slots + 1)
  std::vector<double> truncation_;      // slot -> epsilon (1 where no kernel)
  std::vector<models::CellSuccessor> successors_;
};

}  // namespace hrisk::abstraction
