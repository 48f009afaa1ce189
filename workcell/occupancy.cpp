#include "workcell/occupancy.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace hrisk::workcell {

Cell cell_of(double x, double y, double dx) {
  return {static_cast<int>(std::floor(x / dx)), static_cast<int>(std::floor(y / dx))};
}

Eigen::Vector2d cell_centre(const Cell& cell, double dx) {
  return {(cell.i + 0.5) * dx, (cell.j + 0.5) * dx};
}

CellSet CellSet::from_rows(int row_min, std::vector<std::vector<CellInterval>> rows) {
  CellSet set;
  std::size_t first = 0;
  while (first < rows.size() && rows[first].empty()) ++first;
  std::size_t last = rows.size();
  while (last > first && rows[last - 1].empty()) --last;
  if (first == last) return set;
  set.row_min_ = row_min + static_cast<int>(first);
  set.offsets_.push_back(0);
  for (std::size_t r = first; r < last; ++r) {
    auto& row = rows[r];
    std::sort(row.begin(), row.end(),
              [](const CellInterval& a, const CellInterval& b) { return a.lo < b.lo; });
    const std::size_t begin = set.intervals_.size();
    for (const auto& iv : row) {
      if (iv.hi < iv.lo) continue;
      if (set.intervals_.size() > begin && iv.lo <= set.intervals_.back().hi + 1)
        set.intervals_.back().hi = std::max(set.intervals_.back().hi, iv.hi);
      else
        set.intervals_.push_back(iv);
    }
    set.offsets_.push_back(static_cast<std::uint32_t>(set.intervals_.size()));
  }
  return set;
}

std::size_t CellSet::size() const {
  std::size_t n = 0;
  for (const auto& iv : intervals_) n += static_cast<std::size_t>(iv.hi - iv.lo + 1);
  return n;
}

std::vector<Cell> CellSet::cells() const {
  std::vector<Cell> out;
  out.reserve(size());
  if (empty()) return out;
  for (int j = row_min(); j <= row_max(); ++j)
    for (const auto& iv : row(j))
      for (int i = iv.lo; i <= iv.hi; ++i) out.push_back({i, j});
  return out;
}

CellSet CellSet::united(const CellSet& other) const {
  if (empty()) return other;
  if (other.empty()) return *this;
  const int lo = std::min(row_min(), other.row_min());
  const int hi = std::max(row_max(), other.row_max());
  std::vector<std::vector<CellInterval>> rows(static_cast<std::size_t>(hi - lo + 1));
  for (const CellSet* s : {this, &other})
    for (int j = s->row_min(); j <= s->row_max(); ++j)
      for (const auto& iv : s->row(j)) rows[static_cast<std::size_t>(j - lo)].push_back(iv);
  return from_rows(lo, std::move(rows));
}

