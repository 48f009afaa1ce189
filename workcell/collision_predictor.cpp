// The collision fast path: forward propagation with absorbing bad/safe states and a two-sided
// early exit (the paper's Section V, "bounded reachability with early exit"), over the
// translation-invariant kernel of the abstraction.
#include "workcell/collision_predictor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <new>
#include <stdexcept>
#include <string>

#include "workcell/robot_environment.hpp"

namespace hrisk::workcell {

namespace {

/// A state of the propagation: position and velocity cells and the class of the acceleration
/// (equal (P, V, class) evolve alike, so they are merged).
struct Key {
  int px, py, vx, vy;
  std::uint32_t cls;
};

/// Keys packed into 64 bits for sorting and merging: 16 bits per position coordinate, 8 per
/// velocity coordinate (biased), 16 for the class. The ranges are checked.
std::uint64_t pack(const Key& s) {
  auto field = [](long long v, long long bias, long long max) {
    if (v + bias < 0 || v + bias > max)
      throw std::out_of_range(
          "cell state outside the packable range (|P| < 32768 cells, |V| < 128, class < 65535)");
    return static_cast<std::uint64_t>(v + bias);
  };
  const long long cls = s.cls == models::CellTransitions::no_class ? 0xffff : s.cls;
  return field(s.px, 32768, 65535) << 48 | field(s.py, 32768, 65535) << 32 |
         field(s.vx, 128, 255) << 24 | field(s.vy, 128, 255) << 16 | field(cls, 0, 0xffff);
}

Key unpack(std::uint64_t k) {
  auto f = [&](int shift, int bits, int bias) {
    return static_cast<int>((k >> shift) & ((1ull << bits) - 1)) - bias;
  };
  const auto cls = static_cast<std::uint32_t>(k & 0xffff);
  return {f(48, 16, 32768), f(32, 16, 32768), f(24, 8, 128), f(16, 8, 128),
          cls == 0xffff ? models::CellTransitions::no_class : cls};
}

using Mass = std::vector<std::pair<std::uint64_t, double>>;

/// Sorts by state and adds up the mass of equal states.
void merge(Mass& mass) {
  std::sort(mass.begin(), mass.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::size_t out = 0;
  for (std::size_t i = 0; i < mass.size(); ++i) {
    if (out > 0 && mass[out - 1].first == mass[i].first)
      mass[out - 1].second += mass[i].second;
    else
      mass[out++] = mass[i];
  }
  mass.resize(out);
}

/// Sorts by decreasing mass, equal masses in their order: the permutation of std::stable_sort
/// with `a.second > b.second`, by a stable LSD radix sort (11-bit digits) on the masses' bit
/// patterns, which order as the values do for non-negative doubles (±0 both as 0). Any other
/// mass (negative, NaN), or few states: std::stable_sort itself. `buffer` is scratch.
void sort_by_mass(Mass& mass, Mass& buffer) {
  auto by_mass = [](const auto& a, const auto& b) { return a.second > b.second; };
  const std::size_t n = mass.size();
  if (n < 512) {
    std::stable_sort(mass.begin(), mass.end(), by_mass);
    return;
  }
  constexpr int bits = 11, digits = (64 + bits - 1) / bits;
  constexpr std::size_t buckets = std::size_t{1} << bits;
  // Increasing key = decreasing mass.
  auto key = [](double w) {
    std::uint64_t b = 0;
    if (w != 0) std::memcpy(&b, &w, sizeof b);
    return ~b;
  };
  std::vector<std::uint32_t> count(buckets * digits, 0);
  for (const auto& e : mass) {
    if (!(e.second >= 0)) {
      std::stable_sort(mass.begin(), mass.end(), by_mass);
      return;
    }
    const std::uint64_t k = key(e.second);
    for (int d = 0; d < digits; ++d) ++count[d * buckets + ((k >> (d * bits)) & (buckets - 1))];
  }
  buffer.resize(n);
  Mass* from = &mass;
  Mass* to = &buffer;
  for (int d = 0; d < digits; ++d) {
    std::uint32_t* c = count.data() + d * buckets;
    const std::uint64_t first = (key((*from)[0].second) >> (d * bits)) & (buckets - 1);
    if (c[first] == n) continue;  // every key has this digit: the pass would not move anything
    std::uint32_t sum = 0;
    for (std::size_t b = 0; b < buckets; ++b) {
      const std::uint32_t here = c[b];
      c[b] = sum;
      sum += here;
    }
    for (const auto& e : *from) (*to)[c[(key(e.second) >> (d * bits)) & (buckets - 1)]++] = e;
    std::swap(from, to);
  }
  if (from != &mass) mass.swap(buffer);
}

bool box_meets(const workcell::CellSet& cells, int x0, int y0, int x1, int y1) {
  if (cells.empty()) return false;
  const int r0 = std::max(y0, cells.row_min()), r1 = std::min(y1, cells.row_max());
  for (int j = r0; j <= r1; ++j)
    for (const auto& iv : cells.row(j))
      if (iv.lo <= x1 && iv.hi >= x0) return true;
  return false;
}

/// A cell set as counts over its bounding box (a summed-area table): whether a box, or a run
/// of one row, holds a cell of the set in four lookups, the same answer as box_meets (integer
/// counts, exact).
class CellCounts {
 public:
  explicit CellCounts(const workcell::CellSet& cells) {
    if (cells.empty()) return;
    x0_ = std::numeric_limits<int>::max();
    int x1 = std::numeric_limits<int>::min();
    for (int j = cells.row_min(); j <= cells.row_max(); ++j)
      for (const auto& iv : cells.row(j)) x0_ = std::min(x0_, iv.lo), x1 = std::max(x1, iv.hi);
    y0_ = cells.row_min();
    w_ = x1 - x0_ + 1;
    h_ = cells.row_max() - y0_ + 1;
    const auto stride = static_cast<std::size_t>(w_ + 1);
    sum_.assign(stride * static_cast<std::size_t>(h_ + 1), 0);
    std::vector<std::int32_t> row(static_cast<std::size_t>(w_));
    for (int j = 0; j < h_; ++j) {
      std::fill(row.begin(), row.end(), 0);
      for (const auto& iv : cells.row(y0_ + j))
        for (int i = iv.lo; i <= iv.hi; ++i) row[static_cast<std::size_t>(i - x0_)] = 1;
      const std::int32_t* above = sum_.data() + static_cast<std::size_t>(j) * stride;
      std::int32_t* here = sum_.data() + static_cast<std::size_t>(j + 1) * stride;
      std::int32_t run = 0;
      for (int i = 0; i < w_; ++i) {
        run += row[static_cast<std::size_t>(i)];
        here[i + 1] = above[i + 1] + run;
      }
    }
  }
  /// Some cell of the set in [x0, x1] × [y0, y1].
  bool any(int x0, int y0, int x1, int y1) const {
    x0 = std::max(x0 - x0_, 0), x1 = std::min(x1 - x0_, w_ - 1);
    y0 = std::max(y0 - y0_, 0), y1 = std::min(y1 - y0_, h_ - 1);
    if (x0 > x1 || y0 > y1) return false;
    const auto stride = static_cast<std::size_t>(w_ + 1);
    const std::int32_t* lo = sum_.data() + static_cast<std::size_t>(y0) * stride;
    const std::int32_t* hi = sum_.data() + static_cast<std::size_t>(y1 + 1) * stride;
    return hi[x1 + 1] - hi[x0] - lo[x1 + 1] + lo[x0] > 0;
  }

 private:
  int x0_ = 0, y0_ = 0, w_ = 0, h_ = 0;
  std::vector<std::int32_t> sum_;  // (h + 1) rows of w + 1: cells in [x0, x0 + i) × [y0, y0 + j)
};

}  // namespace

/// Per (V, class): the reachable boxes for 1..m remaining steps (so that the safe test is one
/// lookup, not a virtual call into the abstraction), and the successors as a dense box over
/// the position offset dp with row prefix sums, for the last step by row sums.
struct CollisionPredictor::Tables {
  /// 16 bytes, so that the slots of the kernels a prediction touches stay in cache.
  struct Slot {
    std::uint32_t blob = 0;   // data[blob] = total, data[blob + 1] = truncation, then the rows
    std::uint32_t count = 0;  // successors
    std::int16_t bx0 = 0, by0 = 0, w = 0, h = 0;  // dp box [bx0, bx0 + w) x [by0, by0 + h)
  };
  int nv = 0;
  std::uint32_t ncls = 0;
  int steps = 0;
  /// Every successor has dp = V' (the paper's grid, and coarser acceleration cells with
  /// kv = 1): the last step by row sums applies (successors sharing dp, which differ only in
  /// A', are summed).
  bool aligned = true;
  std::vector<Slot> slots;
  /// Per slot with successors: the sum of their probabilities, the truncation epsilon as the
  /// transitions report it, then h rows of w + 1 prefix sums over the dense dp box (row r,
  /// columns [i0, i1]: rows(s)[r (w + 1) + i1 + 1] - rows(s)[r (w + 1) + i0]).
  std::vector<double> data;
  std::vector<models::CellOffsetBox> reach;  // slot * steps + r - 1
  /// Per slot, its successors' indices by decreasing probability (order[order_start[slot]..]),
  /// for the best-first last two steps.
  std::vector<std::uint32_t> order_start;
  std::vector<std::uint16_t> order;
  /// Per velocity cell V, the in-step segment of a state at P = 0 as the rows of cells
  /// segment_meets tests (relative to P): the segment of a state at P is the same one moved by
  /// P, and so are those rows, exactly, when no floor or ceil argument in segment_meets lies
  /// within rounding of an integer. `certain` checks that at P = 0: the rows are the same with
  /// the guard at 1/4 and at 4 times its 1e-9 m, and every such argument moves monotonically by
  /// at least Δguard/Δx with the guard (each has a ∓guard/Δx term, the others move the same
  /// way), so it lies at least 0.75e-9 m/Δx (≥ 1.5e-9 cells for Δx ≤ 0.5 m) from an integer,
  /// above the rounding at any cell the predictor indexes (|P| < 2^15, |V| < 128: < 1e-9
  /// cells). On the paper's grid every segment is certain (its ends are cell centres: the exact
  /// arguments are rationals with denominators ≤ 2|V| plus multiples of guard/Δx). A state whose
  /// V is not certain is tested by segment_meets itself.
  struct Shape {
    std::uint32_t first = 0, count = 0;    // shape_rows[first .. first + count)
    int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // the rows' bounding box
    bool certain = false;
  };
  std::vector<Shape> shapes;  // (vx + nv) * (2 nv + 1) + vy + nv
  std::vector<workcell::SegmentRow> shape_rows;

