#include "abstraction/kernel_transitions.hpp"

#include <algorithm>
#include <cstdlib>

namespace hrisk::abstraction {

KernelTransitions::KernelTransitions(const Abstraction& abstraction, int max_steps)
    : abstraction_(abstraction),
      regions_(ReachableRegions::compute(abstraction, max_steps)),
      nv_(abstraction.grid().velocity_radius()),
      npdf_(abstraction.rule().num_pdfs) {
  const auto& grid = abstraction.grid();
  const int kv = grid.dv_factor();
  const std::size_t slots = static_cast<std::size_t>(2 * nv_ + 1) * (2 * nv_ + 1) * npdf_;
  offsets_.assign(slots + 1, 0);
  truncation_.assign(slots, 1.0);
  // Slots in index order (vx, then vy, then pdf), so that slot s owns
  // [offsets_[s], offsets_[s + 1]).
  for (int vx = -nv_; vx <= nv_; ++vx) {
    for (int vy = -nv_; vy <= nv_; ++vy) {
      for (std::uint32_t pdf = 0; pdf < npdf_; ++pdf) {
        const auto s = slot(vx, vy, pdf);
        offsets_[s] = successors_.size();
        if (!grid.has_velocity(vx, vy)) continue;
        const auto kernel = abstraction.kernel(vx, vy, pdf);
        if (!kernel) continue;
        truncation_[s] = kernel->truncation();
        for (const Successor a : *kernel) {
          const CellState t = a.next({0, 0, vx, vy, 0, 0}, kv);  // position relative to P
          // The kernel keeps only successors inside the velocity grid (the rest is epsilon).
          const std::uint32_t next = grid.has_velocity(t.vx, t.vy) && grid.has_accel(t.ax, t.ay)
                                         ? abstraction.pdf_of(t.vx, t.vy, t.ax, t.ay)
                                         : no_class;
          auto c = [](int v) { return static_cast<std::int16_t>(v); };
          successors_.push_back(
              {c(t.px), c(t.py), c(t.vx), c(t.vy), a.ax, a.ay, next, a.probability});
        }
      }
    }
  }
  offsets_[slots] = successors_.size();
}

std::uint32_t KernelTransitions::class_of(int vx, int vy, int ax, int ay) const {
  const auto& grid = abstraction_.grid();
  if (!grid.has_velocity(vx, vy)) return no_class;
  // The class depends on A only through its conditioning bin, whose outermost bins extend to
  // infinity: an acceleration beyond the grid falls in the same bin as the grid's edge.
  const int na = grid.accel_radius();
  return abstraction_.pdf_of(vx, vy, std::clamp(ax, -na, na), std::clamp(ay, -na, na));
}

std::span<const models::CellSuccessor> KernelTransitions::successors(int vx, int vy,
                                                                     std::uint32_t cls,
                                                                     double& truncation) const {
  if (cls >= npdf_ || std::abs(vx) > nv_ || std::abs(vy) > nv_) {
    truncation = 1.0;
    return {};
  }
  const auto s = slot(vx, vy, cls);
  truncation = truncation_[s];
  return {successors_.data() + offsets_[s], successors_.data() + offsets_[s + 1]};
}

models::CellOffsetBox KernelTransitions::reachable(int vx, int vy, std::uint32_t cls, int r) const {
  if (r <= 0) return {0, 0, 0, 0};
  const auto& grid = abstraction_.grid();
  if (!grid.has_velocity(vx, vy) || cls >= npdf_ || r > regions_.max_steps() ||
      !abstraction_.kernel(vx, vy, cls)) {
    // Outside what was precomputed: the speed bound, r max_step_cells() cells every way.
    const int reach = r * grid.max_step_cells();
    return {-reach, -reach, reach, reach};
  }
  return regions_.within_pdf(vx, vy, cls, r);
}

std::size_t KernelTransitions::memory_bytes() const {
  return offsets_.size() * sizeof(std::uint64_t) + truncation_.size() * sizeof(double) +
         successors_.size() * sizeof(models::CellSuccessor) + regions_.memory_bytes();
}

}  // namespace hrisk::abstraction
