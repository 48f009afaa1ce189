#include "abstraction/abstraction_file.hpp"

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <span>
#include <utility>

#include <fmt/format.h>
#include <xxhash.h>

#include "abstraction/detail/hra_v3_checksum.hpp"
#include "abstraction/detail/kernel_tables.hpp"
#include "base/mapped_file.hpp"
#include "base/output_file.hpp"

namespace hrisk::abstraction {

namespace {

constexpr char kMagic[8] = {'H', 'R', 'I', 'S', 'K', 'A', 'B', 'S'};
// The payload is the file from this offset to the end: since version 4 (XXH3-64 checksums),
// `tail -c +257 file.hra | xxhsum -H3` prints its checksum (docs/file-formats.md).
constexpr std::size_t kHeaderBytes = 256;

static_assert(sizeof(StoredSuccessor) == 16 && offsetof(StoredSuccessor, djx) == 4 &&
                  offsetof(StoredSuccessor, probability) == 8,
              "the file stores StoredSuccessor as 16 bytes");

// The fixed header (little-endian, as the host: the file is refused on a big-endian host by
// the magic/checksum checks).
struct Header {
  char magic[8];
  std::uint32_t version;
  std::uint32_t header_bytes;
  double dx, dt, max_speed, max_accel, cut, standing_speed;
  std::int32_t nv, na;
  std::uint32_t num_pdfs, standing_pdf;
  std::uint64_t n_speed_edges, n_par_edges, n_perp_edges, n_cell_pdf;
  std::uint64_t n_kernel_of, n_kernels, n_successors;
  std::uint64_t payload_bytes;
  char model_sha256[64];
  std::uint64_t payload_checksum;
  std::int32_t dv_factor, da_factor;  // since version 3
  std::uint64_t header_checksum;      // over the bytes before this field
};
static_assert(sizeof(Header) <= kHeaderBytes);

// Version 2 is the same without the grid factors (an aligned grid): its header checksum sits
// where version 3 keeps dv_factor, over the bytes before it.
constexpr std::size_t kV2ChecksumAt = offsetof(Header, dv_factor);

// Each table is padded with zeros to a multiple of 8 bytes, so that a memory-mapped file can
// be used in place (every table aligned for its type).
template <class T>
void put(std::string& s, const T* p, std::size_t n) {
  s.append(reinterpret_cast<const char*>(p), n * sizeof(T));
  s.append((8 - s.size() % 8) % 8, '\0');
}
constexpr std::uint64_t padded(std::uint64_t bytes) { return (bytes + 7) / 8 * 8; }

// a * b * c, or nothing when it does not fit in 64 bits.
std::optional<std::uint64_t> product(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  std::uint64_t ab = 0, abc = 0;
  if (__builtin_mul_overflow(a, b, &ab) || __builtin_mul_overflow(ab, c, &abc)) return {};
  return abc;
}

}  // namespace

std::uint64_t file_checksum(std::string_view bytes) {
  return XXH3_64bits(bytes.data(), bytes.size());
}

namespace {

// The header and the payload, separately (a 1 cm payload is a gigabyte: never concatenated
// when saving).
std::pair<std::string, std::string> header_and_payload(const Abstraction& a) {
  const Abstraction::Views t = a.views();
  const ClassRule& r = a.rule();
  std::string payload;
  put(payload, r.speed_edges.data(), r.speed_edges.size());
  put(payload, r.a_par_edges.data(), r.a_par_edges.size());
  put(payload, r.a_perp_edges.data(), r.a_perp_edges.size());
  put(payload, r.cell_pdf.data(), r.cell_pdf.size());
  put(payload, t.kernel_of.data(), t.kernel_of.size());
  put(payload, t.offsets.data(), t.offsets.size());
  put(payload, t.epsilon.data(), t.epsilon.size());
  put(payload, t.error.data(), t.error.size());
  // Successors field by field (a record has no padding; written so that the bytes are
  // reproducible whatever the compiler does): ax, ay, djx, djy, dmx, dmy, probability.
  const std::size_t at = payload.size();
  payload.resize(at + t.successors.size() * sizeof(StoredSuccessor), '\0');
  for (std::size_t i = 0; i < t.successors.size(); ++i) {
    char* p = payload.data() + at + i * sizeof(StoredSuccessor);
    const StoredSuccessor& s = t.successors[i];
    std::memcpy(p, &s.ax, 2);
    std::memcpy(p + 2, &s.ay, 2);
    const std::int8_t off[4] = {s.djx, s.djy, s.dmx, s.dmy};
    std::memcpy(p + 4, off, 4);
    std::memcpy(p + 8, &s.probability, 8);
  }

  Header h;
  std::memset(&h, 0, sizeof h);
  std::memcpy(h.magic, kMagic, 8);
  h.version = kAbstractionFileVersion;
  h.header_bytes = kHeaderBytes;
  const GridSpec& g = a.grid().spec();
  h.dx = g.dx, h.dt = g.dt, h.max_speed = g.max_speed, h.max_accel = g.max_accel;
  h.cut = a.cut();
  h.standing_speed = r.standing_speed;
  h.nv = a.grid().velocity_radius();
  h.na = a.grid().accel_radius();
  h.num_pdfs = r.num_pdfs;
  h.standing_pdf = r.standing_pdf;
  h.n_speed_edges = r.speed_edges.size();
  h.n_par_edges = r.a_par_edges.size();
  h.n_perp_edges = r.a_perp_edges.size();
  h.n_cell_pdf = r.cell_pdf.size();
  h.n_kernel_of = t.kernel_of.size();
  h.n_kernels = t.epsilon.size();
  h.n_successors = t.successors.size();
  h.payload_bytes = payload.size();
  std::memcpy(h.model_sha256, a.motion_model_checksum().data(),
              std::min<std::size_t>(64, a.motion_model_checksum().size()));
  h.payload_checksum = file_checksum(payload);
  h.dv_factor = a.grid().dv_factor();
  h.da_factor = a.grid().da_factor();
  h.header_checksum =
      file_checksum({reinterpret_cast<const char*>(&h), offsetof(Header, header_checksum)});
  std::string out(kHeaderBytes, '\0');
  std::memcpy(out.data(), &h, sizeof h);
  return {std::move(out), std::move(payload)};
}

}  // namespace

std::string abstraction_bytes(const Abstraction& a) {
  auto [header, payload] = header_and_payload(a);
  return header + payload;
}

std::optional<std::string> save_abstraction(const Abstraction& a, const std::string& path) {
  const auto [header, payload] = header_and_payload(a);
  // Atomic: a failed write leaves the old file as it was (base/output_file.hpp).
  base::OutputFile os(path);
  os.write(header.data(), static_cast<std::streamsize>(header.size()));
  os.write(payload.data(), static_cast<std::streamsize>(payload.size()));
  return os.commit();
}

namespace {

/// The tolerance of a kernel's mass: its successors' probabilities plus its truncation ε must
/// be 1 within the quadrature's error bound for it plus this (the rounding of ~10^3 summed
/// terms, and the mixture's own normalisation, both far below it).
constexpr double kMassSlack = 1e-6;

/// Meaning, not only bytes: checksums prove the file is the one that was written, not that it
/// is an abstraction. Every number the predictor sums must be a probability, every kernel's
/// mass must add up to 1, and every successor must land inside the grid (a velocity beyond it
/// would index outside the predictor's tables). A poisoned file is refused with the kernel,
/// the successor and the field named — never turned into a GO.
std::optional<std::string> meaning_error(const Header& h, const ClassRule& rule,
                                         const Abstraction::Views& t) {
  auto bad = [](double v) { return !std::isfinite(v); };
  if (bad(h.cut) || h.cut < 0 || h.cut > 1)
    return fmt::format("header field cut = {} is not a probability in [0, 1]", h.cut);
  if (bad(h.standing_speed) || h.standing_speed < 0 || h.standing_speed > h.max_speed)
    return fmt::format("header field standing_speed = {} m/s is not in [0, max_speed = {}]",
                       h.standing_speed, h.max_speed);
  for (const auto* edges : {&rule.speed_edges, &rule.a_par_edges, &rule.a_perp_edges})
    for (std::size_t i = 0; i < edges->size(); ++i)
      if (bad((*edges)[i]) || (i > 0 && !((*edges)[i] > (*edges)[i - 1])))
        return fmt::format("conditioning-bin edge {} = {} is not finite and increasing", i,
                           (*edges)[i]);
  const int nv = h.nv, na = h.na, kv = h.dv_factor, ka = h.da_factor;
  // The base velocity of each kernel (kernel_of is indexed by (vx, vy, pdf), vx, vy in [0, nv]),
  // so that its successors' velocities V + m can be checked against the grid.
  std::vector<std::pair<int, int>> base(t.epsilon.size(), {-1, -1});
  for (std::size_t i = 0; i < t.kernel_of.size(); ++i) {
    const std::int32_t k = t.kernel_of[i];
    if (k < 0) continue;
    const std::size_t v0 = i / h.num_pdfs;
    const std::pair<int, int> v{static_cast<int>(v0 / (static_cast<std::size_t>(nv) + 1)),
                                static_cast<int>(v0 % (static_cast<std::size_t>(nv) + 1))};
    auto& b = base[static_cast<std::size_t>(k)];
    b = b.first == -1 || b == v ? v : std::pair{-2, -2};  // shared by two velocities: not checked
  }
  for (std::size_t k = 0; k < t.epsilon.size(); ++k) {
    const double eps = t.epsilon[k], err = t.error[k];
    if (bad(eps) || eps < 0 || eps > 1)
      return fmt::format("kernel {}: truncation mass ε = {} is not a probability in [0, 1]", k,
                         eps);
    if (bad(err) || err < 0 || err > 1e-2)
      return fmt::format("kernel {}: integration error bound {} is not in [0, 0.01]", k, err);
    double mass = 0;
    for (std::uint64_t i = t.offsets[k]; i < t.offsets[k + 1]; ++i) {
      const StoredSuccessor& st = t.successors[i];
      const double p = st.probability;
      if (bad(p) || p < 0 || p > 1)
        return fmt::format("kernel {}: successor {}: probability {} is not in [0, 1]", k,
                           i - t.offsets[k], p);
      const Successor su = st.decode(kv, ka);
      if (std::abs(su.ax) > na || std::abs(su.ay) > na)
        return fmt::format(
            "kernel {}: successor {}: acceleration cell ({}, {}) beyond the grid's "
            "±{}",
            k, i - t.offsets[k], su.ax, su.ay, na);
      if (const auto [vx, vy] = base[k];
          vx >= 0 && (std::abs(vx + su.mx) > nv || std::abs(vy + su.my) > nv))
        return fmt::format("kernel {}: successor {}: velocity cell ({}, {}) beyond the grid's ±{}",
                           k, i - t.offsets[k], vx + su.mx, vy + su.my, nv);
      mass += p;
    }
    const double total = mass + eps;
    if (!(std::abs(total - 1) <= err + kMassSlack))
      return fmt::format(
          "kernel {}: its successors' probabilities ({}) plus its truncation ε ({}) sum to {}, "
          "not 1 (tolerance {:.3g}: the kernel's integration error bound + {:.0e})",
          k, mass, eps, total, err + kMassSlack, kMassSlack);
  }
  return std::nullopt;
}

// Parses `b`; with an owner (a mapping of the file) the tables are used in place.
// Long because it is the file's checks in the order of its bytes (magic, version, header and
// payload checksums, grid, table sizes, index ranges), each returning through the one `fail`; the
// tables are read only once the header's checks have passed.
AbstractionLoad parse(const std::string& name, std::string_view b,
                      std::shared_ptr<const void> owner) {
  AbstractionLoad out;
  auto fail = [&](const std::string& what) {
    out.diagnostic = Diagnostic{.message = what, .file = name};
    out.error = headline(out.diagnostic);
    return out;
  };
  if (b.size() < 12 || std::memcmp(b.data(), kMagic, 8) != 0)
    return b.size() < 8 ? fail(fmt::format("truncated abstraction file: {} bytes", b.size()))
                        : fail("not an hrisk abstraction file (bad magic)");
  std::uint32_t version;
  std::memcpy(&version, b.data() + 8, 4);
  if (version < 2 || version > kAbstractionFileVersion)
    return fail(fmt::format(
        "abstraction file version {} is not supported (this hrisk reads versions 2, 3 and {}); "
        "rebuild it with 'hrisk abstract'",
        version, kAbstractionFileVersion));
  // Versions 2 and 3 have the older checksum, 4 has XXH3-64.
  const auto hash = version >= 4 ? file_checksum : detail::hra_v3_checksum;
  if (b.size() < kHeaderBytes)
    return fail(fmt::format("truncated abstraction file: {} bytes, the header alone needs {}",
                            b.size(), kHeaderBytes));
  Header h;
  std::memcpy(&h, b.data(), sizeof h);
  if (version == 2) {
    // The fields up to the payload checksum are laid out alike; the grid is aligned.
    std::uint64_t v2_checksum = 0;
    std::memcpy(&v2_checksum, b.data() + kV2ChecksumAt, sizeof v2_checksum);
    if (hash({b.data(), kV2ChecksumAt}) != v2_checksum)
      return fail("corrupted header (checksum mismatch)");
    h.dv_factor = 1;
    h.da_factor = 1;
  } else if (hash({b.data(), offsetof(Header, header_checksum)}) != h.header_checksum) {
    return fail("corrupted header (checksum mismatch)");
  }
  if (b.size() != kHeaderBytes + h.payload_bytes)
    return fail(fmt::format("{} abstraction file: {} bytes, the header announces {}",
                            b.size() < kHeaderBytes + h.payload_bytes ? "truncated" : "oversized",
                            b.size(), kHeaderBytes + h.payload_bytes));
  const std::string_view payload = b.substr(kHeaderBytes);
  if (hash(payload) != h.payload_checksum) return fail("corrupted payload (checksum mismatch)");

  std::string err;
  const std::optional<Grid> grid =
      Grid::make({h.dx, h.dt, h.max_speed, h.max_accel, h.dv_factor, h.da_factor}, err);
  if (!grid) return fail("inconsistent header: " + err);
  if (grid->velocity_radius() != h.nv || grid->accel_radius() != h.na)
    return fail("inconsistent header: the grid radii do not match dx, dt and the bounds");
  // Each count is bounded by the payload it would need before `expect` is trusted: a count
  // such as 2^61 would add 2^64 bytes to it, that is none (unsigned sums wrap).
  const std::uint64_t room = h.payload_bytes;
  const bool counts_fit = h.n_speed_edges <= room / 8 && h.n_par_edges <= room / 8 &&
                          h.n_perp_edges <= room / 8 && h.n_cell_pdf <= room / 4 &&
                          h.n_kernel_of <= room / 4 && h.n_kernels <= room / 24 &&
                          h.n_successors <= room / 16;
  const std::uint64_t expect = 8 * (h.n_speed_edges + h.n_par_edges + h.n_perp_edges) +
                               padded(4 * h.n_cell_pdf) + padded(4 * h.n_kernel_of) +
                               8 * (h.n_kernels + 1) + 16 * h.n_kernels + 16 * h.n_successors;
  const std::uint64_t nv1 = static_cast<std::uint64_t>(h.nv) + 1;  // the grid's radius
  if (!counts_fit || expect != h.payload_bytes || product(nv1, nv1, h.num_pdfs) != h.n_kernel_of ||
      product(h.n_speed_edges + 1, h.n_par_edges + 1, h.n_perp_edges + 1) != h.n_cell_pdf ||
      h.standing_pdf >= h.num_pdfs)
    return fail("inconsistent header: table sizes do not add up");

  std::size_t at = 0;
  auto take = [&](auto& vec, std::uint64_t n) {
    vec.resize(n);
    std::memcpy(vec.data(), payload.data() + at, n * sizeof(vec[0]));
    at = padded(at + n * sizeof(vec[0]));
  };
  auto view = [&]<class T>(std::span<const T>& v, std::uint64_t n) {
    v = {reinterpret_cast<const T*>(payload.data() + at), static_cast<std::size_t>(n)};
    at = padded(at + n * sizeof(T));
  };
  ClassRule rule;
  rule.standing_speed = h.standing_speed;
  rule.num_pdfs = h.num_pdfs;
  rule.standing_pdf = h.standing_pdf;
  take(rule.speed_edges, h.n_speed_edges);
  take(rule.a_par_edges, h.n_par_edges);
  take(rule.a_perp_edges, h.n_perp_edges);
  take(rule.cell_pdf, h.n_cell_pdf);
  Abstraction::Views t;
  view(t.kernel_of, h.n_kernel_of);
  view(t.offsets, h.n_kernels + 1);
  view(t.epsilon, h.n_kernels);
  view(t.error, h.n_kernels);
  view(t.successors, h.n_successors);
  // Every index must be in range, so that lookups never read outside the tables.
  for (std::uint32_t p : rule.cell_pdf)
    if (p >= h.num_pdfs) return fail("inconsistent tables: a pdf index is out of range");
  for (std::int32_t k : t.kernel_of)
    if (k < -1 || k >= static_cast<std::int64_t>(h.n_kernels))
      return fail("inconsistent tables: a kernel index is out of range");
  if (t.offsets.front() != 0 || t.offsets.back() != h.n_successors)
    return fail("inconsistent tables: successor offsets");
  for (std::size_t i = 1; i < t.offsets.size(); ++i)
    if (t.offsets[i] < t.offsets[i - 1]) return fail("inconsistent tables: successor offsets");
  if (auto why = meaning_error(h, rule, t)) return fail("meaningless tables: " + *why);
  std::string checksum(h.model_sha256, 64);
  if (owner) {
    out.abstraction = Abstraction::from_views(*grid, std::move(rule), std::move(checksum), h.cut, t,
                                              std::move(owner));
    return out;
  }
  // From caller-owned bytes: copy the tables.
  Abstraction::Tables copy{{t.kernel_of.begin(), t.kernel_of.end()},
                           {t.offsets.begin(), t.offsets.end()},
                           {t.epsilon.begin(), t.epsilon.end()},
                           {t.error.begin(), t.error.end()},
                           {t.successors.begin(), t.successors.end()}};
  out.abstraction =
      Abstraction::from_tables(*grid, std::move(rule), std::move(checksum), h.cut, std::move(copy));
  return out;
}

}  // namespace

AbstractionLoad parse_abstraction(const std::string& name, std::string_view bytes) {
  return parse(name, bytes, nullptr);
}

AbstractionLoad load_abstraction(const std::string& path) {
  // Mapped, pre-faulted and used in place: here touching fresh memory costs far more than
  // reading the page cache (a 5 cm file loads in about a millisecond instead of tens).
  auto file = std::make_shared<base::MappedFile>();
  if (file->open(path, base::MappedFile::Access::in_place)) {
    AbstractionLoad out;
    out.diagnostic = Diagnostic{.message = fmt::format("cannot open the abstraction file: {}",
                                                       std::strerror(file->error_number())),
                                .file = path};
    out.error = headline(out.diagnostic);
    return out;
  }
  // What could not be mapped (a pipe) was read into a buffer: its tables are copied.
  const std::string_view bytes = file->text();
  const bool in_place = file->mapped();
  return parse(path, bytes, in_place ? std::shared_ptr<const void>(std::move(file)) : nullptr);
}

std::optional<std::string> check_motion_model(const Abstraction& a,
                                              const models::HumanMotionParameters& model,
                                              const std::string& abstraction_name,
                                              const std::string& model_name) {
  const std::string c = abstraction::motion_model_checksum(model);
  if (c == a.motion_model_checksum()) return std::nullopt;
  return fmt::format(
      "{}: error: the abstraction was built from a different motion model than {} (model "
      "checksum {} in the file, {} for {})",
      abstraction_name, model_name, a.motion_model_checksum().substr(0, 12), c.substr(0, 12),
      model_name);
}

}  // namespace hrisk::abstraction