  const Shape& shape(int vx, int vy) const {
    return shapes[static_cast<std::size_t>(vx + nv) * static_cast<std::size_t>(2 * nv + 1) +
                  static_cast<std::size_t>(vy + nv)];
  }

  double total(const Slot& s) const { return data[s.blob]; }
  double truncation(const Slot& s) const { return data[s.blob + 1]; }
  const double* rows(const Slot& s) const { return data.data() + s.blob + 2; }

  static constexpr std::size_t none = static_cast<std::size_t>(-1);
  std::size_t slot(int vx, int vy, std::uint32_t cls) const {
    if (cls >= ncls || std::abs(vx) > nv || std::abs(vy) > nv) return none;
    const auto side = static_cast<std::size_t>(2 * nv + 1);
    return (static_cast<std::size_t>(vx + nv) * side + static_cast<std::size_t>(vy + nv)) * ncls +
           cls;
  }

  Tables(const models::CellTransitions& t, int m)
      : nv(t.velocity_radius()), ncls(t.num_classes()), steps(m) {
    const auto side = static_cast<std::size_t>(2 * nv + 1);
    slots.resize(side * side * ncls);
    reach.resize(slots.size() * static_cast<std::size_t>(steps));
    std::vector<double> dense;
    order_start.assign(slots.size() + 1, 0);
    for (int vx = -nv; vx <= nv; ++vx)
      for (int vy = -nv; vy <= nv; ++vy)
        for (std::uint32_t c = 0; c < ncls; ++c) {
          const std::size_t i = slot(vx, vy, c);
          Slot& sl = slots[i];
          for (int r = 1; r <= steps; ++r)
            reach[i * static_cast<std::size_t>(steps) + static_cast<std::size_t>(r - 1)] =
                t.reachable(vx, vy, c, r);
          double eps = 1;
          const auto succ = t.successors(vx, vy, c, eps);
          if (succ.size() > 0xffff || order.size() + succ.size() > 0xffffffffu)
            throw std::length_error(
                "collision predictor: a kernel with over 65,535 successors, or over 2^32 in all");
          order_start[i] = static_cast<std::uint32_t>(order.size());
          for (std::size_t j = 0; j < succ.size(); ++j)
            order.push_back(static_cast<std::uint16_t>(j));
          std::stable_sort(order.begin() + static_cast<std::ptrdiff_t>(order_start[i]), order.end(),
                           [&](std::uint16_t a, std::uint16_t b) {
                             return succ[a].probability > succ[b].probability;
                           });
          order_start[i + 1] = static_cast<std::uint32_t>(order.size());
          if (succ.empty()) continue;
          sl.count = static_cast<std::uint32_t>(succ.size());
          int x0 = succ[0].dpx, x1 = x0, y0 = succ[0].dpy, y1 = y0;
          for (const auto& a : succ) {
            x0 = std::min<int>(x0, a.dpx), x1 = std::max<int>(x1, a.dpx);
            y0 = std::min<int>(y0, a.dpy), y1 = std::max<int>(y1, a.dpy);
            if (a.dpx != a.vx || a.dpy != a.vy) aligned = false;
          }
          const int w = x1 - x0 + 1, h = y1 - y0 + 1;
          if (w > 32767 || h > 32767 || data.size() > 0xffffffffu - 2 - std::size_t(h) * (w + 1))
            throw std::length_error("collision predictor: kernel tables too large");
          sl.bx0 = static_cast<std::int16_t>(x0), sl.by0 = static_cast<std::int16_t>(y0);
          sl.w = static_cast<std::int16_t>(w), sl.h = static_cast<std::int16_t>(h);
          // One step ahead the successors' own box is exact (the precomputed regions may be
          // wider), and it is what the last step by row sums scans.
          if (steps >= 1) reach[i * static_cast<std::size_t>(steps)] = {x0, y0, x1, y1};
          dense.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0.0);
          double total = 0;
          for (const auto& a : succ) {
            dense[static_cast<std::size_t>(a.dpy - y0) * static_cast<std::size_t>(w) +
                  static_cast<std::size_t>(a.dpx - x0)] += a.probability;
            total += a.probability;
          }
          sl.blob = static_cast<std::uint32_t>(data.size());
          data.push_back(total);
          data.push_back(eps);
          for (int r = 0; r < h; ++r) {
            double sum = 0;
            data.push_back(0);
            for (int x = 0; x < w; ++x) {
              sum += dense[static_cast<std::size_t>(r * w + x)];
              data.push_back(sum);
            }
          }
        }
    for (int vx = -nv; vx <= nv; ++vx)
      for (int vy = -nv; vy <= nv; ++vy) {
        // As Horizon::crosses builds the segment of a state at P = 0.
        const auto [a, b] =
            workcell::in_step_segment({0, 0}, {vx * t.dv(), vy * t.dv()}, t.dt(), t.dx());
        auto rows = workcell::segment_rows(a, b, t.dx());
        Shape sh;
        sh.certain = t.dx() <= 0.5 && rows == workcell::segment_rows(a, b, t.dx(), 0.25e-9) &&
                     rows == workcell::segment_rows(a, b, t.dx(), 4e-9);
        sh.first = static_cast<std::uint32_t>(shape_rows.size());
        for (const auto& r : rows) {
          // An inverted row (not seen) would match an interval covering both ends in
          // segment_meets, not a count of cells: leave such a V to segment_meets.
          if (r.lo > r.hi) sh.certain = false;
          shape_rows.push_back(r);
          if (sh.count++ == 0) sh.x0 = r.lo, sh.x1 = r.hi, sh.y0 = r.j, sh.y1 = r.j;
          sh.x0 = std::min(sh.x0, r.lo), sh.x1 = std::max(sh.x1, r.hi);
          sh.y0 = std::min(sh.y0, r.j), sh.y1 = std::max(sh.y1, r.j);
        }
        shapes.push_back(sh);
      }
  }
  std::size_t bytes() const {
    return slots.size() * sizeof(Slot) + data.size() * sizeof(double) +
           reach.size() * sizeof(models::CellOffsetBox) + shapes.size() * sizeof(Shape) +
           shape_rows.size() * sizeof(workcell::SegmentRow) +
           order_start.size() * sizeof(std::uint32_t) + order.size() * sizeof(std::uint16_t);
  }
};

std::size_t CollisionPredictor::table_bytes() const { return tables_->bytes(); }

models::CellState cell_state_of(const models::CellTransitions& t, double x, double y, double vx,
                                double vy, double ax, double ay) {
  const double dx = t.dx(), dv = t.dv(), da = t.da();
  // Saturating: static_cast of a double beyond int's range (or of NaN) is undefined.
  auto cell = [](double c) {
    constexpr double limit = 1 << 30;
    if (c >= -limit && c <= limit) return static_cast<int>(c);
    return c < 0 ? -(1 << 30) : (1 << 30);  // NaN compares false: +2^30
  };
  auto centred = [&](double v, double d) { return cell(std::floor(v / d + 0.5)); };
  return {cell(std::floor(x / dx)), cell(std::floor(y / dx)), centred(vx, dv),
          centred(vy, dv),          centred(ax, da),          centred(ay, da)};
}

std::vector<std::pair<models::CellState, double>> noisy_start(const models::CellTransitions& t,
                                                              const HumanState& h, double sigma,
                                                              double spacing) {
  const models::CellState point = cell_state_of(t, h.x, h.y, h.vx, h.vy, h.ax, h.ay);
  const int radius = t.velocity_radius();
  // A noise or spacing that is not a number: no start at all, which predict() refuses ("no
  // start state") — never the point, as if the noise were 0.
  if (!std::isfinite(sigma) || sigma < 0 || !std::isfinite(spacing) || !(spacing > 0)) return {};
  // No noise, or an estimate the predictor refuses as it is (its status says why: a NaN
  // saturates to a cell outside every grid).
  const bool finite = std::isfinite(h.x) && std::isfinite(h.y) && std::isfinite(h.vx) &&
                      std::isfinite(h.vy) && std::isfinite(h.ax) && std::isfinite(h.ay);
  if (sigma == 0 || !finite || std::abs(point.vx) > radius || std::abs(point.vy) > radius)
    return {{point, 1.0}};
  // Probabilists' Gauss–Hermite, 3 points: E f(Z) ≈ Σ w_k f(z_k) for Z ~ N(0, 1), exact for
  // polynomials up to degree 5.
  constexpr int kNodes = 3;
  constexpr double z[kNodes] = {-1.7320508075688772, 0.0, 1.7320508075688772};
  constexpr double w[kNodes] = {1.0 / 6, 2.0 / 3, 1.0 / 6};
  const double dx = t.dx(), dv = t.dv();
  // One axis: (position cell, velocity cell) -> weight, over the two samples' errors.
  auto axis = [&](double p, double v) {
    std::vector<std::pair<std::pair<int, int>, double>> cells;
    for (int i = 0; i < kNodes; ++i)
      for (int j = 0; j < kNodes; ++j) {
        const double e1 = sigma * z[i], e0 = sigma * z[j];
        const double cp = std::floor((p - e1) / dx);
        const double cv = std::clamp(std::floor((v - (e1 - e0) / spacing) / dv + 0.5),
                                     static_cast<double>(-radius), static_cast<double>(radius));
        const std::pair key{static_cast<int>(std::clamp(cp, -1e9, 1e9)), static_cast<int>(cv)};
        auto it =
            std::find_if(cells.begin(), cells.end(), [&](const auto& c) { return c.first == key; });
        if (it == cells.end())
          cells.push_back({key, w[i] * w[j]});
        else
          it->second += w[i] * w[j];
      }
    return cells;
  };
  const auto xs = axis(h.x, h.vx), ys = axis(h.y, h.vy);
  std::vector<std::pair<models::CellState, double>> start;
  start.reserve(xs.size() * ys.size());
  double total = 0;
  for (const auto& [cx, wx] : xs)
    for (const auto& [cy, wy] : ys) {
      start.push_back({{cx.first, cy.first, cx.second, cy.second, point.ax, point.ay}, wx * wy});
      total += wx * wy;
    }
  for (auto& [s, weight] : start) weight /= total;
  return start;
}

const char* to_string(PredictionStatus status) {
  switch (status) {
    case PredictionStatus::ok: return "ok";
    case PredictionStatus::not_finite: return "not finite";
    case PredictionStatus::outside_velocity_range: return "outside the velocity range";
    case PredictionStatus::outside_grid: return "outside the grid";
    case PredictionStatus::outside_workspace: return "outside the workspace";
    case PredictionStatus::beyond_plan: return "beyond the plan";
    case PredictionStatus::bad_distribution: return "bad distribution";
    case PredictionStatus::out_of_memory: return "out of memory";
    case PredictionStatus::over_budget: return "over budget";
    case PredictionStatus::failed: return "failed";
  }
  return "unknown";
}

CollisionPredictor::CollisionPredictor(const models::CellTransitions& transitions,
                                       const workcell::PlanarRobot& robot,
                                       const workcell::Plan& plan, PredictorOptions options)
    : transitions_(transitions),
      robot_(robot),
      plan_(plan),
      options_(options),
      tables_(std::make_shared<const Tables>(transitions, static_cast<int>(options.steps))) {}

workcell::RobotMotion CollisionPredictor::motion_from(const workcell::RobotState& robot) const {
  const workcell::Plan& plan = robot.trajectory != nullptr ? *robot.trajectory : plan_;
  return options_.question == workcell::Question::plan
             ? workcell::RobotMotion::plan_only(plan, robot.plan_time)
             : workcell::RobotMotion::go_then_brake(plan, robot, options_.go);
}

double CollisionPredictor::horizon() const {
  return static_cast<double>(options_.steps + 1) * transitions_.dt();
}

double CollisionPredictor::plan_read(const workcell::RobotState& robot) const {
  return motion_from(robot).plan_time(horizon()) - robot.plan_time;
}

CollisionPredictor::CollisionPredictor(const CollisionPredictor& other, PredictorOptions options)
    : transitions_(other.transitions_),
      robot_(other.robot_),
      plan_(other.plan_),
      options_(options),
      tables_(options.steps == other.options_.steps
                  ? other.tables_
                  : std::make_shared<const Tables>(transitions_, static_cast<int>(options.steps))) {
}

Prediction CollisionPredictor::predict(const models::CellState& start, double t0) const noexcept {
  return predict(start, workcell::RobotState{t0, 1, false});
}

namespace {

/// The robot over the horizon, as workcell::RobotEnvironment sees it: the cells that can be bad
/// at every step (`moving` under the robot-speed rule, `occupied` under the relative-speed
/// rule) and the velocity of the link at a cell. The arithmetic is workcell::PlanarRobot's
/// nearest_fraction and point_velocity, operation for operation (with the link direction of
/// each step computed once, not per successor), so that the atoms agree bit for bit.
class Horizon {
 public:
  /// `tables`: the segment shapes of the in-step test (null: segment by segment).
  Horizon(const workcell::PlanarRobot& robot, const workcell::RobotMotion& motion,
          const PredictorOptions& o, double dx, double dt, double dv,
          const CollisionPredictor::Tables* tables)
      : tables_(o.in_step_tables ? tables : nullptr),
        dx_(dx),
        dv_(dv),
        threshold_(o.relspeed_threshold),
        by_velocity_(o.impact == workcell::ImpactRule::relative_speed),
        in_step_(o.in_step && o.swept && !by_velocity_),
        dt_(dt),
        base_(robot.geometry().base) {
    const std::size_t m = o.steps;
    target_.resize(m + 1);
    pose_.resize(m + 1);
    rates_.resize(m + 1);
    unit_.resize(m + 1);
    normal_.resize(m + 1);
    workcell::RobotEnvironmentOptions env;
    env.dx = dx;
    env.dt = dt;
    env.swept = o.swept;
    env.sweep_tolerance = o.sweep_tolerance;
    env.robot_speed_threshold =
        by_velocity_ ? std::numeric_limits<double>::infinity() : o.robot_speed_threshold;
    for (std::size_t k = 0; k <= m; ++k) {
      const double tau = static_cast<double>(k) * dt;
      pose_[k] = motion.pose(tau);
      rates_[k] = motion.velocity(tau);
      auto cells = workcell::step_cells(robot, motion, k, env);
      target_[k] = by_velocity_ ? std::move(cells.occupied) : std::move(cells.moving);
      unit_[k] = Eigen::Vector2d(std::cos(pose_[k].theta), std::sin(pose_[k].theta));
      normal_[k] = Eigen::Vector2d(-unit_[k].y(), unit_[k].x());
    }
    // A pose's cells are one interval per row (the capsule is convex); so is a sweep, mostly.
    // Such steps get a flat row -> interval array for the hot loops.
    spans_.resize(m + 1);
    for (std::size_t k = 0; k <= m; ++k) {
      const auto& c = target_[k];
      if (c.empty()) continue;
      bool simple = true;
      std::vector<workcell::CellInterval> spans;
      for (int j = c.row_min(); j <= c.row_max() && simple; ++j) {
        const auto row = c.row(j);
        simple = row.size() <= 1;
        spans.push_back(row.empty() ? workcell::CellInterval{0, -1} : row[0]);
      }
      if (simple) spans_[k] = std::move(spans);
    }
    // The in-step targets: the moving cells of each step dilated by the widening, as
    // RobotEnvironment::in_step_cells builds them, with their column range for a quick test.
    target_counts_.resize(m + 1);
    target_queries_.assign(m + 1, 0);
    if (in_step_) {
      const int g = workcell::in_step_widening(dx, dv, dt, o.human_max_acceleration).cells;
      crossed_counts_.resize(m + 1);
      crossed_.resize(m + 1);
      columns_.assign(m + 1, {0, -1});
      for (std::size_t k = 0; k <= m; ++k) {
        crossed_[k] = workcell::dilated(target_[k], g);
        const auto& c = crossed_[k];
        if (c.empty()) continue;
        auto& [lo, hi] = columns_[k];
        lo = std::numeric_limits<int>::max(), hi = std::numeric_limits<int>::min();
        for (int j = c.row_min(); j <= c.row_max(); ++j)
          for (const auto& iv : c.row(j)) lo = std::min(lo, iv.lo), hi = std::max(hi, iv.hi);
      }
    }
  }

