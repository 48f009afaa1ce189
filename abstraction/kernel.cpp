// The kernel tables and their lookups: the class rule (which pdf serves a cell class), the
// stored quadrant and quarter-turn rotation, the successor record's encoding, and the tables
// built, parsed or mapped from a file (abstraction/detail/kernel_tables.hpp).

#include "abstraction/kernel.hpp"

#include <algorithm>
#include <memory>
#include <stdexcept>

#include "abstraction/detail/kernel_tables.hpp"

namespace hrisk::abstraction {

ClassRule ClassRule::from(const models::HumanMotionParameters& p) {
  ClassRule r;
  r.standing_speed = p.standing_speed;
  r.speed_edges = p.speed_edges;
  r.a_par_edges = p.a_par_edges;
  r.a_perp_edges = p.a_perp_edges;
  for (std::size_t i : p.cell_pdf) r.cell_pdf.push_back(static_cast<std::uint32_t>(i));
  r.standing_pdf = static_cast<std::uint32_t>(p.standing_pdf);
  r.num_pdfs = static_cast<std::uint32_t>(p.pdfs.size());
  return r;
}

StoredSuccessor StoredSuccessor::encode(const Successor& s, int kv, int ka) {
  auto small = [](int v) {
    if (v < -128 || v > 127) throw std::out_of_range("StoredSuccessor: offset beyond 8 bits");
    return static_cast<std::int8_t>(v);
  };
  return {s.ax,
          s.ay,
          small(s.jx - ka * s.ax),
          small(s.jy - ka * s.ay),
          small(s.mx - velocity_base(s.jx, kv)),
          small(s.my - velocity_base(s.jy, kv)),
          s.probability};
}

std::uint32_t Abstraction::pdf_of(int vx, int vy, int ax, int ay) const {
  if (models::standing_cell(vx, vy, grid_.dv(), rule_.standing_speed)) return rule_.standing_pdf;
  const double norm = models::cell_speed(vx, vy, 1.0);  // |V| in cells
  const double speed = norm * grid_.dv();
  // R(V)^T A da with integer products, so that rotated classes give identical values.
  const double k = grid_.da() / norm;
  const double a_par = (static_cast<double>(vx) * ax + static_cast<double>(vy) * ay) * k;
  const double a_perp = (static_cast<double>(vx) * ay - static_cast<double>(vy) * ax) * k;
  auto bin = [](const std::vector<double>& edges, double x) {
    return static_cast<std::size_t>(std::upper_bound(edges.begin(), edges.end(), x) -
                                    edges.begin());
  };
  const std::size_t s = bin(rule_.speed_edges, speed);
  const std::size_t i = bin(rule_.a_par_edges, a_par);
  const std::size_t j = bin(rule_.a_perp_edges, a_perp);
  const std::size_t np = rule_.a_par_edges.size() + 1, nn = rule_.a_perp_edges.size() + 1;
  return rule_.cell_pdf[(s * np + i) * nn + j];
}

namespace {

/// The stored quadrant (Vx > 0, Vy >= 0, or V = 0) of velocity cell V: the quarter turns r
/// that take the stored kernel to V's, and the stored cell (x0, y0).
void stored_quadrant(int vx, int vy, int& r, int& x0, int& y0) {
  if (vx == 0 && vy == 0) {
    r = 0, x0 = 0, y0 = 0;
  } else if (vx > 0 && vy >= 0) {
    r = 0, x0 = vx, y0 = vy;
  } else if (vx <= 0 && vy > 0) {
    r = 1, x0 = vy, y0 = -vx;
  } else if (vx < 0 && vy <= 0) {
    r = 2, x0 = -vx, y0 = -vy;
  } else {
    r = 3, x0 = -vy, y0 = vx;
  }
}

}  // namespace

std::int32_t Abstraction::stored_kernel_id(int vx, int vy, std::uint32_t pdf, int& r) const {
  int x0, y0;
  stored_quadrant(vx, vy, r, x0, y0);
  const std::size_t v0 = static_cast<std::size_t>(x0) * (grid_.velocity_radius() + 1) + y0;
  return kernel_of_[v0 * rule_.num_pdfs + pdf];
}

KernelView Abstraction::view(std::int32_t id, int r) const {
  const std::span<const StoredSuccessor> base(successors_.data() + offsets_[id],
                                              offsets_[id + 1] - offsets_[id]);
  return {base, r, epsilon_[id], grid_.dv_factor(), grid_.da_factor()};
}

std::int32_t Abstraction::kernel_id(int vx, int vy, int ax, int ay, int& r) const {
  if (!grid_.has_velocity(vx, vy) || !grid_.has_accel(ax, ay)) return -2;
  return stored_kernel_id(vx, vy, pdf_of(vx, vy, ax, ay), r);
}

bool Abstraction::has_kernel(int vx, int vy, int ax, int ay) const {
  int r = 0;
  return kernel_id(vx, vy, ax, ay, r) >= 0;
}

KernelView Abstraction::successors(int vx, int vy, int ax, int ay) const {
  int r = 0;
  const std::int32_t id = kernel_id(vx, vy, ax, ay, r);
  if (id == -2) throw std::out_of_range("successors: the cell class is outside the grid");
  if (id < 0) throw std::out_of_range("successors: the kernel of this class was not built");
  return view(id, r);
}

std::optional<KernelView> Abstraction::kernel(int vx, int vy, std::uint32_t pdf) const {
  if (!grid_.has_velocity(vx, vy) || pdf >= rule_.num_pdfs) return std::nullopt;
  int r = 0;
  const std::int32_t id = stored_kernel_id(vx, vy, pdf, r);
  if (id < 0) return std::nullopt;
  return view(id, r);
}

double Abstraction::truncation(int vx, int vy, int ax, int ay) const {
  return successors(vx, vy, ax, ay).truncation();
}

double Abstraction::error_estimate(int vx, int vy, int ax, int ay) const {
  int r = 0;
  const std::int32_t id = kernel_id(vx, vy, ax, ay, r);
  if (id < 0) throw std::out_of_range("error_estimate: no kernel for this class");
  return error_[id];
}

std::size_t Abstraction::memory_bytes() const {
  return kernel_of_.size() * sizeof(std::int32_t) + offsets_.size() * sizeof(std::uint64_t) +
         (epsilon_.size() + error_.size()) * sizeof(double) +
         successors_.size() * sizeof(StoredSuccessor);
}

Abstraction::Tables Abstraction::tables() const {
  return {{kernel_of_.begin(), kernel_of_.end()},
          {offsets_.begin(), offsets_.end()},
          {epsilon_.begin(), epsilon_.end()},
          {error_.begin(), error_.end()},
          {successors_.begin(), successors_.end()}};
}

void Abstraction::bind(std::shared_ptr<const Tables> t) {
  kernel_of_ = t->kernel_of;
  offsets_ = t->offsets;
  epsilon_ = t->epsilon;
  error_ = t->error;
  successors_ = t->successors;
  storage_ = std::move(t);
}

Abstraction Abstraction::from_tables(const Grid& grid, ClassRule rule, std::string checksum,
                                     double cut, Tables t) {
  Abstraction a;
  a.grid_ = grid;
  a.rule_ = std::move(rule);
  a.model_checksum_ = std::move(checksum);
  a.cut_ = cut;
  a.bind(std::make_shared<const Tables>(std::move(t)));
  return a;
}

Abstraction Abstraction::from_views(const Grid& grid, ClassRule rule, std::string checksum,
                                    double cut, Views v, std::shared_ptr<const void> owner) {
  Abstraction a;
  a.grid_ = grid;
  a.rule_ = std::move(rule);
  a.model_checksum_ = std::move(checksum);
  a.cut_ = cut;
  a.kernel_of_ = v.kernel_of;
  a.offsets_ = v.offsets;
  a.epsilon_ = v.epsilon;
  a.error_ = v.error;
  a.successors_ = v.successors;
  a.storage_ = std::move(owner);
  return a;
}

}  // namespace hrisk::abstraction
