// The kernel-level integrals of Abstraction::build: the probability that the body-frame
// acceleration U ~ (a_par, a_perp) pdfs lands in a rotated world-frame rectangle.

#include "abstraction/detail/quadrature.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hrisk::abstraction {

namespace detail {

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

}  // namespace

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

}  // namespace detail

namespace {

using detail::FastPdf;

double cell_probability_fast(const FastPdf& g1, const FastPdf& g2, double c, double s, int ax,
                             int ay, double da, double tol, double& error) {
  return detail::rect_probability_fast(g1, g2, c, s, (ax - 0.5) * da, (ax + 0.5) * da,
                                       (ay - 0.5) * da, (ay + 0.5) * da, tol, error);
}

}  // namespace

double cell_probability(const models::MotionPdfs& pdfs, double c, double s, int ax, int ay,
                        double da, double tolerance, double& error) {
  const FastPdf g1(pdfs.a_par), g2(pdfs.a_perp);
  return cell_probability_fast(g1, g2, c, s, ax, ay, da, tolerance, error);
}

double rect_probability(const models::MotionPdfs& pdfs, double c, double s, double x0, double x1,
                        double y0, double y1, double tolerance, double& error) {
  const FastPdf g1(pdfs.a_par), g2(pdfs.a_perp);
  return detail::rect_probability_fast(g1, g2, c, s, x0, x1, y0, y1, tolerance, error);
}

}  // namespace hrisk::abstraction
