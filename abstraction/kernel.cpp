#include "abstraction/kernel.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <numbers>
#include <numeric>
#include <set>
#include <stdexcept>

#include "abstraction/detail/sha256.hpp"
#include "models/parallel_for.hpp"

namespace hrisk::abstraction {

namespace {

// The 15-point Gauss-Kronrod rule and its embedded 7-point Gauss rule on [-1, 1] (QUADPACK's
// qk15; Piessens et al., "QUADPACK", 1983): the difference of the two estimates the error of
// the 7-point rule and bounds, very conservatively, that of the 15-point one.
constexpr double kXgk[8] = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.000000000000000000000000000000000};
constexpr double kWgk[8] = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
constexpr double kWg[4] = {0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                           0.381830050505118944950369775488975,
                           0.417959183673469387755102040816327};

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

struct Pt {
  double x, y;
};

// Sutherland-Hodgman clipping of a convex polygon against one axis-aligned half-plane.
int clip(const Pt* in, int n, Pt* out, int axis, double bound, bool keep_below) {
  auto inside = [&](const Pt& p) {
    const double v = axis == 0 ? p.x : p.y;
    return keep_below ? v <= bound : v >= bound;
  };
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const Pt& p = in[i];
    const Pt& q = in[(i + 1) % n];
    const bool ip = inside(p), iq = inside(q);
    if (ip) out[m++] = p;
    if (ip != iq) {
      const double pv = axis == 0 ? p.x : p.y, qv = axis == 0 ? q.x : q.y;
      const double t = (bound - pv) / (qv - pv);
      Pt r{p.x + t * (q.x - p.x), p.y + t * (q.y - p.y)};
      if (axis == 0)
        r.x = bound;
      else
        r.y = bound;
      out[m++] = r;
    }
  }
  return m;
}

// Integral of g1(u1) g2(u2) over a convex polygon: outer variable u1, split at the vertices'
// u1 so that on each slab the u2 extent is linear in u1 and the integrand f(u1) =
// g1(u1) * P2(lo(u1), hi(u1)) is analytic; adaptive Gauss-Kronrod on each slab, with the
// Gauss-Kronrod 7/15 pair: |K15 - G7| is the error estimate (Davis & Rabinowitz, "Methods of
// Numerical Integration", 2nd ed., section 6.2: comparison of two rules).
double integrate_polygon(const Pt* poly, int n, const FastPdf& g1, const FastPdf& g2, double tol,
                         double& error) {
  // Breakpoints: the vertices, and near each kernel of g1 (its centre and +-2, +-6 widths)
  // so that a kernel much narrower than the cell is never stepped over by the rules' nodes.
  double xs[64];
  double first = poly[0].x, last = poly[0].x;
  for (int i = 0; i < n; ++i) {
    xs[i] = poly[i].x;
    first = std::min(first, poly[i].x);
    last = std::max(last, poly[i].x);
  }
  int nx = n;
  for (const FastPdf::Term& t : g1.terms) {
    const double w = 1 / t.inv_width;
    for (double b :
         {t.centre, t.centre - 2 * w, t.centre + 2 * w, t.centre - 6 * w, t.centre + 6 * w})
      if (b > first && b < last && nx < 64) xs[nx++] = b;
  }
  std::sort(xs, xs + nx);
  auto f = [&](double u) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int i = 0; i < n; ++i) {
      const Pt& p = poly[i];
      const Pt& q = poly[(i + 1) % n];
      if (p.x == q.x) continue;
      if (u < std::min(p.x, q.x) || u > std::max(p.x, q.x)) continue;
      const double y = p.y + (u - p.x) * (q.y - p.y) / (q.x - p.x);
      lo = std::min(lo, y);
      hi = std::max(hi, y);
    }
    if (!(lo < hi)) return 0.0;
    return g1.pdf(u) * g2.prob(lo, hi);
  };
  double total = 0;
  struct Piece {
    double x0, x1;
    int depth;
  };
  Piece stack[64];
  for (int k = 0; k + 1 < nx; ++k) {
    if (!(xs[k + 1] > xs[k])) continue;
    int top = 0;
    stack[top++] = {xs[k], xs[k + 1], 0};
    while (top > 0) {
      const Piece pc = stack[--top];
      const double h = 0.5 * (pc.x1 - pc.x0), m = 0.5 * (pc.x1 + pc.x0);
      const double fc = f(m);
      double k15 = kWgk[7] * fc, g7 = kWg[3] * fc;
      for (int i = 0; i < 7; ++i) {
        const double s2 = f(m - h * kXgk[i]) + f(m + h * kXgk[i]);
        k15 += kWgk[i] * s2;
        if (i % 2 == 1) g7 += kWg[i / 2] * s2;
      }
      k15 *= h;
      g7 *= h;
      const double d = std::abs(k15 - g7);
      if (d <= tol || pc.depth >= 40 || top + 2 > 64) {
        total += k15;
        error += d;
      } else {
        stack[top++] = {pc.x0, m, pc.depth + 1};
        stack[top++] = {m, pc.x1, pc.depth + 1};
      }
    }
  }
  return total;
}

