#pragma once
// abstraction/: from recorded human motion to a DTMC. Trajectories, derivatives and body-frame
// accelerations; the fitted acceleration pdfs; the grid; the translation-invariant transition
// kernel of each velocity cell (this header), integrated once and stored in .hra files; the
// on-the-fly local DTMC the predictor walks; Monte Carlo validation and the fit reports.
// Depends on models/ only. Entry point: abstraction::Abstraction.

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "abstraction/grid.hpp"
#include "base/parallel_for.hpp"
#include "models/human_motion.hpp"

namespace hrisk::abstraction {

/// One successor of a kernel, as a KernelView gives it: from (P, V, A) it leads to
/// (P + kv V + j, V + m, A') with probability `probability` (kv = Grid::dv_factor()). On the
/// paper's aligned grid j = m = A', i.e. (P + V + A', V + A', A').
struct Successor {
  std::int16_t ax = 0, ay = 0;  ///< next acceleration cell A'
  std::int16_t jx = 0, jy = 0;  ///< position offset beyond kv V, cells
  std::int16_t mx = 0, my = 0;  ///< velocity increment V' - V, cells
  double probability = 0;

  /// The successor state of `s` (kv: Grid::dv_factor()): (P + kv V + j, V + m, A').
  CellState next(const CellState& s, int kv) const {
    return {s.px + kv * s.vx + jx, s.py + kv * s.vy + jy, s.vx + mx, s.vy + my, ax, ay};
  }
};

/// floor(j / kv + 1/2) = floor((2 j + kv) / (2 kv)): the velocity increment a position offset
/// j beyond kv V implies before the stored correction (StoredSuccessor).
inline int velocity_base(int j, int kv) {
  const int n = 2 * j + kv, d = 2 * kv;
  return n >= 0 ? n / d : -((-n + d - 1) / d);
}

/// A successor as stored (16 bytes, the .hra record): A' and the probability, and the offsets
/// that recover j and m on coarse grids (all zero on the aligned grid):
/// j = ka A' + dj, m = floor(j / kv + 1/2) + dm (kv, ka: Grid::dv_factor(), da_factor()).
struct StoredSuccessor {
  std::int16_t ax = 0, ay = 0;
  std::int8_t djx = 0, djy = 0, dmx = 0, dmy = 0;
  double probability = 0;

  /// Encodes `s` (throws std::out_of_range if an offset does not fit 8 bits).
  static StoredSuccessor encode(const Successor& s, int kv, int ka);
  Successor decode(int kv, int ka) const;
  friend bool operator==(const StoredSuccessor&, const StoredSuccessor&) = default;
};

inline Successor StoredSuccessor::decode(int kv, int ka) const {
  const int jx = ka * ax + djx, jy = ka * ay + djy;
  auto c = [](int v) { return static_cast<std::int16_t>(v); };
  return {
      ax,         ay, c(jx), c(jy), c(velocity_base(jx, kv) + dmx), c(velocity_base(jy, kv) + dmy),
      probability};
}

/// The part of the motion model that decides which pdf serves a cell class (V, A).
struct ClassRule {
  double standing_speed = 0.1;  ///< m/s
  std::vector<double> speed_edges, a_par_edges, a_perp_edges;
  std::vector<std::uint32_t> cell_pdf;
  std::uint32_t standing_pdf = 0;
  std::uint32_t num_pdfs = 0;