  /// The cells where a state can be bad at step k: occupied (relative-speed rule) or moving
  /// (robot-speed rule, where every such cell is bad).
  const workcell::CellSet& target(std::size_t k) const { return target_[k]; }
  /// The arm's joints at step k's instant.
  const workcell::JointState& pose(std::size_t k) const { return pose_[k]; }
  /// Row j's interval of step k, indexed j - target(k).row_min(), when every row of the step
  /// has at most one (empty otherwise).
  const std::vector<workcell::CellInterval>& spans(std::size_t k) const { return spans_[k]; }
  bool is_target(int px, int py, std::size_t k) const {
    const auto& sp = spans_[k];
    if (sp.empty()) return target_[k].contains(px, py);
    const auto r = static_cast<std::size_t>(py - target_[k].row_min());
    return r < sp.size() && px >= sp[r].lo && px <= sp[r].hi;
  }
  double dv() const { return dv_; }
  double threshold() const { return threshold_; }

  Eigen::Vector2d robot_velocity(int px, int py, std::size_t k) const {
    const Eigen::Vector2d p((px + 0.5) * dx_, (py + 0.5) * dx_);
    const auto& q = pose_[k];
    const double lambda =
        q.rho <= 0 ? 0.0 : std::clamp((p - base_).dot(unit_[k]) / q.rho, 0.0, 1.0);
    return lambda * (rates_[k].rho * unit_[k] + q.rho * rates_[k].theta * normal_[k]);
  }
  /// relspeed > threshold for a human in velocity cell V against the robot's velocity.
  bool fast_enough(int vx, int vy, const Eigen::Vector2d& v_robot) const {
    return (Eigen::Vector2d(vx * dv_, vy * dv_) - v_robot).norm() > threshold_;
  }
  /// The bad atom: occupied at step k and relspeed above the threshold, or moving, or (the
  /// in-step rule) crossing.
  bool bad(int px, int py, int vx, int vy, std::size_t k) const {
    if (is_target(px, py, k))
      return !by_velocity_ || fast_enough(vx, vy, robot_velocity(px, py, k));
    return crosses(px, py, vx, vy, k);
  }
  /// The in-step rule: at step k ≥ 1 the state's in-step segment meets the dilated moving cells
  /// of step k − 1 (RobotEnvironment's `moving`, the same arithmetic). With the tables: the
  /// rows of cells segment_meets would test, the shape of V moved by P (exact when the shape is
  /// certain, Tables::Shape), each tested by counts.
  bool crosses(int px, int py, int vx, int vy, std::size_t k) const {
    if (!in_step_ || k == 0) return false;
    const auto& c = crossed_[k - 1];
    if (c.empty()) return false;
    if (tables_ != nullptr && std::abs(vx) <= tables_->nv && std::abs(vy) <= tables_->nv) {
      const auto& sh = tables_->shape(vx, vy);
      if (sh.certain) {
        if (px + sh.x1 < columns_[k - 1].first || px + sh.x0 > columns_[k - 1].second ||
            py + sh.y1 < c.row_min() || py + sh.y0 > c.row_max())
          return false;
        const CellCounts& counts = crossed_counts(k - 1);
        const workcell::SegmentRow* r = tables_->shape_rows.data() + sh.first;
        for (std::uint32_t i = 0; i < sh.count; ++i)
          if (counts.any(px + r[i].lo, py + r[i].j, px + r[i].hi, py + r[i].j)) return true;
        return false;
      }
    }
    const auto [a, b] = workcell::in_step_segment({px, py}, {vx * dv_, vy * dv_}, dt_, dx_);
    // Columns first: most states are nowhere near (segment_meets has its own guard).
    const double x0 = std::min(a.x(), b.x()) / dx_, x1 = std::max(a.x(), b.x()) / dx_;
    if (x1 + 1 < columns_[k - 1].first || x0 - 1 > columns_[k - 1].second) return false;
    return workcell::segment_meets(c, a, b, dx_);
  }
  /// Whether some state with its cell in the box [x0, x1] × [y0, y1] and its in-step segment
  /// inside that box too (both ends' cells there) can cross at step k: the box, grown by one
  /// cell for rounding, meets the dilated moving cells of step k − 1.
  bool may_cross(int x0, int y0, int x1, int y1, std::size_t k) const {
    if (!in_step_ || k == 0 || x1 + 1 < columns_[k - 1].first || x0 - 1 > columns_[k - 1].second)
      return false;
    if (tables_ != nullptr) return crossed_counts(k - 1).any(x0 - 1, y0 - 1, x1 + 1, y1 + 1);
    return box_meets(crossed_[k - 1], x0 - 1, y0 - 1, x1 + 1, y1 + 1);
  }
  /// box_meets(target(k), ...), by counts once a step has been asked often enough to pay for
  /// them (the same answer).
  bool target_meets(std::size_t k, int x0, int y0, int x1, int y1) const {
    if (tables_ == nullptr || target_[k].empty()) return box_meets(target_[k], x0, y0, x1, y1);
    if (!target_counts_[k]) {
      if (++target_queries_[k] < 32) return box_meets(target_[k], x0, y0, x1, y1);
      target_counts_[k] = std::make_unique<CellCounts>(target_[k]);
    }
    return target_counts_[k]->any(x0, y0, x1, y1);
  }
  bool in_step() const { return in_step_; }
  /// Whether cell P itself is in the dilated moving cells that step k's segments are tested
  /// against (then every segment starting in P crosses).
  bool crossed_contains(int px, int py, std::size_t k) const {
    return in_step_ && k >= 1 && crossed_[k - 1].contains(px, py);
  }
  /// The last step ≤ m at which some cell can be bad: past it nothing can go wrong (the
  /// braking robot is at rest, or moves slower than the threshold), so the propagation may
  /// stop there with the same answer. 0 when no step has any. With the in-step rule a step
  /// after the last moving one can still be bad (the path into it crossed the arm).
  std::size_t last_step(std::size_t m) const {
    while (m > 0 && target_[m].empty() && !(in_step_ && !target_[m - 1].empty())) --m;
    return m;
  }
  /// Whether badness depends on the human's velocity (the relative-speed rule).
  bool by_velocity() const { return by_velocity_; }

