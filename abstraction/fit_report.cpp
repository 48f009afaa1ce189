#include "abstraction/fit_report.hpp"

#include <algorithm>
#include <cmath>

namespace hrisk::abstraction {

double histogram_bins(const std::vector<Transition>& transitions, double width,
                      const std::optional<std::vector<double>>& support) {
  if (support && support->size() == 2) return ((*support)[1] - (*support)[0]) / width;
  if (transitions.empty()) return 0;  // no quantile of nothing (all.size() - 1 would wrap)
  std::vector<double> all;
  all.reserve(2 * transitions.size());
  for (const Transition& t : transitions) {
    all.push_back(std::abs(t.next_par));
    all.push_back(std::abs(t.next_perp));
  }
  const auto q =
      all.begin() + static_cast<std::ptrdiff_t>(0.999 * static_cast<double>(all.size() - 1));
  std::nth_element(all.begin(), q, all.end());
  return 2 * std::max(1.0, std::ceil(*q / width - 0.5)) + 1;
}

BinEdgesProblem check_bin_edges(const BinEdges& e, double standing_speed) {
  for (std::size_t i = 0; i < e.speed.size(); ++i)
    if (!(e.speed[i] > standing_speed) || (i > 0 && !(e.speed[i] > e.speed[i - 1])))
      return BinEdgesProblem::speed;
  for (const auto* v : {&e.a_par, &e.a_perp})
    for (std::size_t i = 1; i < v->size(); ++i)
      if (!((*v)[i] > (*v)[i - 1])) return BinEdgesProblem::accel;
  return BinEdgesProblem::none;
}

FitSummary summarize_fit(const MotionModelFit& f) {
  FitSummary s;
  for (const CellAssignment& c : f.cells)
    if (f.pdfs[c.pdf].id != cell_id(c.bin)) ++s.pooled_cells;
  HeldOutOutcome& o = s.held_out;
  for (const PdfFit& p : f.pdfs) {
    if (p.test == 0) continue;
    ++o.pdfs;
    int wins = 0;
    for (const ComponentFit* c : {&p.a_par, &p.a_perp}) {
      ++o.components;
      if (c->kernels_metrics.heldout_loglik > c->gaussian_metrics.heldout_loglik) {
        ++o.kernel_wins;
        ++wins;
      }
    }
    if (wins == 2) ++o.pdf_wins;
  }
  return s;
}

}  // namespace hrisk::abstraction