// The probability that U = R^T a lands in the world rectangle [x0, x1) x [y0, y1): the
// rectangle rotated into the body frame, clipped to the pdfs' support, integrated.
double rect_probability_fast(const FastPdf& g1, const FastPdf& g2, double c, double s, double x0,
                             double x1, double y0, double y1, double tol, double& error) {
  if (c == 1.0 && s == 0.0) return g1.prob(x0, x1) * g2.prob(y0, y1);
  // U = R^T a: u1 = c x + s y, u2 = -s x + c y (counter-clockwise order is kept).
  const Pt corners[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  Pt p[16], q[16];
  for (int i = 0; i < 4; ++i)
    p[i] = {c * corners[i].x + s * corners[i].y, -s * corners[i].x + c * corners[i].y};
  int n = 4;
  n = clip(p, n, q, 0, g1.lo, false);
  if (n < 3) return 0;
  n = clip(q, n, p, 0, g1.hi, true);
  if (n < 3) return 0;
  n = clip(p, n, q, 1, g2.lo, false);
  if (n < 3) return 0;
  n = clip(q, n, p, 1, g2.hi, true);
  if (n < 3) return 0;
  return integrate_polygon(p, n, g1, g2, tol, error);
}

double cell_probability_fast(const FastPdf& g1, const FastPdf& g2, double c, double s, int ax,
                             int ay, double da, double tol, double& error) {
  return rect_probability_fast(g1, g2, c, s, (ax - 0.5) * da, (ax + 0.5) * da, (ay - 0.5) * da,
                               (ay + 0.5) * da, tol, error);
}

// Runs f(i) for i in [0, n) on `threads` threads (models::parallel_for: a worker's exception
// reaches the caller); a progress bar on stderr if asked.
void parallel_for(std::size_t n, unsigned threads, bool progress, const char* what,
                  const std::function<void(std::size_t)>& f) {
  int shown = -1;
  auto show = [&](std::size_t d, std::size_t total) {
    const int pct = total ? static_cast<int>(100 * d / total) : 100;
    if (pct == shown) return;
    shown = pct;
    const int w = 40, fill = pct * w / 100;
    std::fprintf(stderr, "\r%s [%.*s%*s] %3d%% (%zu/%zu)", what, fill,
                 "========================================", w - fill, "", pct, d, total);
    std::fflush(stderr);
  };
  models::parallel_for(n, threads, f, progress ? models::Progress(show) : models::Progress());
  if (progress) {
    show(n, n);
    std::fprintf(stderr, "\n");
  }
}

struct KernelResult {
  std::vector<StoredSuccessor> successors;
  double epsilon = 0, error = 0, speed = 0, accel = 0, cut = 0;
};

struct Job {
  int vx, vy;  // the stored (fundamental-quadrant) velocity cell
  std::uint32_t pdf;
  bool standing;
};

void append_bytes(std::string& s, const void* p, std::size_t n) {
  s.append(static_cast<const char*>(p), n);
}
void append_double(std::string& s, double x) { append_bytes(s, &x, sizeof x); }
void append_pdf(std::string& s, const models::KernelSumPdf& f) {
  append_double(s, f.lower());
  append_double(s, f.upper());
  const std::uint64_t n = f.kernels().size();
  append_bytes(s, &n, sizeof n);
  for (const models::Kernel& k : f.kernels()) {
    append_double(s, k.weight);
    append_double(s, k.centre);
    append_double(s, k.width);
  }
}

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

double support_radius(const models::MotionPdfs& m) {
  const double u1 = std::max(std::abs(m.a_par.lower()), std::abs(m.a_par.upper()));
  const double u2 = std::max(std::abs(m.a_perp.lower()), std::abs(m.a_perp.upper()));
  return std::hypot(u1, u2);
}

}  // namespace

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

double cell_probability(const models::MotionPdfs& pdfs, double c, double s, int ax, int ay,
                        double da, double tolerance, double& error) {
  const FastPdf g1(pdfs.a_par), g2(pdfs.a_perp);
  return cell_probability_fast(g1, g2, c, s, ax, ay, da, tolerance, error);
}

