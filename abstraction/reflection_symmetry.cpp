// Symmetry detection: whether the motion model's pdfs are mirror-symmetric in a_perp (then the
// kernels of reflected velocity cells are reflections of each other; reported by the build).

#include <algorithm>
#include <cmath>
#include <tuple>

#include "abstraction/kernel.hpp"

namespace hrisk::abstraction {

namespace {

bool mirror_equal(const models::KernelSumPdf& a, const models::KernelSumPdf& b, double tol) {
  if (std::abs(a.lower() + b.upper()) > tol || std::abs(a.upper() + b.lower()) > tol) return false;
  if (a.kernels().size() != b.kernels().size()) return false;
  auto ka = a.kernels(), kb = b.kernels();
  for (auto& k : kb) k.centre = -k.centre;
  auto by = [](const models::Kernel& x, const models::Kernel& y) {
    return std::tie(x.centre, x.width, x.weight) < std::tie(y.centre, y.width, y.weight);
  };
  std::sort(ka.begin(), ka.end(), by);
  std::sort(kb.begin(), kb.end(), by);
  for (std::size_t i = 0; i < ka.size(); ++i)
    if (std::abs(ka[i].centre - kb[i].centre) > tol || std::abs(ka[i].width - kb[i].width) > tol ||
        std::abs(ka[i].weight - kb[i].weight) > tol)
      return false;
  return true;
}

bool same_pdf(const models::KernelSumPdf& a, const models::KernelSumPdf& b, double tol) {
  if (std::abs(a.lower() - b.lower()) > tol || std::abs(a.upper() - b.upper()) > tol) return false;
  if (a.kernels().size() != b.kernels().size()) return false;
  for (std::size_t i = 0; i < a.kernels().size(); ++i) {
    const auto &x = a.kernels()[i], &y = b.kernels()[i];
    if (std::abs(x.centre - y.centre) > tol || std::abs(x.width - y.width) > tol ||
        std::abs(x.weight - y.weight) > tol)
      return false;
  }
  return true;
}

}  // namespace

bool reflection_symmetric(const models::HumanMotionParameters& p, double tol) {
  const auto& e = p.a_perp_edges;
  for (std::size_t k = 0; k < e.size(); ++k)
    if (std::abs(e[k] + e[e.size() - 1 - k]) > tol) return false;
  const std::size_t np = p.a_par_edges.size() + 1, nn = e.size() + 1;
  const std::size_t ns = p.speed_edges.size() + 1;
  for (std::size_t s = 0; s < ns; ++s)
    for (std::size_t i = 0; i < np; ++i)
      for (std::size_t j = 0; j < nn; ++j) {
        const auto& a = p.pdfs[p.cell_pdf[(s * np + i) * nn + j]];
        const auto& b = p.pdfs[p.cell_pdf[(s * np + i) * nn + (nn - 1 - j)]];
        if (!same_pdf(a.a_par, b.a_par, tol) || !mirror_equal(a.a_perp, b.a_perp, tol))
          return false;
      }
  const auto& st = p.pdfs[p.standing_pdf];
  return mirror_equal(st.a_perp, st.a_perp, tol);
}

}  // namespace hrisk::abstraction