 private:
  /// The counts of crossed_[k], built on first use.
  const CellCounts& crossed_counts(std::size_t k) const {
    if (!crossed_counts_[k]) crossed_counts_[k] = std::make_unique<CellCounts>(crossed_[k]);
    return *crossed_counts_[k];
  }

  const CollisionPredictor::Tables* tables_;
  double dx_, dv_, threshold_;
  bool by_velocity_, in_step_;
  double dt_;
  Eigen::Vector2d base_;
  std::vector<workcell::CellSet> target_;
  std::vector<workcell::CellSet> crossed_;    // step k: target_[k] dilated (in-step rule)
  std::vector<std::pair<int, int>> columns_;  // crossed_[k]'s column range
  // Per prediction (a Horizon is one Propagation's), built lazily.
  mutable std::vector<std::unique_ptr<CellCounts>> target_counts_, crossed_counts_;
  mutable std::vector<int> target_queries_;
  std::vector<std::vector<workcell::CellInterval>> spans_;
  std::vector<workcell::JointState> pose_;
  std::vector<workcell::JointRates> rates_;
  std::vector<Eigen::Vector2d> unit_, normal_;
};

/// The occupied cells of one step where a human could move *with* the robot (relative speed
/// <= threshold), for the last step by row sums. On the aligned grid a successor of the state
/// at P in cell P' has V' = P' - P, so P' is slow for P iff |V' dv - v_robot(P')| <= threshold,
/// i.e. iff |q(P') - P| <= threshold / dv with q(P') = P' - v_robot(P') / dv. The cells are
/// bucketed by q; the slow cells of a P are found from the buckets within that reach (with a
/// 1e-9 margin, then the atom's exact test) on the first query for that P and remembered.
/// Built on first use, in two stages: the robot's velocities (whose range already rules out
/// most states), then the buckets.
class SlowCells {
 public:
  SlowCells(const Horizon& h, std::size_t k) : h_(h), k_(k) {}

