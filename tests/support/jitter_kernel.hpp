#pragma once

// A synthetic abstraction (models::CellTransitions) for the predictor and simulation tests.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "models/cell_transitions.hpp"

namespace hrisk::testing {

/// A synthetic abstraction: the next acceleration cell is 0 with probability 1 - 4q and one of
/// the four unit cells with q each; velocities beyond |V|_inf <= nv leave the model (truncated).
/// One class for every acceleration.
class JitterKernel : public models::CellTransitions {
 public:
  JitterKernel(double q, int nv, double dx = 0.1, double dt = 0.33)
      : q_(q), nv_(nv), dx_(dx), dt_(dt) {
    const std::pair<int, int> accel[5] = {{0, 0}, {1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (int vx = -nv; vx <= nv; ++vx) {
      for (int vy = -nv; vy <= nv; ++vy) {
        std::vector<models::CellSuccessor> list;
        double truncation = 0;
        for (const auto& [ax, ay] : accel) {
          const double p = ax == 0 && ay == 0 ? 1 - 4 * q : q;
          if (p <= 0) continue;
          if (std::abs(vx + ax) > nv || std::abs(vy + ay) > nv) {
            truncation += p;
            continue;
          }
          auto c = [](int v) { return static_cast<std::int16_t>(v); };
          list.push_back({c(vx + ax), c(vy + ay), c(vx + ax), c(vy + ay), c(ax), c(ay), 0, p});
        }
        table_.push_back({list, truncation});
      }
    }
  }
  double dx() const override { return dx_; }
  double dt() const override { return dt_; }
  int velocity_radius() const override { return nv_; }
  std::uint32_t num_classes() const override { return 1; }
  std::uint32_t class_of(int vx, int vy, int, int) const override {
    return std::abs(vx) <= nv_ && std::abs(vy) <= nv_ ? 0 : no_class;
  }
  std::span<const models::CellSuccessor> successors(int vx, int vy, std::uint32_t cls,
                                                    double& truncation) const override {
    if (cls != 0 || std::abs(vx) > nv_ || std::abs(vy) > nv_) {
      truncation = 1;
      return {};
    }
    const auto& [list, eps] =
        table_[static_cast<std::size_t>((vx + nv_) * (2 * nv_ + 1) + vy + nv_)];
    truncation = eps;
    return list;
  }
  models::CellOffsetBox reachable(int vx, int vy, std::uint32_t, int r) const override {
    auto axis = [&](int v, int& lo, int& hi) {
      int sum_lo = 0, sum_hi = 0;
      lo = hi = 0;
      for (int j = 1; j <= r; ++j) {
        sum_lo += std::max(-nv_, v - (q_ > 0 ? j : 0));
        sum_hi += std::min(nv_, v + (q_ > 0 ? j : 0));
        lo = std::min(lo, sum_lo);
        hi = std::max(hi, sum_hi);
      }
    };
    models::CellOffsetBox b;
    axis(vx, b.x0, b.x1);
    axis(vy, b.y0, b.y1);
    return b;
  }

 private:
  double q_;
  int nv_;
  double dx_, dt_;
  std::vector<std::pair<std::vector<models::CellSuccessor>, double>> table_;
};

}  // namespace hrisk::testing