  static ClassRule from(const models::HumanMotionParameters& p);
};

/// Options of Abstraction::build.
struct KernelOptions {
  double cut = 1e-12;            ///< successors with probability <= cut go to the truncation mass
  double tolerance = 1e-15;      ///< absolute, per integration piece: |K15 - G7| accepted
  int headings = 64;             ///< standing class: headings averaged (a multiple of 8)
  unsigned threads = 0;          ///< 0: std::thread::hardware_concurrency()
  base::StageProgress progress;  ///< stages "standing class", "kernels"; empty: none
  /// Build only the kernels that serve these velocity cells (any quadrant); empty: all.
  std::vector<std::pair<int, int>> velocities;
};

/// What a build did and how accurate it is.
struct BuildStats {
  double seconds = 0;
  std::size_t kernels = 0;
  std::size_t successors = 0;
  std::size_t bytes = 0;             ///< memory of the kernel tables
  double max_integration_error = 0;  ///< max over kernels of the summed |K15 - G7| estimates
  double heading_error = 0;          ///< standing class: sum_A' |mean over N - mean over N/2|
  double max_truncation = 0;         ///< max epsilon over kernels
  double mass_speed = 0, mass_accel = 0, mass_cut = 0;  ///< max per kernel, by cause
  bool reflection_symmetric = false;  ///< the pdfs are mirror-symmetric in a_perp (measured)
};

/// Estimate of a build's size, made before anything is allocated.
struct BuildEstimate {
  std::size_t kernels = 0;
  std::size_t successors = 0;
  std::size_t peak_bytes = 0;  ///< during the build (per-kernel lists + final tables)
};

class Abstraction;

/// The successors of one class, rotated from the stored kernel on the fly (by a multiple of
/// 90 degrees): a random-access range of Successor values.
class KernelView {
 public:
  class iterator {
   public:
    using iterator_category = std::random_access_iterator_tag;
    using value_type = Successor;
    using difference_type = std::ptrdiff_t;
    using pointer = void;
    using reference = Successor;
    iterator() = default;
    iterator(const StoredSuccessor* p, int r, int kv, int ka) : p_(p), r_(r), kv_(kv), ka_(ka) {}
    Successor operator*() const { return rotate(p_->decode(kv_, ka_), r_); }
    Successor operator[](difference_type i) const { return rotate(p_[i].decode(kv_, ka_), r_); }
    iterator& operator++() {
      ++p_;
      return *this;
    }
    iterator operator++(int) {
      iterator t = *this;
      ++p_;
      return t;
    }
    iterator& operator+=(difference_type n) {
      p_ += n;
      return *this;
    }
    iterator operator+(difference_type n) const { return {p_ + n, r_, kv_, ka_}; }
    difference_type operator-(const iterator& o) const { return p_ - o.p_; }
    bool operator==(const iterator& o) const { return p_ == o.p_; }
    bool operator!=(const iterator& o) const { return p_ != o.p_; }

   private:
    const StoredSuccessor* p_ = nullptr;
    int r_ = 0, kv_ = 1, ka_ = 1;
  };

  KernelView() = default;
  /// `kv`, `ka`: the grid's factors, to decode the stored successors.
  KernelView(std::span<const StoredSuccessor> base, int rotation, double truncation, int kv = 1,
             int ka = 1)
      : base_(base), r_(rotation), kv_(kv), ka_(ka), truncation_(truncation) {}

  iterator begin() const { return {base_.data(), r_, kv_, ka_}; }
  iterator end() const { return {base_.data() + base_.size(), r_, kv_, ka_}; }
  std::size_t size() const { return base_.size(); }
  bool empty() const { return base_.empty(); }
  Successor operator[](std::size_t i) const { return rotate(base_[i].decode(kv_, ka_), r_); }
  /// The class's truncation mass epsilon: 1 - sum of the probabilities.
  double truncation() const { return truncation_; }
  /// Rotation applied to the stored kernel, in quarter turns.
  int rotation() const { return r_; }
  /// The stored (unrotated) successors.
  std::span<const StoredSuccessor> stored() const { return base_; }

  /// Every (x, y) pair of `s` rotated by r quarter turns counter-clockwise.
  static Successor rotate(Successor s, int r) {
    auto n = [](std::int16_t v) { return static_cast<std::int16_t>(-v); };
    for (int i = 0; i < r; ++i) s = {n(s.ay), s.ax, n(s.jy), s.jx, n(s.my), s.mx, s.probability};
    return s;
  }