namespace {

struct Extent {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double x) {
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  bool empty() const { return lo > hi; }
};

// x-extent of the disk (c, r) within the closed strip y_lo ≤ y ≤ y_hi.
void add_disk(Extent& e, const Eigen::Vector2d& c, double r, double y_lo, double y_hi) {
  const double dy = std::max({0.0, y_lo - c.y(), c.y() - y_hi});
  if (dy > r) return;
  const double half = std::sqrt(r * r - dy * dy);
  e.add(c.x() - half);
  e.add(c.x() + half);
}

// x-extent of the segment [p, q] within the closed strip.
void add_segment(Extent& e, const Eigen::Vector2d& p, const Eigen::Vector2d& q, double y_lo,
                 double y_hi) {
  const double dy = q.y() - p.y();
  double t0 = 0, t1 = 1;
  if (dy == 0) {
    if (p.y() < y_lo || p.y() > y_hi) return;
  } else {
    double a = (y_lo - p.y()) / dy, b = (y_hi - p.y()) / dy;
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    if (t0 > t1) return;
  }
  e.add(p.x() + t0 * (q.x() - p.x()));
  e.add(p.x() + t1 * (q.x() - p.x()));
}

// Rows that the capsule (a, b, r) may touch, with a margin of one for closed strips.
std::pair<int, int> capsule_row_range(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double r,
                                      double dx) {
  return {static_cast<int>(std::floor((std::min(a.y(), b.y()) - r) / dx)) - 1,
          static_cast<int>(std::floor((std::max(a.y(), b.y()) + r) / dx)) + 1};
}

// Calls sink(j, interval) for each row j of capsule_cells(a, b, radius, dx).
template <class Sink>
void for_each_capsule_row(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double radius,
                          double dx, Sink&& sink) {
  // The capsule C is convex, so C ∩ (row strip) is convex and its x-extent is attained on ∂C,
  // which lies in the two end disks and the two side segments (offset by ±radius along the
  // normal): the hull of their extents within the strip is exact. Closed squares and strips
  // count touching cells; the guard absorbs rounding.
  const double r = std::max(0.0, radius) + 1e-9;
  const auto [j_lo, j_hi] = capsule_row_range(a, b, r, dx);
  const Eigen::Vector2d ab = b - a;
  const double len = ab.norm();
  const Eigen::Vector2d n =
      len > 0 ? Eigen::Vector2d(-ab.y() / len, ab.x() / len) : Eigen::Vector2d::Zero();
  for (int j = j_lo; j <= j_hi; ++j) {
    const double y_lo = j * dx, y_hi = (j + 1) * dx;
    Extent e;
    add_disk(e, a, r, y_lo, y_hi);
    add_disk(e, b, r, y_lo, y_hi);
    if (len > 0) {
      add_segment(e, a + r * n, b + r * n, y_lo, y_hi);
      add_segment(e, a - r * n, b - r * n, y_lo, y_hi);
    }
    if (e.empty()) continue;
    // Closed square [i·Δx, (i+1)·Δx] meets [lo, hi] iff i ≥ lo/Δx − 1 and i ≤ hi/Δx.
    sink(j, CellInterval{static_cast<int>(std::ceil(e.lo / dx - 1)),
                         static_cast<int>(std::floor(e.hi / dx))});
  }
}

// Adds an interval to a row, widening an overlapping or adjacent one when there is one (the
// samples of a sweep overlap heavily), so rows stay short; from_rows merges the rest.
void add_to_row(std::vector<CellInterval>& row, const CellInterval& iv) {
  for (auto& e : row) {
    if (iv.lo <= e.hi + 1 && e.lo <= iv.hi + 1) {
      e.lo = std::min(e.lo, iv.lo);
      e.hi = std::max(e.hi, iv.hi);
      return;
    }
  }
  row.push_back(iv);
}

}  // namespace

CellSet capsule_cells(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double radius,
                      double dx) {
  const int j_lo = capsule_row_range(a, b, std::max(0.0, radius) + 1e-9, dx).first;
  std::vector<std::vector<CellInterval>> rows;
  for_each_capsule_row(a, b, radius, dx, [&](int j, const CellInterval& iv) {
    const auto r = static_cast<std::size_t>(j - j_lo);
    if (rows.size() <= r) rows.resize(r + 1);
    rows[r].push_back(iv);
  });
  return CellSet::from_rows(j_lo, std::move(rows));
}

CellSet occupancy(const PlanarRobot& robot, const JointState& q, double dx) {
  const LinkSegment link = robot.link(q);
  return capsule_cells(link.base, link.tip, robot.inflation(), dx);
}

namespace {

// The fast part of the link at pose q: the sub-segment λ ∈ (thr/S, 1], S the tip's speed.
bool fast_part(const PlanarRobot& robot, const JointState& q, double tip_speed, double threshold,
               LinkSegment& out) {
  const LinkSegment link = robot.link(q);
  if (!(tip_speed > threshold)) return false;
  const double lambda = std::max(0.0, threshold) / tip_speed;
  out = {link.base + lambda * (link.tip - link.base), link.tip};
  return true;
}

}  // namespace

StepCells instant_cells(const PlanarRobot& robot, const RobotMotion& motion, double tau, double dx,
                        double speed_threshold) {
  const JointState q = motion.pose(tau);
  StepCells out;
  out.occupied = occupancy(robot, q, dx);
  LinkSegment fast;
  if (fast_part(robot, q, robot.point_velocity(q, motion.velocity(tau), 1.0).norm(),
                speed_threshold, fast))
    out.moving = capsule_cells(fast.base, fast.tip, robot.inflation(), dx);
  return out;
}