  /// Calls f(P') for the occupied cells P' that are slow for a state at P (relspeed <=
  /// threshold, tested as the atom tests it) and whose offset P' - P lies in [x0, x1] x [y0, y1].
  template <class F>
  void for_candidates(int px, int py, int x0, int y0, int x1, int y1, F&& f) {
    if (stage_ == 0) velocities();
    if (cells_.empty()) return;
    // V' = offset must come within the reach of some robot velocity / dv.
    if (x1 < cx0_ - reach_ || x0 > cx1_ + reach_ || y1 < cy0_ - reach_ || y0 > cy1_ + reach_)
      return;
    if (stage_ == 1) buckets();
    // P within reach of some q: inside the memo's box.
    const auto mx = static_cast<std::size_t>(px - mx0_), my = static_cast<std::size_t>(py - my0_);
    if (mx >= static_cast<std::size_t>(mw_) || my >= static_cast<std::size_t>(mh_)) return;
    auto& range = memo_[my * static_cast<std::size_t>(mw_) + mx];
    if (range.first == unknown) range = find(px, py);
    for (std::uint32_t o = range.first; o < range.second; ++o) {
      const Cell& c = cells_[pool_[o]];
      const int ox = c.px - px, oy = c.py - py;
      if (ox >= x0 && ox <= x1 && oy >= y0 && oy <= y1) f(c.px, c.py);
    }
  }

 private:
  struct Cell {
    int px, py;
    double qx, qy;
    Eigen::Vector2d v_robot;
  };
  static constexpr std::uint32_t unknown = 0xffffffffu;

  void velocities() {
    stage_ = 1;
    const double dv = h_.dv();
    reach_ = std::max(h_.threshold() / dv, 0.0) * (1 + 1e-9) + 1e-9;
    const auto& occ = h_.target(k_);
    if (occ.empty()) return;
    for (int j = occ.row_min(); j <= occ.row_max(); ++j)
      for (const auto& iv : occ.row(j))
        for (int i = iv.lo; i <= iv.hi; ++i) {
          const Eigen::Vector2d v = h_.robot_velocity(i, j, k_);
          cells_.push_back({i, j, i - v.x() / dv, j - v.y() / dv, v});
        }
    double vx0 = cells_[0].v_robot.x(), vx1 = vx0, vy0 = cells_[0].v_robot.y(), vy1 = vy0;
    for (const auto& c : cells_) {
      vx0 = std::min(vx0, c.v_robot.x()), vx1 = std::max(vx1, c.v_robot.x());
      vy0 = std::min(vy0, c.v_robot.y()), vy1 = std::max(vy1, c.v_robot.y());
    }
    cx0_ = vx0 / dv, cx1_ = vx1 / dv, cy0_ = vy0 / dv, cy1_ = vy1 / dv;
  }
  void buckets() {
    stage_ = 2;
    double qx0 = cells_[0].qx, qx1 = qx0, qy0 = cells_[0].qy, qy1 = qy0;
    for (const auto& c : cells_) {
      qx0 = std::min(qx0, c.qx), qx1 = std::max(qx1, c.qx);
      qy0 = std::min(qy0, c.qy), qy1 = std::max(qy1, c.qy);
    }
    gx0_ = static_cast<int>(std::floor(qx0)), gy0_ = static_cast<int>(std::floor(qy0));
    gw_ = static_cast<int>(std::floor(qx1)) - gx0_ + 1;
    gh_ = static_cast<int>(std::floor(qy1)) - gy0_ + 1;
    start_.assign(static_cast<std::size_t>(gw_) * static_cast<std::size_t>(gh_) + 1, 0);
    for (const auto& c : cells_) ++start_[bucket_of(c) + 1];
    for (std::size_t b = 1; b < start_.size(); ++b) start_[b] += start_[b - 1];
    order_.resize(cells_.size());
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::uint32_t c = 0; c < cells_.size(); ++c) order_[fill[bucket_of(cells_[c])]++] = c;
    // The P that can have slow cells lie within reach of the q's box.
    mx0_ = static_cast<int>(std::ceil(qx0 - reach_)),
    my0_ = static_cast<int>(std::ceil(qy0 - reach_));
    mw_ = std::max(static_cast<int>(std::floor(qx1 + reach_)) - mx0_ + 1, 0);
    mh_ = std::max(static_cast<int>(std::floor(qy1 + reach_)) - my0_ + 1, 0);
    memo_.assign(static_cast<std::size_t>(mw_) * static_cast<std::size_t>(mh_), {unknown, unknown});
  }
  std::size_t bucket_of(const Cell& c) const {
    return static_cast<std::size_t>(static_cast<int>(std::floor(c.qy)) - gy0_) *
               static_cast<std::size_t>(gw_) +
           static_cast<std::size_t>(static_cast<int>(std::floor(c.qx)) - gx0_);
  }
  /// The slow cells of P, appended to the pool.
  std::pair<std::uint32_t, std::uint32_t> find(int px, int py) {
    const auto first = static_cast<std::uint32_t>(pool_.size());
    const int bx0 = std::max(static_cast<int>(std::floor(px - reach_)) - gx0_, 0);
    const int bx1 = std::min(static_cast<int>(std::floor(px + reach_)) - gx0_, gw_ - 1);
    const int by0 = std::max(static_cast<int>(std::floor(py - reach_)) - gy0_, 0);
    const int by1 = std::min(static_cast<int>(std::floor(py + reach_)) - gy0_, gh_ - 1);
    for (int by = by0; by <= by1; ++by)
      for (int bx = bx0; bx <= bx1; ++bx) {
        const auto b = static_cast<std::size_t>(by) * static_cast<std::size_t>(gw_) +
                       static_cast<std::size_t>(bx);
        for (std::uint32_t o = start_[b]; o < start_[b + 1]; ++o) {
          const Cell& c = cells_[order_[o]];
          const double ex = c.qx - px, ey = c.qy - py;
          // The disc (with its margin) finds the candidates; the atom's own test decides.
          if (ex * ex + ey * ey <= reach_ * reach_ &&
              !h_.fast_enough(c.px - px, c.py - py, c.v_robot))
            pool_.push_back(order_[o]);
        }
      }
    return {first, static_cast<std::uint32_t>(pool_.size())};
  }

  const Horizon& h_;
  std::size_t k_;
  int stage_ = 0;  // 0: nothing, 1: velocities, 2: buckets
  double reach_ = 0;
  double cx0_ = 0, cx1_ = 0, cy0_ = 0, cy1_ = 0;  // robot velocity / dv, bounding box
  int gx0_ = 0, gy0_ = 0, gw_ = 0, gh_ = 0;       // buckets over floor(q)
  int mx0_ = 0, my0_ = 0, mw_ = 0, mh_ = 0;       // memo over P
  std::vector<Cell> cells_;
  std::vector<std::uint32_t> start_, order_, pool_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> memo_;
};

/// The trace of a run that records nothing: its calls compile to nothing, so that the
/// real-time path is the same code with or without CollisionPredictor::trace.
struct NoTrace {
  static void add(std::size_t /*k*/, const Key& /*s*/, double /*w*/, bool /*bad*/) {}
};

/// The mass per (step, position cell) of a traced run (CollisionPredictor::trace).
class StepTrace {
 public:
  explicit StepTrace(std::size_t steps) : cells_(steps + 1) {}
  void add(std::size_t k, const Key& s, double w, bool bad) {
    auto& c = cells_[k][pack({s.px, s.py, 0, 0, 0})];
    c.first += w;
    if (bad) c.second += w;
  }
  std::vector<std::vector<PredictionTrace::CellMass>> steps() const {
    std::vector<std::vector<PredictionTrace::CellMass>> out(cells_.size());
    for (std::size_t k = 0; k < cells_.size(); ++k) {
      for (const auto& [key, mb] : cells_[k]) {
        const Key s = unpack(key);
        out[k].push_back({s.px, s.py, mb.first, mb.second});
      }
    }
    return out;
  }

 private:
  std::vector<std::map<std::uint64_t, std::pair<double, double>>> cells_;
};

/// One prediction: the forward propagation of DESIGN.md §4 with its running sums.
/// Thrown by Propagation when it reaches PredictorOptions::max_work (caught in predict()).
struct OverBudget {};

class Propagation {
 public:
  using Tables = CollisionPredictor::Tables;

  /// Counts the work done (states touched plus `pending` states built for the next step)
  /// against the budget.
  void charge(std::size_t pending) const {
    if (out_.states_touched + pending > options_.max_work) throw OverBudget{};
  }

  Propagation(const models::CellTransitions& transitions, const Tables& tables,
              const workcell::PlanarRobot& robot, const workcell::RobotMotion& motion,
              const PredictorOptions& options, double floor)
      : floor_(floor),
        transitions_(transitions),
        tables_(tables),
        options_(options),
        horizon_(robot, motion, options, transitions.dx(), transitions.dt(), transitions.dv(),
                 &tables),
        m_(horizon_.last_step(options.steps)),
        theta_(options.halt_threshold),
        by_rows_(options.row_sums && tables.aligned && m_ >= 1),
        slow_(horizon_, m_) {}