 private:
  std::span<const StoredSuccessor> base_;
  int r_ = 0, kv_ = 1, ka_ = 1;
  double truncation_ = 0;
};

/// The translation-invariant transition kernel of the abstraction (docs/abstraction.md): one
/// successor list per (velocity cell, pdf) class, stored for the velocity cells of one quadrant
/// (Vx > 0, Vy >= 0, and V = 0) and rotated by quarter turns for the others.
class Abstraction {
 public:
  /// Builds every kernel (or those of options.velocities) in parallel.
  static Abstraction build(const Grid& grid, const models::HumanMotionParameters& model,
                           const KernelOptions& options = {}, BuildStats* stats = nullptr);
  /// The size of a build, without building.
  static BuildEstimate estimate(const Grid& grid, const models::HumanMotionParameters& model,
                                const KernelOptions& options = {});

  const Grid& grid() const { return grid_; }
  const ClassRule& rule() const { return rule_; }
  /// SHA-256 (hex) of the motion model the kernels were computed from.
  const std::string& motion_model_checksum() const { return model_checksum_; }
  double cut() const { return cut_; }

  /// Index of the pdf serving class (V, A): the standing pdf when |V| dv < standing speed
  /// (or V = 0), else the pdf of the conditioning bin of (|V| dv, R(V)^T A da).
  std::uint32_t pdf_of(int vx, int vy, int ax, int ay) const;
  /// Whether the kernel of (V, A) was built (a restricted build has only some).
  bool has_kernel(int vx, int vy, int ax, int ay) const;
  /// The successors of class (V, A) in O(1). Requires grid().has_velocity(V),
  /// grid().has_accel(A) and has_kernel(V, A); throws std::out_of_range otherwise.
  KernelView successors(int vx, int vy, int ax, int ay) const;
  /// The kernel of velocity cell V with pdf `pdf` (any acceleration cell that selects it), or
  /// nothing if it was not built.
  std::optional<KernelView> kernel(int vx, int vy, std::uint32_t pdf) const;
  /// The class's truncation mass epsilon (same preconditions).
  double truncation(int vx, int vy, int ax, int ay) const;
  /// The class's integration error estimate (same preconditions).
  double error_estimate(int vx, int vy, int ax, int ay) const;

  std::size_t num_kernels() const { return epsilon_.size(); }
  std::size_t num_successors() const { return successors_.size(); }
  std::size_t memory_bytes() const;

  /// The storage (owned tables, or views into a mapped file) and its accessors, for
  /// abstraction_file.cpp and the tests: defined in abstraction/detail/kernel_tables.hpp,
  /// which is not installed.
  struct Tables;
  struct Views;
  static Abstraction from_tables(const Grid& grid, ClassRule rule, std::string checksum, double cut,
                                 Tables tables);
  static Abstraction from_views(const Grid& grid, ClassRule rule, std::string checksum, double cut,
                                Views tables, std::shared_ptr<const void> owner);
  Tables tables() const;
  Views views() const;

 private:
  std::int32_t kernel_id(int vx, int vy, int ax, int ay, int& rotation) const;
  std::int32_t stored_kernel_id(int vx, int vy, std::uint32_t pdf, int& rotation) const;
  KernelView view(std::int32_t id, int rotation) const;

  Grid grid_;
  ClassRule rule_;
  std::string model_checksum_;
  double cut_ = 0;
  // Immutable tables, shared by copies: owned vectors (built, or parsed from memory) or a
  // memory-mapped file.
  std::shared_ptr<const void> storage_;
  std::span<const std::int32_t> kernel_of_;
  std::span<const std::uint64_t> offsets_;
  std::span<const double> epsilon_;
  std::span<const double> error_;
  std::span<const StoredSuccessor> successors_;
  void bind(std::shared_ptr<const Tables> tables);
};

/// SHA-256 (hex) over the motion model's parameters (standing speed, edges, cell map, every
/// pdf's kernels and support), in a fixed binary layout; not dt, which the grid carries.
std::string motion_model_checksum(const models::HumanMotionParameters& model);

/// Whether the pdfs are mirror-symmetric in a_perp (pdf of bin (s, i, j) equals the mirror of
/// that of (s, i, n-1-j), the a_perp edges are symmetric and the standing pdf is symmetric):
/// then the kernels of reflected velocity cells are reflections of each other.
bool reflection_symmetric(const models::HumanMotionParameters& model, double tolerance = 1e-12);

}  // namespace hrisk::abstraction