CellSet swept_occupancy(const PlanarRobot& robot, const Plan& plan, double t0, double t1, double dx,
                        double tolerance) {
  return swept_cells(robot, RobotMotion::plan_only(plan, 0), t0, t1, dx, tolerance,
                     std::numeric_limits<double>::infinity())
      .occupied;
}

namespace {

// Calls sink(j, interval) for each row j of the cells whose closed square meets the convex
// polygon `pts` (in order, either orientation) grown by `radius`. The extent of a convex set
// within a row strip is attained on its boundary, which lies in the vertices' disks and the
// edges offset outwards by radius; all of those lie in the set, so the hull of their extents
// is exact (as for a capsule).
template <class Sink>
void for_each_polygon_row(std::span<const Eigen::Vector2d> pts, double radius, double dx,
                          Sink&& sink) {
  const double r = std::max(0.0, radius) + 1e-9;
  double y_min = std::numeric_limits<double>::infinity(), y_max = -y_min;
  for (const auto& p : pts) y_min = std::min(y_min, p.y()), y_max = std::max(y_max, p.y());
  const auto [j_lo, j_hi] = capsule_row_range({0, y_min}, {0, y_max}, r, dx);
  std::array<Eigen::Vector2d, 8> normal;
  std::array<bool, 8> has_edge{};
  const std::size_t n = pts.size();
  // Twice the signed area: for a proper polygon only the outward offset of each edge is on
  // the boundary (the inward one lies inside); a flat one needs both.
  double area2 = 0;
  for (std::size_t e = 0; e < n; ++e) {
    const Eigen::Vector2d& p = pts[e];
    const Eigen::Vector2d& q = pts[(e + 1) % n];
    area2 += p.x() * q.y() - q.x() * p.y();
  }
  double perimeter = 0;
  for (std::size_t e = 0; e < n; ++e) perimeter += (pts[(e + 1) % n] - pts[e]).norm();
  const bool flat = std::abs(area2) <= 1e-12 * std::max(1.0, perimeter * perimeter);
  const double outward = area2 >= 0 ? 1.0 : -1.0;  // counter-clockwise: right of each edge
  for (std::size_t e = 0; e < n; ++e) {
    const Eigen::Vector2d d = pts[(e + 1) % n] - pts[e];
    const double len = d.norm();
    has_edge[e] = len > 0;
    normal[e] = len > 0 ? Eigen::Vector2d(outward * d.y() / len, -outward * d.x() / len)
                        : Eigen::Vector2d(0, 0);
  }
  for (int j = j_lo; j <= j_hi; ++j) {
    const double y_lo = j * dx, y_hi = (j + 1) * dx;
    Extent ext;
    for (std::size_t e = 0; e < n; ++e) {
      add_disk(ext, pts[e], r, y_lo, y_hi);
      if (!has_edge[e]) continue;
      const Eigen::Vector2d& p = pts[e];
      const Eigen::Vector2d& q = pts[(e + 1) % n];
      add_segment(ext, p + r * normal[e], q + r * normal[e], y_lo, y_hi);
      if (flat) add_segment(ext, p - r * normal[e], q - r * normal[e], y_lo, y_hi);
    }
    if (ext.empty()) continue;
    sink(j, CellInterval{static_cast<int>(std::ceil(ext.lo / dx - 1)),
                         static_cast<int>(std::floor(ext.hi / dx))});
  }
}

}  // namespace