  Prediction run(const std::vector<std::pair<models::CellState, double>>& start) {
    NoTrace none;
    return run(start, none);
  }
  /// The same, telling `trace` each state's mass at each step (Trace::add(k, state, mass,
  /// bad)). A traced run must not take the last steps by row sums, which never build them.
  template <class Trace>
  Prediction run(const std::vector<std::pair<models::CellState, double>>& start, Trace& trace);
  const Horizon& horizon() const { return horizon_; }
  /// The verdict at the end of a run: HALT once bad + truncation reaches θ, GO when even the
  /// dropped mass cannot bring it there; otherwise the pruning left it open.
  void conclude(const char* decided_by);
  bool ambiguous() const { return ambiguous_; }

 private:
  const double floor_;  // states lighter than this are dropped
  bool ambiguous_ = false;
  /// The verdict is known: bad + truncation reached θ, or cannot with `open` mass still open.
  bool settled(double open) const {
    return out_.bad + out_.truncation >= theta_ ||
           out_.bad + out_.truncation + out_.dropped + open < theta_;
  }
  bool is_safe(const Key& s, std::size_t k) const;
  template <class F>
  void for_rows(const Tables::Slot& sl, int px, int py, F&& f) const;
  void last_step(const Key& t, double w, bool new_state);
  bool last_two_steps(const Mass& states, double& remaining, std::size_t& advanced);

  const models::CellTransitions& transitions_;
  const Tables& tables_;
  const PredictorOptions& options_;
  const Horizon horizon_;
  const std::size_t m_;
  const double theta_;
  const bool by_rows_;  // the last step by row sums (PredictorOptions::row_sums)
  SlowCells slow_;
  Prediction out_;