double rect_probability(const models::MotionPdfs& pdfs, double c, double s, double x0, double x1,
                        double y0, double y1, double tolerance, double& error) {
  const FastPdf g1(pdfs.a_par), g2(pdfs.a_perp);
  return rect_probability_fast(g1, g2, c, s, x0, x1, y0, y1, tolerance, error);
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

std::string motion_model_checksum(const models::HumanMotionParameters& p) {
  // dt is left out: an abstraction may apply the pdfs at another step (see hrisk abstract).
  std::string s = "hrisk-motion-parameters-1";
  append_double(s, p.standing_speed);
  for (const auto* e : {&p.speed_edges, &p.a_par_edges, &p.a_perp_edges}) {
    const std::uint64_t n = e->size();
    append_bytes(s, &n, sizeof n);
    for (double x : *e) append_double(s, x);
  }
  for (std::size_t i : p.cell_pdf) {
    const std::uint64_t v = i;
    append_bytes(s, &v, sizeof v);
  }
  const std::uint64_t st = p.standing_pdf;
  append_bytes(s, &st, sizeof st);
  for (const models::MotionPdfs& m : p.pdfs) {
    append_pdf(s, m.a_par);
    append_pdf(s, m.a_perp);
  }
  return detail::sha256_hex(s);
}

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

namespace {

// The stored velocity cells: V = 0 and the quadrant Vx > 0, Vy >= 0.
std::vector<std::pair<int, int>> stored_velocities(const Grid& g, const KernelOptions& o) {
  std::vector<std::pair<int, int>> out;
  const int nv = g.velocity_radius();
  if (o.velocities.empty()) {
    for (int x = 0; x <= nv; ++x)
      for (int y = 0; y <= nv; ++y)
        if ((x > 0 || y == 0) && g.has_velocity(x, y)) out.emplace_back(x, y);
    return out;
  }
  std::set<std::pair<int, int>> s;
  for (auto [vx, vy] : o.velocities) {
    if (!g.has_velocity(vx, vy)) continue;
    int x = vx, y = vy;
    for (int r = 0; r < 4 && !((x > 0 && y >= 0) || (x == 0 && y == 0)); ++r) {
      const int t = x;  // rotate clockwise until in the quadrant
      x = y;
      y = -t;
    }
    s.emplace(x, y);
  }
  return {s.begin(), s.end()};
}

}  // namespace

BuildEstimate Abstraction::estimate(const Grid& g, const models::HumanMotionParameters& model,
                                    const KernelOptions& o) {
  BuildEstimate e;
  const ClassRule rule = ClassRule::from(model);
  const std::size_t np = rule.a_par_edges.size() + 1, nn = rule.a_perp_edges.size() + 1;
  const int nv = g.velocity_radius();
  std::size_t v0_count = 0, succ = 0;
  double widest = 0;
  for (const auto& m : model.pdfs)
    widest =
        std::max({widest, m.a_par.upper() - m.a_par.lower(), m.a_perp.upper() - m.a_perp.lower()});
  // Pieces per axis: the position cells across the support (within the acceleration grid),
  // a fraction of them halved on even-factor grids.
  const int kv = g.dv_factor(), ka = g.da_factor();
  const int period = std::lcm(kv, ka);
  int halved = 0;  // position cells j in one period split at j (an even factor's cell edge)
  for (int j = 0; j < period; ++j)
    halved += (kv % 2 == 0 && (j + kv / 2) % kv == 0) || (ka % 2 == 0 && (j + ka / 2) % ka == 0);
  const double split = static_cast<double>(halved) / period;
  const double side =
      std::min(widest / g.accel_unit() + 2, ka * (2.0 * g.accel_radius() + 1)) * (1 + split);
  const std::size_t per_kernel = static_cast<std::size_t>(side * side);
  // Distinct pdfs per speed bin.
  std::vector<std::size_t> per_speed(rule.speed_edges.size() + 1);
  for (std::size_t s = 0; s < per_speed.size(); ++s) {
    std::set<std::uint32_t> d(rule.cell_pdf.begin() + s * np * nn,
                              rule.cell_pdf.begin() + (s + 1) * np * nn);
    per_speed[s] = d.size();
  }
  if (o.velocities.empty()) {
    for (int x = 0; x <= nv; ++x)
      for (int y = 0; y <= nv; ++y) {
        if (!((x > 0 || y == 0) && g.has_velocity(x, y))) continue;
        ++v0_count;
        std::size_t k = 1;
        if (!models::standing_cell(x, y, g.dv(), rule.standing_speed)) {
          const double speed = models::cell_speed(x, y, g.dv());
          const auto s = std::upper_bound(rule.speed_edges.begin(), rule.speed_edges.end(), speed) -
                         rule.speed_edges.begin();
          k = per_speed[s];
        }
        e.kernels += k;
      }
  } else {
    const auto v = stored_velocities(g, o);
    v0_count = v.size();
    e.kernels = v.size() * np * nn;
  }
  succ = e.kernels * per_kernel;
  e.successors = succ;
  // Per-kernel lists, the final table and the file payload while saving (freed small blocks
  // stay in the allocator): three copies at the peak, measured 3.0 GiB at 1 cm.
  e.peak_bytes = 3 * succ * sizeof(StoredSuccessor) + e.kernels * 4 * sizeof(double) +
                 static_cast<std::size_t>(nv + 1) * (nv + 1) * rule.num_pdfs * sizeof(std::int32_t);
  (void)v0_count;
  return e;
}

Abstraction Abstraction::build(const Grid& grid, const models::HumanMotionParameters& model,
                               const KernelOptions& o, BuildStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  if (o.headings < 8 || o.headings % 8 != 0)
    throw std::invalid_argument("KernelOptions::headings must be a positive multiple of 8");
  Abstraction a;
  a.grid_ = grid;
  a.rule_ = ClassRule::from(model);
  a.model_checksum_ = abstraction::motion_model_checksum(model);
  a.cut_ = o.cut;
  const int nv = grid.velocity_radius(), na = grid.accel_radius();
  const int kv = grid.dv_factor(), ka = grid.da_factor();
  // Integration cells are the pieces of the position/velocity/acceleration refinement, in
  // units of dx/dt^2 (on the aligned grid: the acceleration cells themselves).
  const double unit = grid.accel_unit();
  const std::uint32_t npdf = a.rule_.num_pdfs;
  Tables tab;
  tab.kernel_of.assign(static_cast<std::size_t>(nv + 1) * (nv + 1) * npdf, -1);
  const bool progress = o.progress && isatty(2);

  std::vector<FastPdf> g1, g2;
  for (const auto& m : model.pdfs) {
    g1.emplace_back(m.a_par);
    g2.emplace_back(m.a_perp);
  }

  // Jobs: every (stored velocity cell, pdf) pair some acceleration cell of the grid selects.
  std::vector<Job> jobs;
  for (auto [x, y] : stored_velocities(grid, o)) {
    std::vector<bool> used(npdf, false);
    for (int ax = -na; ax <= na; ++ax)
      for (int ay = -na; ay <= na; ++ay) used[a.pdf_of(x, y, ax, ay)] = true;
    const bool standing = a.pdf_of(x, y, 0, 0) == a.rule_.standing_pdf &&
                          models::standing_cell(x, y, grid.dv(), a.rule_.standing_speed);
    for (std::uint32_t p = 0; p < npdf; ++p)
      if (used[p]) jobs.push_back({x, y, p, standing});
  }

  // The standing class: the kernel averaged over headings theta_k = 2 pi (k + 1/2) / N (a set
  // invariant under quarter turns), with the mean over every other heading as the error
  // estimate of the average.
  const std::uint32_t sp = a.rule_.standing_pdf;
  const int K = static_cast<int>(std::floor(support_radius(model.pdfs[sp]) / unit + 0.5)) + 1;
  const std::vector<AccelPiece> around = grid.pieces(-K, K);
  const int side = static_cast<int>(around.size());
  std::vector<double> avg, avg_half;
  double standing_int_error = 0;
  const bool any_standing =
      std::any_of(jobs.begin(), jobs.end(), [](const Job& j) { return j.standing; });
  if (any_standing) {
    const int n = o.headings;
    std::vector<std::vector<double>> per(n, std::vector<double>(side * side, 0.0));
    std::vector<double> errs(n, 0.0);
    parallel_for(n, o.threads, progress, "standing class", [&](std::size_t k) {
      const double th = 2 * std::numbers::pi * (k + 0.5) / n;
      const double c = std::cos(th), s = std::sin(th);
      for (int ix = 0; ix < side; ++ix)
        for (int iy = 0; iy < side; ++iy) {
          const AccelPiece &px = around[ix], &py = around[iy];
          per[k][ix * side + iy] =
              rect_probability_fast(g1[sp], g2[sp], c, s, px.lo * unit, px.hi * unit, py.lo * unit,
                                    py.hi * unit, o.tolerance, errs[k]);
        }
    });
    avg.assign(side * side, 0.0);
    avg_half.assign(side * side, 0.0);
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < side * side; ++i) {
        avg[i] += per[k][i] / n;
        if (k % 2 == 0) avg_half[i] += per[k][i] / (n / 2);
      }
    for (double e : errs) standing_int_error = std::max(standing_int_error, e);
  }

  std::vector<KernelResult> results(jobs.size());
  auto classify = [&](KernelResult& r, std::vector<StoredSuccessor>& kept, int vx, int vy,
                      const AccelPiece& px, const AccelPiece& py, double p) {
    if (!grid.has_accel(px.a, py.a)) {
      r.accel += p;
    } else if (!grid.has_velocity(vx + px.m, vy + py.m)) {
      r.speed += p;
    } else if (p <= o.cut) {
      r.cut += p;
    } else {
      auto c = [](int v) { return static_cast<std::int16_t>(v); };
      kept.push_back(StoredSuccessor::encode(
          {c(px.a), c(py.a), c(px.j), c(py.j), c(px.m), c(py.m), p}, kv, ka));
    }
  };
  parallel_for(jobs.size(), o.threads, progress, "kernels", [&](std::size_t i) {
    const Job& j = jobs[i];
    KernelResult& r = results[i];
    // A per-thread scratch list, copied once at its final size (no growth slack kept).
    thread_local std::vector<StoredSuccessor> kept;
    kept.clear();
    if (j.standing) {
      for (int ix = 0; ix < side; ++ix)
        for (int iy = 0; iy < side; ++iy) {
          const double p = avg[ix * side + iy];
          if (p > 0) classify(r, kept, j.vx, j.vy, around[ix], around[iy], p);
        }
      r.error = standing_int_error;
    } else {
      const double norm = std::hypot(j.vx, j.vy);
      const double c = j.vy == 0 ? 1.0 : j.vx / norm, s = j.vy == 0 ? 0.0 : j.vy / norm;
      const FastPdf &f1 = g1[j.pdf], &f2 = g2[j.pdf];
      double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
      for (double u1 : {f1.lo, f1.hi})
        for (double u2 : {f2.lo, f2.hi}) {
          const double x = c * u1 - s * u2, y = s * u1 + c * u2;
          xmin = std::min(xmin, x), xmax = std::max(xmax, x);
          ymin = std::min(ymin, y), ymax = std::max(ymax, y);
        }
      const std::vector<AccelPiece> xs = grid.pieces(xmin / unit, xmax / unit);
      const std::vector<AccelPiece> ys = grid.pieces(ymin / unit, ymax / unit);
      for (const AccelPiece& px : xs)
        for (const AccelPiece& py : ys) {
          const double p = rect_probability_fast(f1, f2, c, s, px.lo * unit, px.hi * unit,
                                                 py.lo * unit, py.hi * unit, o.tolerance, r.error);
          if (p > 0) classify(r, kept, j.vx, j.vy, px, py, p);
        }
    }
    r.epsilon = r.accel + r.speed + r.cut;
    r.successors.assign(kept.begin(), kept.end());
  });

  std::size_t total = 0;
  for (const auto& r : results) total += r.successors.size();
  tab.successors.reserve(total);
  tab.offsets.reserve(jobs.size() + 1);
  tab.offsets.push_back(0);
  BuildStats st;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const Job& j = jobs[i];
    const std::size_t v0 = static_cast<std::size_t>(j.vx) * (nv + 1) + j.vy;
    tab.kernel_of[v0 * npdf + j.pdf] = static_cast<std::int32_t>(i);
    KernelResult& r = results[i];
    tab.successors.insert(tab.successors.end(), r.successors.begin(), r.successors.end());
    tab.offsets.push_back(tab.successors.size());
    tab.epsilon.push_back(r.epsilon);
    tab.error.push_back(r.error);
    st.max_integration_error = std::max(st.max_integration_error, r.error);
    st.max_truncation = std::max(st.max_truncation, r.epsilon);
    st.mass_speed = std::max(st.mass_speed, r.speed);
    st.mass_accel = std::max(st.mass_accel, r.accel);
    st.mass_cut = std::max(st.mass_cut, r.cut);
    std::vector<StoredSuccessor>().swap(r.successors);
  }
  if (any_standing)
    for (std::size_t i = 0; i < avg.size(); ++i) st.heading_error += std::abs(avg[i] - avg_half[i]);
  a.bind(std::make_shared<const Tables>(std::move(tab)));
  st.kernels = a.num_kernels();
  st.successors = a.num_successors();
  st.bytes = a.memory_bytes();
  st.reflection_symmetric = reflection_symmetric(model);
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (stats) *stats = st;
  return a;
}

}  // namespace hrisk::abstraction