StepCells swept_cells(const PlanarRobot& robot, const RobotMotion& motion, double tau0, double tau1,
                      double dx, double tolerance, double speed_threshold) {
  if (tolerance <= 0) tolerance = 0.25 * dx;
  if (tau1 < tau0) std::swap(tau0, tau1);
  // Fine samples h apart with v_max·h ≤ tolerance: every link point at any time of [τ0, τ1] is
  // within tolerance/2 (along its path) of its place at the nearest fine sample.
  const double travel = motion.max_point_speed(tau0, tau1) * (tau1 - tau0);
  const double samples = std::ceil(travel / tolerance);
  const std::size_t n = samples > 0 ? static_cast<std::size_t>(std::min(samples, 1e5)) : 0;
  const double half_gap = n > 0 ? 0.5 * travel / static_cast<double>(n) : 0;
  const Eigen::Vector2d base = robot.geometry().base;
  std::vector<Eigen::Vector2d> tips(n + 1);
  std::vector<double> taus(n + 1);
  for (std::size_t k = 0; k <= n; ++k) {
    taus[k] = n > 0 ? tau0 + (tau1 - tau0) * static_cast<double>(k) / static_cast<double>(n) : tau0;
    tips[k] = robot.link(motion.pose(taus[k])).tip;
  }
  // The link is the segment from the fixed base to the tip, so the link at any time between
  // fine samples a..b lies, up to the tips' distance d from the chord [T_a, T_b] plus
  // tolerance/2, in the triangle (base, T_a, T_b): the point at fraction λ is λ of the way to
  // a tip within that distance of the chord. Groups grow while d ≤ tolerance/2; each is
  // covered by its triangle grown by the inflation + tolerance/2 + d. The fast part of the
  // link during a group is λ > threshold / S with S the motion's speed bound over the group
  // (and its half gaps): the triangle's part beyond that fraction, a convex quadrilateral.
  const double radius0 = robot.inflation() + half_gap;
  const bool want_moving = std::isfinite(speed_threshold);
  // Rows the whole step can touch: the tips' and the base's y range, grown by the largest
  // radius a group can have (deviation ≤ tolerance/2).
  double y_min = base.y(), y_max = base.y();
  for (const auto& t : tips) y_min = std::min(y_min, t.y()), y_max = std::max(y_max, t.y());
  // Not a structured binding: the lambda below captures row0 (clang before 16 cannot).
  const std::pair<int, int> row_range =
      capsule_row_range({0, y_min}, {0, y_max}, radius0 + tolerance + 1e-9, dx);
  const int row0 = row_range.first, row1 = row_range.second;
  std::vector<std::vector<CellInterval>> occ_rows(static_cast<std::size_t>(row1 - row0 + 1)),
      mov_rows(occ_rows.size());
  auto add = [&](std::vector<std::vector<CellInterval>>& rows, std::span<const Eigen::Vector2d> pts,
                 double radius) {
    for_each_polygon_row(pts, radius, dx, [&](int j, const CellInterval& iv) {
      add_to_row(rows[static_cast<std::size_t>(j - row0)], iv);
    });
  };
  std::size_t a = 0;
  do {
    std::size_t b = a;
    double dev = 0;
    // Extend the group while every fine tip of it stays within tolerance/2 of the chord.
    while (b < n) {
      double d = 0;
      for (std::size_t k = a + 1; k <= b; ++k)
        d = std::max(d, segment_distance(tips[k], tips[a], tips[b + 1]));
      if (d > 0.5 * tolerance) break;
      ++b;
      dev = d;
    }
    const double radius = radius0 + dev;
    const std::array<Eigen::Vector2d, 3> tri{base, tips[a], tips[b]};
    add(occ_rows, tri, radius);
    if (want_moving) {
      const double h = n > 0 ? (tau1 - tau0) / static_cast<double>(n) : 0;
      const double bound =
          n > 0 ? motion.max_point_speed(std::max(tau0, taus[a] - h), std::min(tau1, taus[b] + h))
                : robot.point_velocity(motion.pose(tau0), motion.velocity(tau0), 1.0).norm();
      if (bound > speed_threshold) {
        const double lambda = std::max(0.0, speed_threshold) / bound;
        const std::array<Eigen::Vector2d, 4> quad{base + lambda * (tips[a] - base), tips[a],
                                                  tips[b], base + lambda * (tips[b] - base)};
        add(mov_rows, quad, radius);
      }
    }
    a = b + (b == a ? 1 : 0);
  } while (a < n);
  StepCells out;
  out.occupied = CellSet::from_rows(row0, std::move(occ_rows));
  out.moving = CellSet::from_rows(row0, std::move(mov_rows));
  return out;
}

InStepWidening in_step_widening(double dx, double dv, double dt, double max_acceleration) {
  InStepWidening w;
  w.half_width = 0.5 * dx + 0.5 * dv * dt;
  // A path x(t) over [0, Δt] with |x''| ≤ a and chord ℓ(t): e = x − ℓ vanishes at both ends
  // and |(n·e)''| ≤ a for every unit n, so |n·e(t)| ≤ a·t(Δt − t)/2 ≤ aΔt²/8.
  w.deviation = std::max(0.0, max_acceleration) * dt * dt / 8;
  // A point z of a closed square Q within half_width + deviation per axis of a point σ of a
  // closed square C: (|Q_i − C_i| − 1)·Δx ≤ |z_i − σ_i|. The guard absorbs rounding.
  w.cells = 1 + static_cast<int>(std::floor((w.half_width + w.deviation) / dx + 1e-9));
  return w;
}