  struct Head {  // a state at step m - 2 in last_two_steps, and how far its successors went
    Key s;
    double w;
    const models::CellSuccessor* succ;
    const std::uint16_t* order;
    std::uint32_t count, next;
  };
  std::vector<Head> heads_;
};

/// Absorbed as safe at step k: the state's reachable region for the remaining steps meets
/// none of the robot's occupancies.
bool Propagation::is_safe(const Key& s, std::size_t k) const {
  if (k == m_) return true;  // not bad at the horizon: no step left to go wrong
  if (!options_.safe_absorption || s.cls == models::CellTransitions::no_class) return false;
  const int r = static_cast<int>(m_ - k);
  const std::size_t slot = tables_.slot(s.vx, s.vy, s.cls);
  auto reach = [&](int steps) -> models::CellOffsetBox {
    if (steps == 0) return {0, 0, 0, 0};
    return slot != Tables::none && steps <= tables_.steps
               ? tables_.reach[slot * static_cast<std::size_t>(tables_.steps) +
                               static_cast<std::size_t>(steps - 1)]
               : transitions_.reachable(s.vx, s.vy, s.cls, steps);
  };
  const auto box = reach(r);
  for (std::size_t j = k + 1; j <= m_; ++j)
    if (horizon_.target_meets(j, s.px + box.x0, s.py + box.y0, s.px + box.x1, s.py + box.y1))
      return false;
  if (!horizon_.in_step()) return true;
  // The in-step rule at step j tests the segment into P_j. On the aligned grid it starts at
  // P_{j-1} (V = P_j - P_{j-1}), so it lies in the box of both; otherwise it starts within the
  // top speed's travel of P_j.
  const int grow = tables_.aligned
                       ? 0
                       : static_cast<int>(std::ceil(tables_.nv * transitions_.dv() *
                                                    transitions_.dt() / transitions_.dx()));
  for (std::size_t j = k + 1; j <= m_; ++j) {
    const auto b1 = reach(static_cast<int>(j - k));
    auto b0 = tables_.aligned ? reach(static_cast<int>(j - k - 1)) : b1;
    const int x0 = std::min(b0.x0, b1.x0) - grow, x1 = std::max(b0.x1, b1.x1) + grow;
    const int y0 = std::min(b0.y0, b1.y0) - grow, y1 = std::max(b0.y1, b1.y1) + grow;
    if (horizon_.may_cross(s.px + x0, s.py + y0, s.px + x1, s.py + y1, j)) return false;
  }
  return true;
}

/// Calls f(row, i0, i1) for each row of the kernel of slot `sl` (placed at P) that meets the
/// robot at step m, with the columns [i0, i1] it covers there.
template <class F>
void Propagation::for_rows(const Tables::Slot& sl, int px, int py, F&& f) const {
  const workcell::CellSet& cells = horizon_.target(m_);
  if (cells.empty()) return;
  const double* pre = tables_.rows(sl);
  const auto stride = static_cast<std::size_t>(sl.w + 1);
  const int r0 = std::max(0, cells.row_min() - py - sl.by0);
  const int r1 = std::min(sl.h - 1, cells.row_max() - py - sl.by0);
  const int x0 = px + sl.bx0, last = sl.w - 1;
  const auto& spans = horizon_.spans(m_);
  if (!spans.empty()) {
    const workcell::CellInterval* iv = spans.data() + (py + sl.by0 - cells.row_min());
    for (int r = r0; r <= r1; ++r) {
      const int i0 = std::max(iv[r].lo - x0, 0), i1 = std::min(iv[r].hi - x0, last);
      if (i0 <= i1) f(pre + static_cast<std::size_t>(r) * stride, i0, i1);
    }
  } else {
    for (int r = r0; r <= r1; ++r)
      for (const auto& iv : cells.row(py + sl.by0 + r)) {
        const int i0 = std::max(iv.lo - x0, 0), i1 = std::min(iv.hi - x0, last);
        if (i0 <= i1) f(pre + static_cast<std::size_t>(r) * stride, i0, i1);
      }
  }
}

/// The last step of the state t at step m - 1, with mass w, by row sums: the bad mass is the
/// kernel's mass over the occupied cells of its successor box, summed per kernel row from
/// prefix sums over the robot's intervals, less the occupied cells where the human would move
/// with the robot; adds w times the bad, safe and truncated parts. `new_state`: t comes
/// straight from step m - 2, so it is absorbed as safe when its successor box (the one-step
/// reachable box) misses the robot, as is_safe would, and counted otherwise.
void Propagation::last_step(const Key& t, double w, bool new_state) {
  const std::size_t si = tables_.slot(t.vx, t.vy, t.cls);
  if (si == Tables::none || tables_.slots[si].count == 0) {
    out_.truncation += w;  // no kernel: all of it left the abstraction
    out_.states_touched += new_state;
    return;
  }
  const auto& sl = tables_.slots[si];
  double bad = 0;
  bool meets = false;
  for_rows(sl, t.px, t.py, [&](const double* row, int i0, int i1) {
    bad += row[i1 + 1] - row[i0];
    meets = true;
  });
  // The in-step rule at step m: the segments from P into the successor box (aligned grid: each
  // starts at P) lie in the box of P and the successors.
  const int bx0 = t.px + sl.bx0, by0 = t.py + sl.by0;
  const bool cross =
      horizon_.may_cross(std::min(t.px, bx0), std::min(t.py, by0), std::max(t.px, bx0 + sl.w - 1),
                         std::max(t.py, by0 + sl.h - 1), m_);
  meets = meets || cross;
  if (new_state) {
    if (!meets && options_.safe_absorption) {
      out_.safe += w;
      return;
    }
    ++out_.states_touched;
  }
  const double total = tables_.total(sl);
  if (bad > 0 && horizon_.by_velocity()) {
    const double* pre = tables_.rows(sl);
    const auto stride = static_cast<std::size_t>(sl.w + 1);
    double slow_mass = 0;
    slow_.for_candidates(
        t.px, t.py, sl.bx0, sl.by0, sl.bx0 + sl.w - 1, sl.by0 + sl.h - 1, [&](int cx, int cy) {
          const int dpx = cx - t.px, dpy = cy - t.py;  // = V'
          const double* row = pre + static_cast<std::size_t>(dpy - sl.by0) * stride;
          const int i = dpx - sl.bx0;
          slow_mass += row[i + 1] - row[i];
        });
    bad -= slow_mass;
  }
  if (cross) {
    if (horizon_.crossed_contains(t.px, t.py, m_)) {
      // Every segment starts in P's square, which is in the dilated moving cells.
      bad = total;
    } else {
      // The successors outside the moving cells whose segment crosses: one by one (the
      // shadow of the arm seen from P is not one interval per kernel row).
      double eps = 0;
      for (const auto& a : transitions_.successors(t.vx, t.vy, t.cls, eps)) {
        const int qx = t.px + a.dpx, qy = t.py + a.dpy;
        if (!horizon_.is_target(qx, qy, m_) && horizon_.crosses(qx, qy, a.vx, a.vy, m_))
          bad += a.probability;
      }
    }
  }
  bad = std::clamp(bad, 0.0, total);
  out_.truncation += w * tables_.truncation(sl);
  out_.bad += w * bad;
  out_.safe += w * (total - bad);
  out_.states_touched += sl.count;
  charge(0);
}

/// The last two steps in one pass (row sums, m >= 2): each successor of a state at step m - 2
/// is bad at step m - 1 or goes through its last step at once (the states of step m - 1 are
/// never built). With early exit they are taken best first, in decreasing mass, in sweeps over
/// a falling mass floor (each kernel's successors sorted once in the tables), so that the
/// verdict comes after the heavy ones and the many light ones are never looked at. Returns
/// whether the verdict was reached before all were done; `remaining` is then the mass not yet
/// looked at.
bool Propagation::last_two_steps(const Mass& states, double& remaining, std::size_t& advanced) {
  heads_.clear();
  double floor = 0;
  for (const auto& [key, w] : states) {
    const Key s = unpack(key);
    double eps = 1;
    const auto succ = transitions_.successors(s.vx, s.vy, s.cls, eps);
    out_.truncation += w * eps;
    remaining -= w * eps;
    const std::size_t si = tables_.slot(s.vx, s.vy, s.cls);
    if (succ.empty() || si == Tables::none) continue;
    heads_.push_back({s, w, succ.data(), tables_.order.data() + tables_.order_start[si],
                      static_cast<std::uint32_t>(succ.size()), 0});
    floor = std::max(floor, w * succ[heads_.back().order[0]].probability);
  }
  const bool early = options_.early_exit;
  if (early && settled(remaining)) return true;
  for (bool left = !heads_.empty(); left;) {
    left = false;
    floor *= 1.0 / 4;
    if (!early || floor < 1e-300) floor = -1;  // the last sweep takes everything
    for (auto& h : heads_) {
      for (; h.next < h.count; ++h.next) {
        // Without early exit the order does not matter: the kernel's own (by dp) is kinder
        // to the caches than the sorted one.
        const auto& a = h.succ[early ? h.order[h.next] : h.next];
        const double mass_t = h.w * a.probability;
        if (mass_t < floor) break;
        const Key t{h.s.px + a.dpx, h.s.py + a.dpy, a.vx, a.vy, a.next_class};
        if (horizon_.bad(t.px, t.py, t.vx, t.vy, m_ - 1)) {
          out_.bad += mass_t;
        } else {
          last_step(t, mass_t, true);
          advanced = m_;
        }
        remaining -= mass_t;
        if (early && settled(remaining)) return true;
      }
      left = left || h.next < h.count;
    }
  }
  return false;
}

void Propagation::conclude(const char* decided_by) {
  out_.halt = out_.bad + out_.truncation >= theta_;
  out_.decided_by = decided_by;
  ambiguous_ = !out_.halt && out_.dropped > 0 && out_.upper() >= theta_;
}

// Long because each step's classification, verdict check and expansion share the running sums
// (undecided, remaining, pending) and leave the step loop from several points (verdict, horizon,
// early exit, the fused last two steps); those two steps are already apart (last_two_steps).
template <class Trace>
Prediction Propagation::run(const std::vector<std::pair<models::CellState, double>>& start,
                            Trace& trace) {
  const std::size_t m = m_;
  Mass mass, next;
  for (const auto& [s, w] : start)
    mass.emplace_back(pack({s.px, s.py, s.vx, s.vy, transitions_.class_of(s.vx, s.vy, s.ax, s.ay)}),
                      w);
  merge(mass);
  for (std::size_t k = 0;; ++k) {
    out_.states_touched += mass.size();
    double undecided = 0;
    std::size_t kept = 0;
    for (const auto& [key, w] : mass) {
      const auto s = unpack(key);
      const bool bad = horizon_.bad(s.px, s.py, s.vx, s.vy, k);
      trace.add(k, s, w, bad);
      if (bad)
        out_.bad += w;
      else if (is_safe(s, k))
        out_.safe += w;
      else if (w < floor_)
        out_.dropped += w;
      else {
        undecided += w;
        mass[kept++] = {key, w};
      }
    }
    mass.resize(kept);
    out_.undecided = undecided;
    out_.steps_run = k;
    // Both bounds only move towards each other: bad + truncation grows, the upper bound
    // shrinks. So the verdict is known as soon as both fall on one side of the threshold.
    if (out_.bad + out_.truncation >= theta_) {
      out_.halt = true;
      out_.decided_by = "threshold reached";
      if (options_.early_exit || mass.empty() || k == m) break;
    } else if (out_.upper() < theta_) {
      out_.halt = false;
      out_.decided_by = "cannot reach threshold";
      if (options_.early_exit || mass.empty() || k == m) break;
    }
    if (mass.empty() || k == m) {
      conclude("horizon");
      break;
    }
    // Successors that are bad or safe at step k + 1 are absorbed at once (the classification
    // is per state, so doing it before merging changes nothing but the order of the sums);
    // only the undecided ones are merged, and the verdict may be known before all are done.
    // At the last step every successor is bad or safe (positions and velocities decide), so
    // the states of step m are never built; with row sums the states of step m - 1 are not
    // built either: each successor that is not bad at once goes through its last step there
    // and then (the last two steps in one pass, unmerged).
    next.clear();
    double remaining = undecided, pending = 0;
    bool decided = false;
    const bool fused = by_rows_ && k + 2 == m;
    // Where every state expanded now is settled for good (the last one or two steps), the
    // heaviest go first: the verdict "cannot reach the threshold" comes as soon as the mass
    // left falls below the margin, which then leaves the many light states undone; and mass
    // that turns out bad reaches the threshold sooner.
    if (options_.early_exit && (fused || (by_rows_ && k + 1 == m))) {
      if (options_.in_step_tables) {
        sort_by_mass(mass, next);
        next.clear();
      } else {  // the reference
        std::stable_sort(mass.begin(), mass.end(),
                         [](const auto& a, const auto& b) { return a.second > b.second; });
      }
    }
    std::size_t advanced = k + 1;
    if (fused) {
      decided = last_two_steps(mass, remaining, advanced);
    } else {
      for (const auto& [key, w] : mass) {
        const auto s = unpack(key);
        if (by_rows_ && k + 1 == m) {
          last_step(s, w, false);
        } else {
          double eps = 0;
          const auto succ = transitions_.successors(s.vx, s.vy, s.cls, eps);
          out_.truncation += w * eps;
          for (const auto& a : succ) {
            const Key t{s.px + a.dpx, s.py + a.dpy, a.vx, a.vy, a.next_class};
            const double mass_t = w * a.probability;
            if (horizon_.bad(t.px, t.py, t.vx, t.vy, k + 1)) {
              trace.add(k + 1, t, mass_t, true);
              out_.bad += mass_t;
            } else if (is_safe(t, k + 1)) {
              trace.add(k + 1, t, mass_t, false);
              out_.safe += mass_t;
            } else {
              next.emplace_back(pack(t), mass_t);
              pending += mass_t;
            }
          }
          if (k + 1 == m) out_.states_touched += succ.size();
          charge(next.size());
        }
        remaining -= w;
        if (options_.early_exit && settled(remaining + pending)) {
          decided = true;
          break;
        }
      }
    }
    if (decided) {
      // Rounding in the running difference must not leave a phantom undecided mass.
      out_.undecided = remaining + pending > 1e-15 * undecided ? remaining + pending : 0;
      out_.steps_run = advanced;
      out_.halt = out_.bad + out_.truncation >= theta_;
      out_.decided_by = out_.halt ? "threshold reached" : "cannot reach threshold";
      out_.states_touched += next.size();
      break;  // settled(): the dropped mass is already on its side
    }
    if (fused) {
      // Every successor went through its last step: nothing is left undecided.
      out_.undecided = 0;
      out_.steps_run = advanced;
      conclude("horizon");
      break;
    }
    merge(next);
    std::swap(mass, next);
  }
  // At the horizon every state left is safe (is_safe), so undecided mass remains only when the
  // verdict was known earlier.
  out_.stopped_early = out_.undecided > 0;
  return out_;
}

/// A number for a message: 4 significant digits.
std::string num(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return text;
}

/// A HALT without a propagation: nothing is known, the bounds are [0, 1].
Prediction cannot_predict(PredictionStatus status, std::string why) {
  Prediction p;
  p.status = status;
  p.halt = true;
  p.undecided = 1;
  p.decided_by = std::move(why);
  return p;
}

}  // namespace

Prediction CollisionPredictor::predict(
    const std::vector<std::pair<models::CellState, double>>& start, double t0) const noexcept {
  return predict(start, workcell::RobotState{t0, 1, false});
}

