#pragma once
// `hrisk fit`'s report as data: the checks of a fit's settings made before it allocates, and the
// summary printed after it (cells pooled, held-out wins of the 3-kernel mixture).
#include <cstddef>
#include <optional>
#include <vector>

#include "abstraction/conditioning_bins.hpp"
#include "abstraction/kinematics.hpp"
#include "abstraction/motion_model_fit.hpp"

namespace hrisk::abstraction {

/// Histogram bins per pdf, estimated before the fit allocates them: the support over the
/// width, the support as fit_motion_model derives it when not given (whole bins covering the
/// 0.999 quantile of |U|). `support`: LOWER, UPPER (m/s^2) when given. No transitions and no
/// support: 0 (there is nothing to fit; the caller says so).
double histogram_bins(const std::vector<Transition>& transitions, double width,
                      const std::optional<std::vector<double>>& support);

/// What is wrong with conditioning bin edges, if anything.
enum class BinEdgesProblem {
  none,
  speed,  ///< speed edges do not increase or do not lie above the standing speed
  accel,  ///< a_par or a_perp edges do not increase
};
BinEdgesProblem check_bin_edges(const BinEdges& edges, double standing_speed);

/// Held-out log-likelihood: the 3-kernel mixture against the Gaussian, over the pdfs with
/// held-out data.
struct HeldOutOutcome {
  std::size_t components = 0, kernel_wins = 0;  ///< a_par and a_perp of each pdf
  std::size_t pdfs = 0, pdf_wins = 0;           ///< pdfs whose both components the kernels win
};

/// The summary of a fit.
struct FitSummary {
  std::size_t pooled_cells = 0;  ///< cells whose pdf is a pool's, not their own
  HeldOutOutcome held_out;
};
FitSummary summarize_fit(const MotionModelFit& fit);

}  // namespace hrisk::abstraction