std::pair<Eigen::Vector2d, Eigen::Vector2d> in_step_segment(const Cell& cell,
                                                            const Eigen::Vector2d& v, double dt,
                                                            double dx) {
  const Eigen::Vector2d b = cell_centre(cell, dx);
  return {Eigen::Vector2d(b.x() - v.x() * dt, b.y() - v.y() * dt), b};
}

CellSet dilated(const CellSet& cells, int g) {
  if (cells.empty() || g <= 0) return cells;
  const int lo = cells.row_min() - g;
  std::vector<std::vector<CellInterval>> rows(
      static_cast<std::size_t>(cells.row_max() - cells.row_min() + 2 * g + 1));
  for (int j = cells.row_min(); j <= cells.row_max(); ++j)
    for (const auto& iv : cells.row(j))
      for (int r = j - g; r <= j + g; ++r)
        add_to_row(rows[static_cast<std::size_t>(r - lo)], {iv.lo - g, iv.hi + g});
  return CellSet::from_rows(lo, std::move(rows));
}

namespace {

// Calls f(j, i0, i1) for the rows j in [j_min, j_max] of the segment [a, b] widened by
// `guard` (m), with the columns [i0, i1] of the closed squares the widened segment meets in
// row j, until f returns true; returns whether it did. One body for segment_meets and
// segment_rows, so that both compute the same numbers operation for operation.
template <class F>
bool for_each_segment_row(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double dx,
                          double guard, int j_min, int j_max, F&& f) {
  const double y_lo = std::min(a.y(), b.y()) - guard, y_hi = std::max(a.y(), b.y()) + guard;
  // Closed squares: row j's strip [jΔx, (j+1)Δx] meets [y_lo, y_hi] iff j ≥ y_lo/Δx − 1 and
  // j ≤ y_hi/Δx.
  const int j0 = std::max(static_cast<int>(std::ceil(y_lo / dx - 1)), j_min);
  const int j1 = std::min(static_cast<int>(std::floor(y_hi / dx)), j_max);
  const double x_lo = std::min(a.x(), b.x()) - guard, x_hi = std::max(a.x(), b.x()) + guard;
  const double ddy = b.y() - a.y();
  for (int j = j0; j <= j1; ++j) {
    // The segment's x-extent within the closed strip, widened by the guard.
    double lo = x_lo, hi = x_hi;
    if (ddy != 0) {
      double t0 = (j * dx - guard - a.y()) / ddy, t1 = ((j + 1) * dx + guard - a.y()) / ddy;
      if (t0 > t1) std::swap(t0, t1);
      t0 = std::max(t0, 0.0), t1 = std::min(t1, 1.0);
      const double xa = a.x() + t0 * (b.x() - a.x()), xb = a.x() + t1 * (b.x() - a.x());
      lo = std::max(x_lo, std::min(xa, xb) - guard), hi = std::min(x_hi, std::max(xa, xb) + guard);
    }
    if (f(j, static_cast<int>(std::ceil(lo / dx - 1)), static_cast<int>(std::floor(hi / dx))))
      return true;
  }
  return false;
}

}  // namespace

bool segment_meets(const CellSet& cells, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                   double dx) {
  if (cells.empty()) return false;
  return for_each_segment_row(a, b, dx, 1e-9, cells.row_min(), cells.row_max(),
                              [&](int j, int i0, int i1) {
                                for (const auto& iv : cells.row(j))
                                  if (iv.lo <= i1 && iv.hi >= i0) return true;
                                return false;
                              });
}

std::vector<SegmentRow> segment_rows(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double dx,
                                     double guard) {
  std::vector<SegmentRow> out;
  for_each_segment_row(a, b, dx, guard, std::numeric_limits<int>::min(),
                       std::numeric_limits<int>::max(), [&](int j, int i0, int i1) {
                         out.push_back({j, i0, i1});
                         return false;
                       });
  return out;
}

}  // namespace hrisk::workcell