Prediction CollisionPredictor::predict(const models::CellState& start,
                                       const workcell::RobotState& robot) const noexcept {
  try {
    return predict(std::vector<std::pair<models::CellState, double>>{{start, 1.0}}, robot);
  } catch (...) {  // the vector's allocation
    return cannot_predict(PredictionStatus::out_of_memory, "out of memory");
  }
}

Prediction CollisionPredictor::predict(const HumanState& h,
                                       const workcell::RobotState& robot) const noexcept {
  for (const double c : {h.x, h.y, h.vx, h.vy, h.ax, h.ay})
    if (!std::isfinite(c))
      return cannot_predict(PredictionStatus::not_finite,
                            "a position, velocity or acceleration is not a finite number");
  return predict(cell_state_of(transitions_, h.x, h.y, h.vx, h.vy, h.ax, h.ay), robot);
}

std::optional<Prediction> CollisionPredictor::unrepresentable(
    const std::vector<std::pair<models::CellState, double>>& start,
    const workcell::RobotState& robot) const {
  using S = PredictionStatus;
  if (!std::isfinite(robot.plan_time) || !std::isfinite(robot.rate))
    return cannot_predict(S::not_finite, "the plan time or the robot's rate is not finite");
  if (robot.trajectory != nullptr) {
    // The rest after a trajectory's last sample is never judged: it must cover what is read.
    const double read = robot.plan_time + plan_read(robot);
    if (robot.plan_time < 0 || !(read <= robot.trajectory->duration() * (1 + 1e-12)))
      return cannot_predict(S::beyond_plan, "the trajectory covers " +
                                                num(robot.trajectory->duration()) +
                                                " s; the prediction reads it from " +
                                                num(robot.plan_time) + " s to " + num(read) + " s");
  } else if (robot.plan_time < 0 || robot.plan_time > plan_.duration()) {
    return cannot_predict(S::beyond_plan, "plan time " + num(robot.plan_time) +
                                              " s outside the plan [0, " + num(plan_.duration()) +
                                              "] s");
  }
  if (start.empty()) return cannot_predict(S::bad_distribution, "no start state");
  const int radius = transitions_.velocity_radius();
  // The propagation indexes positions in 16 bits; its successors move at most `radius` cells
  // a step.
  const long long reach = 32767 - static_cast<long long>(options_.steps + 1) * radius;
  double total = 0;
  for (const auto& [s, w] : start) {
    if (!std::isfinite(w)) return cannot_predict(S::not_finite, "a weight is not finite");
    if (w < 0) return cannot_predict(S::bad_distribution, "a negative weight");
    total += w;
    if (std::abs(s.vx) > radius || std::abs(s.vy) > radius) {
      const double dv = transitions_.dv();
      return cannot_predict(S::outside_velocity_range,
                            "velocity (" + num(s.vx * dv) + ", " + num(s.vy * dv) +
                                ") m/s beyond the abstraction's range of ±" + num(radius * dv) +
                                " m/s per axis");
    }
    if (std::abs(static_cast<long long>(s.px)) > reach ||
        std::abs(static_cast<long long>(s.py)) > reach)
      return cannot_predict(S::outside_grid, "position cell (" + std::to_string(s.px) + ", " +
                                                 std::to_string(s.py) +
                                                 ") beyond the predictor's grid");
  }
  if (!(total > 0) || total > 1 + 1e-9)
    return cannot_predict(S::bad_distribution,
                          "weights summing to " + num(total) + ", not in (0, 1]");
  return std::nullopt;
}

Prediction CollisionPredictor::predict(
    const std::vector<std::pair<models::CellState, double>>& start,
    const workcell::RobotState& robot) const noexcept {
  try {
    if (auto refused = unrepresentable(start, robot)) return std::move(*refused);
    return propagate(start, robot);
  } catch (const std::bad_alloc&) {
    return cannot_predict(PredictionStatus::out_of_memory, "out of memory");
  } catch (const OverBudget&) {
    return cannot_predict(
        PredictionStatus::over_budget,
        "the prediction would classify more than " + num(static_cast<double>(options_.max_work)) +
            " states over its " + std::to_string(options_.steps) +
            " steps (PredictorOptions::max_work; a shorter stop_time or a coarser grid needs "
            "fewer)");
  } catch (const std::exception& e) {
    return cannot_predict(PredictionStatus::failed, e.what());
  } catch (...) {
    return cannot_predict(PredictionStatus::failed, "unknown exception");
  }
}

Prediction CollisionPredictor::propagate(
    const std::vector<std::pair<models::CellState, double>>& start,
    const workcell::RobotState& robot) const {
  const workcell::RobotMotion motion = motion_from(robot);
  const double floor = options_.drop_fraction * options_.halt_threshold;
  Propagation pruned(transitions_, *tables_, robot_, motion, options_, floor);
  Prediction p = pruned.run(start);
  if (!pruned.ambiguous()) return p;
  Propagation exact(transitions_, *tables_, robot_, motion, options_, 0);
  Prediction q = exact.run(start);
  q.refined = true;
  q.states_touched += p.states_touched;
  return q;
}

PredictionTrace CollisionPredictor::trace(const HumanState& h, const workcell::RobotState& robot,
                                          std::size_t max_work) const {
  const Prediction refused = predict(h, robot);
  if (refused.status != PredictionStatus::ok) {
    PredictionTrace out;
    out.prediction = refused;
    return out;
  }
  return trace({{cell_state_of(transitions_, h.x, h.y, h.vx, h.vy, h.ax, h.ay), 1.0}}, robot,
               max_work);
}

PredictionTrace CollisionPredictor::trace(
    const std::vector<std::pair<models::CellState, double>>& start,
    const workcell::RobotState& robot, std::size_t max_work) const {
  PredictionTrace out;
  out.prediction = predict(start, robot);
  if (out.prediction.status != PredictionStatus::ok) return out;
  PredictorOptions o = options_;
  o.early_exit = false;
  o.row_sums = false;
  o.drop_fraction = 0;
  // Every step expanded, successor by successor (a noisy start's 625 points too): more work
  // than the real-time path's budget allows, but not unbounded.
  o.max_work = max_work > 0 ? max_work : 20 * options_.max_work;
  try {
    const workcell::RobotMotion motion = motion_from(robot);
    Propagation run(transitions_, *tables_, robot_, motion, o, 0);
    StepTrace steps(o.steps);
    out.prediction = run.run(start, steps);
    out.steps = steps.steps();
    out.steps.resize(o.steps + 1);  // empty after the last step the robot can be met at
    for (std::size_t k = 0; k <= o.steps; ++k) {
      out.robot_cells.push_back(run.horizon().target(k));
      out.poses.push_back(run.horizon().pose(k));
    }
  } catch (const OverBudget&) {
    out = {};
    out.prediction = cannot_predict(PredictionStatus::over_budget,
                                    "the traced run to the horizon would classify more than " +
                                        num(static_cast<double>(o.max_work)) + " states");
  } catch (const std::bad_alloc&) {
    out = {};
    out.prediction = cannot_predict(PredictionStatus::out_of_memory, "out of memory");
  }
  return out;
}

bool CollisionPredictor::may_reach(const Eigen::Vector2d& p, double max_speed,
                                   const workcell::RobotState& robot, double head_start) const {
  const workcell::RobotMotion motion = motion_from(robot);
  const double dt = transitions_.dt();
  const double horizon = this->horizon();  // through the last step
  const double h = dt / 20;
  const double threshold = options_.impact == workcell::ImpactRule::robot_speed
                               ? options_.robot_speed_threshold
                               : -1.0;  // relative speed: any contact may be an impact
  for (double tau = 0; tau < horizon; tau += h) {
    if (!(motion.max_point_speed(tau, tau + h) > threshold)) continue;
    // Within [τ, τ + h] the link moves at most the bound × h; the person at most max_speed·(τ + h).
    const double reach =
        max_speed * (head_start + tau + h) + motion.max_point_speed(tau, tau + h) * h;
    if (robot_.clearance(motion.pose(tau), p) <= reach + transitions_.dx()) return true;
  }
  return false;
}

PredictorOptions predictor_options(const workcell::Scenario& scenario) {
  PredictorOptions o;
  o.steps = scenario.steps();
  o.question = scenario.question;
  o.go = scenario.go_timing();
  o.impact = scenario.impact_rule;
  o.relspeed_threshold = scenario.relative_speed_threshold;
  o.robot_speed_threshold = scenario.robot_speed_threshold;
  o.halt_threshold = scenario.halt_threshold;
  o.swept = scenario.swept_occupancy;
  o.sweep_tolerance = scenario.sweep_tolerance;
  o.in_step = scenario.in_step_motion;
  o.human_max_acceleration = scenario.human_max_acceleration;
  return o;
}

}  // namespace hrisk::workcell
