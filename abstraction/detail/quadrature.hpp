#pragma once

// The kernel-level integrals of Abstraction::build (abstraction/quadrature.cpp): the
// probability that the body-frame acceleration lands in a world-frame rectangle. Not installed.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "models/human_motion.hpp"

namespace hrisk::abstraction {

namespace detail {

// A KernelSumPdf with its constants folded, for the inner loops.
struct FastPdf {
  struct Term {
    double pdf_coef, centre, inv_width, cdf_coef, inv_sigma;
  };
  std::vector<Term> terms;
  double lo = 0, hi = 0;

  explicit FastPdf(const models::KernelSumPdf& f) : lo(f.lower()), hi(f.upper()) {
    const double z = f.support_mass();
    for (const models::Kernel& k : f.kernels())
      terms.push_back({k.weight / (k.width * std::sqrt(std::numbers::pi) * z), k.centre,
                       1 / k.width, k.weight / z, std::numbers::sqrt2 / k.width});
  }
  double pdf(double x) const {
    double s = 0;
    for (const Term& t : terms) {
      const double u = (x - t.centre) * t.inv_width;
      if (u * u < 45) s += t.pdf_coef * std::exp(-u * u);  // else below 3e-20 relative
    }
    return s;
  }
  double prob(double a, double b) const {
    a = std::max(a, lo);
    b = std::min(b, hi);
    if (!(a < b)) return 0;
    double s = 0;
    for (const Term& t : terms) {
      const double za = (a - t.centre) * t.inv_sigma, zb = (b - t.centre) * t.inv_sigma;
      // Beyond 9 sigma a normal tail is below 1.2e-19: skip the erfc calls.
      if (za > 9 || zb < -9) continue;
      if (za < -9 && zb > 9) {
        s += t.cdf_coef;
        continue;
      }
      s += t.cdf_coef * models::normal_interval(za, zb);
    }
    return s;
  }
};

// The probability that U = R^T a lands in the world rectangle [x0, x1) x [y0, y1) (c, s: the
// heading's cosine and sine), with the summed |K15 - G7| estimates added to `error`.
double rect_probability_fast(const FastPdf& g1, const FastPdf& g2, double c, double s, double x0,
                             double x1, double y0, double y1, double tol, double& error);

}  // namespace detail

/// Kernel-level integral used by build (exposed for tests): the probability that the body-frame
/// acceleration U ~ pdfs lands in R(heading)^T (world cell (ax, ay) of size da), with the summed
/// error estimate added to `error`.
double cell_probability(const models::MotionPdfs& pdfs, double heading_cos, double heading_sin,
                        int ax, int ay, double da, double tolerance, double& error);
/// The same over the world-frame rectangle [x0, x1) x [y0, y1) (m/s^2).
double rect_probability(const models::MotionPdfs& pdfs, double heading_cos, double heading_sin,
                        double x0, double x1, double y0, double y1, double tolerance,
                        double& error);

}  // namespace hrisk::abstraction
